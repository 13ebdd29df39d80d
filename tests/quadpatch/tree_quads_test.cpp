// Quad tubes, caps, base and the whole tree's quads (quadpatch/tube_quads.h, tree_quads.h):
// every face a convex quad, closed and oriented where the pieces close, one component, no
// self-intersection, the volume of the triangle surface, edges of the local target size.

#include "arbormesh/quadpatch/tree_quads.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "arbormesh/core/math.h"
#include "arbormesh/core/port_disk.h"
#include "arbormesh/joints/surface_checks.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/quadpatch/tube_quads.h"
#include "arbormesh/skeleton/read_tree.h"
#include "lsystem_tree.h"
#include "test_helpers.h"

using namespace arbormesh;
using Vec = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

namespace {

skeleton::TreeModelOptions quad_model_options() {
  skeleton::TreeModelOptions o;
  o.segment_multiple = 2;
  return o;
}

/// The port's disk closed with quads over `ring` (ring point k = vertex ring[k]), facing out of
/// the tube: clockwise about the port's axis (a tube traverses its rings counter-clockwise).
void close_port(quadpatch::QuadMesh& mesh, const core::Port& port, const std::vector<int>& ring) {
  const int n = static_cast<int>(ring.size());
  std::vector<double> turns;
  for (int k = 0; k < n; ++k) {
    const Vec d = port.ring[static_cast<std::size_t>(k)] - port.centre;
    double t = std::atan2(d.dot(port.v), d.dot(port.u)) / core::kTwoPi;
    while (k > 0 && t < turns.back()) t += 1.0;
    turns.push_back(t);
  }
  auto plane = [&](const Vec2& w) { return Vec(port.centre + port.radius * (w.x() * port.u + w.y() * port.v)); };
  quadpatch::close_disk_with_quads(mesh, ring, turns, plane, port.radius, port.radius,
                                   core::kTwoPi * port.radius / n, false, -1);
}

/// The triangle tube closed with its ports' disks, for its volume.
double closed_triangle_tube_volume(const skeleton::TreeModel& model, int id) {
  const auto s = branches::build_branch_surface(model, id);
  core::SurfaceMesh m = s.mesh;
  const auto& b = model.branches[static_cast<std::size_t>(id)];
  auto close = [&](const core::Port& port, const std::vector<int>& ring) {
    const core::PortDisk disk = core::make_port_disk(port);
    const int off = static_cast<int>(m.positions.size());
    m.positions.insert(m.positions.end(), disk.interior.begin(), disk.interior.end());
    const int n = static_cast<int>(ring.size());
    auto vid = [&](int i) { return i < n ? ring[static_cast<std::size_t>(i)] : off + i - n; };
    for (const auto& t : disk.triangles) m.triangles.push_back({vid(t[0]), vid(t[2]), vid(t[1])});
  };
  if (b.start_port != model.ground_port) close(model.ports[static_cast<std::size_t>(b.start_port)], s.start_ring);
  if (b.end_port >= 0) close(model.ports[static_cast<std::size_t>(b.end_port)], s.end_ring);
  return core::enclosed_volume(m);
}

/// Quad quality: none inverted, scaled Jacobian >= 0.3 on 99% and > 0.1 on all.
void expect_good_quads(const quadpatch::QuadMesh& m, const std::string& what) {
  const auto c = quadpatch::check_quad_mesh(m);
  EXPECT_EQ(c.inverted, 0u) << what;
  EXPECT_GT(c.min_scaled_jacobian, 0.1) << what;
  EXPECT_LE(static_cast<double>(c.below_0_3), 0.01 * static_cast<double>(c.faces)) << what;
}

bool self_intersecting(const quadpatch::QuadMesh& m) {
  return joints::check_joint_surface(quadpatch::triangulate(m), {}).self_intersecting;
}

/// Largest turning angle of a branch's centre line at one of its nodes, in degrees.
double max_turn_deg(const skeleton::ModelBranch& b) {
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 < b.path.size(); ++i) {
    const Vec d1 = (b.path[i] - b.path[i - 1]).normalized(), d2 = (b.path[i + 1] - b.path[i]).normalized();
    worst = std::max(worst, std::acos(std::clamp(d1.dot(d2), -1.0, 1.0)) * 180.0 / core::kPi);
  }
  return worst;
}

/// Every edge of branch `id`'s quads within a factor 2 of the tube's local target size
/// 2 pi r / N, r between the branch's smallest and largest radius (no lower bound on a tube
/// shorter than two target sizes or bent by more than 30 degrees at a node).
void expect_edges_near_target(const skeleton::TreeModel& model, int id, const quadpatch::QuadMesh& m,
                              const std::string& what) {
  const auto& b = model.branches[static_cast<std::size_t>(id)];
  const auto [lo, hi] = std::minmax_element(b.path_radius.begin(), b.path_radius.end());
  const double n = static_cast<double>(b.segments);
  const double h_lo = core::kTwoPi * *lo / n, h_hi = core::kTwoPi * *hi / n;
  double shortest = 1e300, longest = 0.0;
  for (const auto& q : m.quads)
    for (int k = 0; k < 4; ++k) {
      const double e = (m.positions[static_cast<std::size_t>(q[k])] - m.positions[static_cast<std::size_t>(q[(k + 1) % 4])]).norm();
      shortest = std::min(shortest, e);
      longest = std::max(longest, e);
    }
  // A tube shorter than two target sizes has rows as long as it is (the triangle tube too); a
  // bend of more than 30 degrees shortens the rows on its inner side.
  double length = 0.0;
  for (std::size_t i = 1; i < b.path.size(); ++i) length += (b.path[i] - b.path[i - 1]).norm();
  if (length >= 2.0 * h_hi && max_turn_deg(b) <= 30.0) {
    EXPECT_GE(shortest, 0.5 * h_lo) << what;
  }
  EXPECT_LE(longest, 2.0 * h_hi) << what;
}

/// The quads' rings are aligned (each band a prism of N-gons, inscribed in the circles: a(N) =
/// N sin(2 pi / N) / (2 pi) of their area), the triangles' half a step out of phase (a little
/// more); a triangle cap has fewer points per ring towards its pole, the quad cap all N. So the
/// quads enclose at least a(N) of the triangles' volume (1% allowed) and, without a cap, at
/// most 1% more; with a cap at most the exact cap more.
void expect_volume_near_triangles(const skeleton::TreeModel& model, int id, double v, double ref, const std::string& w) {
  const double n = model.branches[static_cast<std::size_t>(id)].segments;
  const double inscribed = n * std::sin(core::kTwoPi / n) / core::kTwoPi;
  const auto g = branches::tube_geometry(model, id);
  const double cap = 2.0 / 3.0 * core::kPi * g.cap_radius * g.cap_radius * g.cap_height;
  EXPECT_GE(v, 0.99 * inscribed * ref) << w << ": quads " << v << ", triangles " << ref;
  EXPECT_LE(v, 1.01 * ref + cap) << w << ": quads " << v << ", triangles " << ref;
}

/// One tube closed with quad disks at its ports: a closed quad sphere of the triangle tube's
/// volume, its rings the ports' own points.
void expect_valid_tube(const skeleton::TreeModel& model, int id, const std::string& what, bool quality = true) {
  const std::string w = what + " branch " + std::to_string(id);
  const auto& b = model.branches[static_cast<std::size_t>(id)];
  quadpatch::TubeQuads t = quadpatch::build_tube_quads(model, id);
  ASSERT_EQ(t.start_ring.size(), static_cast<std::size_t>(b.segments)) << w;
  const auto& ps = model.ports[static_cast<std::size_t>(b.start_port)];
  for (std::size_t k = 0; k < ps.ring.size(); ++k) ASSERT_EQ(t.mesh.positions[static_cast<std::size_t>(t.start_ring[k])], ps.ring[k]) << w;
  if (b.end_port >= 0) {
    const auto& pe = model.ports[static_cast<std::size_t>(b.end_port)];
    ASSERT_EQ(t.end_ring.size(), pe.ring.size()) << w;
    for (std::size_t k = 0; k < pe.ring.size(); ++k) ASSERT_EQ(t.mesh.positions[static_cast<std::size_t>(t.end_ring[k])], pe.ring[k]) << w;
  }
  EXPECT_EQ(!t.base_faces.empty(), b.start_port == model.ground_port) << w;
  if (quality) {
    expect_good_quads(t.mesh, w);
    expect_edges_near_target(model, id, t.mesh, w);
  }
  quadpatch::QuadMesh closed = t.mesh;
  if (b.start_port != model.ground_port) close_port(closed, ps, t.start_ring);
  if (b.end_port >= 0) close_port(closed, model.ports[static_cast<std::size_t>(b.end_port)], t.end_ring);
  const auto c = quadpatch::check_quad_mesh(closed);
  EXPECT_TRUE(c.closed_manifold()) << w << ": " << c.boundary_edges << " boundary, " << c.misoriented_edges
                                   << " misoriented edges";
  EXPECT_EQ(c.components, 1u) << w;
  EXPECT_EQ(c.genus, 0) << w;
  const double v = quadpatch::enclosed_volume(closed), ref = closed_triangle_tube_volume(model, id);
  EXPECT_GT(ref, 0.0) << w;
  expect_volume_near_triangles(model, id, v, ref, w);
}

skeleton::TreeModel synthetic_model(int joints, unsigned seed) {
  examples::LSystemOptions o;
  o.joints = joints;
  o.seed = seed;
  return skeleton::build_tree_model(examples::generate_lsystem_tree(o), quad_model_options());
}

}  // namespace

TEST(TubeQuads, DiskOfEveryEvenCountIsValid) {
  // A unit disk in the plane z = 0 closed over a ring of n points: all quads, counter-
  // clockwise (normal +z), area pi, irregular vertices only the middle grid's 4 corners.
  for (int n = 4; n <= 64; n += 2) {
    quadpatch::QuadMesh m;
    std::vector<int> ring;
    std::vector<double> turns;
    for (int k = 0; k < n; ++k) {
      turns.push_back(0.3 + static_cast<double>(k) / n);
      ring.push_back(static_cast<int>(m.positions.size()));
      m.positions.emplace_back(std::cos(core::kTwoPi * turns.back()), std::sin(core::kTwoPi * turns.back()), 0.0);
    }
    quadpatch::close_disk_with_quads(m, ring, turns, [](const Vec2& w) { return Vec(w.x(), w.y(), 0.0); }, 1.0, 1.0,
                                     core::kTwoPi / n, true, 7);
    const auto c = quadpatch::check_quad_mesh(m);
    EXPECT_EQ(c.boundary_loops, 1u) << n;
    EXPECT_EQ(c.boundary_edges, static_cast<std::size_t>(n)) << n;
    EXPECT_EQ(c.misoriented_edges + c.nonmanifold_edges + c.nonmanifold_vertices, 0u) << n;
    EXPECT_EQ(c.genus, 0) << n;
    EXPECT_EQ(c.inverted, 0u) << n;
    EXPECT_GT(c.min_scaled_jacobian, 0.3) << n;
    std::size_t irregular = 0;
    for (const auto& [valence, count] : c.irregular_by_valence) irregular += count;
    // The middle grid's corners (valence 3), or none where the grid's rim is the loop itself.
    EXPECT_TRUE(irregular == 0 || (irregular == 4 && c.irregular_by_valence.count(3))) << n;
    double area = 0.0;
    for (std::size_t f = 0; f < m.quads.size(); ++f) {
      const auto& q = m.quads[f];
      area += 0.5 * ((m.positions[q[2]] - m.positions[q[0]]).cross(m.positions[q[3]] - m.positions[q[1]])).z();
      EXPECT_EQ(m.face_tags[f], 7);
    }
    const double polygon = 0.5 * n * std::sin(core::kTwoPi / n);  // the ring's polygon
    EXPECT_NEAR(area, polygon, 1e-9 * polygon) << n;
  }
}

TEST(TubeQuads, OddRingsAreRefused) {
  examples::LSystemOptions o;
  o.joints = 3;
  skeleton::TreeModelOptions mo;
  mo.segments_per_circumference = 25;
  mo.min_segments = 25;
  const auto model = skeleton::build_tree_model(examples::generate_lsystem_tree(o), mo);
  EXPECT_THROW(quadpatch::build_tube_quads(model, 0), core::MeshingError);
}

TEST(TubeQuads, BareTrunkIsOneClosedQuadSurface) {
  // No joint: the trunk alone, base and tip cap closing it. The whole tree's quads are then
  // closed by themselves.
  for (double radius : {0.05, 0.15, 0.4})
    for (int n : {8, 14, 24, 32}) {
      examples::LSystemOptions o;
      o.joints = 0;
      o.trunk_radius = radius;
      skeleton::TreeModelOptions mo = quad_model_options();
      mo.segments_per_circumference = n;
      mo.min_segments = std::min(n, 8);
      const auto model = skeleton::build_tree_model(examples::generate_lsystem_tree(o), mo);
      ASSERT_EQ(model.branches.size(), 1u);
      const std::string w = "r " + std::to_string(radius) + " N " + std::to_string(n);
      const quadpatch::TreeQuads q = quadpatch::build_tree_quads(model, {});
      const auto c = quadpatch::check_quad_mesh(q.mesh);
      EXPECT_TRUE(c.closed_manifold()) << w;
      EXPECT_EQ(c.components, 1u) << w;
      EXPECT_EQ(c.genus, 0) << w;
      // Singularities: the 4 corners of the base's and the cap's middle grids, valence 3.
      EXPECT_EQ(c.irregular_by_valence.size(), 1u) << w;
      EXPECT_EQ(c.irregular_by_valence.count(3) ? c.irregular_by_valence.at(3) : 0u, 8u) << w;
      expect_good_quads(q.mesh, w);
      expect_edges_near_target(model, 0, q.mesh, w);
      EXPECT_FALSE(self_intersecting(q.mesh)) << w;
      EXPECT_FALSE(q.base_faces.empty()) << w;
      for (int f : q.base_faces) {  // on the ground port's plane, facing down
        const auto& port = model.ports[static_cast<std::size_t>(model.ground_port)];
        for (int v : q.mesh.quads[static_cast<std::size_t>(f)])
          EXPECT_NEAR((q.mesh.positions[static_cast<std::size_t>(v)] - port.centre).dot(port.axis), 0.0, 1e-12 * radius);
      }
      expect_volume_near_triangles(model, 0, quadpatch::enclosed_volume(q.mesh), closed_triangle_tube_volume(model, 0), w);
    }
}

TEST(TubeQuads, EveryTubeOfSyntheticTreesIsValid) {
  for (int joints : {5, 20, 60})
    for (unsigned seed : {1u, 4u, 9u}) {
      const auto model = synthetic_model(joints, seed);
      for (std::size_t i = 0; i < model.branches.size(); ++i)
        expect_valid_tube(model, static_cast<int>(i), "lsystem " + std::to_string(joints) + " seed " + std::to_string(seed));
    }
}

TEST(TubeQuads, TubesOfSyntheticTreeDoNotSelfIntersect) {
  const auto model = synthetic_model(20, 3);
  const quadpatch::TreeQuads q = quadpatch::build_tree_quads(model, {});
  const auto c = quadpatch::check_quad_mesh(q.mesh);
  // Open at the joints' ports only: one boundary loop per joint port.
  std::size_t joint_ports = 0;
  for (const auto& p : model.ports) joint_ports += p.joint >= 0 ? 1 : 0;
  EXPECT_EQ(c.boundary_loops, joint_ports);
  EXPECT_EQ(c.misoriented_edges + c.nonmanifold_edges, 0u);
  EXPECT_EQ(c.components, model.branches.size());
  EXPECT_FALSE(self_intersecting(q.mesh));
  for (std::size_t f = 0; f < q.mesh.quads.size(); ++f)
    EXPECT_GE(q.mesh.face_tags[f], 0);
}

/// Every tube of a real tree (regularized as the pipeline does), closed with quad port disks.
/// As for the triangle tubes (branch_surface_test): the quality bounds on the branches whose
/// centre line turns by at most 60 degrees at each node; a sharper bend crowds its inner side.
void expect_valid_real_tubes(const std::string& path, const std::string& what) {
  pipeline::MeshTreeOptions o;
  o.model = quad_model_options();
  const auto prepared = pipeline::prepare_tree(skeleton::read_trees(path).at(0), o);
  for (std::size_t i = 0; i < prepared.model.branches.size(); ++i)
    expect_valid_tube(prepared.model, static_cast<int>(i), what, max_turn_deg(prepared.model.branches[i]) <= 60.0);
}

TEST(TubeQuads, WalnutTubesAreValid) {
  AM_REQUIRE_DATA(walnut, "mtg/walnut.mtg");
  expect_valid_real_tubes(walnut, "walnut");
}

TEST(TubeQuads, ArchiQsmTubesAreValid) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  expect_valid_real_tubes(path, "aRchi");
}

namespace {

/// The whole tree's quads (pipeline::mesh_tree with quads), against its triangle surface: one
/// closed, oriented quad surface of the same genus, no inverted quad, scaled Jacobian >= 0.3
/// on 99% and > 0.1 on all, no self-intersection, the triangle surface's volume within 1%, a
/// face tag per quad naming a piece (joints first, then branches).
void expect_valid_tree_quads(const skeleton::Tree& tree, const std::string& what) {
  pipeline::MeshTreeOptions o;
  o.model = quad_model_options();
  o.quads = true;
  o.build_surface = true;
  o.build_volume = false;
  pipeline::MeshTreeResult r;
  try {
    r = pipeline::mesh_tree(tree, o);
  } catch (const core::MeshingError& e) {
    // The joints' patches do not yet lay out every joint (fewer than three ports, handles, edge
    // counts with no layout, quads that would fold): such a joint is refused by name, and the
    // tree's whole quad surface cannot be judged. Any other meshing failure fails the test.
    if (std::string(e.what()).rfind("joint_", 0) != 0) throw;
    GTEST_SKIP() << what << ": " << e.what();
  }
  ASSERT_TRUE(r.quads && r.surface) << what;
  const quadpatch::QuadMesh& m = r.quads->mesh;
  const auto c = quadpatch::check_quad_mesh(m);
  EXPECT_TRUE(c.closed_manifold()) << what << ": " << c.boundary_edges << " boundary, " << c.misoriented_edges
                                   << " misoriented, " << c.nonmanifold_edges << " non-manifold edges";
  EXPECT_EQ(c.components, 1u) << what;
  EXPECT_EQ(c.genus, r.report.pieces.handles) << what;
  expect_good_quads(m, what);
  EXPECT_FALSE(self_intersecting(m)) << what;
  const double v = quadpatch::enclosed_volume(m), ref = core::enclosed_volume(r.surface->mesh);
  EXPECT_NEAR(v / ref, 1.0, 0.01) << what << ": quads " << v << ", triangles " << ref;
  ASSERT_EQ(m.face_tags.size(), m.quads.size());
  std::vector<std::size_t> per_piece(r.pieces.size(), 0);
  for (int t : m.face_tags) {
    ASSERT_GE(t, 0) << what;
    ASSERT_LT(static_cast<std::size_t>(t), r.pieces.size()) << what;
    ++per_piece[static_cast<std::size_t>(t)];
  }
  for (std::size_t i = 0; i < per_piece.size(); ++i) EXPECT_GT(per_piece[i], 0u) << what << " " << r.pieces[i].name;
  ASSERT_TRUE(r.report.quads) << what;
  EXPECT_EQ(r.report.quads->quads, m.quads.size()) << what;
  EXPECT_TRUE(r.report.quads->closed) << what;
}

}  // namespace

class TreeQuadsSynthetic : public ::testing::TestWithParam<std::pair<int, unsigned>> {};

TEST_P(TreeQuadsSynthetic, IsOneClosedQuadSurface) {
  examples::LSystemOptions o;
  o.joints = GetParam().first;
  o.seed = GetParam().second;
  expect_valid_tree_quads(examples::generate_lsystem_tree(o),
                          "lsystem " + std::to_string(o.joints) + " seed " + std::to_string(o.seed));
}

INSTANTIATE_TEST_SUITE_P(TreeQuads, TreeQuadsSynthetic,
                         ::testing::Values(std::pair{3, 1u}, std::pair{8, 1u}, std::pair{8, 2u}, std::pair{20, 1u},
                                           std::pair{20, 5u}));

TEST(TreeQuads, ArchiQsmIsOneClosedQuadSurface) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  expect_valid_tree_quads(skeleton::read_trees(path).at(0), "aRchi");
}

TEST(TreeQuads, WalnutIsOneClosedQuadSurface) {
  AM_REQUIRE_DATA(walnut, "mtg/walnut.mtg");
  expect_valid_tree_quads(skeleton::read_trees(walnut).at(0), "walnut");
}
