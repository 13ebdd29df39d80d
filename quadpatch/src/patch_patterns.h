#pragma once
/// @file patch_patterns.h
/// Private to quadpatch/: quad layouts of an n-sided patch with given edge counts per side, and
/// their gridding.
///
/// A patch of n sides (3 to 6) around one singularity of valence n: side j (from corner j-1 to
/// corner j) is split at f_j edges from its start, spokes join the centre to the split points,
/// and the corner regions are quad grids. Opposite sides of every region being equal gives
/// m_j = f_j + f_{j+2} (indices mod n), which fixes the f_j (two 3-cycles for n = 6, one
/// 5-cycle for n = 5); the layout exists when every f_j >= 1.
///
/// A 6-sided patch around two valence-5 singularities: a band of t >= 0 quad strips from side
/// `axis` to the opposite side (axis + 3) splits it into two pentagons, each around one
/// valence-5 singularity; the band's length L and where it meets the two sides are searched.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <utility>
#include <vector>

namespace arbormesh::quadpatch::detail {

/// `polyline` resampled at `count` equal arc-length steps (both ends kept, count + 1 points).
std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& polyline, int count);

/// The centre splits f_j of an n-gon with side counts m (n = 3, 5, 6), or false.
bool centre_splits(const std::vector<int>& m, std::vector<int>& f);

/// 1 - smallest / largest of the splits (0: a regular patch).
double split_skew(const std::vector<int>& f);

struct PatchPattern {
  enum Kind { kNone, kCentre, kTwoFives } kind = kNone;
  std::vector<int> f;          ///< kCentre: the splits
  int axis = 0;                ///< kTwoFives: the band goes from side axis to axis + 3
  int t = 0, alpha = 0, gamma = 0, length = 0;  ///< kTwoFives: strips, offsets on both sides, L
  double skew = 1.0;           ///< of the chosen layout (largest over its pentagons)
};

/// Chooses the layout of a 6-sided patch with side counts m: one valence-6 singularity when it
/// exists with skew <= max_skew, else two valence-5 ones (band length near band_target[axis],
/// in edges), else one valence-6 with any skew; kNone when neither exists.
PatchPattern choose_hexagon_pattern(const std::array<int, 6>& m, double max_skew,
                                    const std::array<double, 3>& band_target);

/// Builds quads on a patch: `sides` are vertex lists, counter-clockwise, side j from corner j-1
/// to corner j (sides[j].back() == sides[j+1].front()). New vertices are appended to
/// `positions`, placed on curves and surfaces of the patch and moved by `project`.
struct PatchMesher {
  std::vector<Eigen::Vector3d>& positions;
  std::vector<std::array<int, 4>>& quads;
  std::vector<int>& quad_patch;
  std::vector<char>& singular;  ///< per vertex: a layout singularity (a patch centre)
  /// The skin's point near x and its outward normal there.
  std::function<std::pair<Eigen::Vector3d, Eigen::Vector3d>(const Eigen::Vector3d&)> project;

  /// The skin point above the chord midpoint of a and b: lifted along their mean normal by a
  /// quarter of the chord, then projected (the closest point from outside the body does not
  /// jump across a crotch as one from deep inside can).
  Eigen::Vector3d midpoint(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  /// Vertex ids from a to b with `count` segments along the skin: the chord bisected with
  /// midpoint() until its pieces are a quarter of a segment, resampled by arc length.
  std::vector<int> line(int a, int b, int count);
  /// A quad grid on four sides (s0 and s2 the same count, s1 and s3 the same), Coons patch.
  void grid(const std::vector<int>& s0, const std::vector<int>& s1, const std::vector<int>& s2,
            const std::vector<int>& s3, int patch);
  /// The n-gon around one singularity (kCentre splits f), its centre at `centre` (NaN: the
  /// boundary's mean lifted along its mean normal onto the skin).
  void centre_patch(const std::vector<std::vector<int>>& sides, const std::vector<int>& f, int patch,
                    const Eigen::Vector3d& centre);
  /// A 6-sided patch with `pattern` (`centre` as centre_patch's, for the valence-6 layout).
  void hexagon(const std::vector<std::vector<int>>& sides, const PatchPattern& pattern, int patch,
               const Eigen::Vector3d& centre);
};

}  // namespace arbormesh::quadpatch::detail
