// An independent check of a written whole-tree surface: reads the OFF file with CGAL's own
// reader (not arbormesh's) and asks CGAL's Polygon Mesh Processing whether it is a closed,
// outward-oriented 2-manifold without self-intersections.
// Usage: arbormesh_surface_check SURFACE.off [MAX_PAIRS_LISTED (5)]
// Prints one line per property and "surface ok" or "surface BAD"; exit status 0, 1 (bad
// surface) or 2 (unreadable file).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/boost/graph/helpers.h>

#include <cstdio>
#include <cstdlib>
#include <iterator>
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
  const bool ok = triangles && closed && outward && pairs.empty();
  std::printf("surface %s\n", ok ? "ok" : "BAD");
  return ok ? 0 : 1;
}
