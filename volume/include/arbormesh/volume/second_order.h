#pragma once
/// @file second_order.h
/// Second-order (10-node) tetrahedra from a stitched linear mesh: one node per mesh edge, so
/// neighbouring elements, and neighbouring pieces, share their mid-edge nodes and the mesh stays
/// conforming.
///
/// Boundary mid-edge nodes go on the piece's tube when both end points lie on it (to 1e-6
/// relative), else on the true-surface point the piece gives (`given`: a joint's exact skin, a
/// tip's spheroid), else at the midpoint of a cubic Hermite curve from the end points' tangent
/// planes; the flat base cap, creases not on a tube (faces more than 30 degrees apart) and
/// interior edges stay straight. An element that would fold (Jacobian ratio below 0.05) has its
/// interior nodes moved first, then its boundary node moved back towards the straight midpoint.
/// See docs/architecture.md, "Volume".

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/piece_info.h"

namespace arbormesh::volume {

/// The nodes a linear TetMesh needs to become quadratic.
struct QuadraticNodes {
  /// Mid-edge nodes; node k has the global index mesh.positions.size() + k.
  std::vector<Eigen::Vector3d> positions;
  /// Per tetrahedron, the global indices of the nodes on its edges (0,1) (1,2) (2,0) (0,3) (1,3)
  /// (2,3): the order of VTK's quadratic tetra, CalculiX's C3D10 and Abaqus (Gmsh swaps the last
  /// two; the writer does that).
  std::vector<std::array<int, 6>> tet_edges;
  /// Per boundary face, the nodes on its edges (0,1) (1,2) (2,0).
  std::vector<std::array<int, 3>> face_edges;
  bool empty() const { return tet_edges.empty(); }
};

struct SecondOrderReport {
  std::size_t edges = 0;           ///< mid-edge nodes made
  std::size_t on_tube = 0;         ///< boundary nodes placed on a tube
  std::size_t given = 0;           ///< boundary nodes placed at the surface builder's point
  std::size_t interpolated = 0;    ///< boundary nodes placed on the Hermite interpolation
  std::size_t straight_boundary = 0;  ///< boundary nodes left straight (flat base, creases)
  std::size_t interior_curved = 0;  ///< interior nodes moved to follow the curved boundary
  std::size_t relaxed = 0;         ///< boundary nodes moved back to keep elements valid
  double max_relaxed_offset = 0;   ///< largest distance of a relaxed node from its placed point / edge length
  double min_jacobian_ratio = 0;   ///< min over elements of min det J / (6 x linear volume)
};

/// Adds the mid-edge nodes to `mesh` (see the file comment).
/// @param[in] mesh    positively oriented linear mesh; boundary tagged bark/base (SurfaceTag)
/// @param[in] pieces  one per tet tag; centre_line used for tube pieces
/// @param[out] report counts and the element quality figure, when not null
/// @param[in] given   empty, or per boundary face of `mesh` the points of the true surface on
///                    its edges (0,1) (1,2) (2,0), NaN where none is given (boundary_edge_nodes)
/// @throws core::MeshingError when an element stays invalid even with straight edges (a bug)
QuadraticNodes make_second_order(const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces,
                                 SecondOrderReport* report = nullptr,
                                 const std::vector<std::array<Eigen::Vector3d, 3>>& given = {});

/// min over the 10 nodes and 4 Gauss points of det J, divided by 6 x the volume of the
/// straight-sided element (1 for a straight-sided tetrahedron, <= 0 when inverted).
/// @param[in] x  the 10 node positions, in the QuadraticNodes::tet_edges order
double quadratic_jacobian_ratio(const std::array<Eigen::Vector3d, 10>& x);

}  // namespace arbormesh::volume
