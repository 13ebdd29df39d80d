#pragma once
/// @file inp.h
/// The Abaqus / CalculiX input deck of a tree mesh (model data only, no step): a file to
/// `*INCLUDE` in an analysis deck. Checked with CalculiX 2.20 (tests/solver/).
///
/// Contents (docs/user-guide.md, "Solver decks"): `*NODE, NSET=NALL`; `*ELEMENT` C3D4 or C3D10
/// per piece with `ELSET=<piece name>`; `ELSET=EALL`, `ELSET=MAT_<material>`; `NSET=BASE`;
/// `SURFACE=BARK` as element faces (CalculiX's S1 = (1,2,3), S2 = (1,4,2), S3 = (2,4,3),
/// S4 = (3,4,1)); `*MATERIAL` in the local axes 1 = L, 2 = R, 3 = T; each element's frame in
/// `*DISTRIBUTION, NAME=FIBRE_FRAMES` (axis 1 its fibre, axis 2 radial from the piece's axis)
/// with `*ORIENTATION, NAME=FIBRE`; `*SOLID SECTION` per material. Set and material names are
/// reduced to letters, digits and `_` (CalculiX is case-insensitive: names that then clash get
/// a numeric suffix).

#include <ostream>
#include <vector>

#include "arbormesh/volume/piece_info.h"
#include "arbormesh/volume/writers.h"

namespace arbormesh::volume {

/// Writes the deck described above.
void write_inp(std::ostream& out, const VolumeOutput& volume, const std::vector<PieceInfo>& pieces,
               const ExportOptions& options);

/// The material frame (L, R) of an element with the given centroid and fibre in a piece of
/// the given axis (piece_axis): L the fibre, R the unit radial direction from the axis's
/// nearest point towards the centroid, perpendicular to L (any perpendicular on the axis).
void material_frame(const std::vector<AxisSegment>& axis, const Eigen::Vector3d& centroid, const Eigen::Vector3d& fibre,
                    Eigen::Vector3d& l, Eigen::Vector3d& r);

/// The same with the fibre of the field at the centroid (fibre_at over piece_axis(piece)).
void material_frame(const PieceInfo& piece, const Eigen::Vector3d& centroid, Eigen::Vector3d& l, Eigen::Vector3d& r);

}  // namespace arbormesh::volume
