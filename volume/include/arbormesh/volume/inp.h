#pragma once
/// @file inp.h
/// The Abaqus / CalculiX input deck of a tree mesh (model data only, no step): a file to
/// `*INCLUDE` in an analysis deck. Checked with CalculiX 2.20 (tests/solver/).
///
/// Contents:
/// - `*NODE, NSET=NALL`; `*ELEMENT, TYPE=C3D4` (or `C3D10` for second order), one block per
///   piece with `ELSET=<piece name>` (trunk_0, branch_<id>, joint_<id>); `ELSET=EALL`;
///   `ELSET=MAT_<material>` per material;
/// - `*NSET, NSET=BASE`: every node of the base cap (to clamp);
/// - `*SURFACE, NAME=BARK, TYPE=ELEMENT`: the element faces of the outer surface but the base,
///   in the element-face form `<element>, S<k>` with CalculiX's tetrahedron faces S1 = (1,2,3),
///   S2 = (1,4,2), S3 = (2,4,3), S4 = (3,4,1);
/// - `*MATERIAL` per material with `*ELASTIC, TYPE=ENGINEERING CONSTANTS` in the local axes
///   1 = L (fibre), 2 = R (radial), 3 = T (tangential), and `*DENSITY`;
/// - the material frame of every element: `*DISTRIBUTION, NAME=FIBRE_FRAMES` (one line per
///   element, first or second order: local axis 1 = the element's own fibre, VolumeOutput::fibre
///   (fibre_field.h: the sweep's tangent in a tube, the blend of the nearest branch axes in a
///   joint); axis 2 = radial from the nearest point of the piece's axis through the element's
///   centroid, made perpendicular to axis 1) and
///   `*ORIENTATION, NAME=FIBRE, SYSTEM=RECTANGULAR` referring to it;
/// - `*SOLID SECTION, ELSET=MAT_<material>, MATERIAL=<material>, ORIENTATION=FIBRE` per material.
/// Set and material names are reduced to letters, digits and `_` (CalculiX is case-insensitive:
/// names that then clash get a numeric suffix).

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
