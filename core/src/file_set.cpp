#include "arbormesh/core/file_set.h"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "arbormesh/core/error.h"

namespace arbormesh::core {
namespace fs = std::filesystem;

namespace {

/// `dir/name.ext` -> `dir/.name.partial-<pid>.ext`.
std::string temporary_for(const std::string& target) {
  const fs::path t(target);
  const std::string name = "." + t.stem().string() + ".partial-" + std::to_string(::getpid()) + t.extension().string();
  return (t.parent_path() / name).string();
}

}  // namespace

AtomicFileSet::~AtomicFileSet() { discard(); }

void AtomicFileSet::discard() noexcept {
  for (const Staged& s : staged_) {
    std::error_code ec;
    fs::remove(s.temporary, ec);
  }
  staged_.clear();
}

void AtomicFileSet::add(const std::string& target, const std::function<void(const std::string&)>& write) {
  const fs::path folder = fs::path(target).parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw OutputError(target, "cannot write the file: no folder " + folder.string());
  Staged s{target, temporary_for(target)};
  try {
    write(s.temporary);
  } catch (const OutputError& e) {
    fs::remove(s.temporary, ec);
    // The writer named the temporary: the user asked for the target.
    std::string what = e.what();
    if (what.rfind(e.file + ": ", 0) == 0) what = what.substr(e.file.size() + 2);
    throw OutputError(target, what);
  } catch (...) {
    fs::remove(s.temporary, ec);
    throw;
  }
  if (!fs::exists(s.temporary, ec)) throw OutputError(target, "cannot write the file (the writer made none)");
  staged_.push_back(std::move(s));
}

void AtomicFileSet::add_stream(const std::string& target, const std::function<void(std::ostream&)>& write) {
  add(target, [&](const std::string& path) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw OutputError(target, std::string("cannot write the file: ") + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw OutputError(target, "the write failed (disk full?)");
  });
}

void AtomicFileSet::commit() {
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    std::error_code ec;
    fs::rename(staged_[i].temporary, staged_[i].target, ec);
    if (ec) {
      const std::string target = staged_[i].target;
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i));
      discard();
      throw OutputError(target, "cannot write the file: " + ec.message());
    }
  }
  staged_.clear();
}

void write_file_atomically(const std::string& target, const std::function<void(std::ostream&)>& write) {
  AtomicFileSet set;
  set.add_stream(target, write);
  set.commit();
}

}  // namespace arbormesh::core
