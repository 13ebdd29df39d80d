// White-box tests of the double-precision mixed complex (joints/src/skin_complex.h) against
// CGAL's Skin_surface_3 (joints/src/skin_surface.h, SkinMesher::kCgal): the same marching
// mesh to rounding, every cell positively oriented, neighbours mutual, and the mesh's
// vertices on the exact skin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "skin_complex.h"
#include "skin_surface.h"

namespace arbormesh::joints::detail {
namespace {

double signed_volume(const std::array<Eigen::Vector3d, 4>& t) {
  return (t[1] - t[0]).dot((t[2] - t[0]).cross(t[3] - t[0])) / 6.0;
}

/// Closed and consistently oriented: every directed edge once, its reverse once.
bool closed_and_oriented(const core::SurfaceMesh& m) {
  std::set<std::pair<int, int>> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (!directed.insert({t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}).second) return false;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) return false;
  return true;
}

/// The problems of a complex and its mesh, or "".
std::string check_complex(const SkinMeshes& s, double off_skin = 1e-9) {
  const MixedComplex& c = s.complex;
  std::string problems;
  if (c.cells.size() != c.neighbours.size() || c.cells.size() != c.quadric.size()) return "arrays differ in size";
  std::size_t flat = 0;
  for (std::size_t t = 0; t < c.cells.size(); ++t) {
    if (!(signed_volume(c.cells[t]) > 0.0)) ++flat;
    for (int k = 0; k < 4; ++k) {
      const int n = c.neighbours[t][static_cast<std::size_t>(k)];
      if (n < 0) continue;
      bool back = false;
      for (const int m : c.neighbours[static_cast<std::size_t>(n)]) back = back || m == static_cast<int>(t);
      if (!back) return "neighbours are not mutual at cell " + std::to_string(t);
    }
  }
  if (flat && !s.by_cgal) problems +=  // CGAL keeps flat cells in degenerate layouts
      std::to_string(flat) + " cells not positively oriented; ";
  if (!closed_and_oriented(s.fine)) problems += "mesh not closed and oriented; ";
  if (!(core::enclosed_volume(s.fine) > 0.0)) problems += "mesh not outward; ";
  if (s.fine_cell.size() != s.fine.triangles.size()) return problems + "one cell per face expected";
  double worst = 0.0;
  for (std::size_t f = 0; f < s.fine.triangles.size(); ++f)
    for (const int v : s.fine.triangles[f]) {
      const Eigen::Vector3d& x = s.fine.positions[static_cast<std::size_t>(v)];
      const int cell = c.locate(x, s.fine_cell[f]);
      if (cell < 0) return problems + "a mesh vertex is not located from its face's cell";
      const Quadric& q = c.quadrics[static_cast<std::size_t>(c.quadric[static_cast<std::size_t>(cell)])];
      worst = std::max(worst, std::abs(q.value(x)) / q.gradient(x).norm());
    }
  if (worst > off_skin) problems += "a vertex " + std::to_string(worst) + " off the exact skin; ";
  return problems;
}

TEST(SkinComplex, OneBallIsItsSphere) {
  const std::vector<SkinBall> balls{{Eigen::Vector3d(1, 2, 3), 1.5}};
  const SkinMeshes s = mesh_skin_surface(balls, 0.25, 0, SkinMesher::kOwn);
  EXPECT_EQ(check_complex(s), "");
  for (const Eigen::Vector3d& x : s.fine.positions) EXPECT_NEAR((x - balls[0].centre).norm(), 1.5, 1e-6);  // centres move by 1e-7 r
}

/// Random clusters and chains of balls, as merged joints have them: the same marching mesh as
/// CGAL's (vertex and face counts, enclosed volume to 1e-6), and a valid complex.
TEST(SkinComplex, SameMeshAsCgalOnRandomBalls) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 2 + trial * 3;
    std::vector<SkinBall> balls;
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      SkinBall b;
      // Branches of balls one radius apart leaving a common centre, radii tapering.
      if (i % 12 == 0) at = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 0.5;
      b.radius = 0.4 + 0.5 * std::abs(unit(rng));
      at += Eigen::Vector3d(unit(rng), unit(rng), 1.0).normalized() * b.radius * 0.9;
      b.centre = at;
      balls.push_back(b);
    }
    for (const double shrink : {0.25, 0.45}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + ", " + std::to_string(n) + " balls, shrink " +
                   std::to_string(shrink));
      const SkinMeshes own = mesh_skin_surface(balls, shrink, 0, SkinMesher::kOwn);
      const SkinMeshes cgal = mesh_skin_surface(balls, shrink, 0, SkinMesher::kCgal);
      EXPECT_EQ(check_complex(own), "");
      EXPECT_EQ(own.attempts, 1);
      EXPECT_FALSE(own.by_cgal);
      EXPECT_EQ(own.fine.positions.size(), cgal.fine.positions.size());
      EXPECT_EQ(own.fine.triangles.size(), cgal.fine.triangles.size());
      const double v_own = core::enclosed_volume(own.fine), v_cgal = core::enclosed_volume(cgal.fine);
      EXPECT_NEAR(v_own, v_cgal, 1e-4 * v_cgal);  // CGAL bisects its edge points to 1e-5
    }
  }
}

/// Layouts that make CGAL's skin fail without the perturbation (equal balls on a line, on a
/// circle, on a grid in a plane) give a valid complex too (where rounding breaks the double-
/// precision one, the grid, CGAL's is used, whose mesh vertices are bisected to 1e-5).
TEST(SkinComplex, DegenerateLayouts) {
  std::vector<std::vector<SkinBall>> layouts(3);
  for (int i = 0; i < 8; ++i) layouts[0].push_back({Eigen::Vector3d(0.8 * i, 0, 0), 1.0});
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * M_PI * i / 12.0;
    layouts[1].push_back({Eigen::Vector3d(3.0 * std::cos(a), 3.0 * std::sin(a), 0), 1.0});
  }
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) layouts[2].push_back({Eigen::Vector3d(1.2 * i, 1.2 * j, 0), 0.8});
  for (std::size_t l = 0; l < layouts.size(); ++l) {
    SCOPED_TRACE("layout " + std::to_string(l));
    const SkinMeshes own = mesh_skin_surface(layouts[l], 0.25, 0, SkinMesher::kOwn);
    EXPECT_EQ(check_complex(own, 1e-4), "");
    const SkinMeshes cgal = mesh_skin_surface(layouts[l], 0.25, 0, SkinMesher::kCgal);
    // The double-precision complex may take a larger perturbation (up to 1e-3 of a radius).
    EXPECT_NEAR(core::enclosed_volume(own.fine), core::enclosed_volume(cgal.fine), 1e-2 * core::enclosed_volume(cgal.fine));
  }
}

/// The same balls give the same complex and mesh, bit for bit.
TEST(SkinComplex, Deterministic) {
  std::vector<SkinBall> balls;
  for (int i = 0; i < 40; ++i)
    balls.push_back({Eigen::Vector3d(std::sin(i * 0.7) * 2.0, std::cos(i * 1.3) * 2.0, 0.3 * i), 0.5 + 0.01 * i});
  const SkinMeshes a = mesh_skin_surface(balls, 0.25, 0);
  const SkinMeshes b = mesh_skin_surface(balls, 0.25, 0);
  EXPECT_EQ(a.fine.positions, b.fine.positions);
  EXPECT_EQ(a.fine.triangles, b.fine.triangles);
  EXPECT_EQ(a.fine_cell, b.fine_cell);
  EXPECT_EQ(a.complex.quadric, b.complex.quadric);
}

}  // namespace
}  // namespace arbormesh::joints::detail
