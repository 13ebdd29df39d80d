// Volume stage: TetGen keeps every boundary triangle, pieces stitch into one conforming mesh,
// the meshed volume equals the enclosed volume of the surface, results do not depend on the
// number of threads.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "checks.h"
#include "sketch_tree.h"
#include "trunk_piece.h"
#include "arbormesh/skeleton/tree_model.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/quality.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "arbormesh/volume/writers.h"
#include "mesher_process.h"

#include <filesystem>
#include <tetgen.h>

using namespace arbormesh;

namespace {

/// A trunk along z, slightly leaning in x, of three nodes.
skeleton::Tree straight_trunk(double length, double radius) {
  return test::chain_tree({{0, 0, 0}, {0.1, 0, length / 2}, {0.2, 0, length}}, radius);
}

using test::trunk_piece;

/// A straight trunk cut in two pieces at a port half-way up: piece 0 from the ground to the
/// cut, piece 1 from the cut to a rounded tip. Both sides use the same ring points; the cut's
/// port (id 1) faces down into piece 0 and its mirror (id 2, same points in reverse order)
/// faces up into piece 1, so the pieces share port 1's disk.
struct SplitTrunk {
  skeleton::TreeModel model;
  std::vector<core::Piece> pieces;
};

SplitTrunk split_trunk(double length, double radius, int n) {
  SplitTrunk st;
  auto& m = st.model;
  auto make_port = [&](int id, Eigen::Vector3d c, Eigen::Vector3d axis) {
    core::Port p;
    p.id = id;
    p.centre = c;
    p.axis = axis;
    p.u = Eigen::Vector3d::UnitX();
    p.v = axis.cross(p.u);
    p.radius = radius;
    core::make_ring(p, n);
    m.ports.push_back(p);
  };
  make_port(0, {0, 0, 0}, Eigen::Vector3d::UnitZ());
  make_port(1, {0, 0, length / 2}, -Eigen::Vector3d::UnitZ());
  make_port(2, {0, 0, length / 2}, Eigen::Vector3d::UnitZ());
  for (int k = 0; k < n; ++k) m.ports[2].ring[static_cast<std::size_t>(k)] = m.ports[1].ring[static_cast<std::size_t>((n - k) % n)];
  m.ground_port = 0;
  skeleton::ModelBranch lower, upper;
  lower.id = 0;
  lower.path = {{0, 0, 0}, {0, 0, length / 2}};
  lower.path_radius = {radius, radius};
  lower.start_port = 0;
  lower.end_port = 1;
  lower.is_trunk = true;
  upper.id = 1;
  upper.path = {{0, 0, length / 2}, {0, 0, length}};
  upper.path_radius = {radius, radius};
  upper.start_port = 2;
  m.branches = {lower, upper};
  auto a = branches::build_branch_surface(m, 0);
  auto b = branches::build_branch_surface(m, 1);
  core::Piece pa, pb;
  pa.kind = core::PieceKind::trunk;
  pa.id = 0;
  pa.name = "trunk_0";
  pa.surface = std::move(a.mesh);
  pa.base_faces = std::move(a.base_faces);
  pa.ports = {1};
  pa.port_rings = {a.end_ring};
  pb.kind = core::PieceKind::branch;
  pb.id = 1;
  pb.name = "branch_1";
  pb.surface = std::move(b.mesh);
  pb.ports = {1};
  std::vector<int> ring(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) ring[static_cast<std::size_t>(j)] = b.start_ring[static_cast<std::size_t>((n - j) % n)];
  pb.port_rings = {ring};
  st.pieces = {pa, pb};
  return st;
}

}  // namespace

TEST(Tetrahedralize, KeepsTheBoundaryAndTheVolume) {
  const auto model = skeleton::build_tree_model(straight_trunk(5.0, 0.15));
  ASSERT_EQ(model.branches.size(), 1u);
  const core::Piece trunk = trunk_piece(model);
  const core::TetMesh m = volume::mesh_volume({trunk}, model.ports, {});
  const auto c = volume::check_conformity(m);
  EXPECT_TRUE(c.ok()) << c.nonconforming_faces << " bad faces, " << c.inverted << " inverted";
  EXPECT_EQ(m.boundary.size(), trunk.surface.triangles.size());
  EXPECT_NEAR(c.volume / core::enclosed_volume(trunk.surface), 1.0, 1e-9);
  // The surface vertices come first, unchanged.
  for (std::size_t i = 0; i < trunk.surface.positions.size(); ++i) ASSERT_TRUE(m.positions[i] == trunk.surface.positions[i]);
  std::size_t base = 0;
  for (int t : m.boundary_tags) base += t == volume::SurfaceTag::base;
  EXPECT_EQ(base, trunk.base_faces.size());
  EXPECT_GT(m.tets.size(), 100u);
}

TEST(Tetrahedralize, TetGensAddedPointsAreBoundedAndThePieceNamedWhenTheBoundStopsIt) {
  const auto model = skeleton::build_tree_model(straight_trunk(5.0, 0.15));
  const core::Piece trunk = trunk_piece(model);
  volume::TetOptions o;
  o.mend_slivers = false;
  o.size_factor = 0.5;  // an interior finer than the boundary: many points to add
  const core::TetMesh free_run = volume::tetrahedralize(trunk.surface, o, "trunk_0");
  const std::size_t added = free_run.positions.size() - trunk.surface.positions.size();
  ASSERT_GT(added, 200u);
  std::vector<std::string> warnings;
  core::set_log_sink([&](core::LogLevel, const std::string&, const std::string& m) { warnings.push_back(m); });
  o.max_added_points = added / 4;
  const core::TetMesh bounded = volume::tetrahedralize(trunk.surface, o, "trunk_0");
  core::set_log_sink(nullptr);
  EXPECT_LE(bounded.positions.size(), trunk.surface.positions.size() + added / 4);
  EXPECT_TRUE(volume::check_conformity(bounded).ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "trunk_0: TetGen stopped at the bound on its work (" + std::to_string(added / 4) +
                                   " added points)");
}

TEST(Conformity, EachKindOfDefectIsFoundOnAnyThreadCount) {
  const auto model = skeleton::build_tree_model(straight_trunk(5.0, 0.15));
  const core::Piece trunk = trunk_piece(model);
  const core::TetMesh good = volume::mesh_volume({trunk}, model.ports, {});
  ASSERT_GT(good.positions.size(), 4096u);  // several vertex ranges for the parallel face walk
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    const auto ok = volume::check_conformity(good);
    ASSERT_TRUE(ok.ok());
    EXPECT_EQ(ok.boundary_faces, good.boundary.size());
    EXPECT_EQ(4 * good.tets.size(), 2 * ok.interior_faces + ok.boundary_faces);
    const std::size_t late = good.tets.size() * 3 / 4;  // a tetrahedron among the high vertex ids
    core::TetMesh m = good;
    std::swap(m.tets[late][0], m.tets[late][1]);
    EXPECT_EQ(volume::check_conformity(m).inverted, 1u) << "a flipped tetrahedron";
    m = good;
    m.tets.erase(m.tets.begin() + static_cast<long>(late));
    m.tet_tags.erase(m.tet_tags.begin() + static_cast<long>(late));
    EXPECT_GT(volume::check_conformity(m).nonconforming_faces, 0u) << "a hole: faces on one tetrahedron, not on the boundary";
    m = good;
    m.tets.push_back(m.tets[late]);
    m.tet_tags.push_back(m.tet_tags[late]);
    EXPECT_GT(volume::check_conformity(m).nonconforming_faces, 0u) << "a face in three tetrahedra";
    m = good;
    m.boundary.pop_back();
    m.boundary_tags.pop_back();
    EXPECT_GT(volume::check_conformity(m).nonconforming_faces, 0u) << "a boundary face missing from the list";
    m = good;
    m.boundary.push_back(m.boundary.front());
    m.boundary_tags.push_back(m.boundary_tags.front());
    EXPECT_GT(volume::check_conformity(m).nonconforming_faces, 0u) << "a boundary face listed twice";
    m = good;
    m.positions.push_back(Eigen::Vector3d(9, 9, 9));
    EXPECT_EQ(volume::check_conformity(m).unused_nodes, 1u);
  }
}

TEST(Tetrahedralize, OpenSurfaceIsAMeshingErrorNamingThePiece) {
  const auto model = skeleton::build_tree_model(straight_trunk(2.0, 0.1));
  core::Piece trunk = trunk_piece(model);
  trunk.surface.triangles.pop_back();  // a hole
  try {
    volume::mesh_volume({trunk}, model.ports, {});
    FAIL() << "an open surface must not mesh";
  } catch (const core::MeshingError& e) {
    EXPECT_NE(std::string(e.what()).find("trunk_0"), std::string::npos) << e.what();
  }
}

TEST(Tetrahedralize, SameResultForAnyThreadCount) {
  const auto model = skeleton::build_tree_model(straight_trunk(3.0, 0.2));
  const core::Piece trunk = trunk_piece(model);
  volume::VolumeOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = volume::mesh_volume({trunk, trunk}, model.ports, one);
  const auto b = volume::mesh_volume({trunk, trunk}, model.ports, two);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.tets, b.tets);
}

TEST(Stitching, TwoPiecesSharingAPortBecomeOneConformingSolid) {
  const int n = 16;
  const SplitTrunk st = split_trunk(2.0, 0.1, n);
  const core::TetMesh m = volume::mesh_volume(st.pieces, st.model.ports, {});
  const auto c = volume::check_conformity(m);
  EXPECT_TRUE(c.ok()) << c.nonconforming_faces << " bad faces, " << c.inverted << " inverted, " << c.unused_nodes
                      << " unused nodes";
  // The boundary is the two piece surfaces; the shared disk is interior.
  EXPECT_EQ(m.boundary.size(), st.pieces[0].surface.triangles.size() + st.pieces[1].surface.triangles.size());
  // One node per ring point: the two pieces' vertices minus the n shared ones, plus interior.
  std::map<std::array<double, 3>, int> seen;
  for (const auto& p : m.positions) ++seen[{p.x(), p.y(), p.z()}];
  for (const auto& [p, count] : seen) ASSERT_EQ(count, 1) << "duplicate node at " << p[0] << " " << p[1] << " " << p[2];
  // Both pieces' tets are present and the volume is the union's.
  std::size_t t0 = 0, t1 = 0;
  for (int t : m.tet_tags) (t == 0 ? t0 : t1) += 1;
  EXPECT_GT(t0, 0u);
  EXPECT_GT(t1, 0u);
  const double v = core::enclosed_volume(st.pieces[0].surface) + core::enclosed_volume(st.pieces[1].surface);
  // Each open piece's "enclosed volume" misses its disk's cone from the origin; the disk lies
  // in a plane through the axis' point (0, 0, 1) and the two cones cancel.
  EXPECT_NEAR(c.volume / v, 1.0, 1e-9);
}

TEST(Stitching, APortRingUsedByOnePieceOnlyIsAMeshingError) {
  SplitTrunk st = split_trunk(2.0, 0.1, 12);
  st.pieces.pop_back();
  EXPECT_THROW(volume::assemble_surface(st.pieces, st.model.ports), core::MeshingError);
}

TEST(Quality, RegularTetrahedronAndASliver) {
  core::TetMesh m;
  m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0.01}};
  m.tets = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  if (core::tet_volume(m, 0) < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  if (core::tet_volume(m, 1) < 0) std::swap(m.tets[1][2], m.tets[1][3]);
  m.tet_tags = {0, 3};
  double lo = 0, hi = 0;
  volume::dihedral_range_deg(m, 0, lo, hi);
  EXPECT_NEAR(lo, std::acos(1.0 / 3.0) * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(hi, lo, 1e-9);
  EXPECT_NEAR(volume::radius_edge_ratio(m, 0), std::sqrt(6.0) / 4.0, 1e-12);
  volume::dihedral_range_deg(m, 1, lo, hi);
  EXPECT_LT(lo, 2.0);
  EXPECT_GT(hi, 170.0);
  const auto q = volume::measure_quality(m);
  EXPECT_EQ(q.tets, 2u);
  EXPECT_EQ(q.below_5deg, 1u);
  ASSERT_EQ(q.tets_per_tag.size(), 4u);
  EXPECT_EQ(q.tets_per_tag[3], 1u);
}

TEST(Quality, DefaultTrunkMeshHasNoDihedralBelowFiveDegrees) {
  const auto model = skeleton::build_tree_model(straight_trunk(5.0, 0.15));
  const core::TetMesh m = volume::mesh_volume({trunk_piece(model)}, model.ports, {});
  const auto q = volume::measure_quality(m);
  EXPECT_EQ(q.below_5deg, 0u) << "min dihedral " << q.min_dihedral_deg;
  EXPECT_LT(q.radius_edge_p99, 2.5);
}

class BothMeshers : public ::testing::TestWithParam<volume::Mesher> {};

TEST_P(BothMeshers, KeepTheBoundaryStitchAndAreThreadCountIndependent) {
  volume::VolumeOptions o;
  o.tet.mesher = GetParam();
  const auto model = skeleton::build_tree_model(straight_trunk(3.0, 0.2));
  const core::Piece trunk = trunk_piece(model);
  o.threads = 1;
  const core::TetMesh a = volume::mesh_volume({trunk}, model.ports, o);
  o.threads = 2;
  const core::TetMesh b = volume::mesh_volume({trunk}, model.ports, o);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.tets, b.tets);
  const auto c = volume::check_conformity(a);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(a.boundary.size(), trunk.surface.triangles.size());
  EXPECT_NEAR(c.volume / core::enclosed_volume(trunk.surface), 1.0, 1e-9);
  EXPECT_EQ(volume::measure_quality(a).below_5deg, 0u);

  const SplitTrunk st = split_trunk(2.0, 0.1, 12);
  const core::TetMesh s = volume::mesh_volume(st.pieces, st.model.ports, o);
  EXPECT_TRUE(volume::check_conformity(s).ok());
}

INSTANTIATE_TEST_SUITE_P(Volume, BothMeshers, ::testing::Values(volume::Mesher::tetgen, volume::Mesher::gmsh),
                         [](const auto& info) { return info.param == volume::Mesher::tetgen ? "TetGen" : "Gmsh"; });

namespace {

/// agraf.mtg's branch_171 closed with its port disk: a short tube of two rings (8 and 6
/// points, the tip cap flattened) whose cocircular points trip an assertion in TetGen 1.5.0's
/// point location when it sorts them along its Hilbert curve.
core::SurfaceMesh agraf_branch_171() {
  core::SurfaceMesh s;
  s.positions = {{-36.893829822030419, -87.998145172220589, 1749.960446163517},
                 {-36.188666649986246, -89.959004783258862, 1750.6052909713708},
                 {-35.368638981318362, -90.771219428060547, 1752.4562129937729},
                 {-34.914107902811232, -89.959004783258862, 1754.4289672128953},
                 {-35.091331555734264, -87.998145172220589, 1755.3679409624049},
                 {-35.796494727778438, -86.037285561182316, 1754.7230961545511},
                 {-36.616522396446321, -85.225070916380631, 1752.872174132149},
                 {-37.071053474953452, -86.037285561182316, 1750.8994199130266},
                 {-39.744430450008508, -89.833711562873077, 1752.0751430605542},
                 {-38.971933616932176, -90.814141368392228, 1753.657311205644},
                 {-38.640630196339444, -89.833711562873106, 1755.3865438215616},
                 {-39.081823608823058, -87.872851951834832, 1755.5336082923895},
                 {-39.854320441899397, -86.892422146315681, 1753.9514401472998},
                 {-40.185623862492122, -87.872851951834804, 1752.2222075313821},
                 {-40, -89, 1754},
                 {-35.992580688882342, -87.998145172220589, 1752.6641935629609}};
  s.triangles = {{0, 8, 13},  {0, 1, 8},   {1, 2, 8},    {2, 9, 8},    {2, 3, 9},    {3, 10, 9},  {3, 4, 10},
                 {4, 11, 10}, {4, 5, 11},  {5, 6, 11},   {6, 12, 11},  {6, 7, 12},   {7, 13, 12}, {7, 0, 13},
                 {8, 9, 14},  {9, 10, 14}, {10, 11, 14}, {11, 12, 14}, {12, 13, 14}, {13, 8, 14}, {0, 15, 1},
                 {1, 15, 2},  {2, 15, 3},  {3, 15, 4},   {4, 15, 5},   {5, 15, 6},   {6, 15, 7},  {7, 15, 0}};
  return s;
}

}  // namespace

TEST(Tetrahedralize, APieceTetGensSortedInsertionCrashesOnIsMeshedAtTheAskedQuality) {
  // It used to fall back to Gmsh.
  const core::SurfaceMesh s = agraf_branch_171();
  std::string fallback = "not set";
  const core::TetMesh m = volume::tetrahedralize(s, {}, "branch_171", &fallback);
  EXPECT_EQ(fallback, "") << "not meshed by TetGen at the asked quality";
  const volume::ConformityReport c = volume::check_conformity(m);  // boundary = the given triangles
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.boundary_faces, s.triangles.size());
  for (std::size_t i = 0; i < s.positions.size(); ++i) EXPECT_EQ(m.positions[i], s.positions[i]);
  EXPECT_NEAR(c.volume / core::enclosed_volume(s), 1.0, 1e-9);
}

TEST(Tetrahedralize, ASelfIntersectingPieceFailsWithBothBackendsAndNamesThePiece) {
  // Two tetrahedra-shaped shells crossing each other, glued into one "closed" surface.
  core::SurfaceMesh s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.2, -0.5}, {1.2, 0.2, 0.5}, {0.2, 1.2, 0.5}, {0.2, 0.2, 1.5}};
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 6, 5}, {4, 5, 7}, {4, 7, 6}, {5, 6, 7}};
  try {
    volume::tetrahedralize(s, {}, "joint_7 (skeleton nodes 3 4)");
    FAIL() << "a self-intersecting surface must not mesh";
  } catch (const core::MeshingError& e) {
    EXPECT_NE(std::string(e.what()).find("joint_7 (skeleton nodes 3 4)"), std::string::npos) << e.what();
  }
}

TEST(MesherWorkers, SameMeshesAsForkedChildrenAndAFailedRunLeavesThemWorking) {
  // ctest runs each test in a process of its own, so the runs before start_mesher_workers fork
  // this process, and the ones after go to the workers.
  const auto model = skeleton::build_tree_model(straight_trunk(3.0, 0.2));
  const core::Piece trunk = trunk_piece(model);
  const SplitTrunk st = split_trunk(2.0, 0.1, 12);
  volume::VolumeOptions o;
  o.threads = 2;
  const core::TetMesh forked = volume::mesh_volume({trunk}, model.ports, o);
  const core::TetMesh forked_split = volume::mesh_volume(st.pieces, st.model.ports, o);

  EXPECT_EQ(volume::mesher_workers(), 0);
  volume::start_mesher_workers(2);
  volume::start_mesher_workers(3);  // a second call does nothing
  EXPECT_EQ(volume::mesher_workers(), 2);
  const core::TetMesh pooled = volume::mesh_volume({trunk}, model.ports, o);
  EXPECT_EQ(pooled.positions, forked.positions);
  EXPECT_EQ(pooled.tets, forked.tets);
  EXPECT_EQ(pooled.boundary, forked.boundary);
  EXPECT_EQ(pooled.boundary_tags, forked.boundary_tags);
  const core::TetMesh pooled_split = volume::mesh_volume(st.pieces, st.model.ports, o);
  EXPECT_EQ(pooled_split.tets, forked_split.tets);
  EXPECT_TRUE(volume::check_conformity(pooled_split).ok());

  // A piece no mesher can take (TetGen may end its process over it) is an error naming it, and
  // the workers still mesh the next pieces, several at once.
  core::SurfaceMesh crossing;
  crossing.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.2, -0.5}, {1.2, 0.2, 0.5}, {0.2, 1.2, 0.5}, {0.2, 0.2, 1.5}};
  crossing.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 6, 5}, {4, 5, 7}, {4, 7, 6}, {5, 6, 7}};
  EXPECT_THROW(volume::tetrahedralize(crossing, {}, "joint_7"), core::MeshingError);
  EXPECT_EQ(volume::mesher_workers(), 2);
  const core::TetMesh again = volume::mesh_volume({trunk, trunk, trunk, trunk}, model.ports, o);
  ASSERT_EQ(again.tets.size(), 4 * forked.tets.size());
  EXPECT_TRUE(std::equal(forked.tets.begin(), forked.tets.end(), again.tets.begin()));

  // A TetGen assertion ends the worker's TetGen runner (agraf's branch_171): the retry with the
  // points unsorted and the pieces after it get a new runner, at the asked quality.
  std::string fallback = "not set";
  const core::TetMesh tube = volume::tetrahedralize(agraf_branch_171(), {}, "branch_171", &fallback);
  EXPECT_EQ(fallback, "");
  EXPECT_TRUE(volume::check_conformity(tube).ok());
  EXPECT_EQ(volume::mesher_workers(), 2);
  const core::TetMesh after = volume::mesh_volume({trunk}, model.ports, o);
  EXPECT_EQ(after.tets, forked.tets);
  EXPECT_GT(volume::mesher_peak_memory_mib(), 0.0);  // the runners report their peaks
}

TEST(MesherRuns, FailuresAreTypedNotWorded) {
  // The retry policy switches on the kind: a crash, a reported error, a broken contract, none.
  const auto model = skeleton::build_tree_model(straight_trunk(3.0, 0.2));
  core::Piece trunk = trunk_piece(model);
  core::SurfaceMesh closed = trunk.surface;
  volume::detail::MeshJob sorted;
  sorted.tetgen_switches = "pYQ";
  sorted.mend_slivers = false;
  // TetGen 1.5.0's sorted insertion trips an assertion on agraf's branch_171: its process dies.
  const volume::detail::RunResult crash = volume::detail::run_job(sorted, agraf_branch_171());
  ASSERT_FALSE(crash);
  EXPECT_EQ(crash.kind, volume::detail::FailureKind::crashed) << crash.why;
  // Two tetrahedra crossing each other: Gmsh reports an error (TetGen 1.5's error paths end its
  // process: a crash).
  core::SurfaceMesh crossing;
  crossing.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.2, -0.5}, {1.2, 0.2, 0.5}, {0.2, 1.2, 0.5}, {0.2, 0.2, 1.5}};
  crossing.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 6, 5}, {4, 5, 7}, {4, 7, 6}, {5, 6, 7}};
  volume::detail::MeshJob gmsh;
  gmsh.mesher = volume::Mesher::gmsh;
  const volume::detail::RunResult reported = volume::detail::run_job(gmsh, crossing);
  ASSERT_FALSE(reported);
  EXPECT_EQ(reported.kind, volume::detail::FailureKind::reported) << reported.why;
  const auto none = volume::detail::checked_tet_mesh(closed, closed.positions, {}, "TestMesher");
  EXPECT_EQ(none.kind, volume::detail::FailureKind::no_tetrahedra);
  std::vector<Eigen::Vector3d> moved = closed.positions;
  moved[0].x() += 1e-3;
  const auto broke = volume::detail::checked_tet_mesh(closed, moved, {{0, 1, 2, 3}}, "TestMesher");
  EXPECT_EQ(broke.kind, volume::detail::FailureKind::broke_contract);
  EXPECT_NE(broke.why.find("TestMesher moved input point 0"), std::string::npos) << broke.why;
}

TEST(SurfaceFiles, TetGensOwnReaderTakesTheOffWeWrite) {
  // TetGen's reader took a '#' line after OFF for the counts and crashed (`throw int`): the
  // surface written as .off must load there and tetrahedralize as it is.
  const auto model = skeleton::build_tree_model(straight_trunk(3.0, 0.2));
  const core::Piece trunk = trunk_piece(model);
  const volume::AssembledSurface s = volume::assemble_surface({trunk}, model.ports);
  const auto dir = std::filesystem::path(ARBORMESH_TEST_SCRATCH_DIR) / "tetgen_off";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "trunk.off").string();
  volume::write_surface(path, s, volume::piece_infos({trunk}), {});
  tetgenio in, out;
  std::vector<char> name(path.begin(), path.end());
  name.push_back('\0');
  ASSERT_TRUE(in.load_off(name.data()));
  EXPECT_EQ(in.numberofpoints, static_cast<int>(s.mesh.positions.size()));
  EXPECT_EQ(in.numberoffacets, static_cast<int>(s.mesh.triangles.size()));
  char switches[] = "pQ";
  ASSERT_NO_THROW(tetrahedralize(switches, &in, &out));
  EXPECT_GT(out.numberoftetrahedra, 0);
}
