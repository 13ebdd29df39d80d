#pragma once
/// @file size_field.h
/// Private to joints/: the target edge length over a joint (paper §6.2, graded).
///
/// Each port ring fixes the edge length next to it (its own chord length, N = ring size), and
/// the field grows away from each ring by at most `gradation` per unit distance:
///   h(x) = min( h_max,  min_i (h_i + gradation * dist(x, ring_i)),  curvature bound ),
/// then made `gradation`-Lipschitz along the surface (Dijkstra over the reference mesh). So a
/// trunk joint carrying a twig is fine only around the twig. The curvature bound keeps the
/// angular resolution of the coarsest ring where the skin bends more tightly than the rings:
/// h <= curvature_ratio * max_i(h_i / r_i) / kappa_max (kappa from the exact skin's quadrics),
/// and never below half the finest ring's edge.

#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "mixed_complex.h"
#include "opening.h"

namespace arbormesh::joints::detail {

struct SizeFieldOptions {
  double gradation = 0.25;       ///< max growth of h per unit distance (dimensionless)
  double max_edge_ratio = 1.0;   ///< h_max = max_edge_ratio * (longest ring edge of the joint)
  double curvature_ratio = 1.0;  ///< 0 disables the curvature bound
};

/// Target edge length at every vertex of `reference` (same length unit as its positions).
/// `skin` and `face_cell` (one cell per reference face) give the exact curvature.
std::vector<double> compute_size_field(const core::SurfaceMesh& reference, const MixedComplex& skin,
                                       const std::vector<int>& face_cell, const std::vector<PortFrame>& ports,
                                       const SizeFieldOptions& options);

}  // namespace arbormesh::joints::detail
