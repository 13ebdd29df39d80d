#pragma once
// The cylinder list every QSM reader fills (TreeQSM text, QSM CSV, TreeQSM .mat), and its one
// conversion into skeleton trees (qsm_reader.cpp, which documents the scheme).

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton::detail {

/// One QSM cylinder as a reader saw it.
struct QsmCylinder {
  long long id = 0;
  long long parent_id = 0;  ///< as written; meaningful only when has_parent
  bool has_parent = false;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit vector
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
  double length = 0.0;
  double radius = 0.0;
  long long extension = -1;  ///< id of the cylinder continuing this one, or -1
  long line = 0;             ///< line of the file, 0 for binary files (messages then name the cylinder)
  std::vector<std::string> attributes;  ///< the file's other columns, as text
};

/// Axis vectors that were not of unit length (TreeQSM rounds them), for one warning per file.
struct AxisRenormalisations {
  std::size_t count = 0;
  long first_line = 0;           ///< the first one's line, or 0
  long long first_cylinder = 0;  ///< the first one's cylinder id (named when it has no line)
  /// The warning, or "" when every axis was a unit vector.
  std::string warning() const;
};

/// Sets c.axis to `axis` normalised and c.end to c.start + c.length * c.axis. A zero (or
/// non-finite) axis is accepted only on a zero-length cylinder, which then points up.
/// @returns "" when fine, else what is wrong ("is the zero vector")
std::string set_axis_and_end(QsmCylinder& c, const Eigen::Vector3d& axis, AxisRenormalisations& renormalised);

/// Builds one tree per root cylinder from cylinders whose parents are resolved (has_parent,
/// parent_id refer to ids). Node attributes: "cylinder", "cylinder_point", then
/// `file_attributes` (renamed "qsm_<name>" where they clash).
/// @throws InputError (located by each cylinder's line) for duplicate ids, unknown parents,
///         self-parents, parent cycles and an empty list
std::vector<Tree> cylinders_to_trees(const std::vector<QsmCylinder>& cylinders, const std::string& path,
                                     const std::vector<std::string>& file_attributes,
                                     std::vector<std::string> warnings);

}  // namespace arbormesh::skeleton::detail
