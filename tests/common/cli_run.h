#pragma once
/// @file cli_run.h
/// Runs the arbormesh executable of the build (ARBORMESH_BINARY) for the command-line tests.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace arbormesh::test {

struct RunResult {
  int status = -1;  ///< exit status; -1 when it did not exit normally
  std::string out;  ///< stdout, and stderr with `merge`
};

/// `arbormesh ARGS` through the shell (ARGS may redirect); stderr into `out` with `merge`,
/// else thrown away.
inline RunResult run_arbormesh(const std::string& args, bool merge = true) {
  const std::string cmd = std::string(ARBORMESH_BINARY) + " " + args + (merge ? " 2>&1" : " 2>/dev/null");
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace arbormesh::test
