#pragma once
/// @file math.h
/// The one home of the constants and angle conversions every module uses.

namespace arbormesh::core {

constexpr double kPi = 3.14159265358979323846;
/// A full turn in radians.
constexpr double kTwoPi = 2.0 * kPi;
/// Degrees per radian: `angle_rad * kDegPerRad` is in degrees.
constexpr double kDegPerRad = 180.0 / kPi;

}  // namespace arbormesh::core
