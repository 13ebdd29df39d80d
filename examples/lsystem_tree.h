#pragma once
/// @file lsystem_tree.h
/// A small synthetic tree generator: a parametric, bracketed L-system grown breadth-first until
/// it has an exact number of branching nodes. It gives the tests, the README demo and the
/// benchmarks trees of any size without shipping data, with the features meshing has to cope
/// with: da Vinci radii, joints of 2 to 5 children, curved internodes and (on purpose) very short
/// internodes between joints so that joint merging gets exercised.
///
/// The grammar (modules carry the turtle state as parameters, so each rewrite places its nodes
/// at once instead of re-interpreting the whole string):
///
///     axiom:  A(trunk)
///     p1:     A -> I(l) [ &(a) /(phi_1) A ] ... [ &(a) /(phi_k-1) A ] A     (branching, k children)
///     p2:     A -> I(l) T                                                (terminal, a tip)
///
/// `I(l)` is a curved internode of `nodes_per_internode` intermediate nodes, `&(a)` pitches down
/// by the branch angle, `/(phi)` rolls by the phyllotactic divergence. Every derivation step
/// rewrites all apices `A` in parallel with p1 while joints remain to be made; in the step where
/// fewer joints remain than apices, the thickest apices branch first; after it every apex
/// takes p2. So the tree has exactly LSystemOptions::joints nodes with two or more children.

#include <string>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::examples {

/// Parameters of generate_lsystem_tree(). Lengths and radii are in `unit`; angles as stated.
struct LSystemOptions {
  /// Exact number of branching nodes (nodes with two or more children), 0..100000. 0 gives a
  /// bare trunk.
  int joints = 20;
  /// Children of each branching node (one apical continuation plus laterals), drawn uniformly
  /// from [children_min, children_max]; 2 <= children_min <= children_max <= 5.
  int children_min = 2;
  int children_max = 3;
  /// Radius of the trunk at the root, > 0.
  double trunk_radius = 0.15;
  /// Length of the trunk from the root to the first branching node, > 0.
  double trunk_length = 2.0;
  /// Length of an internode of radius trunk_radius, > 0; thinner internodes are shorter, see
  /// length_exponent. Never shorter than 2 x its own radius (except the short ones below).
  double internode_length = 1.0;
  /// Internode length scales as (radius / trunk_radius)^length_exponent, 0..2 (0.5: roughly the
  /// elastic-similarity allometry of real branches; 0: all internodes equally long).
  double length_exponent = 0.5;
  /// Largest random bend per internode segment, in radians, 0..1. Internodes are made of
  /// nodes_per_internode + 1 segments, each turned by up to this much about a random axis.
  double curvature = 0.08;
  /// Angle between a lateral child and its parent's axis, in degrees, 0..120.
  double branch_angle = 40.0;
  /// Uniform random spread added to branch_angle, +- this many degrees, 0..60.
  double branch_angle_jitter = 8.0;
  /// Phyllotactic divergence between successive laterals on one axis, in degrees (137.5: the
  /// golden angle of spiral phyllotaxis).
  double divergence_angle = 137.5;
  /// Share of the parent's cross-section area that the apical child keeps, 0 < a < 1. It is
  /// raised where needed so that no lateral is thicker than the apical child. Laterals share
  /// the rest, so parent r^2 = sum of children r^2 (da Vinci) holds exactly at every joint.
  double apical_dominance = 0.5;
  /// Random spread of the laterals' area shares, 0..0.9 (0: equal shares).
  double radius_jitter = 0.2;
  /// Fraction, 0..1, of the internodes between two branching nodes that are made very short
  /// (short_internode_factor x their radius) so that adjacent joints overlap and must be merged
  /// by the mesher (paper §4.1.3). The trunk is never short.
  double short_internode_fraction = 0.1;
  /// Length of a short internode as a multiple of its radius, in (0, 10] (0.3: the balls of
  /// the two joints overlap strongly).
  double short_internode_factor = 0.3;
  /// Intermediate nodes along each internode, 0..50, so that internodes are curved polylines.
  /// Short internodes are always one straight segment.
  int nodes_per_internode = 3;
  /// Bend of every segment towards +z (positive: branches turn up) or -z (negative: they
  /// droop), as the fraction of a unit vector added to the heading, -1..1. 0 = off.
  double gravitropism = 0.0;
  /// Seed of the generator; equal options and seed give the same tree on every platform.
  unsigned seed = 1;
  /// Unit of lengths and radii written into the Tree (a name core::metres_per_unit knows).
  std::string unit = "m";
};

/// Checks `options` against the ranges documented on LSystemOptions.
/// @throws core::InputError naming the first bad option and its allowed range
void validate_lsystem_options(const LSystemOptions& options);

/// Grows a tree from `options` (see the grammar in this file's description).
///
/// The result is a valid skeleton::Tree: its root (node 0) sits at the origin with the trunk
/// growing along +z; node attributes are "branch_order" (0 for the trunk, +1 per lateral) and
/// "axis" (an id shared by the nodes of one apical lineage). Every branching node has
/// children_min..children_max children, the apical one first; at each, the parent's radius
/// squared equals the sum of its children's radii squared and no child is thicker than it.
/// Deterministic for given options: the random stream is std::mt19937_64 mapped to [0, 1) by
/// this file's own code (not the standard library's distributions, whose output differs
/// between implementations), so only the math library's sin/cos/sqrt can vary the last bits.
/// @throws core::InputError when options are out of range (validate_lsystem_options)
skeleton::Tree generate_lsystem_tree(const LSystemOptions& options);

}  // namespace arbormesh::examples
