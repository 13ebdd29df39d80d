// Writing trees to a file chosen by its extension.
//
// Every file is first written to a temporary file beside its destination and renamed into
// place only when all files of the call were written completely, so a failure (full disk,
// missing directory, a writer throwing) leaves neither a truncated file nor a partial set.

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;
namespace fs = std::filesystem;

namespace {

enum class OutputFormat { swc, treetools, mtg };

// A name unlikely to collide with anything, hidden, in the destination's directory (rename is
// atomic only within one file system).
fs::path temporary_path(const fs::path& target) {
  thread_local std::mt19937_64 rng(static_cast<unsigned long long>(
      std::chrono::steady_clock::now().time_since_epoch().count() ^ std::random_device{}()));
  char suffix[24];
  std::snprintf(suffix, sizeof suffix, "%016llx", static_cast<unsigned long long>(rng()));
  fs::path p = target;
  p.replace_filename("." + target.filename().string() + "." + suffix + ".tmp");
  return p;
}

struct Pending {
  fs::path target;
  fs::path temporary;
};

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

// Writes one file's content to its temporary file. @throws InputError when it cannot.
void write_temporary(const Pending& f, const std::function<void(std::ostream&)>& write) {
  std::ofstream out(f.temporary, std::ios::binary | std::ios::trunc);
  if (!out) {
    const int err = errno;
    throw InputError(
        f.target.string(), 0,
        std::string("cannot create the output file: ") + (err ? std::strerror(err) : "open failed"));
  }
  write(out);
  out.flush();
  out.close();
  if (!out) throw InputError(f.target.string(), 0, "writing the output file failed (disk full?)");
}

}  // namespace

/// Writes `trees` in the format of the extension of `path` (case-insensitive): `.swc` (one file
/// per tree, `name_<K>.swc` with K from 1 when there are several), `.txt`/`.csv` (one treetools
/// tree file holding all trees), `.mtg` (like .swc). All files are written to temporaries first.
/// @returns the paths written, in tree order
/// @throws InputError for an unknown extension, no trees, or a file that cannot be written
std::string per_tree_path(const std::string& path, std::size_t k, std::size_t n) {
  if (n <= 1) return path;
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + "_" + std::to_string(k) + p.extension().string())).string();
}

std::vector<std::string> write_trees(const std::string& path, const std::vector<Tree>& trees) {
  const fs::path target(path);
  const std::string ext = detail::to_lower(target.extension().string());
  OutputFormat format;
  if (ext == ".swc")
    format = OutputFormat::swc;
  else if (ext == ".csv" || ext == ".txt")
    format = OutputFormat::treetools;
  else if (ext == ".mtg")
    format = OutputFormat::mtg;
  else
    throw InputError(path, 0,
                     "unknown output extension '" + target.extension().string() +
                         "' (accepted: .swc, .mtg, .txt or .csv for a treetools tree file)");
  if (trees.empty()) throw InputError(path, 0, "no trees to write");

  std::vector<Pending> files;
  std::vector<std::function<void(std::ostream&)>> writers;
  if (format == OutputFormat::treetools) {
    // One tree file holds every tree, one per line.
    files.push_back({target, temporary_path(target)});
    writers.emplace_back([&trees](std::ostream& out) { write_treetools(out, trees); });
  } else {
    // SWC and MTG hold one tree each: `name_<K>.ext` when there are several.
    for (std::size_t k = 0; k < trees.size(); ++k) {
      const fs::path p = per_tree_path(path, k, trees.size());
      files.push_back({p, temporary_path(p)});
      const Tree& tree = trees[k];
      if (format == OutputFormat::swc)
        writers.emplace_back([&tree](std::ostream& out) { write_swc(out, tree); });
      else
        writers.emplace_back([&tree](std::ostream& out) { write_mtg(out, tree); });
    }
  }
  std::size_t written = 0;
  try {
    for (; written < files.size(); ++written) write_temporary(files[written], writers[written]);
  } catch (...) {
    for (std::size_t k = 0; k <= written && k < files.size(); ++k) remove_quietly(files[k].temporary);
    throw;
  }
  std::vector<std::string> paths;
  for (std::size_t k = 0; k < files.size(); ++k) {
    std::error_code ec;
    fs::rename(files[k].temporary, files[k].target, ec);
    if (ec) {
      for (std::size_t j = k; j < files.size(); ++j) remove_quietly(files[j].temporary);
      throw InputError(files[k].target.string(), 0,
                       "cannot move the written file into place: " + ec.message());
    }
    paths.push_back(files[k].target.string());
  }
  return paths;
}

}  // namespace arbormesh::skeleton
