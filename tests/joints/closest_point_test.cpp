// The remesher's closest-point hierarchy (joints/src/closest_point.h) against brute force.
#include "closest_point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using arbormesh::joints::detail::closest_on_triangle;
using arbormesh::joints::detail::TriangleBvh;
using Vec = Eigen::Vector3d;

/// A bumpy closed surface (a latitude-longitude sphere with a radius that varies with angle),
/// so that the closest face is often far in index order from a nearby one.
arbormesh::core::SurfaceMesh bumpy_sphere(int rings, int sectors) {
  arbormesh::core::SurfaceMesh m;
  const double pi = std::acos(-1.0);
  m.positions.emplace_back(0.0, 0.0, 1.0);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const double theta = pi * i / rings, phi = 2.0 * pi * j / sectors;
      const double r = 1.0 + 0.3 * std::sin(3.0 * phi) * std::sin(2.0 * theta);
      m.positions.emplace_back(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                               r * std::cos(theta));
    }
  m.positions.emplace_back(0.0, 0.0, -1.0);
  const int south = static_cast<int>(m.positions.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * sectors + (j % sectors); };
  for (int j = 0; j < sectors; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
    m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  }
  return m;
}

double brute_force(const arbormesh::core::SurfaceMesh& m, const Vec& x) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    int feature = 6;
    const Vec p = closest_on_triangle(x, m.positions[static_cast<std::size_t>(t[0])],
                                      m.positions[static_cast<std::size_t>(t[1])],
                                      m.positions[static_cast<std::size_t>(t[2])], &feature);
    best = std::min(best, (x - p).squaredNorm());
  }
  return best;
}

/// The hit's point must be the closest point of its own face.
void expect_on_face(const arbormesh::core::SurfaceMesh& m, const Vec& x, const TriangleBvh::Hit& hit) {
  ASSERT_GE(hit.face, 0);
  const auto& t = m.triangles[static_cast<std::size_t>(hit.face)];
  int feature = 6;
  const Vec p = closest_on_triangle(x, m.positions[static_cast<std::size_t>(t[0])],
                                    m.positions[static_cast<std::size_t>(t[1])],
                                    m.positions[static_cast<std::size_t>(t[2])], &feature);
  EXPECT_EQ((p - hit.point).norm(), 0.0);
  EXPECT_EQ(hit.squared_distance, (x - hit.point).squaredNorm());
}

TEST(ClosestPoint, TriangleFeatures) {
  const Vec a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  int feature = -1;
  EXPECT_EQ((closest_on_triangle(Vec(-1, -1, 2), a, b, c, &feature) - a).norm(), 0.0);
  EXPECT_EQ(feature, 0);
  EXPECT_EQ((closest_on_triangle(Vec(2, -0.5, 0), a, b, c, &feature) - b).norm(), 0.0);
  EXPECT_EQ(feature, 1);
  EXPECT_EQ((closest_on_triangle(Vec(0.5, -1, 1), a, b, c, &feature) - Vec(0.5, 0, 0)).norm(), 0.0);
  EXPECT_EQ(feature, 3);
  EXPECT_NEAR((closest_on_triangle(Vec(1, 1, -3), a, b, c, &feature) - Vec(0.5, 0.5, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(feature, 4);
  EXPECT_NEAR((closest_on_triangle(Vec(0.2, 0.3, 5), a, b, c, &feature) - Vec(0.2, 0.3, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(feature, 6);
}

TEST(ClosestPoint, HierarchyMatchesBruteForce) {
  const auto mesh = bumpy_sphere(40, 64);
  const TriangleBvh bvh(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, static_cast<int>(mesh.triangles.size()) - 1);
  for (int q = 0; q < 3000; ++q) {
    const double scale = q % 3 == 0 ? 0.5 : (q % 3 == 1 ? 1.4 : 6.0);  // inside, near, far
    const Vec x(scale * u(rng), scale * u(rng), scale * u(rng));
    const double expected = brute_force(mesh, x);
    const TriangleBvh::Hit free = bvh.closest(x);
    EXPECT_EQ(free.squared_distance, expected) << "query " << q;
    expect_on_face(mesh, x, free);
    // A bound from an arbitrary face (usually far from the answer) must not change it.
    TriangleBvh::Hit bound;
    bound.face = face(rng);
    const auto& t = mesh.triangles[static_cast<std::size_t>(bound.face)];
    int feature = 6;
    bound.point = closest_on_triangle(x, mesh.positions[static_cast<std::size_t>(t[0])],
                                      mesh.positions[static_cast<std::size_t>(t[1])],
                                      mesh.positions[static_cast<std::size_t>(t[2])], &feature);
    const TriangleBvh::Hit bounded = bvh.closest(x, bound);
    EXPECT_EQ(bounded.squared_distance, expected) << "query " << q;
    expect_on_face(mesh, x, bounded);
    // The answer as its own bound is kept.
    EXPECT_EQ(bvh.closest(x, free).face, free.face);
  }
}

TEST(ClosestPoint, EmptyMeshAndInvalidBound) {
  const arbormesh::core::SurfaceMesh empty;
  const TriangleBvh none(empty);
  EXPECT_EQ(none.closest(Vec(1, 2, 3)).face, -1);
  const auto mesh = bumpy_sphere(6, 8);
  const TriangleBvh bvh(mesh);
  TriangleBvh::Hit bad;
  bad.face = static_cast<int>(mesh.triangles.size());  // out of range: ignored
  const Vec x(0.1, 2.0, -0.3);
  EXPECT_EQ(bvh.closest(x, bad).squared_distance, brute_force(mesh, x));
}

}  // namespace
