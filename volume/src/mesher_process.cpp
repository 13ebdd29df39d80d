// Mesher runs in processes of their own: the message format, the forked child, and the pool of
// mesher workers (see mesher_process.h for why).

#include "mesher_process.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "arbormesh/core/log.h"
#include "tetgen_backend.h"

namespace arbormesh::volume::detail {
namespace {

// ---- Messages: a u64 byte count, then the bytes, over a stream socket. -----------------------

bool send_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);  // a dead peer is an error, not SIGPIPE
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool recv_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool send_message(int fd, const std::string& message) {
  const std::uint64_t n = message.size();
  return send_all(fd, &n, sizeof n) && send_all(fd, message.data(), message.size());
}

bool recv_message(int fd, std::string& message) {
  std::uint64_t n = 0;
  if (!recv_all(fd, &n, sizeof n) || n > (std::uint64_t(1) << 40)) return false;
  message.resize(n);
  return recv_all(fd, message.data(), message.size());
}

/// Appends plain values and vectors of them to a message.
struct Writer {
  std::string out;
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>  // T: plain data (numbers, arrays of them, Eigen's fixed vectors)
  void vector(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void text(const std::string& s) { vector(std::vector<char>(s.begin(), s.end())); }
};

/// Reads what a Writer wrote; every read is bounds-checked.
struct Reader {
  const std::string& in;
  std::size_t at = 0;
  template <class T>
  bool value(T& v) {
    if (at + sizeof v > in.size()) return false;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return true;
  }
  template <class T>
  bool vector(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!value(n) || n > (in.size() - at) / sizeof(T)) return false;
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), in.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return true;
  }
  bool text(std::string& s) {
    std::vector<char> c;
    if (!vector(c)) return false;
    s.assign(c.begin(), c.end());
    return true;
  }
};

// A result is [u64 1][positions][tets][boundary][boundary tags] or [u64 0][u8 kind][why].
std::string failure_message(FailureKind kind, const std::string& why) {
  Writer w;
  w.value(std::uint64_t(0));
  w.value(static_cast<std::uint8_t>(kind));
  w.text(why);
  return std::move(w.out);
}

std::string result_message(const RunResult& r) {
  if (!r) return failure_message(r.kind, r.why);
  Writer w;
  w.value(std::uint64_t(1));
  w.vector(r.mesh->positions);
  w.vector(r.mesh->tets);
  w.vector(r.mesh->boundary);
  w.vector(r.mesh->boundary_tags);
  return std::move(w.out);
}

RunResult read_result(const std::string& message, const std::string& name) {
  Reader r{message};
  std::uint64_t ok = 0;
  if (!r.value(ok)) return RunResult::failed(FailureKind::crashed, name + "'s process ended without a result");
  if (ok == 0) {
    std::uint8_t kind = 0;
    std::string why;
    if (!r.value(kind) || kind < 1 || kind > 4 || !r.text(why))
      return RunResult::failed(FailureKind::crashed, name + " failed without saying why");
    return RunResult::failed(static_cast<FailureKind>(kind), why);
  }
  core::TetMesh m;
  if (!r.vector(m.positions) || !r.vector(m.tets) || !r.vector(m.boundary) || !r.vector(m.boundary_tags))
    return RunResult::failed(FailureKind::crashed, name + "'s result was cut short");
  return RunResult::of(std::move(m));
}

// A job is [u32 mesher][switches][u8 unsorted][u8 mend slivers][i32 algorithm][f64 size factor]
// [positions][triangles][tags].
std::string job_message(const MeshJob& job, const core::SurfaceMesh& s) {
  Writer w;
  w.value(static_cast<std::uint32_t>(job.mesher));
  w.text(job.tetgen_switches);
  w.value(static_cast<std::uint8_t>(job.tetgen_unsorted));
  w.value(static_cast<std::uint8_t>(job.mend_slivers));
  w.value(static_cast<std::int32_t>(job.gmsh_algorithm));
  w.value(job.size_factor);
  w.vector(s.positions);
  w.vector(s.triangles);
  w.vector(s.face_tags);
  return std::move(w.out);
}

bool read_job(const std::string& message, MeshJob& job, core::SurfaceMesh& s) {
  Reader r{message};
  std::uint32_t mesher = 0;
  std::int32_t algorithm = 0;
  std::uint8_t unsorted = 0, mend = 0;
  if (!r.value(mesher) || !r.text(job.tetgen_switches) || !r.value(unsorted) || !r.value(mend) ||
      !r.value(algorithm) || !r.value(job.size_factor) || !r.vector(s.positions) || !r.vector(s.triangles) ||
      !r.vector(s.face_tags))
    return false;
  job.mesher = mesher == static_cast<std::uint32_t>(Mesher::gmsh) ? Mesher::gmsh : Mesher::tetgen;
  job.gmsh_algorithm = algorithm;
  job.tetgen_unsorted = unsorted != 0;
  job.mend_slivers = mend != 0;
  return true;
}

constexpr const char* kCrashed = " crashed (signal ";

const char* mesher_name(const MeshJob& job) { return job.mesher == Mesher::tetgen ? "TetGen" : "Gmsh"; }

/// Runs `job` in a child forked from this process; returns the child's result message, or a
/// failure message naming the mesher when the child dies before it has sent one.
std::string run_in_child(const MeshJob& job, const core::SurfaceMesh& s) {
  const std::string name = mesher_name(job);
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0)
    return failure_message(FailureKind::reported, "cannot create a socket for " + name + ": " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return failure_message(FailureKind::reported, "cannot start a process for " + name + ": " + std::strerror(errno));
  }
  if (pid == 0) {  // child: mesh, send, leave without running any exit handler
    ::close(fds[0]);
    RunResult r;
    try {
      r = run_job_here(job, s);
    } catch (const std::exception& e) {
      r = RunResult::failed(FailureKind::reported, e.what());
    }
    const bool sent = send_message(fds[1], result_message(r));
    ::_exit(sent ? 0 : 3);
  }
  ::close(fds[1]);
  std::string message;
  const bool received = recv_message(fds[0], message);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    return failure_message(FailureKind::crashed, name + kCrashed + std::to_string(WTERMSIG(status)) + ")");
  if (!received || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return failure_message(FailureKind::crashed, name + "'s process ended without a result");
  return message;
}

// ---- The workers. --------------------------------------------------------------------------

/// The peak resident memory, KiB, of this process (RUSAGE_SELF) or of its finished children
/// (RUSAGE_CHILDREN).
std::uint64_t max_rss_kib(int who) {
  struct rusage ru {};
  ::getrusage(who, &ru);
  return static_cast<std::uint64_t>(ru.ru_maxrss);
}

/// Whether a result message says the mesher failed.
bool is_failure(const std::string& result) {
  std::uint64_t ok = 0;
  return !Reader{result}.value(ok) || ok == 0;
}

/// A TetGen runner's life: jobs in, results out, each run in this process, until the socket
/// closes or a run fails: TetGen's error paths free its memory twice, and a process that has
/// been through one is not trusted with the next job. Each reply is [u64 peak KiB of this
/// process] then the result.
[[noreturn]] void runner_loop(int fd) {
  std::string request;
  while (recv_message(fd, request)) {
    MeshJob job;
    core::SurfaceMesh s;
    RunResult r = RunResult::failed(FailureKind::reported, "a garbled mesher job");
    if (read_job(request, job, s)) {
      try {
        r = run_job_here(job, s);
      } catch (const std::exception& e) {
        r = RunResult::failed(FailureKind::reported, e.what());
      }
    }
    Writer reply;
    reply.value(max_rss_kib(RUSAGE_SELF));
    reply.out += result_message(r);
    if (!send_message(fd, reply.out) || !r) break;
  }
  ::_exit(0);
}

/// A worker's TetGen runner: a child that runs job after job (forking a child per run cost
/// about a third of the tetrahedralization's CPU time in the kernel: copying page tables,
/// faulting in the child, tearing it down). Started on first use, and again after a runner
/// has ended (a failed or crashed run).
class Runner {
 public:
  /// `worker_fd`: the worker's own socket, which the runner must not hold open (the main
  /// process tells a dead worker by that socket's end).
  explicit Runner(int worker_fd) : worker_fd_(worker_fd) {}
  /// The result message of `request`, a TetGen job; `peak_kib` is raised to the runner's peak.
  std::string run(const std::string& request, std::uint64_t& peak_kib) {
    if (fd_ < 0 && !start())
      return failure_message(FailureKind::reported, std::string("cannot start a process for TetGen: ") + std::strerror(errno));
    std::string reply;
    std::uint64_t peak = 0;
    if (send_message(fd_, request) && recv_message(fd_, reply) && Reader{reply}.value(peak)) {
      peak_kib = std::max(peak_kib, peak);
      reply.erase(0, sizeof peak);
      if (is_failure(reply)) stop();  // it leaves after a failed run
      return reply;
    }
    const int status = stop();  // it died during the run
    if (WIFSIGNALED(status))
      return failure_message(FailureKind::crashed, std::string("TetGen") + kCrashed + std::to_string(WTERMSIG(status)) + ")");
    return failure_message(FailureKind::crashed, "TetGen's process ended without a result");
  }

 private:
  bool start() {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) return false;
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return false;
    }
    if (pid == 0) {
      ::close(fds[0]);
      ::close(worker_fd_);
      runner_loop(fds[1]);
    }
    ::close(fds[1]);
    pid_ = pid;
    fd_ = fds[0];
    return true;
  }
  /// Ends the runner (it ends on its own once its socket closes) and returns its wait status.
  int stop() {
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
  }
  int worker_fd_;
  pid_t pid_ = -1;
  int fd_ = -1;
};

/// A worker's life: jobs in, results out, until the socket closes: TetGen jobs in its runner,
/// Gmsh jobs (Gmsh keeps global state) in a child forked for each. Each reply is [u64 peak KiB
/// of the mesher processes so far] then the result.
[[noreturn]] void worker_loop(int fd) {
  std::string request;
  Runner runner(fd);
  std::uint64_t runner_peak_kib = 0;
  while (recv_message(fd, request)) {
    std::uint32_t mesher = 0;
    std::string result;
    if (!Reader{request}.value(mesher)) {
      result = failure_message(FailureKind::reported, "a garbled mesher job");
    } else if (mesher == static_cast<std::uint32_t>(Mesher::tetgen)) {
      result = runner.run(request, runner_peak_kib);
    } else {
      MeshJob job;
      core::SurfaceMesh s;
      result = read_job(request, job, s) ? run_in_child(job, s)
                                         : failure_message(FailureKind::reported, "a garbled mesher job");
    }
    Writer reply;
    reply.value(std::max(max_rss_kib(RUSAGE_CHILDREN), runner_peak_kib));
    reply.out += result;
    if (!send_message(fd, reply.out)) break;
  }
  ::_exit(0);
}

class WorkerPool {
 public:
  void start(int count) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (started_) return;
    started_ = true;
    for (int i = 0; i < count; ++i) {
      int fds[2];
      if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) break;
      const pid_t pid = ::fork();
      if (pid < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        break;
      }
      if (pid == 0) {
        // The worker keeps only its own end: a worker holding another's socket would keep
        // that one alive after this process ends.
        for (const Worker& w : workers_) ::close(w.fd);
        ::close(fds[0]);
        worker_loop(fds[1]);
      }
      ::close(fds[1]);
      idle_.push_back(workers_.size());
      workers_.push_back({pid, fds[0]});
    }
    if (static_cast<int>(workers_.size()) < count)
      core::log_warning("volume", "started " + std::to_string(workers_.size()) + " of " + std::to_string(count) +
                                      " mesher workers: " + std::strerror(errno));
  }

  bool has_workers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return !workers_.empty();
  }

  /// The largest mesher process so far, KiB (the workers' children).
  std::uint64_t peak_kib() const { return peak_kib_.load(); }

  int live_workers() {
    std::lock_guard<std::mutex> lock(mutex_);
    // Only idle workers are counted safely; a busy one's slot belongs to its caller.
    int n = static_cast<int>(workers_.size() - idle_.size());
    for (std::size_t k : idle_) n += workers_[k].fd >= 0 ? 1 : 0;
    return n;
  }

  /// Runs the job in an idle worker (waiting for one); a worker that has died is replaced by
  /// forking this process for each of its later jobs.
  std::string run(const MeshJob& job, const core::SurfaceMesh& s) {
    std::size_t k = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      idle_cv_.wait(lock, [&] { return !idle_.empty(); });
      k = idle_.back();
      idle_.pop_back();
    }
    Worker& w = workers_[k];  // this thread's alone until it is idle again
    std::string reply;
    std::uint64_t peak_kib = 0;
    const bool ok = w.fd >= 0 && send_message(w.fd, job_message(job, s)) && recv_message(w.fd, reply) &&
                    Reader{reply}.value(peak_kib);
    if (ok) {
      reply.erase(0, sizeof peak_kib);
      std::uint64_t seen = peak_kib_.load();
      while (peak_kib > seen && !peak_kib_.compare_exchange_weak(seen, peak_kib)) {
      }
    } else {
      if (w.fd >= 0) {
        ::close(w.fd);
        ::kill(w.pid, SIGKILL);
        while (::waitpid(w.pid, nullptr, 0) < 0 && errno == EINTR) {
        }
        w.fd = -1;
        core::log_warning("volume", "a mesher worker ended unexpectedly; its jobs now run in children of this process");
      }
      reply = run_in_child(job, s);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      idle_.push_back(k);
    }
    idle_cv_.notify_one();
    return reply;
  }

 private:
  struct Worker {
    pid_t pid;
    int fd;  ///< -1 once the worker has died
  };
  std::mutex mutex_;
  std::condition_variable idle_cv_;
  bool started_ = false;
  std::vector<Worker> workers_;
  std::vector<std::size_t> idle_;
  std::atomic<std::uint64_t> peak_kib_{0};
};

WorkerPool& pool() {
  static WorkerPool p;
  return p;
}

}  // namespace

RunResult run_job_here(const MeshJob& job, const core::SurfaceMesh& surface) {
  if (job.mesher == Mesher::tetgen)
    return run_tetgen(surface, job.tetgen_switches, job.tetgen_unsorted, job.mend_slivers);
  return run_gmsh(surface, job.gmsh_algorithm, job.size_factor, job.mend_slivers);
}

RunResult run_job(const MeshJob& job, const core::SurfaceMesh& surface) {
  const std::string message = pool().has_workers() ? pool().run(job, surface) : run_in_child(job, surface);
  return read_result(message, mesher_name(job));
}

}  // namespace arbormesh::volume::detail

namespace arbormesh::volume {

void start_mesher_workers(int count) {
  if (count <= 0) count = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  detail::pool().start(count);
}

int mesher_workers() { return detail::pool().live_workers(); }

double mesher_peak_memory_mib() {
  // Runs forked from this process are its own children; runs in workers are the workers'.
  const std::uint64_t kib = std::max(detail::pool().peak_kib(), detail::max_rss_kib(RUSAGE_CHILDREN));
  return static_cast<double>(kib) / 1024.0;
}

}  // namespace arbormesh::volume
