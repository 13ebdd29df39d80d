// The fibre field (volume/fibre_field.h): the sweep's tangent along a bent tube, the blend of
// branch axes across a crotch, and the agreement figures of the report.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "arbormesh/skeleton/tree_model.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/fibre_field.h"
#include "sketch_tree.h"
#include "trunk_piece.h"

using namespace arbormesh;
using Vec = Eigen::Vector3d;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double angle_deg(const Vec& a, const Vec& b) { return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg; }

/// The largest turn of f(x) between neighbouring samples of [from, to] in 2000 steps.
template <class F>
double largest_step(const F& f, double from, double to) {
  double largest = 0;
  Vec previous = f(from);
  for (int k = 1; k <= 2000; ++k) {
    const Vec v = f(from + (to - from) * k / 2000.0);
    largest = std::max(largest, angle_deg(v, previous));
    previous = v;
  }
  return largest;
}

/// A fork at the origin: the parent stem along z below it, two daughters 30 degrees either side
/// of z in the x-z plane, all of radius r.
std::vector<volume::AxisSegment> fork(double r) {
  const Vec o = Vec::Zero(), below(0, 0, -1);
  const Vec left(-std::sin(30 * kDeg), 0, std::cos(30 * kDeg)), right(std::sin(30 * kDeg), 0, std::cos(30 * kDeg));
  return {volume::axis_segment(below, o, r, r), volume::axis_segment(o, left, r, r), volume::axis_segment(o, right, r, r)};
}

}  // namespace

TEST(FibreField, AxisChainHasTheSegmentsOfTheLine) {
  const auto chain = volume::axis_chain({{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {1, 0, 2}}, {0.2, 0.1, 0.1, 0.05});
  ASSERT_EQ(chain.size(), 2u);  // the repeated point is dropped
  EXPECT_NEAR((chain[0].direction - Vec::UnitZ()).norm(), 0, 1e-15);
  EXPECT_NEAR((chain[1].direction - Vec(1, 0, 1).normalized()).norm(), 0, 1e-15);
  EXPECT_EQ(chain[0].radius_a, 0.2);
  EXPECT_EQ(chain[1].radius_a, 0.1);
  EXPECT_EQ(chain[1].radius_b, 0.05);
  EXPECT_TRUE(volume::axis_chain({{1, 2, 3}, {1, 2, 3}}, {}).empty());
}

TEST(FibreField, ABendTurnsAcrossItsBisectorPlaneOnBothSides) {
  // Two segments meeting at the origin with a 60-degree turn, radius 0.1.
  const double r = 0.1;
  const Vec in = Vec::UnitZ(), out(std::sin(60 * kDeg), 0, std::cos(60 * kDeg));
  const std::vector<volume::AxisSegment> axis = {volume::axis_segment(-in, Vec::Zero(), r, r),
                                                 volume::axis_segment(Vec::Zero(), out, r, r)};
  const Vec normal = (in + out).normalized();  // of the bisector plane
  const Vec across = Vec::UnitY().cross(normal);  // in the plane, towards the outer side
  for (double side : {-1.0, 1.0}) {  // inner and outer side of the bend
    const Vec on_plane = 0.06 * side * across;
    EXPECT_LT(angle_deg(volume::fibre_at(axis, on_plane, Vec::UnitX(), r), normal), 1e-9);
    // A radius from the plane, each segment's own direction.
    EXPECT_LT(angle_deg(volume::fibre_at(axis, on_plane - r * normal, Vec::UnitX(), r), in), 1e-6);
    EXPECT_LT(angle_deg(volume::fibre_at(axis, on_plane + r * normal, Vec::UnitX(), r), out), 1e-6);
    // and a continuous turn between, over a band of about a tenth of the radius.
    const auto at = [&](double x) { return volume::fibre_at(axis, on_plane + x * normal, Vec::UnitX(), r); };
    EXPECT_LT(largest_step(at, -r, r), 1.0) << "side " << side;
    const double part = angle_deg(at(0.03 * r), in);
    EXPECT_GT(part, 31.0) << "side " << side;
    EXPECT_LT(part, 59.0) << "side " << side;
  }
}

TEST(FibreField, EachDaughterKeepsItsAxisAndTheCrotchTurnsGradually) {
  const double r = 0.1;
  const auto axis = fork(r);
  const Vec left = axis[1].direction, right = axis[2].direction;
  // Deep in each stem: its own axis.
  EXPECT_LT(angle_deg(volume::fibre_at(axis, 0.5 * left + Vec(0, 0.02, 0), Vec::UnitX(), r), left), 1e-6);
  EXPECT_LT(angle_deg(volume::fibre_at(axis, 0.5 * right + Vec(0, -0.03, 0), Vec::UnitX(), r), right), 1e-6);
  EXPECT_LT(angle_deg(volume::fibre_at(axis, Vec(0.02, 0, -0.5), Vec::UnitX(), r), Vec::UnitZ()), 1e-6);
  // In the crotch plane (x = 0, above the fork) both daughters are equally near: the grain
  // runs between them, along z.
  EXPECT_LT(angle_deg(volume::fibre_at(axis, Vec(0, 0.01, 0.3), Vec::UnitX(), r), Vec::UnitZ()), 1e-9);
  // Across the crotch the direction turns from one daughter to the other without a jump, over
  // a fraction of the radius.
  const auto at = [&](double x) { return volume::fibre_at(axis, Vec(x, 0, 0.5), Vec::UnitX(), r); };
  EXPECT_LT(angle_deg(at(-r), left), 1e-9);
  EXPECT_LT(angle_deg(at(r), right), 1e-9);
  EXPECT_LT(largest_step(at, -r, r), 1.0);  // 60 degrees in steps of r/1000: no jump at a plane
  const double part = angle_deg(at(0.3 * 0.1 * r), left);
  EXPECT_GT(part, 31.0);
  EXPECT_LT(part, 59.0);
  // Without a blend, the nearest axis alone: a jump of 60 degrees at the crotch plane.
  volume::FibreOptions sharp;
  sharp.blend = 0;
  EXPECT_NEAR(angle_deg(volume::fibre_at(axis, Vec(-1e-4, 0, 0.5), Vec::UnitX(), r, sharp),
                        volume::fibre_at(axis, Vec(1e-4, 0, 0.5), Vec::UnitX(), r, sharp)),
              60.0, 1e-9);
  // No axis: the fallback.
  EXPECT_LT(angle_deg(volume::fibre_at({}, Vec::Zero(), Vec(0, 2, 0), r), Vec::UnitY()), 1e-12);
}

TEST(FibreField, ElementsOfABentTubeFollowItsCentreLine) {
  // A trunk bending through 60 degrees in the x-z plane, meshed as one piece.
  std::vector<Vec> points;
  const double bend_radius = 1.0;
  for (int k = 0; k <= 12; ++k) {
    const double a = 60.0 * kDeg * k / 12;
    points.emplace_back(bend_radius * (1 - std::cos(a)), 0, bend_radius * std::sin(a));
  }
  const skeleton::TreeModel model = skeleton::build_tree_model(test::chain_tree(points, 0.08));
  std::vector<core::Piece> pieces{test::trunk_piece(model)};
  pieces[0].radius = 0.08;
  std::vector<volume::PieceInfo> infos = volume::piece_infos(pieces);
  const auto& b = model.branches[0];
  infos[0].centre_line = b.path;
  infos[0].centre_radius = b.path_radius;
  infos[0].fibre = (b.path.back() - b.path.front()).normalized();  // the chord: one per piece
  const core::TetMesh mesh = volume::mesh_volume(pieces, model.ports, {});
  const std::vector<Vec> fibre = volume::fibre_field(mesh, infos);
  ASSERT_EQ(fibre.size(), mesh.tets.size());
  // The true grain: tangent of the arc at the centroid's angle about the bend's centre.
  double worst = 0, worst_chord = 0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    Vec c = Vec::Zero();
    for (int n : mesh.tets[t]) c += mesh.positions[static_cast<std::size_t>(n)] / 4.0;
    // (clamped to the arc: beyond its end the tip cap continues the last tangent)
    const double a = std::clamp(std::atan2(c.z(), bend_radius - c.x()), 0.0, 60.0 * kDeg);
    const Vec tangent(std::sin(a), 0, std::cos(a));
    EXPECT_NEAR(fibre[t].norm(), 1.0, 1e-12);
    // The field's search over a tree of segments gives fibre_at's result bit for bit.
    ASSERT_EQ(fibre[t], volume::fibre_at(volume::piece_axis(infos[0]), c, infos[0].fibre, infos[0].radius));
    worst = std::max(worst, angle_deg(fibre[t], tangent));
    worst_chord = std::max(worst_chord, angle_deg(infos[0].fibre, tangent));
  }
  EXPECT_LT(worst, 4.0);         // the polyline's 5-degree chords
  EXPECT_GT(worst_chord, 25.0);  // one fibre per piece is 30 degrees off at both ends
  // The report's figures: every element within 15 degrees of the skeleton; the chord is not.
  std::vector<volume::AxisSegment> skeleton;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) skeleton.push_back(volume::axis_segment(points[k], points[k + 1], 0, 0));
  const volume::FibreAgreement field = volume::fibre_agreement(mesh, fibre, infos, skeleton);
  EXPECT_DOUBLE_EQ(field.kind[0].within_15deg, 1.0);
  EXPECT_DOUBLE_EQ(field.all.within_30deg, 1.0);
  EXPECT_GT(field.all.volume, 0);
  const volume::FibreAgreement chord =
      volume::fibre_agreement(mesh, std::vector<Vec>(mesh.tets.size(), infos[0].fibre), infos, skeleton);
  EXPECT_LT(chord.all.within_15deg, 0.6);
  EXPECT_GT(chord.all.within_15deg, 0.4);
  EXPECT_DOUBLE_EQ(chord.all.within_30deg, 1.0);
  EXPECT_DOUBLE_EQ(chord.kind[2].volume, 0.0);  // no joint
}
