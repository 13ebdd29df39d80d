#pragma once
// `arbormesh batch`: the jobs (one per tree), running them as child processes within a memory
// budget, the completion records that make a rerun skip finished trees, and the summary.

#include <cstdint>
#include <string>
#include <vector>

namespace arbormesh::app::batch {

/// One tree to mesh: `arbormesh mesh INPUT --tree K` in a process of its own.
struct Job {
  std::string name;                 ///< folder name under OUTDIR: <input stem>_<K>
  std::string input;                ///< input file as given (a folder's or manifest's entry resolved)
  int tree = -1;                    ///< tree index in the file; -1: the file could not be read
  std::vector<std::string> args;    ///< mesh options for this tree (global ones, then the manifest line's)
  std::string input_hash;           ///< content hash of the input file (hex)
  std::size_t nodes = 0, joints = 0;
  double memory_mib = 0;            ///< estimated peak of the child and its mesher workers
  std::string read_error;           ///< why the file could not be read (tree == -1)
};

/// What came of one job; the summary's row.
struct Result {
  std::string status;  ///< "meshed", "done before" (skipped: complete from an earlier run), "failed", "not run"
  std::string error;   ///< the child's error message (piece and skeleton nodes for meshing failures)
  int exit_code = 0;   ///< the child's exit status, or 128 + signal
  double seconds = 0;
  double started_s = -1;              ///< when it started, seconds after the run began (-1: not run now)
  double peak_memory_mib = 0;         ///< the child's own peak resident memory
  double peak_memory_mesher_mib = 0;  ///< its mesher workers' (TetGen/Gmsh processes) peak
  long long tetrahedra = -1, surface_triangles = -1, mesh_nodes = -1;
  double min_dihedral_deg = -1, max_radius_edge = -1;
  std::vector<std::string> outputs;  ///< files written, relative to OUTDIR
};

struct RunOptions {
  std::string outdir;
  std::vector<std::string> formats;  ///< output extensions without the dot: msh, vtu, inp, ply, ..., png (preview)
  int jobs = 1;
  double memory_limit_mib = 0;
  int threads_per_job = 1;   ///< --threads given to each child unless its options name one
  double timeout_s = 0;      ///< 0: none
  bool force = false;        ///< redo trees that are complete
  bool terminal = false;     ///< draw a progress line (stderr is a terminal, not -q)
  bool quiet = false;
  std::string executable;    ///< this arbormesh, run as the child
};

/// The output options of `arbormesh mesh` for `formats`, files `dir/stem.FORMAT`: `-o FILE` for
/// meshes, `--preview FILE` for png.
std::vector<std::string> output_args(const std::vector<std::string>& formats, const std::string& dir,
                                     const std::string& stem);

/// FNV-1a 64 of a file's bytes, as 16 hex digits.
/// @throws core::InputError when the file cannot be read
std::string hash_file(const std::string& path);

/// The path of the running executable (/proc/self/exe).
std::string self_executable();

/// Total memory the machine makes available now (MemAvailable), MiB.
double available_memory_mib();

/// Runs the jobs (largest estimate first; those complete from an earlier run with the same input,
/// options and formats are skipped after checking their outputs' hashes), returns one result per
/// job in the order given. Ctrl-C / SIGTERM / SIGHUP kill the running children (their whole
/// process groups) and leave their trees not run; `interrupted` is set then.
std::vector<Result> run_jobs(const std::vector<Job>& jobs, const RunOptions& options, bool& interrupted);

/// Writes OUTDIR/summary.csv and summary.json (atomically) and prints the table on stdout and
/// the failures on stderr.
void write_summary(const std::vector<Job>& jobs, const std::vector<Result>& results, const RunOptions& options,
                   double seconds);

}  // namespace arbormesh::app::batch
