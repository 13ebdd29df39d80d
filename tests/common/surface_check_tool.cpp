// An independent check of a written whole-tree surface: reads the OFF file with CGAL's own
// reader (not arbormesh's) and asks CGAL's Polygon Mesh Processing whether it is a closed,
// outward-oriented 2-manifold without self-intersections, and whether two of its vertices are
// so close that a tet mesher takes them for one point (TetGen 1.5 merges points closer than
// 1e-8 x the bounding box's diagonal, its default -T tolerance, and then fails).
// Usage: arbormesh_surface_check SURFACE.off [MAX_PAIRS_LISTED (5)]
// Prints one line per property and "surface ok" or "surface BAD"; exit status 0, 1 (bad
// surface) or 2 (unreadable file).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <unordered_map>
#include <utility>
#include <vector>

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s SURFACE.off [MAX_PAIRS_LISTED]\n", argv[0]);
    return 2;
  }
  Mesh mesh;
  if (!CGAL::IO::read_polygon_mesh(argv[1], mesh) || mesh.is_empty()) {
    std::printf("%s: CGAL cannot read it as a polygon mesh\n", argv[1]);
    return 2;
  }
  const bool triangles = CGAL::is_triangle_mesh(mesh);
  const bool closed = CGAL::is_closed(mesh);
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  if (triangles) PMP::self_intersections(mesh, std::back_inserter(pairs));
  const bool outward = triangles && closed && PMP::is_outward_oriented(mesh);
  std::printf("faces %zu vertices %zu\n", static_cast<std::size_t>(mesh.number_of_faces()),
              static_cast<std::size_t>(mesh.number_of_vertices()));
  std::printf("triangles %s\nclosed %s\noutward %s\nself-intersecting pairs %zu\n", triangles ? "yes" : "no",
              closed ? "yes" : "no", outward ? "yes" : "no", pairs.size());
  const std::size_t listed = argc == 3 ? std::strtoul(argv[2], nullptr, 10) : 5;
  for (std::size_t i = 0; i < pairs.size() && i < listed; ++i)
    std::printf("  faces %u and %u intersect\n", static_cast<unsigned>(pairs[i].first), static_cast<unsigned>(pairs[i].second));
  // Vertex pairs closer than kMergeTolerance x the diagonal: a uniform grid of that cell size.
  constexpr double kMergeTolerance = 1e-8;
  const CGAL::Bbox_3 box = CGAL::Polygon_mesh_processing::bbox(mesh);
  const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                    CGAL::square(box.zmax() - box.zmin()));
  const double gap = kMergeTolerance * diagonal;
  std::size_t close_pairs = 0;
  if (gap > 0.0) {
    auto cell = [&](const Kernel::Point_3& p, int dx, int dy, int dz) {
      const auto c = [&](double x, int d) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / gap)) + d) & 0x1fffff; };
      return (c(p.x(), dx) << 42) | (c(p.y(), dy) << 21) | c(p.z(), dz);
    };
    std::unordered_map<std::uint64_t, std::vector<Mesh::Vertex_index>> grid;
    for (const auto v : mesh.vertices()) grid[cell(mesh.point(v), 0, 0, 0)].push_back(v);
    for (const auto v : mesh.vertices())
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find(cell(mesh.point(v), dx, dy, dz));
            if (it == grid.end()) continue;
            for (const auto w : it->second)
              if (v < w && CGAL::squared_distance(mesh.point(v), mesh.point(w)) < gap * gap) {
                if (close_pairs < listed)
                  std::printf("  vertices %u and %u are %g apart\n", static_cast<unsigned>(v), static_cast<unsigned>(w),
                              std::sqrt(CGAL::squared_distance(mesh.point(v), mesh.point(w))));
                ++close_pairs;
              }
          }
  }
  std::printf("vertex pairs closer than %g x the diagonal %zu\n", kMergeTolerance, close_pairs);
  const bool ok = triangles && closed && outward && pairs.empty() && close_pairs == 0;
  std::printf("surface %s\n", ok ? "ok" : "BAD");
  return ok ? 0 : 1;
}
