// The quad mesh checks the quad stages are judged by: topology (closed, oriented, manifold,
// genus, boundary loops, irregular vertices) and shape (scaled Jacobian, volume).

#include <gtest/gtest.h>

#include <cmath>

#include "arbormesh/core/math.h"
#include "arbormesh/quadpatch/quad_mesh.h"

namespace arbormesh::quadpatch {
namespace {

/// The unit cube, six outward quads.
QuadMesh unit_cube() {
  QuadMesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return m;
}

/// A torus gridded n x m (every vertex of valence 4), outward.
QuadMesh torus(int n, int m) {
  QuadMesh t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = core::kTwoPi * i / n, v = core::kTwoPi * j / m;
      t.positions.emplace_back((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v));
    }
  auto id = [&](int i, int j) { return ((i + n) % n) * m + (j + m) % m; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) t.quads.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return t;
}

TEST(QuadMesh, CubeIsClosedGenusZeroAndRegularInShape) {
  const QuadMesh cube = unit_cube();
  const QuadMeshCheck c = check_quad_mesh(cube);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 2);
  EXPECT_EQ(c.genus, 0);
  EXPECT_DOUBLE_EQ(c.min_scaled_jacobian, 1.0);
  EXPECT_EQ(c.below_0_3, 0u);
  // The cube's corners have valence 3: eight irregular vertices.
  ASSERT_EQ(c.irregular_by_valence.size(), 1u);
  EXPECT_EQ(c.irregular_by_valence.at(3), 8u);
  EXPECT_NEAR(enclosed_volume(cube), 1.0, 1e-12);
  EXPECT_EQ(triangulate(cube).triangles.size(), 12u);
}

TEST(QuadMesh, FlippedFaceIsMisorientedAndRemovedFaceLeavesOneBoundaryLoop) {
  QuadMesh flipped = unit_cube();
  std::swap(flipped.quads[0][1], flipped.quads[0][3]);
  const QuadMeshCheck f = check_quad_mesh(flipped);
  EXPECT_FALSE(f.closed_manifold());
  EXPECT_EQ(f.misoriented_edges, 4u);

  QuadMesh open = unit_cube();
  open.quads.pop_back();
  const QuadMeshCheck o = check_quad_mesh(open);
  EXPECT_EQ(o.boundary_edges, 4u);
  EXPECT_EQ(o.boundary_loops, 1u);
  EXPECT_EQ(o.genus, 0);  // a disk
}

TEST(QuadMesh, TorusHasGenusOneAndNoIrregularVertex) {
  const QuadMeshCheck c = check_quad_mesh(torus(24, 12));
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.genus, 1);
  EXPECT_TRUE(c.irregular_by_valence.empty());
  EXPECT_GT(c.min_scaled_jacobian, 0.9);
}

TEST(QuadMesh, ScaledJacobianSeesNonConvexAndInvertedQuads) {
  QuadMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.8, 0.8, 0}};
  m.quads = {{0, 1, 2, 3}, {0, 1, 4, 3}, {0, 3, 2, 1}};
  EXPECT_DOUBLE_EQ(scaled_jacobian(m, 0), 1.0);
  // A dart: vertex 4 pushed inside makes the corner at 4 reflex.
  QuadMesh dart;
  dart.positions = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.3, 0}, {0, 1, 0}};
  dart.quads = {{0, 1, 2, 3}};
  EXPECT_LT(scaled_jacobian(dart, 0), 0.0);
  // A square with a zero edge is degenerate.
  QuadMesh degenerate;
  degenerate.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  degenerate.quads = {{0, 1, 2, 3}};
  EXPECT_EQ(scaled_jacobian(degenerate, 0), -1.0);
  const QuadMeshCheck c = check_quad_mesh(dart);
  EXPECT_EQ(c.inverted, 1u);
}

}  // namespace
}  // namespace arbormesh::quadpatch
