#include "arbormesh/volume/assemble.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <limits>
#include <optional>

#include "arbormesh/core/error.h"
#include "arbormesh/core/largest_first.h"
#include "arbormesh/core/port_disk.h"
#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"

namespace arbormesh::volume {
namespace {

std::string describe(const core::Piece& p) {
  return p.name + " (skeleton nodes" + (p.skeleton_nodes.empty() ? " none" : core::node_list(p.skeleton_nodes, 8)) + ")";
}

/// Global vertex ids of shared port points (ring points, then disk interior points).
struct PortVertices {
  std::vector<int> ring;
  std::vector<int> disk;  ///< interior disk points (volume only)
};

/// True when the open surface runs along ring k -> k+1 (so the closing disk must run k+1 -> k).
bool surface_follows_ring(const core::SurfaceMesh& s, const std::vector<int>& ring) {
  if (ring.size() < 2) return false;
  const int a = ring[0], b = ring[1];
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[static_cast<std::size_t>(k)] == a && t[static_cast<std::size_t>((k + 1) % 3)] == b) return true;
  return false;
}

}  // namespace

AssembledSurface assemble_surface(const std::vector<core::Piece>& pieces, const std::vector<core::Port>& ports) {
  AssembledSurface out;
  std::vector<PortVertices> shared(ports.size());
  std::vector<int> uses(ports.size(), 0);
  for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
    const core::Piece& piece = pieces[pi];
    AM_ASSERT(piece.ports.size() == piece.port_rings.size(), "piece ports and rings differ");
    std::vector<int> global(piece.surface.positions.size(), -1);
    for (std::size_t k = 0; k < piece.ports.size(); ++k) {
      const int port = piece.ports[k];
      AM_ASSERT(port >= 0 && static_cast<std::size_t>(port) < ports.size(), "port id out of range");
      auto& sv = shared[static_cast<std::size_t>(port)];
      ++uses[static_cast<std::size_t>(port)];
      const auto& ring = piece.port_rings[k];
      if (sv.ring.empty()) {
        for (int v : ring) {
          sv.ring.push_back(static_cast<int>(out.mesh.positions.size()));
          out.mesh.positions.push_back(piece.surface.positions[static_cast<std::size_t>(v)]);
        }
      }
      if (sv.ring.size() != ring.size())
        throw core::MeshingError(describe(piece) + ": port " + std::to_string(port) + " has " +
                                 std::to_string(ring.size()) + " ring points here but " +
                                 std::to_string(sv.ring.size()) + " on its other side");
      for (std::size_t i = 0; i < ring.size(); ++i) global[static_cast<std::size_t>(ring[i])] = sv.ring[i];
    }
    for (std::size_t v = 0; v < global.size(); ++v)
      if (global[v] < 0) {
        global[v] = static_cast<int>(out.mesh.positions.size());
        out.mesh.positions.push_back(piece.surface.positions[v]);
      }
    std::vector<char> is_base(piece.surface.triangles.size(), 0);
    for (int f : piece.base_faces) is_base[static_cast<std::size_t>(f)] = 1;
    for (std::size_t f = 0; f < piece.surface.triangles.size(); ++f) {
      const auto& t = piece.surface.triangles[f];
      out.mesh.triangles.push_back({global[static_cast<std::size_t>(t[0])], global[static_cast<std::size_t>(t[1])],
                                    global[static_cast<std::size_t>(t[2])]});
      out.mesh.face_tags.push_back(static_cast<int>(pi));
      out.face_kind.push_back(is_base[f] ? SurfaceTag::base : SurfaceTag::bark);
    }
  }
  for (std::size_t p = 0; p < ports.size(); ++p)
    if (uses[p] != 0 && uses[p] != 2)
      throw core::MeshingError("port " + std::to_string(p) + " is used by " + std::to_string(uses[p]) +
                               " piece(s); every port joins exactly two");
  return out;
}

ConformityReport check_conformity(const core::TetMesh& m) {
  using Face = std::array<int, 3>;
  ConformityReport r;
  std::vector<char> used(m.positions.size(), 0);
  for (const auto& e : m.tets)
    for (int i : e) used[static_cast<std::size_t>(i)] = 1;
  // Volumes on all threads, summed per fixed block and then in block order: the same total
  // for any thread count.
  constexpr std::size_t kBlock = 1 << 14;
  const std::size_t blocks = (m.tets.size() + kBlock - 1) / kBlock;
  std::vector<double> block_volume(blocks, 0.0);
  std::vector<std::size_t> block_inverted(blocks, 0);
  tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
    for (std::size_t t = b * kBlock; t < std::min(m.tets.size(), (b + 1) * kBlock); ++t) {
      const double v = core::tet_volume(m, t);
      block_inverted[b] += !(v > 0);
      block_volume[b] += v;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b) {
    r.volume += block_volume[b];
    r.inverted += block_inverted[b];
  }
  std::vector<Face> boundary;
  boundary.reserve(m.boundary.size());
  for (Face f : m.boundary) {
    std::sort(f.begin(), f.end());
    boundary.push_back(f);
  }
  std::sort(boundary.begin(), boundary.end());
  const bool repeated = std::adjacent_find(boundary.begin(), boundary.end()) != boundary.end();
  // Each vertex's faces on all threads (the counts are sums: the same in any order). Within a
  // range of vertices the faces arrive in lexicographic order, as the boundary list is sorted:
  // walk both together from the range's first boundary face.
  struct Counts {
    std::size_t interior = 0, boundary = 0, bad = 0;
  };
  core::TetFaceBuckets buckets(m.tets, m.positions.size());
  const Counts counts = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, m.positions.size(), 1024), Counts{},
      [&](const tbb::blocked_range<std::size_t>& range, Counts c) {
        const Face from{static_cast<int>(range.begin()), std::numeric_limits<int>::min(), std::numeric_limits<int>::min()};
        std::size_t j = static_cast<std::size_t>(std::lower_bound(boundary.begin(), boundary.end(), from) - boundary.begin());
        for (std::size_t v = range.begin(); v != range.end(); ++v)
          buckets.visit(v, [&](const Face& f, int n) {
            while (j < boundary.size() && boundary[j] < f) ++j;
            const bool on_boundary = j < boundary.size() && boundary[j] == f;
            if (n == 2) {
              ++c.interior;
              if (on_boundary) ++c.bad;
            } else if (n == 1) {
              ++c.boundary;
              if (!on_boundary) ++c.bad;
            } else {
              ++c.bad;
            }
          });
        return c;
      },
      [](Counts a, const Counts& b) {
        a.interior += b.interior;
        a.boundary += b.boundary;
        a.bad += b.bad;
        return a;
      });
  r.interior_faces = counts.interior;
  r.boundary_faces = counts.boundary;
  r.nonconforming_faces += counts.bad;
  if (repeated || r.boundary_faces != boundary.size()) ++r.nonconforming_faces;
  for (char u : used) r.unused_nodes += u ? 0 : 1;
  return r;
}

core::TetMesh mesh_volume(const std::vector<core::Piece>& pieces, const std::vector<core::Port>& ports,
                          const VolumeOptions& options, std::vector<std::string>* fallbacks) {
  // Disks are built once per port; both pieces at a port use the same one.
  std::vector<std::optional<core::PortDisk>> disks(ports.size());
  for (const auto& piece : pieces)
    for (int p : piece.ports)
      if (!disks[static_cast<std::size_t>(p)]) disks[static_cast<std::size_t>(p)] = core::make_port_disk(ports[static_cast<std::size_t>(p)]);

  // Close and tetrahedralize each piece on its own.
  std::vector<std::vector<std::vector<int>>> disk_local(pieces.size());  // per piece, per port: local ids of disk interior points
  std::vector<core::TetMesh> local(pieces.size());
  std::vector<std::string> errors(pieces.size()), fallback(pieces.size());
  core::Progress progress("tetrahedralize", pieces.size());
  auto mesh_piece = [&](std::size_t pi) {
    const core::Piece& piece = pieces[pi];
    core::SurfaceMesh s = piece.surface;
    s.face_tags.assign(s.triangles.size(), SurfaceTag::bark);
    for (int f : piece.base_faces) s.face_tags[static_cast<std::size_t>(f)] = SurfaceTag::base;
    disk_local[pi].resize(piece.ports.size());
    for (std::size_t k = 0; k < piece.ports.size(); ++k) {
      const auto& disk = *disks[static_cast<std::size_t>(piece.ports[k])];
      const auto& ring = piece.port_rings[k];
      const int n = static_cast<int>(ring.size());
      const bool flip = surface_follows_ring(piece.surface, ring);
      auto& ids = disk_local[pi][k];
      for (const auto& q : disk.interior) {
        ids.push_back(static_cast<int>(s.positions.size()));
        s.positions.push_back(q);
      }
      auto vid = [&](int i) { return i < n ? ring[static_cast<std::size_t>(i)] : ids[static_cast<std::size_t>(i - n)]; };
      for (const auto& t : disk.triangles) {
        s.triangles.push_back(flip ? std::array<int, 3>{vid(t[0]), vid(t[2]), vid(t[1])}
                                   : std::array<int, 3>{vid(t[0]), vid(t[1]), vid(t[2])});
        s.face_tags.push_back(0);  // interface
      }
    }
    try {
      local[pi] = tetrahedralize(s, options.tet, describe(piece), &fallback[pi]);
      if (!fallback[pi].empty() && !options.diagnostics_dir.empty())
        core::write_off(options.diagnostics_dir + "/" + piece.name + ".off", s);
    } catch (const core::Error& e) {
      errors[pi] = e.what();
      if (!options.diagnostics_dir.empty()) {
        const std::string path = options.diagnostics_dir + "/" + piece.name + ".off";
        if (core::write_off(path, s)) errors[pi] += " (closed piece written to " + path + ")";
      }
    }
    progress.advance();
  };
  {
    const core::ThreadLimit limit(options.threads);
    std::vector<double> cost(pieces.size());
    for (std::size_t pi = 0; pi < pieces.size(); ++pi) cost[pi] = static_cast<double>(pieces[pi].surface.triangles.size());
    core::run_largest_first(cost, mesh_piece);
  }
  progress.finish();
  for (std::size_t pi = 0; pi < pieces.size(); ++pi)
    if (!errors[pi].empty()) throw core::MeshingError(errors[pi]);
  if (fallbacks)
    for (std::size_t pi = 0; pi < pieces.size(); ++pi)
      if (!fallback[pi].empty()) fallbacks->push_back(pieces[pi].name + ": " + fallback[pi]);

  // Stitch: port ring and disk points are shared by their port; everything else is per piece.
  core::TetMesh out;
  std::vector<PortVertices> shared(ports.size());
  for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
    const core::Piece& piece = pieces[pi];
    const core::TetMesh& lm = local[pi];
    std::vector<int> global(lm.positions.size(), -1);
    for (std::size_t k = 0; k < piece.ports.size(); ++k) {
      auto& sv = shared[static_cast<std::size_t>(piece.ports[k])];
      const auto& ring = piece.port_rings[k];
      const auto& ids = disk_local[pi][k];
      if (sv.ring.empty()) {
        for (int v : ring) {
          sv.ring.push_back(static_cast<int>(out.positions.size()));
          out.positions.push_back(lm.positions[static_cast<std::size_t>(v)]);
        }
        for (int v : ids) {
          sv.disk.push_back(static_cast<int>(out.positions.size()));
          out.positions.push_back(lm.positions[static_cast<std::size_t>(v)]);
        }
      }
      for (std::size_t i = 0; i < ring.size(); ++i) global[static_cast<std::size_t>(ring[i])] = sv.ring[i];
      for (std::size_t i = 0; i < ids.size(); ++i) global[static_cast<std::size_t>(ids[i])] = sv.disk[i];
    }
    for (std::size_t v = 0; v < global.size(); ++v)
      if (global[v] < 0) {
        global[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(lm.positions[v]);
      }
    for (const auto& e : lm.tets) {
      out.tets.push_back({global[static_cast<std::size_t>(e[0])], global[static_cast<std::size_t>(e[1])],
                          global[static_cast<std::size_t>(e[2])], global[static_cast<std::size_t>(e[3])]});
      out.tet_tags.push_back(static_cast<int>(pi));
    }
    for (std::size_t f = 0; f < lm.boundary.size(); ++f) {
      if (lm.boundary_tags[f] == 0) continue;  // interface disk: interior of the stitched mesh
      const auto& t = lm.boundary[f];
      out.boundary.push_back({global[static_cast<std::size_t>(t[0])], global[static_cast<std::size_t>(t[1])],
                              global[static_cast<std::size_t>(t[2])]});
      out.boundary_tags.push_back(lm.boundary_tags[f]);
    }
  }
  return out;
}

std::vector<std::array<Eigen::Vector3d, 3>> boundary_edge_nodes(const std::vector<core::Piece>& pieces) {
  std::vector<std::array<Eigen::Vector3d, 3>> out;
  const bool any = std::any_of(pieces.begin(), pieces.end(), [](const core::Piece& p) { return !p.edge_nodes.empty(); });
  if (!any) return out;
  for (const core::Piece& p : pieces) {
    AM_ASSERT(p.edge_nodes.empty() || p.edge_nodes.size() == p.surface.triangles.size(),
              p.name + ": one edge_nodes entry per surface face");
    if (p.edge_nodes.empty())
      out.insert(out.end(), p.surface.triangles.size(), core::no_edge_nodes());
    else
      out.insert(out.end(), p.edge_nodes.begin(), p.edge_nodes.end());
  }
  return out;
}

}  // namespace arbormesh::volume
