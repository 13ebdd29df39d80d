// Branch tubes: end rings are the port rings exactly, the surface is a consistently oriented
// manifold open only at its port rings, and tube + port disks enclose the expected volume.

#include "arbormesh/branches/branch_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "arbormesh/core/port_disk.h"
#include "arbormesh/skeleton/read_tree.h"
#include "checks.h"
#include "lsystem_tree.h"
#include "sketch_tree.h"
#include "test_helpers.h"

using namespace arbormesh;
using Vec = Eigen::Vector3d;

namespace {

/// Directed edge counts of a surface: every interior edge once in each direction.
struct EdgeCheck {
  std::size_t boundary = 0, non_manifold = 0, misoriented = 0;
  std::map<std::pair<int, int>, int> directed;
};
EdgeCheck check_edges(const core::SurfaceMesh& m) {
  EdgeCheck c;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++c.directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : c.directed) {
    if (n > 1) ++c.misoriented;
    const auto it = c.directed.find({e.second, e.first});
    if (it == c.directed.end()) ++c.boundary;
  }
  return c;
}

double signed_volume(const std::vector<Vec>& p, const std::vector<std::array<int, 3>>& tris) {
  double v = 0;
  for (const auto& t : tris) v += p[t[0]].dot(p[t[1]].cross(p[t[2]])) / 6.0;
  return v;
}

double min_angle_deg(const core::SurfaceMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec a = m.positions[t[(k + 1) % 3]] - m.positions[t[k]];
    const Vec b = m.positions[t[(k + 2) % 3]] - m.positions[t[k]];
    best = std::min(best, std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI);
  }
  return best;
}

/// Closes a branch surface with the disks of its ports (as the volume stage will) and returns
/// the closed triangle soup.
std::pair<std::vector<Vec>, std::vector<std::array<int, 3>>> close_with_disks(
    const skeleton::TreeModel& model, const skeleton::ModelBranch& b, const branches::BranchSurface& s) {
  auto p = s.mesh.positions;
  auto tris = s.mesh.triangles;
  auto add_disk = [&](int port, const std::vector<int>& ring, bool flip) {
    const auto disk = core::make_port_disk(model.ports[static_cast<std::size_t>(port)]);
    const int off = static_cast<int>(p.size());
    for (const auto& q : disk.interior) p.push_back(q);
    const int n = static_cast<int>(ring.size());
    auto id = [&](int i) { return i < n ? ring[static_cast<std::size_t>(i)] : off + i - n; };
    for (const auto& t : disk.triangles)
      tris.push_back(flip ? std::array<int, 3>{id(t[0]), id(t[2]), id(t[1])} : std::array<int, 3>{id(t[0]), id(t[1]), id(t[2])});
  };
  if (b.start_port != model.ground_port) add_disk(b.start_port, s.start_ring, true);
  if (b.end_port >= 0) add_disk(b.end_port, s.end_ring, true);
  return {p, tris};
}

/// Largest turning angle of a branch's centre line at one of its nodes, in degrees.
double max_turn_deg(const skeleton::ModelBranch& b) {
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 < b.path.size(); ++i) {
    const Vec d1 = (b.path[i] - b.path[i - 1]).normalized(), d2 = (b.path[i + 1] - b.path[i]).normalized();
    worst = std::max(worst, std::acos(std::clamp(d1.dot(d2), -1.0, 1.0)) * 180.0 / M_PI);
  }
  return worst;
}

void expect_valid_branch(const skeleton::TreeModel& model, int id, const std::string& what,
                         bool check_quality = true) {
  const auto& b = model.branches[static_cast<std::size_t>(id)];
  const auto s = branches::build_branch_surface(model, id);
  SCOPED_TRACE(what + " branch " + std::to_string(id));
  const auto& ps = model.ports[static_cast<std::size_t>(b.start_port)];
  std::vector<core::Port> ports{ps};
  std::vector<std::vector<int>> rings{s.start_ring};
  std::size_t expected_boundary = b.start_port == model.ground_port ? 0 : ps.ring.size();
  if (b.end_port >= 0) {
    const auto& pe = model.ports[static_cast<std::size_t>(b.end_port)];
    ports.push_back(pe);
    rings.push_back(s.end_ring);
    expected_boundary += pe.ring.size();
  }
  ASSERT_EQ(test::rings_exact(s.mesh, ports, rings), "");
  const auto edges = check_edges(s.mesh);
  EXPECT_EQ(edges.misoriented, 0u);
  EXPECT_EQ(edges.boundary, expected_boundary);
  EXPECT_EQ(s.mesh.face_tags.size(), s.mesh.triangles.size());
  // Closed with its port disks, the tube is a closed, outward-oriented solid.
  const auto [p, tris] = close_with_disks(model, b, s);
  core::SurfaceMesh closed{p, tris, {}};
  const auto ce = check_edges(closed);
  EXPECT_EQ(ce.boundary, 0u);
  EXPECT_EQ(ce.misoriented, 0u);
  EXPECT_GT(signed_volume(p, tris), 0.0);
  if (!check_quality) return;
  std::size_t good = 0;
  for (std::size_t f = 0; f < s.mesh.triangles.size(); ++f) good += min_angle_deg(s.mesh, f) >= 20.0;
  EXPECT_GE(static_cast<double>(good), 0.95 * static_cast<double>(s.mesh.triangles.size()));
}

}  // namespace

TEST(BranchSurface, StraightTrunkIsAClosedCylinderOfTheRightVolume) {
  const double r = 0.15, len = 5.0;
  const auto tree = test::chain_tree({{0, 0, 0}, {0, 0, len / 2}, {0, 0, len}}, r);
  const auto model = skeleton::build_tree_model(tree);
  ASSERT_EQ(model.branches.size(), 1u);
  expect_valid_branch(model, 0, "trunk");
  const auto s = branches::build_branch_surface(model, 0);
  EXPECT_FALSE(s.base_faces.empty());
  const double v = signed_volume(s.mesh.positions, s.mesh.triangles);
  const int n = static_cast<int>(model.ports[0].ring.size());
  // Polygonal cylinder volume plus a polygonal half-ellipsoid cap of height r.
  const double poly = 0.5 * n * std::sin(2 * M_PI / n) * r * r;
  const double expected = poly * (len - r) + poly * r * 2.0 / 3.0;
  EXPECT_NEAR(v / expected, 1.0, 0.03);
}

TEST(BranchSurface, YTreeTubesMatchTheirPortsExactly) {
  test::SketchTree b;
  const auto root = b.add(-1, {0, 0, 0}, 0.2);
  const auto fork = b.add(root, {0, 0, 2}, 0.2);
  b.add(b.add(fork, {0.1, 1.2, 3.5}, 0.12), {0.3, 1.5, 4.5}, 0.12);
  b.add(fork, {0.2, -1.0, 3.8}, 0.1);
  const auto tree = b.build();
  const auto model = skeleton::build_tree_model(tree);
  for (std::size_t i = 0; i < model.branches.size(); ++i) expect_valid_branch(model, static_cast<int>(i), "Y");
}

TEST(BranchSurface, EveryBranchOfSyntheticTreesIsValid) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    examples::LSystemOptions o;
    o.joints = 30;
    o.seed = seed;
    const auto tree = examples::generate_lsystem_tree(o);
    const auto model = skeleton::build_tree_model(tree);
    for (std::size_t i = 0; i < model.branches.size(); ++i)
      expect_valid_branch(model, static_cast<int>(i), "seed " + std::to_string(seed));
  }
}

TEST(BranchSurface, EveryBranchOfWalnutIsValid) {
  AM_REQUIRE_DATA(walnut, "mtg/walnut.mtg");
  const auto trees = skeleton::read_trees(walnut);
  const auto model = skeleton::build_tree_model(trees.at(0));
  // walnut.mtg has zig-zags (turns up to 175 degrees between consecutive nodes) that no tube
  // can follow without folding; skeleton regularization prunes those. Here every branch must
  // still be a valid open tube matching its ports, and the quality bound applies to the
  // branches whose centre line turns by at most 60 degrees at each node (about 77% of them).
  std::size_t smooth = 0;
  for (std::size_t i = 0; i < model.branches.size(); ++i) {
    const bool is_smooth = max_turn_deg(model.branches[i]) <= 60.0;
    smooth += is_smooth;
    expect_valid_branch(model, static_cast<int>(i), "walnut", is_smooth);
  }
  EXPECT_GT(smooth, model.branches.size() / 2);
}

TEST(BranchSurface, EdgeNodesLieOnTheSweepThroughABend) {
  // A trunk of radius r turning by 33.7 degrees at its middle node: with edge nodes asked for,
  // every edge of the tube and the tip gets a node of the true surface (the flat base none).
  // The tube is a sweep of circles of radius r about the centre line whose planes lean
  // towards the bisector plane at the bend: its points keep between r cos(theta / 2) and r
  // from the centre line.
  const double r = 0.15;
  const Vec bend(0, 0, 2);
  const auto tree = test::chain_tree({{0, 0, 0}, bend, {1.0, 0, 3.5}}, r);
  const auto model = skeleton::build_tree_model(tree);
  ASSERT_EQ(model.branches.size(), 1u);
  branches::BranchOptions options;
  options.edge_nodes = true;
  const auto s = branches::build_branch_surface(model, 0, options);
  ASSERT_EQ(s.edge_nodes.size(), s.mesh.triangles.size());
  const Vec d1 = bend.normalized(), d2 = (Vec(1.0, 0, 3.5) - bend).normalized();
  const double half_turn = 0.5 * std::acos(d1.dot(d2));
  auto off_line = [&](const Vec& x) {  // distance to the centre polyline, and whether near the bend
    const double t1 = std::clamp(x.dot(d1), 0.0, bend.norm());
    const double t2 = std::clamp((x - bend).dot(d2), 0.0, (Vec(1.0, 0, 3.5) - bend).norm());
    return std::min((x - t1 * d1).norm(), (x - bend - t2 * d2).norm());
  };
  const double tip_start = (Vec(1.0, 0, 3.5) - bend).norm() - 1.05 * r;  // the cap begins there
  std::vector<char> base(s.mesh.triangles.size(), 0);
  for (const int f : s.base_faces) base[static_cast<std::size_t>(f)] = 1;
  std::size_t near_bend = 0, straight = 0;
  for (std::size_t f = 0; f < s.mesh.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const Vec& x = s.edge_nodes[f][k];
      if (base[f]) {
        EXPECT_FALSE(x.allFinite());
        continue;
      }
      ASSERT_TRUE(x.allFinite()) << "face " << f << " edge " << k;
      const Vec& a = s.mesh.positions[static_cast<std::size_t>(s.mesh.triangles[f][k])];
      const Vec& b = s.mesh.positions[static_cast<std::size_t>(s.mesh.triangles[f][(k + 1) % 3])];
      EXPECT_LE((x - 0.5 * (a + b)).norm(), 0.25 * (a - b).norm());
      if ((x - bend).dot(d2) > tip_start) continue;  // on the tip cap (tested in ReadBack)
      // Not beyond the radius, no nearer than the leaning circles allow, and away from the
      // bend out from the chord's midpoint (the tube is convex about its centre line there).
      const double rho = off_line(x);
      EXPECT_GE(rho, r * std::cos(half_turn) - 1e-12 * r);
      EXPECT_LE(rho, r * (1.0 + 1e-12));
      if ((x - bend).norm() < 2.0 * r) {
        ++near_bend;
      } else {
        EXPECT_GE(rho, off_line(0.5 * (a + b)) - 1e-12 * r) << x.transpose() << " a " << a.transpose() << " b " << b.transpose();
        ++straight;
      }
    }
  EXPECT_GT(near_bend, 50u);
  EXPECT_GT(straight, 500u);
}
