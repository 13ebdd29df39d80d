#pragma once
/// @file port_disk.h
/// The interface template of a port (DESIGN.md): a planar disk triangulation of its ring, used
/// to close the pieces on both sides of the port, and the ring-to-ring strip triangulation that
/// tubes, caps and disks are made of. Both are deterministic functions of their input, so two
/// pieces that build the disk of the same Port get the same points bit for bit.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "arbormesh/core/port.h"

namespace arbormesh::core {

/// A disk triangulation of a port. Vertex i < N is port.ring[i]; vertex N + k is interior[k].
struct PortDisk {
  std::vector<Eigen::Vector3d> interior;
  /// Triangles over ring + interior vertices, counter-clockwise about port.axis (their normal
  /// is +axis).
  std::vector<std::array<int, 3>> triangles;
};

/// Builds the disk: concentric rings of points spaced like the port ring (edge length
/// 2 pi r / N), each ring half a step out of phase with the next, and a centre point.
PortDisk make_port_disk(const Port& port);

/// Triangulates the band between two closed loops of vertex ids. Loop `a` and loop `b` both run
/// counter-clockwise about a common direction T, and `b` lies after `a` along T (or, for a disk,
/// inside `a`). `ta`, `tb` are each vertex's angular parameter in turns (any real values,
/// increasing along each loop, comparable between the loops). The triangles go counter-
/// clockwise seen from outside the band (for a tube: normals point away from its axis; for a
/// disk band: normals along T = the disk's axis).
void stitch_loops(const std::vector<int>& a, const std::vector<double>& ta, const std::vector<int>& b,
                  const std::vector<double>& tb, std::vector<std::array<int, 3>>& out);

}  // namespace arbormesh::core
