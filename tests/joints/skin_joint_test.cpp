#include "arbormesh/joints/skin_joint.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/joints/surface_checks.h"
#include "arbormesh/skeleton/collisions.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/regularize.h"
#include "checks.h"
#include "joint_factory.h"
#include "test_helpers.h"

namespace arbormesh {
namespace {

std::vector<core::Port> ports_of(const skeleton::TreeModel& model, int joint) {
  std::vector<core::Port> out;
  for (const int p : model.joints[static_cast<std::size_t>(joint)].ports)
    out.push_back(model.ports[static_cast<std::size_t>(p)]);
  return out;
}

/// Builds joint `joint` and checks it against the port contract and the quality bounds of
/// issue 3. Returns "" when it is valid, else what is wrong.
std::string check_joint(const skeleton::TreeModel& model, int joint, std::size_t* faces = nullptr,
                        const joints::JointOptions& options = {}) {
  joints::JointSurface built;
  try {
    built = joints::build_joint_surface(model, joint, options);
  } catch (const std::exception& e) {
    return std::string("threw: ") + e.what();
  }
  const core::SurfaceMesh& mesh = built.mesh;
  if (faces) *faces = mesh.triangles.size();
  const joints::SurfaceCheck c = joints::check_joint_surface(mesh, ports_of(model, joint));
  // The ring vertices the joint lists are its ports' ring points, bit for bit.
  std::string problems = test::rings_exact(mesh, ports_of(model, joint), built.port_rings);
  if (!problems.empty()) problems += "; ";
  if (built.genus != c.genus) problems += "the genus returned differs from the surface's; ";
  for (const auto& p : c.problems) problems += p + "; ";
  if (c.fraction_below_20deg > 0.01)
    problems += std::to_string(100.0 * c.fraction_below_20deg) + "% of triangles below 20 degrees; ";
  if (c.max_ring_normal_deg > 10.0)
    problems += "normal at a ring " + std::to_string(c.max_ring_normal_deg) + " degrees off the tube; ";
  bool tags_ok = mesh.face_tags.size() == mesh.triangles.size();
  for (const int t : mesh.face_tags) tags_ok = tags_ok && t == joint;
  if (!tags_ok) problems += "face tags are not the joint id; ";
  return problems;
}

test::JointSpec y_fork(double scale) {
  test::JointSpec s;
  s.name = "Y fork";
  test::BranchingPoint p;
  p.centre = Eigen::Vector3d(1, 2, 3) * scale;
  p.directions = {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0.5, 0, 1), Eigen::Vector3d(-0.4, 0.1, 1)};
  p.radii = {1.0 * scale, 0.8 * scale, 0.6 * scale};
  s.points.push_back(p);
  return s;
}

TEST(SkinJoint, YForkIsValidAtEveryScale) {
  for (const double scale : {1e-3, 1.0, 1e3}) {
    const auto model = test::make_joint_model(y_fork(scale));
    EXPECT_EQ(check_joint(model, 0), "") << "scale " << scale;
  }
}

TEST(SkinJoint, FacesAreTaggedAndRingsAreExact) {
  const auto model = test::make_joint_model(y_fork(1.0));
  joints::JointSurfaceInfo info;
  const core::SurfaceMesh m = joints::build_joint_surface(model, 0, {}, &info).mesh;
  EXPECT_EQ(info.balls, static_cast<int>(model.joints[0].balls.size()));
  EXPECT_GE(info.skin_attempts, 1);
  // Every ring point is a vertex, bit for bit.
  for (const core::Port& p : ports_of(model, 0))
    for (const Eigen::Vector3d& x : p.ring) {
      int found = 0;
      for (const Eigen::Vector3d& y : m.positions) found += x == y;
      EXPECT_EQ(found, 1);
    }
  EXPECT_EQ(info.genus, 0);  // a sphere with three holes
}

/// The ball whose sphere patch of the skin holds x: the skin of shrink s is the sphere
/// |x - c_i| = r_i inside the mixed cell (1 - s) c_i + s V_i of ball i, V_i its cell in the
/// power diagram of the grown balls (radius r / sqrt(s)). -1 when x is in none (a blend), or
/// within `margin` (power distance, x r_i^2) of its boundary.
int sphere_patch_of(const std::vector<skeleton::Ball>& balls, double s, const Eigen::Vector3d& x, double margin) {
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const Eigen::Vector3d y = balls[i].centre + (x - balls[i].centre) / s;
    const double own = (y - balls[i].centre).squaredNorm() - balls[i].radius * balls[i].radius / s;
    bool inside = true;
    for (std::size_t j = 0; j < balls.size() && inside; ++j)
      if (j != i)
        inside = own + margin * balls[i].radius * balls[i].radius <
                 (y - balls[j].centre).squaredNorm() - balls[j].radius * balls[j].radius / s;
    if (inside) return static_cast<int>(i);
  }
  return -1;
}

TEST(SkinJoint, VerticesAndEdgeNodesLieOnTheExactSkin) {
  const auto model = test::make_joint_model(y_fork(1.0));
  joints::JointOptions options;
  options.edge_nodes = true;
  joints::JointSurfaceInfo info;
  const core::SurfaceMesh m = joints::build_joint_surface(model, 0, options, &info).mesh;
  ASSERT_EQ(info.edge_nodes.size(), m.triangles.size());
  EXPECT_GT(info.exact_vertices, 0);
  EXPECT_EQ(info.inexact_vertices, 0);
  const auto& balls = model.joints[0].balls;
  const auto ports = ports_of(model, 0);
  // Off the collars and bands (the skin is bent onto the port circle there).
  auto near_port = [&](const Eigen::Vector3d& x) {
    for (const core::Port& p : ports) {
      const double t = (x - p.centre).dot(p.axis);
      if (t > -(options.collar_length + 0.1) * p.radius && (x - p.centre - t * p.axis).norm() < 2.0 * p.radius) return true;
    }
    return false;
  };
  // The distance of x to the sphere of its patch, x the ball radius; -1 when x is in no patch.
  auto off_sphere = [&](const Eigen::Vector3d& x) {
    if (near_port(x)) return -1.0;
    const int i = sphere_patch_of(balls, model.skin_shrink, x, 0.05);
    if (i < 0) return -1.0;
    const skeleton::Ball& b = balls[static_cast<std::size_t>(i)];
    return std::abs((x - b.centre).norm() - b.radius) / b.radius;
  };
  std::size_t vertices = 0, nodes = 0, finite = 0;
  for (const Eigen::Vector3d& x : m.positions) {
    const double d = off_sphere(x);
    if (d < 0) continue;
    EXPECT_LT(d, 1e-6) << "vertex " << x.transpose();  // CGAL's balls are moved by 1e-7 r
    ++vertices;
  }
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d& x = info.edge_nodes[f][k];
      if (!x.allFinite()) continue;
      ++finite;
      // Near its edge's midpoint: a short step off the chord, towards the outside or in.
      const Eigen::Vector3d mid = 0.5 * (m.positions[static_cast<std::size_t>(m.triangles[f][k])] +
                                         m.positions[static_cast<std::size_t>(m.triangles[f][(k + 1) % 3])]);
      const double edge = (m.positions[static_cast<std::size_t>(m.triangles[f][k])] -
                           m.positions[static_cast<std::size_t>(m.triangles[f][(k + 1) % 3])]).norm();
      EXPECT_LE((x - mid).norm(), 0.25 * edge);
      const double d = off_sphere(x);
      if (d < 0) continue;
      EXPECT_LT(d, 1e-6) << "edge node " << x.transpose();
      ++nodes;
    }
  // Enough points fall in sphere patches (blends cover much of a fork with dormant balls
  // every radius); the rings' own edges get no node (the tubes' circles give those); most
  // other edges do, and so do the edges of the bands between each ring and the row behind it
  // where the row is on the skin (not kept within kBandTilt of the ring, as in this fork's
  // crotches): there the surface is the collared skin, tangent to the port's cylinder at the
  // ring, so the band's nodes lie within a few percent of the port radius from it.
  EXPECT_GT(vertices, m.positions.size() / 20);
  EXPECT_GT(nodes, finite / 20);
  std::vector<char> on_ring(m.positions.size(), 0);
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    for (const core::Port& p : ports)
      for (const Eigen::Vector3d& q : p.ring)
        if (q == m.positions[v]) on_ring[v] = 1;
  std::size_t band_edges = 0, band_nodes = 0, missing = 0;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const auto a = static_cast<std::size_t>(m.triangles[f][k]), b = static_cast<std::size_t>(m.triangles[f][(k + 1) % 3]);
      const Eigen::Vector3d& x = info.edge_nodes[f][k];
      if (on_ring[a] && on_ring[b]) {
        EXPECT_FALSE(x.allFinite()) << "a ring edge has a joint node";
        continue;
      }
      if (!x.allFinite()) ++missing;
      if (!on_ring[a] && !on_ring[b]) continue;
      ++band_edges;
      if (!x.allFinite()) continue;
      ++band_nodes;
      double off = 1.0;
      for (const core::Port& p : ports) {
        const double t = (x - p.centre).dot(p.axis);
        if (t < -1.0 * p.radius || t > 1e-9) continue;
        off = std::min(off, std::abs((x - p.centre - t * p.axis).norm() - p.radius) / p.radius);
      }
      EXPECT_LT(off, 0.05) << "band node " << x.transpose();
    }
  EXPECT_GT(band_edges, 0u);
  EXPECT_GT(band_nodes, band_edges / 3);
  EXPECT_LT(missing, 3 * m.triangles.size() / 10);
}

/// A torus of n x m quads split into triangles (outward), or with face `hole` removed.
core::SurfaceMesh torus(int n, int m, int hole = -1) {
  core::SurfaceMesh t;
  const double kTwoPi = 6.283185307179586;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double a = kTwoPi * i / n, b = kTwoPi * j / m;
      t.positions.emplace_back((3.0 + std::cos(b)) * std::cos(a), (3.0 + std::cos(b)) * std::sin(a), std::sin(b));
    }
  auto id = [&](int i, int j) { return ((i + n) % n) * m + (j + m) % m; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      t.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  if (hole >= 0) t.triangles.erase(t.triangles.begin() + hole);
  return t;
}

TEST(SurfaceCheck, GenusFromEulerCharacteristic) {
  core::SurfaceMesh octahedron;
  octahedron.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  octahedron.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  EXPECT_EQ(joints::check_joint_surface(octahedron, {}).genus, 0);
  octahedron.triangles.pop_back();  // a sphere with one hole
  const joints::SurfaceCheck open = joints::check_joint_surface(octahedron, {});
  EXPECT_EQ(open.boundary_loops, 1);
  EXPECT_EQ(open.genus, 0);
  EXPECT_EQ(joints::check_joint_surface(torus(12, 8), {}).genus, 1);
  const joints::SurfaceCheck holed = joints::check_joint_surface(torus(12, 8, 5), {});
  EXPECT_EQ(holed.boundary_loops, 1);
  EXPECT_EQ(holed.pieces, 1);
  EXPECT_EQ(holed.genus, 1);
  // Two separate pieces: no single genus.
  core::SurfaceMesh two = torus(12, 8);
  const int offset = static_cast<int>(two.positions.size());
  for (const auto& x : torus(12, 8).positions) two.positions.push_back(x + Eigen::Vector3d(20, 0, 0));
  for (const auto& t : torus(12, 8).triangles) two.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const joints::SurfaceCheck c2 = joints::check_joint_surface(two, {});
  EXPECT_EQ(c2.pieces, 2);
  EXPECT_EQ(c2.genus, -1);
  EXPECT_FALSE(c2.valid());
}

TEST(SkinJoint, GradedSizing) {
  // A thick parent with a thin twig: the twig's ring is finer, and the joint is not meshed at
  // the twig's density everywhere.
  test::JointSpec s;
  test::BranchingPoint p;
  p.directions = {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0.1, 1), Eigen::Vector3d(1, 0, 0.3)};
  p.radii = {1.0, 0.95, 0.1};
  s.points.push_back(p);
  const auto model = test::make_joint_model(s);
  const auto ports = ports_of(model, 0);
  ASSERT_EQ(ports.size(), 3u);
  EXPECT_EQ(ports[0].segments(), 24u);
  EXPECT_EQ(ports[2].segments(), 8u);
  std::size_t faces = 0;
  EXPECT_EQ(check_joint(model, 0, &faces), "");
  const core::SurfaceMesh m = joints::build_joint_surface(model, 0).mesh;
  double shortest = 1e300, longest = 0.0;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const double l = (m.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] -
                        m.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])])
                           .norm();
      shortest = std::min(shortest, l);
      longest = std::max(longest, l);
    }
  EXPECT_GT(longest / shortest, 3.0) << "edge lengths are not graded";
}

TEST(SkinJoint, DegenerateSymmetricLayouts) {
  // Equal balls evenly spaced on a line (straight continuation), co-spherical symmetric
  // crosses and stars: CGAL asserts on some of these unperturbed (CGAL issue 6147).
  std::vector<std::vector<Eigen::Vector3d>> layouts = {
      {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}},
      {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}},
      {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}},
      {{0, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {0, 1, 1}, {0, -1, 1}},
  };
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    test::JointSpec s;
    test::BranchingPoint p;
    p.directions = layouts[i];
    p.radii.assign(layouts[i].size(), 1.0);
    s.points.push_back(p);
    const auto model = test::make_joint_model(s);
    EXPECT_EQ(check_joint(model, 0), "") << "layout " << i;
  }
  // Equal balls evenly spaced on a line, as the only balls of a joint with two opposite ports.
  skeleton::TreeModel model;
  skeleton::ModelJoint joint;
  joint.id = 0;
  for (int end = 0; end < 2; ++end) {
    core::Port port;
    port.id = end;
    port.axis = Eigen::Vector3d(0, 0, end == 0 ? -1.0 : 1.0);
    port.centre = 2.0 * port.axis;
    port.radius = 1.0;
    port.u = core::any_perpendicular(port.axis);
    port.v = port.axis.cross(port.u);
    port.joint = 0;
    core::make_ring(port, 12);
    model.ports.push_back(port);
    joint.ports.push_back(end);
    joint.balls.push_back({port.centre, 1.0, true, end});
  }
  for (int k = -1; k <= 1; ++k) joint.balls.push_back({Eigen::Vector3d(0, 0, k), 1.0, false, -1});
  model.joints.push_back(joint);
  EXPECT_EQ(check_joint(model, 0), "") << "balls on a line";
}

/// Many thin branches leaving close together (the crown of a pollarded or pruned stem): at the
/// paper's shrink 0.25 the skin fills the crotches between them into one lump. The joint's
/// shrink is raised until its closed skin encloses at most 1.2 x its balls' union (or reaches
/// max_shrink), and the surface is still valid, rings exact.
test::JointSpec crowded_crown() {
  test::JointSpec s;
  s.name = "crowded crown";
  test::BranchingPoint p;
  p.directions.push_back(Eigen::Vector3d(0, 0, -1));
  p.radii.push_back(1.0);
  constexpr int kChildren = 10;
  for (int i = 0; i < kChildren; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / kChildren;
    p.directions.push_back(Eigen::Vector3d(0.4 * std::cos(a), 0.4 * std::sin(a), 1.0));
    p.radii.push_back(0.3);
  }
  s.points.push_back(p);
  return s;
}

TEST(SkinJoint, CrowdedJointRaisesItsShrinkSoTheSkinDoesNotBulge) {
  const auto model = test::make_joint_model(crowded_crown());
  joints::JointOptions paper;
  paper.max_skin_excess = 0.0;  // the paper's constant shrink
  joints::JointSurfaceInfo at_paper, raised;
  joints::build_joint_surface(model, 0, paper, &at_paper);
  EXPECT_EQ(at_paper.shrink, 0.25);
  // The ratio is measured on the marching-tetrahedra mesh, whose chords lie inside the skin
  // (this joint's exact skin is about 1.22 x its balls, its mesh 1.18 x): the bound here is
  // 1.15 rather than the default 1.2.
  EXPECT_GT(at_paper.skin_volume_ratio, 1.15) << "the test joint does not bulge at shrink 0.25";

  joints::JointOptions defaults;
  defaults.max_skin_excess = 0.15;
  joints::build_joint_surface(model, 0, defaults, &raised);
  EXPECT_GT(raised.shrink, 0.25);
  EXPECT_LE(raised.shrink, defaults.max_shrink);
  EXPECT_TRUE(raised.skin_volume_ratio <= 1.15 || raised.shrink == defaults.max_shrink)
      << "ratio " << raised.skin_volume_ratio << " at shrink " << raised.shrink;
  EXPECT_LT(raised.skin_volume_ratio, at_paper.skin_volume_ratio);
  EXPECT_GE(raised.skin_volume_ratio, 0.95) << "the skin contains its balls' union (up to CGAL's chords)";
  EXPECT_EQ(check_joint(model, 0, nullptr, defaults), "");
  std::cout << "crowded joint: skin / balls " << at_paper.skin_volume_ratio << " at shrink 0.25, "
            << raised.skin_volume_ratio << " at " << raised.shrink << "\n";
}

TEST(SkinJoint, RejectsBadArguments) {
  const auto model = test::make_joint_model(y_fork(1.0));
  EXPECT_THROW(joints::build_joint_surface(model, 1), core::InputError);
  EXPECT_THROW(joints::build_joint_surface(model, -1), core::InputError);
  auto bad = model;
  bad.skin_shrink = 1.5;
  EXPECT_THROW(joints::build_joint_surface(bad, 0), core::InputError);
  bad.skin_shrink = 0.0;  // a model placed without the skin-side test has no skin to build
  EXPECT_THROW(joints::build_joint_surface(bad, 0), core::InputError);
  joints::JointOptions below;
  below.max_shrink = 1.0;  // the union of the balls: not a smooth skin
  EXPECT_THROW(joints::build_joint_surface(model, 0, below), core::InputError);
}

TEST(SkinJoint, Deterministic) {
  // Bit-identical surfaces run after run and on any thread: CGAL's skin code orders its
  // containers by memory address, so skin_surface.cpp gives it address-ordered allocations.
  const auto model = test::make_joint_model(test::random_joint(7));
  const core::SurfaceMesh a = joints::build_joint_surface(model, 0).mesh;
  const core::SurfaceMesh b = joints::build_joint_surface(model, 0).mesh;
  std::vector<core::SurfaceMesh> parallel(3);
  tbb::parallel_for(0, 3, [&](int i) { parallel[static_cast<std::size_t>(i)] = joints::build_joint_surface(model, 0).mesh; });
  for (const core::SurfaceMesh* m : std::vector<const core::SurfaceMesh*>{&b, &parallel[0], &parallel[1], &parallel[2]}) {
    ASSERT_EQ(a.positions.size(), m->positions.size());
    ASSERT_EQ(a.triangles, m->triangles);
    for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], m->positions[i]) << "vertex " << i;
  }
}

/// 240 random joints (fixed seeds): 2 to 8 children, child-child angles down to 10 degrees,
/// radius ratios up to 1:10, merged neighbours on short internodes, degenerate layouts.
TEST(SkinJoint, RandomJointsAreValid) {
  constexpr int kJoints = 240;
  std::vector<std::string> result(kJoints);
  std::vector<std::size_t> faces(kJoints, 0);
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, kJoints, [&](int i) {
    const test::JointSpec spec = test::random_joint(static_cast<std::uint64_t>(i));
    const auto model = test::make_joint_model(spec);
    result[static_cast<std::size_t>(i)] = check_joint(model, 0, &faces[static_cast<std::size_t>(i)]);
  });
  int valid = 0;
  std::size_t total = 0;
  for (int i = 0; i < kJoints; ++i) {
    valid += result[static_cast<std::size_t>(i)].empty();
    total += faces[static_cast<std::size_t>(i)];
    EXPECT_EQ(result[static_cast<std::size_t>(i)], "") << "random joint " << i;
  }
  std::cout << "random joints: " << valid << "/" << kJoints << " valid, " << total << " triangles, "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
}

/// Every joint of a real tree file is valid, with the model `arbormesh mesh` builds by default:
/// the regularized skeleton (skeleton/regularize.h), its model, colliding branches pruned.
void check_every_joint(const std::string& path) {
  const auto trees = skeleton::read_trees(path);
  ASSERT_FALSE(trees.empty());
  for (std::size_t t = 0; t < trees.size(); ++t) {
    skeleton::Tree tree = skeleton::regularize_tree(trees[t], skeleton::RegularizeOptions{});
    const skeleton::TreeModelOptions model_options;
    skeleton::TreeModel model = skeleton::build_tree_model(tree, model_options);
    skeleton::resolve_collisions(tree, model, model_options, skeleton::CollisionPolicy::prune);
    const int n = static_cast<int>(model.joints.size());
    std::vector<std::string> result(static_cast<std::size_t>(n));
    std::vector<std::size_t> faces(static_cast<std::size_t>(n), 0);
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(0, n, [&](int j) {
      result[static_cast<std::size_t>(j)] = check_joint(model, j, &faces[static_cast<std::size_t>(j)]);
    });
    int valid = 0;
    std::size_t total = 0;
    for (int j = 0; j < n; ++j) {
      valid += result[static_cast<std::size_t>(j)].empty();
      total += faces[static_cast<std::size_t>(j)];
      EXPECT_EQ(result[static_cast<std::size_t>(j)], "") << path << " tree " << t << " joint " << j;
    }
    std::cout << path << " tree " << t << ": " << valid << "/" << n << " joints valid, " << total
              << " triangles, " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s\n";
  }
}

TEST(SkinJointRealFiles, Walnut) {
  AM_REQUIRE_DATA(path, "mtg/walnut.mtg");
  check_every_joint(path);
}

TEST(SkinJointRealFiles, Maple) {
  AM_REQUIRE_DATA(path, "mtg/mappleT_F_0.mtg");
  check_every_joint(path);
}

TEST(SkinJointRealFiles, ArchiQsm) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  check_every_joint(path);
}

}  // namespace
}  // namespace arbormesh
