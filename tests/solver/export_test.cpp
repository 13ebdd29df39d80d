// Solver export without a solver: second-order nodes (shared, on the tube, valid elements),
// material rules, and the .inp text CalculiX needs (field and line lengths, sets, faces).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"
#include "sketch_tree.h"
#include "trunk_piece.h"
#include "arbormesh/skeleton/tree_model.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/inp.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/second_order.h"
#include "arbormesh/volume/writers.h"

using namespace arbormesh;

namespace {

constexpr double kLength = 2.0, kRadius = 0.1;

struct Trunk {
  skeleton::TreeModel model;
  std::vector<core::Piece> pieces;
  std::vector<volume::PieceInfo> infos;
  core::TetMesh mesh;
};

/// A straight trunk of one piece, meshed, with its centre line for the second-order stage.
Trunk make_trunk() {
  Trunk t;
  t.model = skeleton::build_tree_model(test::chain_tree({{0, 0, 0}, {0, 0, kLength / 2}, {0, 0, kLength}}, kRadius));
  core::Piece p = test::trunk_piece(t.model);
  p.radius = kRadius;
  t.pieces.push_back(std::move(p));
  t.infos = volume::piece_infos(t.pieces);
  t.infos[0].centre_line = t.model.branches[0].path;
  t.infos[0].centre_radius = t.model.branches[0].path_radius;
  t.mesh = volume::mesh_volume(t.pieces, t.model.ports, {});
  return t;
}

std::array<Eigen::Vector3d, 10> straight_tet() {
  std::array<Eigen::Vector3d, 10> x;
  x[0] = {0, 0, 0};
  x[1] = {1, 0, 0};
  x[2] = {0, 1, 0};
  x[3] = {0, 0, 1};
  const int e[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  for (int k = 0; k < 6; ++k) x[static_cast<std::size_t>(4 + k)] = 0.5 * (x[static_cast<std::size_t>(e[k][0])] + x[static_cast<std::size_t>(e[k][1])]);
  return x;
}

}  // namespace

TEST(SecondOrder, StraightSidedElementHasJacobianRatioOne) {
  EXPECT_NEAR(volume::quadratic_jacobian_ratio(straight_tet()), 1.0, 1e-12);
}

TEST(SecondOrder, AMidEdgeNodePushedAcrossTheElementInvertsIt) {
  auto x = straight_tet();
  x[4] = {0.5, 0.9, 0.9};  // node of edge (0,1) pulled far inside, past the opposite edges
  EXPECT_LE(volume::quadratic_jacobian_ratio(x), 0.0);
}

TEST(SecondOrder, TrunkNodesAreSharedOnTheTubeAndElementsValid) {
  const Trunk t = make_trunk();
  volume::SecondOrderReport rep;
  const volume::QuadraticNodes q = volume::make_second_order(t.mesh, t.infos, &rep);
  ASSERT_EQ(q.tet_edges.size(), t.mesh.tets.size());
  ASSERT_EQ(q.face_edges.size(), t.mesh.boundary.size());
  // One node per distinct edge.
  std::set<std::pair<int, int>> edges;
  for (const auto& e : t.mesh.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) edges.insert(std::minmax(e[static_cast<std::size_t>(a)], e[static_cast<std::size_t>(b)]));
  EXPECT_EQ(q.positions.size(), edges.size());
  EXPECT_EQ(rep.edges, edges.size());
  EXPECT_GT(rep.min_jacobian_ratio, 0.0);
  EXPECT_GT(rep.on_tube, 0u);
  // Bark faces whose corners lie on the tube have their mid-edge nodes on it too.
  const int nv = static_cast<int>(t.mesh.positions.size());
  std::size_t checked = 0;
  for (std::size_t f = 0; f < t.mesh.boundary.size(); ++f) {
    bool on = true;
    for (int v : t.mesh.boundary[f]) on &= std::abs(t.mesh.positions[static_cast<std::size_t>(v)].head<2>().norm() - kRadius) < 1e-12;
    if (!on) continue;
    for (int n : q.face_edges[f]) EXPECT_NEAR(q.positions[static_cast<std::size_t>(n - nv)].head<2>().norm(), kRadius, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  // Deterministic.
  const volume::QuadraticNodes again = volume::make_second_order(t.mesh, t.infos);
  EXPECT_EQ(again.tet_edges, q.tet_edges);
  EXPECT_EQ(again.positions, q.positions);
}

namespace {

/// A unit corner tetrahedron split into four about its centroid (vertex 4): the edges to the
/// centroid are inside, the outer faces are the bark of one joint piece.
core::TetMesh split_corner_tet() {
  core::TetMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.25, 0.25, 0.25}};
  m.boundary = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& f : m.boundary) {
    std::array<int, 4> t{f[0], f[2], f[1], 4};  // the outward face reversed, apex inside
    if (core::tet_volume(core::TetMesh{m.positions, {t}, {0}, {}, {}}, 0) < 0) std::swap(t[0], t[1]);
    m.tets.push_back(t);
  }
  m.tet_tags.assign(4, 0);
  m.boundary_tags.assign(4, volume::SurfaceTag::bark);
  return m;
}

/// No surface point given on any boundary edge (NaN), to be filled in per test.
std::vector<std::array<Eigen::Vector3d, 3>> no_given_nodes(const core::TetMesh& m) {
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return std::vector<std::array<Eigen::Vector3d, 3>>(m.boundary.size(), {nan, nan, nan});
}

std::vector<volume::PieceInfo> one_joint() {
  volume::PieceInfo j;
  j.kind = core::PieceKind::joint;
  j.name = "joint_0";
  return {j};
}

}  // namespace

TEST(SecondOrder, OnlyTheNodeThatFoldsAnElementIsMovedOffTheSurface) {
  const core::TetMesh m = split_corner_tet();
  std::vector<std::array<Eigen::Vector3d, 3>> given = no_given_nodes(m);
  // Face 0 (z = 0), edges (0,2) (2,1) (1,0): two bulge outwards a little, the third is pulled
  // inside past the centroid's height (0.25), deeper than curved inside edges can follow.
  constexpr double kDeep = 0.3;
  given[0] = {Eigen::Vector3d(0, 0.5, -0.02), Eigen::Vector3d(0.5, 0.5, -0.02), Eigen::Vector3d(0.5, 0, kDeep)};
  volume::SecondOrderReport rep;
  const volume::QuadraticNodes q = volume::make_second_order(m, one_joint(), &rep, given);
  EXPECT_EQ(rep.given, 3u);
  EXPECT_EQ(rep.relaxed, 1u);
  EXPECT_GE(rep.min_jacobian_ratio, 0.05);
  const int nv = static_cast<int>(m.positions.size());
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(q.positions[static_cast<std::size_t>(q.face_edges[0][static_cast<std::size_t>(k)] - nv)], given[0][static_cast<std::size_t>(k)]);
  const Eigen::Vector3d moved = q.positions[static_cast<std::size_t>(q.face_edges[0][2] - nv)];
  EXPECT_GT((moved - given[0][2]).norm(), 0.01);
  EXPECT_LT(moved.z(), kDeep);
  EXPECT_GT(rep.max_relaxed_offset, 0.01);
}

TEST(SecondOrder, InsideNodesFollowAConcaveFaceSoItsNodesStayOnTheSurface) {
  const core::TetMesh m = split_corner_tet();
  std::vector<std::array<Eigen::Vector3d, 3>> given = no_given_nodes(m);
  // A concave face: its three nodes pulled in by 0.15, 60% of the way to the centroid. The
  // straight inside edges would fold the element under it; curved, they make room.
  given[0] = {Eigen::Vector3d(0, 0.5, 0.15), Eigen::Vector3d(0.5, 0.5, 0.15), Eigen::Vector3d(0.5, 0, 0.15)};
  volume::SecondOrderReport rep;
  const volume::QuadraticNodes q = volume::make_second_order(m, one_joint(), &rep, given);
  EXPECT_EQ(rep.given, 3u);
  EXPECT_EQ(rep.relaxed, 0u);
  EXPECT_GT(rep.interior_curved, 0u);
  EXPECT_GE(rep.min_jacobian_ratio, 0.05);
  const int nv = static_cast<int>(m.positions.size());
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(q.positions[static_cast<std::size_t>(q.face_edges[0][static_cast<std::size_t>(k)] - nv)], given[0][static_cast<std::size_t>(k)]);
  // Straight, the same nodes fold the element: the curving is what keeps them.
  std::array<Eigen::Vector3d, 10> x;
  const auto& t = m.tets[0];
  for (int k = 0; k < 4; ++k) x[static_cast<std::size_t>(k)] = m.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
  const int edge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d mid = 0.5 * (x[static_cast<std::size_t>(edge[k][0])] + x[static_cast<std::size_t>(edge[k][1])]);
    x[static_cast<std::size_t>(4 + k)] = mid;
    for (int j = 0; j < 3; ++j)
      if ((given[0][static_cast<std::size_t>(j)].head<2>() - mid.head<2>()).norm() < 1e-12 && std::abs(mid.z()) < 1e-12)
        x[static_cast<std::size_t>(4 + k)] = given[0][static_cast<std::size_t>(j)];
  }
  EXPECT_LT(volume::quadratic_jacobian_ratio(x), 0.05);
}

TEST(Materials, DefaultGreenWoodIsAValidOrthotropicMaterial) {
  const volume::Material m = volume::default_green_wood();
  EXPECT_EQ(volume::validate_material(m), "");
  EXPECT_GT(m.E_L, m.E_R);
  EXPECT_GT(m.E_R, m.E_T);
  volume::Material bad = m;
  bad.nu_RT = 2.0;
  EXPECT_NE(volume::validate_material(bad), "");
}

TEST(Materials, RulesMatchKindOrderRadiusAndAttributes) {
  volume::PieceFacts trunk{core::PieceKind::trunk, 0, 0.2, {{"Species", "oak"}, {"age", "12"}}};
  volume::PieceFacts twig{core::PieceKind::branch, 3, 0.01, {{"Species", "oak"}, {"age", "2"}}};
  volume::MaterialRule by_kind;
  by_kind.kinds = {core::PieceKind::branch, core::PieceKind::joint};
  EXPECT_FALSE(by_kind.matches(trunk));
  EXPECT_TRUE(by_kind.matches(twig));
  volume::MaterialRule by_order;
  by_order.has_order = true;
  by_order.order_min = 2;
  by_order.order_max = 5;
  EXPECT_FALSE(by_order.matches(trunk));
  EXPECT_TRUE(by_order.matches(twig));
  volume::MaterialRule by_radius;
  by_radius.has_radius = true;
  by_radius.radius_min = 0.1;
  by_radius.radius_max = 1.0;
  EXPECT_TRUE(by_radius.matches(trunk));
  EXPECT_FALSE(by_radius.matches(twig));
  volume::MaterialRule by_text;
  by_text.attribute = "Species";
  by_text.equals = "oak";
  EXPECT_TRUE(by_text.matches(trunk));
  by_text.equals = "ash";
  EXPECT_FALSE(by_text.matches(trunk));
  volume::MaterialRule by_value;
  by_value.attribute = "age";
  by_value.attribute_is_text = false;
  by_value.value_min = 10;
  by_value.value_max = 20;
  EXPECT_TRUE(by_value.matches(trunk));
  EXPECT_FALSE(by_value.matches(twig));
  by_value.attribute = "height";  // absent: no match
  EXPECT_FALSE(by_value.matches(trunk));

  volume::MaterialRules rules;
  rules.source = "rules.json";
  rules.materials = {volume::default_green_wood(), volume::default_green_wood()};
  rules.materials[1].name = "twig";
  by_order.material = 1;
  rules.rules = {by_order};
  EXPECT_THROW(volume::assign_materials(rules, {trunk, twig}, {"trunk_0", "branch_1"}), core::InputError);
  rules.default_material = 0;
  const auto a = volume::assign_materials(rules, {trunk, twig}, {"trunk_0", "branch_1"});
  ASSERT_EQ(a.materials.size(), 2u);
  EXPECT_EQ(a.materials[static_cast<std::size_t>(a.piece_material[0])].name, "green_wood");
  EXPECT_EQ(a.materials[static_cast<std::size_t>(a.piece_material[1])].name, "twig");
  EXPECT_TRUE(a.from_rules);
}

TEST(Inp, FieldsAndLinesFitCalculiXAndSetsAreComplete) {
  const Trunk t = make_trunk();
  volume::VolumeOutput v;
  v.mesh = t.mesh;
  v.quadratic = volume::make_second_order(t.mesh, t.infos);
  v.materials = volume::default_materials(1);
  std::ostringstream out;
  volume::write_inp(out, v, t.infos, {"m", 41, false});
  std::istringstream in(out.str());
  std::string line, section;
  std::size_t elements = 0, bark = 0, frames = 0, longest_line = 0, longest_field = 0;
  while (std::getline(in, line)) {
    if (line.rfind("**", 0) == 0) continue;
    longest_line = std::max(longest_line, line.size());
    if (line[0] == '*') {
      section = line.substr(0, line.find(','));
      continue;
    }
    std::stringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) longest_field = std::max(longest_field, f.size() - (f[0] == ' ' ? 1 : 0));
    if (section == "*ELEMENT") ++elements;
    if (section == "*SURFACE") ++bark;
    if (section == "*DISTRIBUTION") ++frames;
  }
  EXPECT_LE(longest_line, 132u);
  EXPECT_LE(longest_field, 20u);
  EXPECT_EQ(elements, t.mesh.tets.size());
  std::size_t bark_faces = 0;
  for (int tag : t.mesh.boundary_tags) bark_faces += tag == volume::SurfaceTag::bark;
  EXPECT_EQ(bark, bark_faces);
  EXPECT_EQ(frames, t.mesh.tets.size() + 1);  // one per element plus the default
  EXPECT_NE(out.str().find("*ELEMENT, TYPE=C3D10, ELSET=trunk_0"), std::string::npos);
  EXPECT_NE(out.str().find("*NSET, NSET=BASE"), std::string::npos);
  EXPECT_NE(out.str().find("*SOLID SECTION, ELSET=MAT_green_wood, MATERIAL=green_wood, ORIENTATION=FIBRE"),
            std::string::npos);
}

TEST(Inp, MaterialFrameFollowsTheCentreLine) {
  // A centre line bending by 45 degrees at (0, 0, 1): each segment's direction in its own wood,
  // turning across the bisector plane of the bend (fibre_field.h).
  volume::PieceInfo p;
  p.centre_line = {{0, 0, 0}, {0, 0, 1}, {1, 0, 2}};
  p.radius = 0.1;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), bend = Eigen::Vector3d(1, 0, 1).normalized();
  Eigen::Vector3d l, r;
  volume::material_frame(p, {0.05, 0, 0.5}, l, r);
  EXPECT_NEAR((l - z).norm(), 0, 1e-12);
  EXPECT_NEAR((r - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  volume::material_frame(p, {0.5, 0.05, 1.5}, l, r);
  EXPECT_NEAR((l - bend).norm(), 0, 1e-12);
  EXPECT_NEAR(r.dot(l), 0, 1e-12);
  EXPECT_NEAR(r.norm(), 1, 1e-12);
  // On the outer side of the bend, in its bisector plane: half-way between the two.
  const Eigen::Vector3d bisector = (z + bend).normalized();
  const Eigen::Vector3d out = bisector.cross(Eigen::Vector3d::UnitY());  // in the plane, away from the turn
  ASSERT_LT(out.x(), 0);
  volume::material_frame(p, Eigen::Vector3d(0, 0, 1) + 0.05 * out, l, r);
  EXPECT_NEAR((l - bisector).norm(), 0, 1e-9);
  EXPECT_NEAR((r - out).norm(), 0, 1e-9);
}
