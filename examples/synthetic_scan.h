#pragma once
/// @file synthetic_scan.h
/// Synthetic laser scans of known trees, with the truth per point, for the tests and the bench
/// of the cloud-to-skeleton stage (skeleton/cloud_skeleton.h, paper §3).
///
/// Points are sampled on each skeleton segment's cylinder (a frustum between the two nodes'
/// radii), with a density per unit of bark area that falls linearly with height, Gaussian
/// noise, occlusion (bark facing away from every scanner direction is not seen, and small
/// random voxels are missing), and leaf points scattered around the terminal internodes: sparser
/// (a volume, not a surface) and darker. A flat, sparser ground under the trees is optional.

#include <Eigen/Core>
#include <vector>

#include "arbormesh/skeleton/point_cloud.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::examples {

/// Parameters of scan_trees(). Lengths in the trees' unit (metres for the defaults).
struct ScanOptions {
  double wood_spacing = 0.015;  ///< mean point spacing on the bark at the ground (1 / sqrt(density))
  double top_density = 0.7;     ///< bark density at the highest point, relative to the ground's
  double noise = 0.002;         ///< standard deviation of the Gaussian noise on each coordinate
  int scanners = 2;             ///< horizontal scanner directions, 120 degrees apart; 0 = no self-occlusion
  double hole_voxel = 0.08;     ///< edge of the voxels that may be missing
  double hole_fraction = 0.03;  ///< share of voxels missing
  /// Leaf points per unit length of terminal internode, within leaf_spread of it.
  double leaf_points_per_length = 1500.0;
  double leaf_spread = 0.25;
  double wood_intensity = 0.6, leaf_intensity = 0.35, ground_intensity = 0.45;
  double intensity_noise = 0.04;  ///< standard deviation of the intensity
  bool intensity = true;          ///< false: the cloud has no intensity
  double ground_spacing = 0.08;   ///< 0 = no ground
  double ground_margin = 1.5;     ///< ground beyond the trees' horizontal extent
  unsigned seed = 1;
};

/// A scan and its truth.
struct SyntheticScan {
  skeleton::PointCloud cloud;
  /// The trees as scanned (moved to their positions).
  std::vector<skeleton::Tree> trees;
  /// Per point: its tree (-1 = ground), 1 on wood / 0 on a leaf or the ground, and for wood the
  /// child node of the segment it lies on (-1 otherwise).
  std::vector<int> tree_of_point, wood_of_point, node_of_point;
};

/// Scans `trees`, tree i moved by positions[i] (its root's own position kept otherwise).
/// Deterministic for a seed (its own uniform mapping of std::mt19937_64).
SyntheticScan scan_trees(const std::vector<skeleton::Tree>& trees, const std::vector<Eigen::Vector3d>& positions,
                         const ScanOptions& options);

}  // namespace arbormesh::examples
