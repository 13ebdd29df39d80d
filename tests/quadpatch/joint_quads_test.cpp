// The joints' quad patches (quadpatch/joint_quads.h, issue 23 part 1): on hand-made and random
// joints (tests/joints/joint_factory.h), every face a quad, the mesh open exactly at the port
// rings (bit for bit, ring order), no inverted quad, scaled Jacobian >= 0.3 on 99% and > 0.1
// on all, every vertex on the exact skin, singularities only at patch centres and at most two
// per port, the same result twice.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "arbormesh/core/error.h"
#include "arbormesh/joints/joint_skin.h"
#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/quadpatch/joint_quads.h"
#include "arbormesh/skeleton/collisions.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/regularize.h"
#include "../joints/joint_factory.h"
#include "test_helpers.h"

namespace arbormesh {
namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// The model with every ring of joint 0 given an even count (the next one up), as
/// TreeModelOptions::segment_multiple = 2 does for whole trees.
skeleton::TreeModel with_even_rings(skeleton::TreeModel model) {
  for (core::Port& p : model.ports)
    if (p.ring.size() % 2 != 0) core::make_ring(p, static_cast<int>(p.ring.size()) + 1);
  return model;
}

test::JointSpec star(const std::vector<Eigen::Vector3d>& dirs, const std::vector<double>& radii, int max_segments,
                     int min_segments) {
  test::JointSpec s;
  s.name = "star";
  test::BranchingPoint p;
  p.directions = dirs;
  p.radii = radii;
  s.points.push_back(p);
  s.max_segments = max_segments;
  s.min_segments = min_segments;
  return s;
}

/// Everything the quads of joint `j` must satisfy; "" when they do, else what fails.
/// The skin the quads are built on (JointQuadOptions::skin_subdivisions by default).
joints::JointSkin skin_of(const skeleton::TreeModel& model, int j) {
  joints::JointOptions o;
  o.subdivisions = quadpatch::JointQuadOptions().skin_subdivisions;
  return joints::JointSkin(model, j, o);
}

std::string check_joint_quads(const skeleton::TreeModel& model, int j, const quadpatch::JointQuads& q,
                              const joints::JointSkin* skin) {
  const quadpatch::QuadMesh& m = q.mesh;
  const skeleton::ModelJoint& joint = model.joints[at(j)];
  std::string bad;
  auto fail = [&](const std::string& s) { bad += (bad.empty() ? "" : "; ") + s; };
  if (m.face_tags.size() != m.quads.size()) fail("face tags");
  for (int t : m.face_tags)
    if (t != j) { fail("a face tag is not the joint id"); break; }
  for (const auto& f : m.quads) {
    const std::set<int> distinct(f.begin(), f.end());
    if (distinct.size() != 4) { fail("a quad with a repeated vertex"); break; }
  }
  const quadpatch::QuadMeshCheck c = quadpatch::check_quad_mesh(m);
  std::size_t ring_points = 0;
  for (int pid : joint.ports) ring_points += model.ports[at(pid)].ring.size();
  if (c.nonmanifold_edges || c.misoriented_edges || c.nonmanifold_vertices) fail("not an oriented manifold");
  if (c.boundary_loops != joint.ports.size()) fail(std::to_string(c.boundary_loops) + " boundary loops");
  if (c.boundary_edges != ring_points) fail(std::to_string(c.boundary_edges) + " boundary edges");
  if (c.components != 1 || c.genus != 0) fail("not one sphere with holes");
  if (c.unused_vertices) fail("unused vertices");
  if (c.inverted) fail(std::to_string(c.inverted) + " inverted quads");
  if (!(c.min_scaled_jacobian > 0.1)) fail("min scaled Jacobian " + std::to_string(c.min_scaled_jacobian));
  if (static_cast<double>(c.below_0_3) > 0.01 * static_cast<double>(c.faces))
    fail(std::to_string(c.below_0_3) + " of " + std::to_string(c.faces) + " quads under 0.3");
  // The rings, bit for bit and in order: ring point k+1 -> k is an edge of a quad (the joint's
  // side traverses its openings clockwise about the axis; the tube counter-clockwise).
  std::set<std::pair<int, int>> directed;
  for (const auto& f : m.quads)
    for (int k = 0; k < 4; ++k) directed.insert({f[at(k)], f[at((k + 1) % 4)]});
  if (q.port_rings.size() != joint.ports.size()) fail("port_rings");
  std::set<int> ring_vertices;
  for (std::size_t p = 0; p < q.port_rings.size() && p < joint.ports.size(); ++p) {
    const core::Port& port = model.ports[at(joint.ports[p])];
    const auto& r = q.port_rings[p];
    if (r.size() != port.ring.size()) { fail("a ring's size"); continue; }
    for (std::size_t k = 0; k < r.size(); ++k) {
      ring_vertices.insert(r[k]);
      if (!(m.positions[at(r[k])] == port.ring[k])) fail("ring point moved");
      if (!directed.count({r[(k + 1) % r.size()], r[k]}) || directed.count({r[k], r[(k + 1) % r.size()]}))
        fail("ring edge not on the boundary in ring order");
    }
  }
  // Singularities: only the layout's centres, at most two per port.
  std::map<int, int> valence;
  for (const auto& [a, b] : directed) ++valence[a];  // each interior vertex: one outgoing edge per quad
  std::size_t singular = 0;
  const std::set<int> centres(q.centres.begin(), q.centres.end());
  for (const auto& [v, val] : valence)
    if (!ring_vertices.count(v) && val != 4) {
      ++singular;
      if (!centres.count(v)) { fail("a singularity off the patch centres"); break; }
    }
  if (singular > 2 * joint.ports.size()) fail(std::to_string(singular) + " singularities");
  if (skin) {
    double r_min = 1e300;
    for (int pid : joint.ports) r_min = std::min(r_min, model.ports[at(pid)].radius);
    double worst = 0.0;
    for (std::size_t v = 0; v < m.positions.size(); ++v)
      if (!ring_vertices.count(static_cast<int>(v)))
        worst = std::max(worst, skin->off_skin(m.positions[v]) / r_min);
    if (worst > 1e-6) fail("a vertex " + std::to_string(worst) + " radii off the skin");
  }
  return bad;
}

TEST(JointQuads, YForkWithEqualRings) {
  const auto model = with_even_rings(test::make_joint_model(
      star({{0, 0, -1}, {0.5, 0, 1}, {-0.4, 0.1, 1}}, {1.0, 0.8, 0.6}, 24, 24)));
  const quadpatch::JointQuads q = quadpatch::build_joint_quads(model, 0);
  const joints::JointSkin skin = skin_of(model, 0);
  EXPECT_EQ(check_joint_quads(model, 0, q, &skin), "");
  EXPECT_EQ(q.info.patches, 2);  // a sphere with three openings: two 6-sided patches
  EXPECT_EQ(q.info.delaunay_edges, 3);
  EXPECT_GT(q.info.quads, 0u);
}

TEST(JointQuads, GradedRingsThreeAndFourPorts) {
  const std::vector<test::JointSpec> specs{
      star({{0, 0, -1}, {0.5, 0, 1}, {-0.4, 0.1, 1}}, {1.0, 0.5, 0.3}, 24, 8),
      star({{0, 0, -1}, {1, 0, 0.6}, {-0.5, 0.8, 0.6}, {-0.5, -0.8, 0.6}}, {1.0, 0.6, 0.5, 0.4}, 24, 8),
      star({{0, 0, -1}, {0.2, 0, 1}, {1, 0.2, 0}, {-1, 0.1, 0.2}}, {1.0, 0.9, 0.4, 0.3}, 20, 8),
  };
  for (std::size_t s = 0; s < specs.size(); ++s) {
    const auto model = with_even_rings(test::make_joint_model(specs[s]));
    const quadpatch::JointQuads q = quadpatch::build_joint_quads(model, 0);
    const joints::JointSkin skin = skin_of(model, 0);
    EXPECT_EQ(check_joint_quads(model, 0, q, &skin), "") << "joint " << s;
    EXPECT_EQ(q.info.patches, 2 * static_cast<int>(model.joints[0].ports.size()) - 4) << "joint " << s;
  }
}

TEST(JointQuads, Deterministic) {
  const auto model = with_even_rings(test::make_joint_model(
      star({{0, 0, -1}, {1, 0, 0.6}, {-0.5, 0.8, 0.6}, {-0.5, -0.8, 0.6}}, {1.0, 0.6, 0.5, 0.4}, 24, 8)));
  const quadpatch::JointQuads a = quadpatch::build_joint_quads(model, 0);
  const quadpatch::JointQuads b = quadpatch::build_joint_quads(model, 0);
  EXPECT_EQ(a.mesh.quads, b.mesh.quads);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
}

TEST(JointQuads, OddRingIsAnInputError) {
  auto model = test::make_joint_model(star({{0, 0, -1}, {0.5, 0, 1}, {-0.4, 0.1, 1}}, {1.0, 0.8, 0.6}, 24, 24));
  core::make_ring(model.ports[at(model.joints[0].ports[1])], 25);
  EXPECT_THROW(quadpatch::build_joint_quads(model, 0), core::InputError);
  EXPECT_THROW(quadpatch::build_joint_quads(model, 7), core::InputError);
}

TEST(JointQuads, DebugFilesAreWritten) {
  const auto model = with_even_rings(test::make_joint_model(
      star({{0, 0, -1}, {0.5, 0, 1}, {-0.4, 0.1, 1}}, {1.0, 0.5, 0.3}, 24, 8)));
  quadpatch::JointQuadOptions o;
  o.keep_stages = true;
  const quadpatch::JointQuads q = quadpatch::build_joint_quads(model, 0, o);
  const std::string dir = std::string(ARBORMESH_TEST_SCRATCH_DIR) + "/joint_quads_debug";
  std::filesystem::create_directories(dir);
  const auto files = quadpatch::write_joint_quad_debug(q, 0, dir);
  EXPECT_EQ(files.size(), 4u);
  for (const auto& f : files) EXPECT_GT(std::filesystem::file_size(f), 100u) << f;
  EXPECT_EQ(q.stages.quad_patch.size(), q.mesh.quads.size());
  EXPECT_EQ(q.stages.voronoi_label.size(), q.stages.skin.positions.size());
}

/// Builds the quads of joint j of `model` and, when they are built, the triangle joint too;
/// adds the seconds of each, and counts the joint as passed (every check), failed (quads built
/// that fail a check: a test failure) or refused (a MeshingError, with its reason kept).
struct QuadRun {
  int passed = 0, failed = 0, refused = 0;
  double quad_seconds = 0.0, triangle_seconds = 0.0;
  std::map<std::string, int> reasons;
  void run(const skeleton::TreeModel& model, int j, const std::string& name) {
    try {
      const quadpatch::JointQuads q = quadpatch::build_joint_quads(model, j);
      std::string problems = check_joint_quads(model, j, q, nullptr);
      if (!(q.info.max_skin_distance_rel <= 1e-6))
        problems += " a vertex " + std::to_string(q.info.max_skin_distance_rel) + " radii off the skin";
      if (!problems.empty()) {
        ++failed;
        ADD_FAILURE() << name << ": " << problems;
        return;
      }
      ++passed;
      quad_seconds += q.info.seconds;
      const auto t0 = std::chrono::steady_clock::now();
      joints::build_joint_surface(model, j);
      triangle_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } catch (const core::MeshingError& e) {
      ++refused;
      const std::string what = e.what();
      // the reason without the joint's name and the figures in brackets
      const std::size_t colon = what.find("): ");
      const std::string reason = what.substr(colon == std::string::npos ? 0 : colon + 3);
      reasons[reason.substr(0, std::min<std::size_t>(reason.find(" ("), 60))]++;
    }
  }
  void print(const std::string& what) const {
    std::printf("%s: %d pass, %d fail checks, %d refused; on the passing, quads %.3f s, triangle joints %.3f s\n",
                what.c_str(), passed, failed, refused, quad_seconds, triangle_seconds);
    for (const auto& [r, n] : reasons) std::printf("  refused %d: %s\n", n, r.c_str());
  }
};

// 200 random joints (joint_factory.h: 2 to 8 children, merged neighbours, degenerate layouts),
// even rings, those of up to 5 ports: quads that are built pass every check; the share that
// is built and the seconds against the triangle joint are printed.
TEST(JointQuads, RandomJoints) {
  QuadRun r;
  int skipped = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    skeleton::TreeModel model;
    try {
      model = with_even_rings(test::make_joint_model(test::random_joint(seed)));
    } catch (const std::exception&) {
      ++skipped;
      continue;
    }
    if (model.joints[0].ports.size() > 5) {
      ++skipped;
      continue;
    }
    r.run(model, 0, "random joint " + std::to_string(seed));
  }
  std::printf("(%d seeds with more than 5 ports or no model skipped)\n", skipped);
  r.print("random joints");
  EXPECT_EQ(r.failed, 0);
  EXPECT_GE(r.passed, 1);
}

// The first 100 joints of walnut (../shared/data/mtg/walnut.mtg), with the model arbormesh mesh
// builds (regularized, collisions pruned) and even rings (segment_multiple 2).
TEST(JointQuadsRealFiles, Walnut) {
  AM_REQUIRE_DATA(path, "mtg/walnut.mtg");
  const auto trees = skeleton::read_trees(path);
  ASSERT_FALSE(trees.empty());
  skeleton::Tree tree = skeleton::regularize_tree(trees[0], skeleton::RegularizeOptions{});
  skeleton::TreeModelOptions options;
  options.segment_multiple = 2;
  skeleton::TreeModel model = skeleton::build_tree_model(tree, options);
  skeleton::resolve_collisions(tree, model, options, skeleton::CollisionPolicy::prune);
  QuadRun r;
  const int n = std::min<int>(100, static_cast<int>(model.joints.size()));
  for (int j = 0; j < n; ++j) r.run(model, j, "walnut joint " + std::to_string(j));
  r.print("walnut, first " + std::to_string(n) + " joints");
  EXPECT_EQ(r.failed, 0);
}

}  // namespace
}  // namespace arbormesh
