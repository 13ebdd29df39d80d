// Gmsh 4.8 behind volume::tetrahedralize. Gmsh's API and its global state stay in this file.

#include <gmsh.h>

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include "tetgen_backend.h"

namespace arbormesh::volume::detail {
namespace {

/// Gmsh's global state for one call: initialized quiet, finalized on every exit path.
struct GmshSession {
  GmshSession() {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 0);
  }
  ~GmshSession() {
    try {
      gmsh::finalize();
    } catch (...) {
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

}  // namespace

namespace {

RunResult gmsh_once(const core::SurfaceMesh& s, int algorithm, double size_factor,
                    const std::vector<Eigen::Vector3d>& added) {
  try {
    GmshSession session;
    gmsh::model::add("piece");
    // The surface as a discrete entity carrying our triangles as they are: no parametrization
    // is built, so Gmsh has nothing to remesh it on and keeps it.
    const int surface = gmsh::model::addDiscreteEntity(2);
    std::vector<std::size_t> node_tags(s.positions.size());
    std::vector<double> coords(3 * s.positions.size());
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      node_tags[i] = i + 1;
      for (int k = 0; k < 3; ++k) coords[3 * i + static_cast<std::size_t>(k)] = s.positions[i][k];
    }
    gmsh::model::mesh::addNodes(2, surface, node_tags, coords);
    std::vector<std::size_t> tri(3 * s.triangles.size());
    for (std::size_t f = 0; f < s.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k)
        tri[3 * f + static_cast<std::size_t>(k)] = static_cast<std::size_t>(s.triangles[f][static_cast<std::size_t>(k)]) + 1;
    gmsh::model::mesh::addElementsByType(surface, 2, {}, tri);
    // A built-in-kernel volume bounded by the discrete surface (a discrete volume is not
    // meshed by generate(3) in Gmsh 4.8).
    const int loop = gmsh::model::geo::addSurfaceLoop({surface});
    const int volume = gmsh::model::geo::addVolume({loop});
    // Points inside the slivers of an earlier run (mend_slivers): discrete point entities with
    // node tags after the surface's (so the surface keeps tags 1..n), embedded in the volume.
    std::vector<int> embedded;
    for (std::size_t k = 0; k < added.size(); ++k) {
      const int point = gmsh::model::addDiscreteEntity(0);
      gmsh::model::mesh::addNodes(0, point, {s.positions.size() + k + 1}, {added[k].x(), added[k].y(), added[k].z()});
      embedded.push_back(point);
    }
    gmsh::model::geo::synchronize();
    if (!embedded.empty()) gmsh::model::mesh::embed(0, embedded, 3, volume);
    // Node tags as given (Gmsh renumbers by entity, points first, after meshing by default).
    gmsh::option::setNumber("Mesh.Renumber", 0);
    gmsh::option::setNumber("Mesh.Algorithm3D", algorithm);
    gmsh::option::setNumber("Mesh.MeshSizeFactor", size_factor);
    // Gmsh's own optimizer (Debian's Gmsh has no Netgen): it moves and swaps inside the volume
    // only (the boundary is checked afterwards all the same).
    gmsh::option::setNumber("Mesh.Optimize", 1);
    gmsh::model::mesh::generate(3);

    std::vector<std::size_t> tags;
    std::vector<double> xyz, param;
    gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, false, false);
    std::size_t max_tag = 0;
    for (std::size_t t : tags) max_tag = std::max(max_tag, t);
    // Input nodes keep their tags 1..n; Gmsh's new nodes follow in tag order.
    std::vector<int> index(max_tag + 1, -1);
    std::vector<Eigen::Vector3d> points(s.positions.size());
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const Eigen::Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (tags[i] >= 1 && tags[i] <= s.positions.size()) {
        index[tags[i]] = static_cast<int>(tags[i] - 1);
        points[tags[i] - 1] = p;
      }
    }
    std::vector<std::size_t> extra;
    for (std::size_t t : tags)
      if (t > s.positions.size()) extra.push_back(t);
    std::sort(extra.begin(), extra.end());
    for (std::size_t t : extra) index[t] = static_cast<int>(points.size()), points.emplace_back();
    for (std::size_t i = 0; i < tags.size(); ++i)
      if (tags[i] > s.positions.size()) points[static_cast<std::size_t>(index[tags[i]])] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};

    std::vector<std::size_t> el_tags, el_nodes;
    gmsh::model::mesh::getElementsByType(4, el_tags, el_nodes);
    std::vector<std::array<int, 4>> tets(el_tags.size());
    for (std::size_t e = 0; e < tets.size(); ++e)
      for (int k = 0; k < 4; ++k) {
        const std::size_t t = el_nodes[4 * e + static_cast<std::size_t>(k)];
        tets[e][static_cast<std::size_t>(k)] = t <= max_tag ? index[t] : -1;
      }
    return checked_tet_mesh(s, std::move(points), std::move(tets), "Gmsh");
  } catch (const std::string& e) {  // Gmsh 4.8's API throws its last error message
    return RunResult::failed(FailureKind::reported, "Gmsh: " + e);
  } catch (const std::exception& e) {
    return RunResult::failed(FailureKind::reported, std::string("Gmsh: ") + e.what());
  } catch (...) {
    return RunResult::failed(FailureKind::reported, "Gmsh failed");
  }
}

}  // namespace

RunResult run_gmsh(const core::SurfaceMesh& s, int algorithm, double size_factor, bool mend) {
  RunResult first = gmsh_once(s, algorithm, size_factor, {});
  if (!mend) return first;
  return mend_slivers(std::move(first), s, [&](const std::vector<Eigen::Vector3d>& added) {
    return gmsh_once(s, algorithm, size_factor, added);
  });
}

}  // namespace arbormesh::volume::detail
