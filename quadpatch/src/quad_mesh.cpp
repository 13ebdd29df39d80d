#include "arbormesh/quadpatch/quad_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace arbormesh::quadpatch {
namespace {

Eigen::Vector3d newell_normal(const QuadMesh& mesh, std::size_t face) {
  const std::array<int, 4>& q = mesh.quads[face];
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) n += mesh.positions[q[i]].cross(mesh.positions[q[(i + 1) % 4]]);
  return n;
}

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

/// Union-find over face indices, for the components.
struct Components {
  std::vector<std::size_t> parent;
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

}  // namespace

double scaled_jacobian(const QuadMesh& mesh, std::size_t face) {
  const Eigen::Vector3d n = newell_normal(mesh, face);
  const double n_norm = n.norm();
  if (!(n_norm > 0.0)) return -1.0;
  const std::array<int, 4>& q = mesh.quads[face];
  double worst = 1.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p = mesh.positions[q[i]];
    const Eigen::Vector3d e1 = mesh.positions[q[(i + 1) % 4]] - p;
    const Eigen::Vector3d e2 = mesh.positions[q[(i + 3) % 4]] - p;
    const double scale = e1.norm() * e2.norm();
    if (!(scale > 0.0)) return -1.0;
    worst = std::min(worst, e1.cross(e2).dot(n) / (n_norm * scale));
  }
  return worst;
}

core::SurfaceMesh triangulate(const QuadMesh& mesh) {
  core::SurfaceMesh out;
  out.positions = mesh.positions;
  out.triangles.reserve(2 * mesh.quads.size());
  if (!mesh.face_tags.empty()) out.face_tags.reserve(2 * mesh.quads.size());
  for (std::size_t f = 0; f < mesh.quads.size(); ++f) {
    const std::array<int, 4>& q = mesh.quads[f];
    const double d02 = (mesh.positions[q[0]] - mesh.positions[q[2]]).squaredNorm();
    const double d13 = (mesh.positions[q[1]] - mesh.positions[q[3]]).squaredNorm();
    if (d02 <= d13) {
      out.triangles.push_back({q[0], q[1], q[2]});
      out.triangles.push_back({q[0], q[2], q[3]});
    } else {
      out.triangles.push_back({q[1], q[2], q[3]});
      out.triangles.push_back({q[1], q[3], q[0]});
    }
    if (!mesh.face_tags.empty()) out.face_tags.insert(out.face_tags.end(), 2, mesh.face_tags[f]);
  }
  return out;
}

double enclosed_volume(const QuadMesh& mesh) { return core::enclosed_volume(triangulate(mesh)); }

QuadMeshCheck check_quad_mesh(const QuadMesh& mesh) {
  QuadMeshCheck c;
  c.faces = mesh.quads.size();
  struct EdgeUse {
    int forward = 0, backward = 0;  // traversals a->b with a < b, and b->a
    int a = 0, b = 0;
    std::size_t first_face = 0;  // the first quad seen on the edge, joined with the others
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(2 * c.faces + 8);
  std::vector<int> valence(mesh.positions.size(), 0);
  std::vector<std::vector<std::size_t>> faces_of(mesh.positions.size());
  Components components(c.faces);
  for (std::size_t f = 0; f < c.faces; ++f) {
    const std::array<int, 4>& q = mesh.quads[f];
    for (int i = 0; i < 4; ++i) {
      const int a = q[i], b = q[(i + 1) % 4];
      faces_of[a].push_back(f);
      auto [it, inserted] = edges.try_emplace(edge_key(a, b));
      EdgeUse& use = it->second;
      if (inserted) {
        use.a = std::min(a, b);
        use.b = std::max(a, b);
        use.first_face = f;
      } else {
        components.join(f, use.first_face);
      }
      (a < b ? use.forward : use.backward) += 1;
    }
  }
  c.edges = edges.size();
  std::vector<int> boundary_next(mesh.positions.size(), -1);
  std::vector<char> on_boundary(mesh.positions.size(), 0);
  for (const auto& [key, use] : edges) {
    ++valence[use.a];
    ++valence[use.b];
    const int uses = use.forward + use.backward;
    if (uses == 1) {
      ++c.boundary_edges;
      on_boundary[use.a] = on_boundary[use.b] = 1;
      // The boundary runs opposite to the quad's traversal.
      if (use.forward == 1) boundary_next[use.b] = use.a;
      else boundary_next[use.a] = use.b;
    } else if (uses > 2) {
      ++c.nonmanifold_edges;
    } else if (use.forward != 1) {
      ++c.misoriented_edges;
    }
  }
  // Boundary loops: follow boundary_next from each unvisited boundary vertex.
  std::vector<char> visited(mesh.positions.size(), 0);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (boundary_next[v] < 0 || visited[v]) continue;
    ++c.boundary_loops;
    for (int w = static_cast<int>(v); w >= 0 && !visited[w]; w = boundary_next[w]) visited[w] = 1;
  }
  std::size_t used = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (faces_of[v].empty()) {
      ++c.unused_vertices;
      continue;
    }
    ++used;
    // One fan: the faces around v connected through edges at v.
    std::vector<std::size_t>& fs = faces_of[v];
    std::sort(fs.begin(), fs.end());
    fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
    std::unordered_map<int, std::vector<std::size_t>> by_neighbour;
    for (std::size_t f : fs) {
      const std::array<int, 4>& q = mesh.quads[f];
      for (int i = 0; i < 4; ++i)
        if (q[i] == static_cast<int>(v)) {
          by_neighbour[q[(i + 1) % 4]].push_back(f);
          by_neighbour[q[(i + 3) % 4]].push_back(f);
        }
    }
    std::unordered_map<std::size_t, std::size_t> local;
    for (std::size_t i = 0; i < fs.size(); ++i) local[fs[i]] = i;
    Components fan(fs.size());
    for (const auto& [w, list] : by_neighbour)
      for (std::size_t i = 1; i < list.size(); ++i) fan.join(local[list[0]], local[list[i]]);
    std::size_t fans = 0;
    for (std::size_t i = 0; i < fs.size(); ++i) fans += fan.find(i) == i;
    if (fans > 1) ++c.nonmanifold_vertices;
    if (!on_boundary[v] && valence[v] != 4) ++c.irregular_by_valence[valence[v]];
  }
  c.vertices = used;
  for (std::size_t f = 0; f < c.faces; ++f) c.components += components.find(f) == f;
  c.euler = static_cast<long>(used) - static_cast<long>(c.edges) + static_cast<long>(c.faces);
  c.genus = (2 * static_cast<long>(c.components) - c.euler - static_cast<long>(c.boundary_loops)) / 2;
  for (std::size_t f = 0; f < c.faces; ++f) {
    const double j = scaled_jacobian(mesh, f);
    c.min_scaled_jacobian = std::min(c.min_scaled_jacobian, j);
    if (j < 0.3) ++c.below_0_3;
    if (j <= 0.0) ++c.inverted;
  }
  return c;
}

}  // namespace arbormesh::quadpatch
