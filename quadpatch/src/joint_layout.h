#pragma once
/// @file joint_layout.h
/// Private to quadpatch/: the patch layout of one joint (paper §5): tips, their geodesic
/// Voronoi regions on the closed skin, the dual Delaunay triangles, geodesic paths between
/// connected tips, trimmed at the port rings, and the ring vertices where they end.

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "arbormesh/joints/joint_skin.h"
#include "geodesic.h"

namespace arbormesh::quadpatch::detail {

/// A port ring of the joint, with its frame (core::Port's).
struct RingFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();
  double radius = 0.0, phase = 0.0;
  std::vector<Eigen::Vector3d> ring;
  int n() const { return static_cast<int>(ring.size()); }
  double edge() const;                                  ///< mean ring edge
  double axial(const Eigen::Vector3d& x) const { return (x - centre).dot(axis); }
  double radial(const Eigen::Vector3d& x) const;        ///< distance from the axis
  double ring_position(const Eigen::Vector3d& x) const; ///< fractional ring index in [0, n)
};

struct JointLayout {
  std::vector<Eigen::Vector3d> tips;  ///< on the skin, one per ring
  std::vector<int> tip_vertex;        ///< nearest skin mesh vertex
  VoronoiRegions voronoi;
  std::string source;                 ///< "voronoi" or "hull"
  /// Delaunay triangles of the tips, counter-clockwise seen from outside; one patch each.
  std::vector<std::array<int, 3>> triangles;
  /// Per triangle, its Voronoi vertex on the skin (the mean of the skin faces whose corners lie
  /// in its three regions), the patch's centre; NaN for the hull layout.
  std::vector<Eigen::Vector3d> triangle_centre;
  std::vector<std::array<int, 2>> edges;  ///< a < b
  std::map<std::pair<int, int>, int> edge_of;  ///< (a, b) with a < b -> index into edges
  std::vector<std::vector<Eigen::Vector3d>> paths;  ///< per edge, tip a to tip b
  /// Per edge, the path between its ring crossings (ring a's vertex, interior, ring b's vertex).
  std::vector<std::vector<Eigen::Vector3d>> trimmed;
  std::vector<std::array<int, 2>> ring_vertex;  ///< per edge, ring point index on ring a and on ring b
  std::vector<int> count;             ///< per edge, segments of its path
  double length(int edge) const;      ///< of trimmed[edge]
};

/// Builds the layout. `h` the target edge length along the paths.
/// @throws core::MeshingError (message starting with `who`) when no layout is found
JointLayout build_joint_layout(const joints::JointSkin& skin, const std::vector<RingFrame>& rings,
                               const Eigen::Vector3d& centre, double h, const std::string& who);

}  // namespace arbormesh::quadpatch::detail
