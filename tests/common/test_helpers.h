#pragma once
// Shared helpers for arbormesh tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace arbormesh::test {

/// Folder of the real public input files (../shared/data beside the project), or "" when absent.
inline std::string shared_data_dir() {
  const std::filesystem::path p(ARBORMESH_SHARED_DATA_DIR);
  return std::filesystem::is_directory(p) ? p.string() : std::string();
}

/// Full path of a file under ../shared/data, e.g. data_file("mtg/walnut.mtg"); "" when absent.
inline std::string data_file(const std::string& relative) {
  const std::string dir = shared_data_dir();
  if (dir.empty()) return {};
  const auto p = std::filesystem::path(dir) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

/// The text of a regression input in tests/data/ (e.g. "y_tree.swc"; provenance in its README).
inline std::string test_data_text(const std::string& name) {
  const auto p = std::filesystem::path(ARBORMESH_SOURCE_DIR) / "tests" / "data" / name;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("test data file missing: " + p.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Directory for a test's scratch files (created, unique per test name).
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto p = std::filesystem::path(ARBORMESH_TEST_SCRATCH_DIR) / name;
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace arbormesh::test

/// Skips the current test, saying why, when a ../shared/data file is missing; else defines `var`.
#define AM_REQUIRE_DATA(var, relative)                                                        \
  const std::string var = ::arbormesh::test::data_file(relative);                             \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << (relative)                            \
                                << " not found (checkout outside the project's machines)"
