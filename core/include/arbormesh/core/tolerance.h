#pragma once
/// @file tolerance.h
/// The tolerance policy. Every geometric comparison in arbormesh is relative: a factor below
/// times a length the call site names (a radius, an extent, the magnitudes compared), never an
/// absolute distance, so that a tree in millimetres and one in metres are meshed alike. Each
/// factor stands for one kind of question; a call site picks the kind, not a number. Factors
/// that belong to one algorithm (a solver's convergence, a perturbation schedule) stay beside
/// it with their reason.

namespace arbormesh::core::tolerance {

/// Equal up to rounding: two values computed by different routes that are equal in exact
/// arithmetic (coincident points, a parameter at the end of its range, a vector that is zero),
/// relative to the magnitudes compared.
constexpr double kRounding = 1e-12;

/// On the geometry: a point constructed onto a curve, surface, plane or parameter range and then
/// tested against it, relative to the local radius or extent (constructions lose a few digits
/// more than a single rounding).
constexpr double kOnGeometry = 1e-9;

/// In contact: two bodies touching, a point on a boundary, a direction too short to trust,
/// relative to the local radius (inputs come with a few significant digits, not sixteen).
constexpr double kContact = 1e-6;

/// Below this a divisor is treated as zero (guards a division that may underflow; not a
/// length comparison).
constexpr double kUnderflow = 1e-300;

}  // namespace arbormesh::core::tolerance
