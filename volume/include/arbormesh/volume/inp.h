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
///   element: local axis 1 = the branch's centre-line direction nearest to the element, axis 2 =
///   radial from the centre line through the element's centroid) and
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

/// The material frame (L, R) of an element with the given centroid in a piece: L along the
/// nearest segment of the piece's centre line (or the piece's fibre when it has none), R the
/// unit radial direction from the line towards the centroid (any perpendicular on the line).
void material_frame(const PieceInfo& piece, const Eigen::Vector3d& centroid, Eigen::Vector3d& l, Eigen::Vector3d& r);

}  // namespace arbormesh::volume
