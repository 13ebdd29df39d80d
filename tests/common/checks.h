#pragma once
// Checks shared by the C++ test suites: the port contract (rings exact, bit for bit), closed
// oriented surfaces, conforming volume meshes, and the input errors readers must raise.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/core/port.h"
#include "arbormesh/core/surface_mesh.h"

/// Expects `haystack` to contain `needle`, printing the haystack when it does not.
#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

namespace arbormesh::test {

/// The message of the core::InputError `f` throws, or a marker when it throws none (so an
/// EXPECT_CONTAINS on it fails, naming what happened).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "<no InputError thrown>";
}

/// "" when vertex ring_vertices[r][k] of `surface` is ports[r]'s ring point k, bit for bit
/// (the port contract), else what is wrong.
inline std::string rings_exact(const core::SurfaceMesh& surface, const std::vector<core::Port>& ports,
                               const std::vector<std::vector<int>>& ring_vertices) {
  std::vector<std::vector<Eigen::Vector3d>> rings;
  for (const core::Port& p : ports) rings.push_back(p.ring);
  if (ring_vertices.size() != ports.size())
    return std::to_string(ring_vertices.size()) + " rings listed for " + std::to_string(ports.size()) + " ports";
  if (!core::rings_match_exactly(surface, rings, ring_vertices)) return "a listed ring vertex is not its port's ring point";
  return "";
}

}  // namespace arbormesh::test
