// `arbormesh batch`: child processes, the memory budget, completion records and the summary.
//
// Each tree is meshed by this same executable (`arbormesh mesh INPUT --tree K ...`) in a process
// group of its own, writing into OUTDIR/.<name>.partial/; only when it exits 0 and its outputs are
// hashed into a completion record (written last, atomically) is that folder renamed to
// OUTDIR/<name>/. A crash, an out-of-memory kill or Ctrl-C therefore never leaves a folder a rerun
// takes as done: a rerun trusts a folder only when its record names the same input content,
// options and formats and every output still has the recorded size and hash.

#include "batch_jobs.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"

namespace arbormesh::app::batch {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace {

constexpr const char* kRecord = "batch-record.json";
constexpr const char* kLog = "log.txt";
constexpr const char* kReport = "report.json";

volatile sig_atomic_t g_interrupt = 0;
extern "C" void on_interrupt(int sig) { g_interrupt = sig; }

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string format_duration(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

/// What a completion record must match: the same input bytes, tree, options and formats.
json record_key(const Job& job, const RunOptions& o) {
  return {{"input_hash", job.input_hash}, {"tree", job.tree}, {"args", job.args}, {"formats", o.formats}};
}

json result_json(const Result& r) {
  return {{"status", r.status},
          {"seconds", r.seconds},
          {"peak_memory_mib", r.peak_memory_mib},
          {"peak_memory_mesher_mib", r.peak_memory_mesher_mib},
          {"mesh_nodes", r.mesh_nodes},
          {"tetrahedra", r.tetrahedra},
          {"surface_triangles", r.surface_triangles},
          {"min_dihedral_deg", r.min_dihedral_deg},
          {"max_radius_edge", r.max_radius_edge}};
}

template <class T>
T value_or(const json& j, const char* key, T fallback) {
  const auto it = j.find(key);
  return it != j.end() && !it->is_null() ? it->get<T>() : fallback;
}

/// The regular files of `dir` but the record, sorted.
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != kRecord) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// The earlier run's result when OUTDIR/<name>/ is complete for this job, checked file by file.
bool complete_before(const Job& job, const RunOptions& o, Result& out) {
  const fs::path dir = fs::path(o.outdir) / job.name;
  std::ifstream in(dir / kRecord);
  if (!in) return false;
  json rec;
  try {
    in >> rec;
    if (rec.at("key") != record_key(job, o)) return false;
    for (const auto& f : rec.at("files")) {
      const fs::path p = dir / f.at("name").get<std::string>();
      std::error_code ec;
      if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) != f.at("size").get<std::uintmax_t>()) return false;
      if (hash_file(p.string()) != f.at("hash").get<std::string>()) return false;
    }
    const json& r = rec.at("result");
    out.status = "done before";
    out.seconds = value_or(r, "seconds", 0.0);
    out.peak_memory_mib = value_or(r, "peak_memory_mib", 0.0);
    out.peak_memory_mesher_mib = value_or(r, "peak_memory_mesher_mib", 0.0);
    out.mesh_nodes = value_or(r, "mesh_nodes", -1LL);
    out.tetrahedra = value_or(r, "tetrahedra", -1LL);
    out.surface_triangles = value_or(r, "surface_triangles", -1LL);
    out.min_dihedral_deg = value_or(r, "min_dihedral_deg", -1.0);
    out.max_radius_edge = value_or(r, "max_radius_edge", -1.0);
    for (const auto& f : rec.at("files")) out.outputs.push_back(job.name + "/" + f.at("name").get<std::string>());
    return true;
  } catch (const std::exception&) {
    return false;  // a damaged record: redo the tree
  }
}

/// The last `arbormesh: error:` line of a child's log, without the prefix.
std::string error_from_log(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  const std::string prefix = "arbormesh: error: ";
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) last = line.substr(prefix.size());
  return last;
}

/// Figures from the child's --report JSON (one tree).
void read_report(const fs::path& path, Result& r) {
  std::ifstream in(path);
  if (!in) return;
  try {
    json rep;
    in >> rep;
    r.peak_memory_mib = value_or(rep, "peak_memory_mib", r.peak_memory_mib);
    r.peak_memory_mesher_mib = value_or(rep, "peak_memory_mesher_mib", 0.0);
    if (!rep.contains("trees") || rep["trees"].empty()) return;
    const json& t = rep["trees"][0];
    if (t.contains("volume")) {
      r.tetrahedra = value_or(t["volume"], "tetrahedra", -1LL);
      r.mesh_nodes = value_or(t["volume"], "nodes", -1LL);
    }
    if (t.contains("surface")) r.surface_triangles = value_or(t["surface"], "triangles", -1LL);
    if (t.contains("quality")) {
      r.min_dihedral_deg = value_or(t["quality"], "min_dihedral_deg", -1.0);
      r.max_radius_edge = value_or(t["quality"], "max_radius_edge", -1.0);
    }
  } catch (const std::exception&) {
  }
}

bool has_option(const std::vector<std::string>& args, const std::string& name) {
  for (const auto& a : args)
    if (a == name || a.rfind(name + "=", 0) == 0) return true;
  return false;
}

struct Running {
  std::size_t job;
  pid_t pid;
  Clock::time_point start;
  bool timed_out = false;
};

/// Forks `arbormesh mesh ...` for one job, in a process group of its own, its output in the log.
pid_t spawn(const Job& job, const RunOptions& o, const fs::path& staging) {
  std::vector<std::string> argv = {o.executable, "mesh", job.input, "--tree", std::to_string(job.tree)};
  for (const auto& a : output_args(o.formats, staging.string(), job.name)) argv.push_back(a);
  argv.push_back("--report");
  argv.push_back((staging / kReport).string());
  if (!has_option(job.args, "--threads")) {
    argv.push_back("--threads");
    argv.push_back(std::to_string(o.threads_per_job));
  }
  argv.insert(argv.end(), job.args.begin(), job.args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const std::string log = (staging / kLog).string();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw core::Error(std::string("batch: cannot start a process: ") + std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the batch killed outright takes its children along
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    if (null >= 0) ::dup2(null, 0);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGHUP, SIG_DFL);
    ::execv(cargv[0], cargv.data());
    const char msg[] = "arbormesh: error: batch: cannot run the arbormesh executable\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

/// Moves a finished job's staging folder into place (a meshed one with its record, written last).
void finish(const Job& job, const RunOptions& o, const fs::path& staging, Result& r) {
  const fs::path final_dir = fs::path(o.outdir) / job.name;
  if (r.status == "meshed") {
    json files = json::array();
    for (const auto& f : o.formats)
      if (!fs::exists(staging / (job.name + "." + f))) {
        r.status = "failed";
        r.error = "arbormesh mesh exited 0 without writing " + job.name + "." + f;
      }
    if (r.status == "meshed") {
      for (const auto& name : files_in(staging)) {
        if (name == kLog) continue;
        const fs::path p = staging / name;
        files.push_back({{"name", name}, {"size", fs::file_size(p)}, {"hash", hash_file(p.string())}});
        r.outputs.push_back(job.name + "/" + name);
      }
      const json rec = {{"key", record_key(job, o)}, {"input", job.input}, {"files", files}, {"result", result_json(r)}};
      core::write_file_atomically((staging / kRecord).string(), [&](std::ostream& out) { out << rec.dump(2) << "\n"; });
    }
  }
  std::error_code ec;
  fs::remove_all(final_dir, ec);
  fs::rename(staging, final_dir, ec);
  if (ec) throw core::OutputError(final_dir.string(), "cannot move the tree's outputs into place: " + ec.message());
}

std::string signal_message(int sig) {
  std::string m = "killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  if (sig == SIGKILL) m += "; the kernel's out-of-memory killer sends this: see --memory-limit, --jobs";
  return m;
}

/// The progress line: done / failed / running, elapsed, an estimate of the time left.
class Display {
 public:
  Display(const RunOptions& o, std::size_t total) : o_(o), total_(total), start_(Clock::now()) {}
  void line(const std::string& s) {
    if (o_.quiet) return;
    clear();
    std::cerr << s << "\n";
    drawn_ = false;
  }
  void status(std::size_t done, std::size_t failed, std::size_t running, double left_s) {
    if (!o_.terminal) return;
    if (drawn_ && seconds_since(last_) < 0.5) return;
    last_ = Clock::now();
    std::ostringstream s;
    s << "batch: " << done << "/" << total_ << " done, " << failed << " failed, " << running << " running, "
      << format_duration(seconds_since(start_)) << " elapsed";
    if (left_s >= 0) s << ", ~" << format_duration(left_s) << " left";
    std::cerr << "\r\033[K" << s.str() << std::flush;
    drawn_ = true;
  }
  void clear() {
    if (drawn_) std::cerr << "\r\033[K" << std::flush;
    drawn_ = false;
  }

 private:
  const RunOptions& o_;
  std::size_t total_;
  Clock::time_point start_, last_;
  bool drawn_ = false;
};

std::string describe(const Job& job, const Result& r) {
  std::ostringstream s;
  s << job.name << ": " << r.status;
  if (r.status == "failed") {
    s << ": " << r.error;
  } else {
    s << " in " << format_duration(r.seconds);
    if (r.tetrahedra >= 0) s << ", " << r.tetrahedra << " tetrahedra";
    if (r.surface_triangles >= 0 && r.tetrahedra < 0) s << ", " << r.surface_triangles << " triangles";
    s << ", " << static_cast<long>(r.peak_memory_mib + r.peak_memory_mesher_mib) << " MiB peak";
  }
  return s.str();
}

}  // namespace

std::vector<std::string> output_args(const std::vector<std::string>& formats, const std::string& dir,
                                     const std::string& stem) {
  std::vector<std::string> args;
  for (const auto& f : formats) {
    args.push_back(f == "png" ? "--preview" : "-o");
    args.push_back((fs::path(dir) / (stem + "." + f)).string());
  }
  return args;
}

std::string hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, 0, "cannot read the file");
  std::uint64_t h = 14695981039346656037ull;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[static_cast<std::size_t>(i)]);
      h *= 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw core::Error("batch: cannot find the arbormesh executable (/proc/self/exe): " + ec.message());
  return p.string();
}

double available_memory_mib() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib / 1024.0;
  return 4096.0;  // no /proc/meminfo: assume a small machine
}

std::vector<Result> run_jobs(const std::vector<Job>& jobs, const RunOptions& o, bool& interrupted) {
  std::vector<Result> results(jobs.size());
  Display display(o, jobs.size());
  fs::create_directories(o.outdir);
  // One batch at a time in a folder (the lock goes with the process, however it ends); then the
  // partial folders an earlier, killed batch left can go.
  const std::string lock_path = (fs::path(o.outdir) / ".batch.lock").string();
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0)
    throw core::InputError(o.outdir + ": another arbormesh batch is running in this folder");
  for (const auto& e : fs::directory_iterator(o.outdir)) {
    const std::string n = e.path().filename().string();
    if (e.is_directory() && n.size() > 9 && n[0] == '.' && n.compare(n.size() - 8, 8, ".partial") == 0) {
      std::error_code ec;
      fs::remove_all(e.path(), ec);
    }
  }
  std::size_t done = 0, failed = 0;
  // Largest estimate first (longest-processing-time order), ties in the order given.
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    Result& r = results[i];
    if (jobs[i].tree < 0) {
      r.status = "failed";
      r.error = jobs[i].read_error;
      r.exit_code = 1;
      ++failed;
      display.line(describe(jobs[i], r));
    } else if (!o.force && complete_before(jobs[i], o, r)) {
      ++done;
      display.line(describe(jobs[i], r));
    } else {
      r.status = "not run";
      pending.push_back(i);
    }
  }
  std::stable_sort(pending.begin(), pending.end(),
                   [&](std::size_t a, std::size_t b) { return jobs[a].memory_mib > jobs[b].memory_mib; });

  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {}, old_hup {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  sigaction(SIGHUP, &sa, &old_hup);
  g_interrupt = 0;

  std::vector<Running> running;
  const auto run_start = Clock::now();
  std::size_t next = 0;
  double memory_in_use = 0;
  // Observed peak / estimate, at least 1: later estimates learn from the trees done.
  double estimate_factor = 1.0;
  double seconds_per_weight = -1, weight_done = 0, seconds_done = 0;
  auto weight = [&](std::size_t j) { return 1.0 + static_cast<double>(jobs[j].joints); };
  auto estimate = [&](std::size_t j) { return jobs[j].memory_mib * estimate_factor; };
  auto staging_of = [&](std::size_t j) { return fs::path(o.outdir) / ("." + jobs[j].name + ".partial"); };

  while ((next < pending.size() || !running.empty()) && !g_interrupt) {
    // Start what the budget allows, in order: the largest waiting tree goes first, alone if it
    // alone exceeds the budget.
    while (next < pending.size() && static_cast<int>(running.size()) < o.jobs) {
      const std::size_t j = pending[next];
      const double need = estimate(j);
      if (!running.empty() && memory_in_use + need > o.memory_limit_mib) break;
      const fs::path staging = staging_of(j);
      std::error_code ec;
      fs::remove_all(staging, ec);
      fs::remove_all(fs::path(o.outdir) / jobs[j].name, ec);  // stale: other input, options or damaged
      fs::create_directories(staging);
      running.push_back({j, spawn(jobs[j], o, staging), Clock::now()});
      results[j].started_s = seconds_since(run_start);
      memory_in_use += need;
      ++next;
    }
    // Reap.
    int status = 0;
    rusage ru{};
    const pid_t pid = ::wait4(-1, &status, WNOHANG, &ru);
    if (pid > 0) {
      const auto it = std::find_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; });
      if (it == running.end()) continue;
      const Running run = *it;
      running.erase(it);
      ::kill(-run.pid, SIGKILL);  // mesher workers left behind by a killed child
      const std::size_t j = run.job;
      memory_in_use -= estimate(j);
      Result& r = results[j];
      r.seconds = seconds_since(run.start);
      r.peak_memory_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;
      const fs::path staging = staging_of(j);
      if (WIFEXITED(status)) {
        r.exit_code = WEXITSTATUS(status);
        if (r.exit_code == 0) {
          r.status = "meshed";
          read_report(staging / kReport, r);
        } else {
          r.status = "failed";
          r.error = error_from_log(staging / kLog);
          if (r.error.empty()) r.error = "arbormesh mesh exited with status " + std::to_string(r.exit_code);
        }
      } else {
        const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        r.exit_code = 128 + sig;
        r.status = "failed";
        r.error = run.timed_out ? "timed out after " + format_duration(o.timeout_s) + " (--timeout)"
                                : signal_message(sig);
      }
      try {
        finish(jobs[j], o, staging, r);
      } catch (const core::Error& e) {
        r.status = "failed";
        r.error = e.what();
      }
      if (r.status == "failed") {
        ++failed;
      } else {
        ++done;
        const double peak = r.peak_memory_mib + r.peak_memory_mesher_mib;
        if (jobs[j].memory_mib > 0) estimate_factor = std::max(estimate_factor, peak / jobs[j].memory_mib);
        weight_done += weight(j);
        seconds_done += r.seconds;
        seconds_per_weight = seconds_done / weight_done;
      }
      display.line(describe(jobs[j], r));
      continue;
    }
    // Timeouts, then the progress line, then a short sleep (a signal cuts it short).
    for (auto& run : running)
      if (o.timeout_s > 0 && !run.timed_out && seconds_since(run.start) > o.timeout_s) {
        run.timed_out = true;
        ::kill(-run.pid, SIGKILL);
      }
    double left = -1;
    if (seconds_per_weight >= 0) {
      double w = 0;
      for (std::size_t k = next; k < pending.size(); ++k) w += weight(pending[k]);
      for (const auto& run : running)
        w += std::max(0.0, weight(run.job) - seconds_since(run.start) / std::max(seconds_per_weight, 1e-9));
      left = w * seconds_per_weight / std::max(1, o.jobs);
    }
    display.status(done, failed, running.size(), left);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }

  interrupted = g_interrupt != 0;
  if (interrupted) {
    // Children first get SIGTERM, then SIGKILL; their partial folders go.
    for (const auto& run : running) ::kill(-run.pid, SIGTERM);
    const auto t0 = Clock::now();
    while (!running.empty()) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid > 0) {
        running.erase(std::remove_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; }),
                      running.end());
        ::kill(-pid, SIGKILL);
        continue;
      }
      if (pid < 0 && errno == ECHILD) break;
      if (seconds_since(t0) > 2.0)
        for (const auto& run : running) ::kill(-run.pid, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (std::size_t k = 0; k < pending.size(); ++k) {
      std::error_code ec;
      fs::remove_all(staging_of(pending[k]), ec);
    }
  }
  display.clear();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGHUP, &old_hup, nullptr);
  ::close(lock_fd);
  return results;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number(double v, int digits) {
  if (v < 0) return "";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string count(long long v) { return v < 0 ? "" : std::to_string(v); }

}  // namespace

void write_summary(const std::vector<Job>& jobs, const std::vector<Result>& results, const RunOptions& o,
                   double seconds) {
  const std::vector<std::string> header = {"name",  "input",  "tree",  "status", "seconds", "peak_memory_mib",
                                           "peak_memory_mesher_mib", "nodes", "joints", "tetrahedra",
                                           "surface_triangles", "min_dihedral_deg", "max_radius_edge", "error"};
  std::vector<std::vector<std::string>> rows;
  json tj = json::array();
  std::size_t meshed = 0, before = 0, failed = 0, not_run = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    const Result& r = results[i];
    meshed += r.status == "meshed";
    before += r.status == "done before";
    failed += r.status == "failed";
    not_run += r.status == "not run";
    rows.push_back({j.name, j.input, j.tree < 0 ? "" : std::to_string(j.tree), r.status, number(r.seconds, 2),
                    number(r.peak_memory_mib, 1), number(r.peak_memory_mesher_mib, 1),
                    j.tree < 0 ? "" : std::to_string(j.nodes), j.tree < 0 ? "" : std::to_string(j.joints),
                    count(r.tetrahedra), count(r.surface_triangles), number(r.min_dihedral_deg, 2),
                    number(r.max_radius_edge, 2), r.error});
    json t = result_json(r);
    t["name"] = j.name;
    t["input"] = j.input;
    t["tree"] = j.tree < 0 ? json(nullptr) : json(j.tree);
    t["nodes"] = j.nodes;
    t["joints"] = j.joints;
    t["error"] = r.error;
    t["exit_code"] = r.exit_code;
    t["started_s"] = r.started_s < 0 ? json(nullptr) : json(r.started_s);
    t["memory_estimate_mib"] = j.memory_mib;
    t["outputs"] = r.outputs;
    for (const char* k : {"mesh_nodes", "tetrahedra", "surface_triangles", "min_dihedral_deg", "max_radius_edge"})
      if (t[k].is_number() && t[k].get<double>() < 0) t[k] = nullptr;
    tj.push_back(t);
  }
  const fs::path dir(o.outdir);
  core::write_file_atomically((dir / "summary.csv").string(), [&](std::ostream& out) {
    for (std::size_t c = 0; c < header.size(); ++c) out << (c ? "," : "") << header[c];
    out << "\n";
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << csv_field(row[c]);
      out << "\n";
    }
  });
  const json summary = {{"trees", tj},
                        {"meshed", meshed},
                        {"done_before", before},
                        {"failed", failed},
                        {"not_run", not_run},
                        {"seconds", seconds},
                        {"formats", o.formats}};
  core::write_file_atomically((dir / "summary.json").string(),
                              [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  if (o.quiet) {
    for (std::size_t i = 0; i < jobs.size(); ++i)
      if (results[i].status == "failed") std::cerr << "arbormesh: error: " << jobs[i].name << ": " << results[i].error << "\n";
    return;
  }
  // The table: name, status, seconds, memory, elements, quality.
  std::size_t w = 4;
  for (const auto& j : jobs) w = std::max(w, j.name.size());
  std::ostringstream t;
  t << std::left << std::setw(static_cast<int>(w)) << "tree" << "  " << std::setw(11) << "status" << std::right
    << std::setw(9) << "seconds" << std::setw(10) << "peak MiB" << std::setw(12) << "tetrahedra" << std::setw(10)
    << "min dih" << "\n";
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Result& r = results[i];
    t << std::left << std::setw(static_cast<int>(w)) << jobs[i].name << "  " << std::setw(11) << r.status
      << std::right << std::setw(9) << number(r.seconds, 1) << std::setw(10)
      << (r.peak_memory_mib > 0 ? number(r.peak_memory_mib + r.peak_memory_mesher_mib, 0) : "") << std::setw(12)
      << count(r.tetrahedra) << std::setw(10) << number(r.min_dihedral_deg, 1) << "\n";
  }
  t << jobs.size() << " trees: " << meshed << " meshed, " << before << " done before, " << failed << " failed";
  if (not_run) t << ", " << not_run << " not run";
  t << " in " << format_duration(seconds) << "; summary in " << (dir / "summary.csv").string() << "\n";
  std::cout << t.str() << std::flush;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    if (results[i].status == "failed")
      std::cerr << "arbormesh: error: " << jobs[i].name << " (" << jobs[i].input << "): " << results[i].error << "\n";
}

}  // namespace arbormesh::app::batch
