#pragma once
/// @file fibre_field.h
/// The wood's fibre direction in every tetrahedron, from the skeleton its piece was built from
/// (PieceInfo::axis, every segment pointing away from the root), and how well a field follows
/// a skeleton.
///
/// At a point q every segment k of the axis is a candidate with its own direction and distance
///     e_k = |q - nearest point of k| + (how far q lies beyond the end of k, along k),
/// and the fibre is the candidates' directions blended with weights
///     w_k = 1 - smoothstep(x) = 1 - x^2 (3 - 2 x),  x = (e_k - e_min) / (blend r) in [0, 1],
/// r the local radius of the nearest candidate; 0 beyond the band. Why this model (grain along
/// the stem, turning across a bend's bisector plane, dividing at forks, narrow because QSM
/// skeletons zig-zag): docs/architecture.md, "Volume"; measurements: volume/README.md.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/piece_info.h"

namespace arbormesh::volume {

/// The segment from a to b (direction (b - a) normalized; UnitZ when a == b).
AxisSegment axis_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_a, double radius_b);

/// The axis segments of a polyline (root side first) with its radius at each point (missing:
/// 0). Repeated points are dropped; fewer than two distinct points give no segment.
std::vector<AxisSegment> axis_chain(const std::vector<Eigen::Vector3d>& line, const std::vector<double>& radius);

struct FibreOptions {
  /// Width of the blend between candidate segments, as a fraction of the local radius (see
  /// the model above; volume/README.md says why a tenth). 0: the nearest segment alone.
  double blend = 0.1;
};

/// The piece's axis: PieceInfo::axis, or else axis_chain of its centre line (radius
/// centre_radius or PieceInfo::radius); empty when it has neither.
std::vector<AxisSegment> piece_axis(const PieceInfo& piece);

/// The fibre (unit) at `point` from the segments of an axis (the model above); `fallback`
/// (normalized) when there are none. `fallback_radius` stands in for a zero local radius.
Eigen::Vector3d fibre_at(const std::vector<AxisSegment>& axis, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& fallback, double fallback_radius, const FibreOptions& options = {});

/// The fibre at each tetrahedron's centroid (tet_tags index `pieces`), one unit vector per
/// mesh.tets entry. Parallel (oneTBB, within the caller's thread limit); the result does not
/// depend on the thread count.
std::vector<Eigen::Vector3d> fibre_field(const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces,
                                         const FibreOptions& options = {});

/// The point of an axis nearest to `point` (for the radial material axis); `point` itself
/// when the axis is empty.
Eigen::Vector3d nearest_axis_point(const std::vector<AxisSegment>& axis, const Eigen::Vector3d& point);

/// How closely a fibre field follows a skeleton: per part kind, the share of the volume whose
/// fibre is within 15 and 30 degrees of the direction of the skeleton segment nearest to the
/// element's centroid (directions compared up to sign; a centroid equally near several
/// segments, as beyond the vertex of a bend, may follow any of them).
struct FibreAgreement {
  struct Share {
    double volume = 0.0;        ///< the kind's meshed volume
    double within_15deg = 0.0;  ///< share of `volume`, in [0, 1]
    double within_30deg = 0.0;
  };
  std::array<Share, 3> kind;  ///< index: core::PieceKind (trunk, branch, joint)
  Share all;
};

/// Measures `fibre` (one per tet) against `skeleton` (every segment of the tree; only a and b
/// are used). Parallel; the sums run in a fixed order, so the figures do not depend on the
/// thread count.
FibreAgreement fibre_agreement(const core::TetMesh& mesh, const std::vector<Eigen::Vector3d>& fibre,
                               const std::vector<PieceInfo>& pieces, const std::vector<AxisSegment>& skeleton);

}  // namespace arbormesh::volume
