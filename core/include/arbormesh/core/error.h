#pragma once
/// @file error.h
/// The one error hierarchy of arbormesh. Library code throws these; `app/` maps them to exit
/// statuses (InputError and OutputError -> 1, MeshingError/ExternalToolError -> 2, anything
/// else -> 2).

#include <stdexcept>
#include <string>
#include <vector>

namespace arbormesh::core {

/// Base of every error arbormesh throws.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bad input: a file that cannot be read, a syntax error, a value out of range. The message
/// reads `FILE:LINE: what is wrong` when a line is known, `FILE: what is wrong` otherwise.
struct InputError : Error {
  /// @param[in] file  path as the user gave it (may be empty)
  /// @param[in] line  1-based line number, or 0 when no line applies
  /// @param[in] what  what is wrong, without a trailing period
  InputError(const std::string& file, long line, const std::string& what);
  explicit InputError(const std::string& what) : Error(what) {}
  std::string file;
  long line = 0;
};

/// An output that cannot be written (no such folder, no permission, disk full). The message
/// reads `FILE: what went wrong`. Nothing of a failed set of outputs is left behind
/// (core::AtomicFileSet).
struct OutputError : Error {
  OutputError(const std::string& file, const std::string& what);
  std::string file;
};

/// A meshing stage failed on a piece; the message names the piece and its skeleton node ids.
struct MeshingError : Error {
  using Error::Error;
};

/// A third-party tool (TetGen, Gmsh, CGAL) failed; translated at the adapter.
struct ExternalToolError : Error {
  using Error::Error;
};

/// A broken invariant inside arbormesh: a bug, never the user's fault.
struct LogicError : Error {
  using Error::Error;
};

/// Skeleton node ids for a MeshingError message: " 3 4 5", the first `max_shown` of them, then
/// " ..." when there are more.
std::string node_list(const std::vector<int>& nodes, std::size_t max_shown);

[[noreturn]] void throw_logic_error(const char* file, int line, const std::string& what);

}  // namespace arbormesh::core

/// Checks an invariant and throws LogicError with the source location when it fails.
#define AM_ASSERT(cond, msg)                                                  \
  do {                                                                        \
    if (!(cond)) ::arbormesh::core::throw_logic_error(__FILE__, __LINE__, msg); \
  } while (0)
