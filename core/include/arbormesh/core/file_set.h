#pragma once
/// @file file_set.h
/// Outputs written all or nothing. Every file of a set is first written to a hidden temporary
/// beside its target (same folder, so the final rename is atomic); only when all of them have
/// been written are they renamed into place. A set destroyed before commit() removes its
/// temporaries, so a failed or interrupted run never leaves a file that looks whole.

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace arbormesh::core {

class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();

  /// Writes `target` through `write`, which receives the path to write to: a hidden temporary
  /// in the target's folder that keeps the target's extension (writers that choose their
  /// format by extension see the right one).
  /// @throws core::OutputError naming `target` when the folder is not writable; whatever
  ///         `write` throws (the temporary is removed)
  void add(const std::string& target, const std::function<void(const std::string& path)>& write);

  /// Writes `target` from a stream (text or binary).
  void add_stream(const std::string& target, const std::function<void(std::ostream&)>& write);

  /// Renames every temporary onto its target, in the order they were added.
  /// @throws core::OutputError when a rename fails (the remaining temporaries are removed)
  void commit();

  std::size_t size() const { return staged_.size(); }

 private:
  struct Staged {
    std::string target, temporary;
  };
  std::vector<Staged> staged_;
  void discard() noexcept;
};

/// Writes one file all or nothing (an AtomicFileSet of one).
void write_file_atomically(const std::string& target, const std::function<void(std::ostream&)>& write);

}  // namespace arbormesh::core
