// Mutation tests of the skeleton readers.
//
// Every real input file under ../shared/data is corrupted in thousands of ways in total (byte
// flips, lost and repeated lines, bad numbers, huge MTG `<<` ranges, missing section headers,
// NUL and non-UTF-8 bytes, megabyte lines, ...). Each corrupted text must either give trees
// that pass check_tree_invariants, or make the reader throw core::InputError with a message that
// starts with the file's path. Any other exception, a crash, or a hang is a reader bug.
//
// Besides the real files, a synthetic tree written by arbormesh's own SWC, MTG and treetools
// writers, and as PLY (ASCII and binary) and OBJ skeleton graphs, is mutated (the data has no
// SWC or graph file), so is the project's own aRchi QSM table
// (tests/data/archi_qsm.csv), and one chain 200,000 nodes deep is read in every format (a
// reader that recurses per level would overflow the stack).
//
// Point clouds (LAS, text, PLY; the real ones under clouds/ and some written at test time) get
// the same treatment through read_point_cloud: a cloud of finite points or an InputError.
//
// TreeQSM .mat files are binary: besides the text mutations above (which reach them through
// read_trees, their NUL bytes sending them there), the real one and small ones written at test
// time (v5 plain and zlib-compressed, TreeQSM 2.0's arrays) get binary mutations: cuts at
// every few bytes, bit flips, and 1-, 2-, 4- and 8-byte words overwritten with 0, all ones and
// huge sizes where matio keeps its tags, dimensions and lengths.
//
// Most mutations go straight to the per-format reader (formats.h) on the mutated text, which is
// fast; texts with a NUL byte, and every tenth of the others, are written to a scratch file and
// go through read_trees() like a user's file does (format sniffing, UTF-8 handling, validation).
//
// Environment:
//   ARBORMESH_MUTATIONS       total mutations over all files (default 3000)
//   ARBORMESH_MUTATION_SEED   run only the mutation with this seed (as printed in a failure)
//   ARBORMESH_MUTATION_SLOW   seconds one mutation may take before it counts as a failure
//                             (default 10)
//   ARBORMESH_MUTATION_VERBOSE=1  print every mutation and its outcome
//   ARBORMESH_DEEP_CHAIN      depth of the deep-chain inputs (default 200000)
//
// A failure names the file, seed, base (full text or prefix), kind, what was changed and the
// route, and the mutated text is kept in the scratch folder so that `arbormesh check` can be run
// on it. A crash or a watchdog abort prints the mutation being run before the process dies.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <new>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/cloud_io.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/validate.h"
#include "las_files.h"
#include "test_helpers.h"
#include "treeqsm_mat_files.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define AM_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define AM_TEST_SANITIZED 1
#endif
#endif
#ifdef AM_TEST_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

namespace arbormesh::skeleton {
namespace {

// ---------------------------------------------------------------------------------------------
// Crash and hang reporting. gtest cannot report a mutation that kills the process, so the one
// being run is kept in a fixed buffer that a signal handler (or ASan's death callback) prints.

char g_current[1024] = "(no mutation running)";

void print_current() {
  const char head[] = "\n*** mutation test: the process died while running this mutation:\n    ";
  [[maybe_unused]] auto a = ::write(2, head, sizeof head - 1);
  [[maybe_unused]] auto b = ::write(2, g_current, std::strlen(g_current));
  [[maybe_unused]] auto c = ::write(2, "\n", 1);
}

extern "C" void on_fatal_signal(int sig) {
  if (sig == SIGALRM) {
    const char msg[] = "\n*** mutation test: watchdog: one mutation ran longer than its time limit";
    [[maybe_unused]] auto a = ::write(2, msg, sizeof msg - 1);
  }
  print_current();
  std::signal(sig == SIGALRM ? SIGABRT : sig, SIG_DFL);
  std::raise(sig == SIGALRM ? SIGABRT : sig);
}

#ifdef AM_TEST_SANITIZED
extern "C" void on_sanitizer_death() { print_current(); }
#endif

void install_crash_reporting() {
  static bool done = false;
  if (done) return;
  done = true;
#ifdef AM_TEST_SANITIZED
  // ASan reports SEGV and heap errors itself, then calls this before exiting.
  __sanitizer_set_death_callback(on_sanitizer_death);
  std::signal(SIGABRT, on_fatal_signal);
#else
  // An alternate stack, so that a stack overflow (a reader recursing once per nesting level)
  // still reaches the handler.
  static std::vector<char> alt_stack(1 << 16);
  stack_t ss{};
  ss.ss_sp = alt_stack.data();
  ss.ss_size = alt_stack.size();
  sigaltstack(&ss, nullptr);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
    struct sigaction sa{};
    sa.sa_handler = on_fatal_signal;
    sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
  // A reader that believes a corrupted count and allocates tens of gigabytes should fail with
  // bad_alloc here (reported as a bug) rather than push a shared machine into swap. ASan
  // reserves terabytes of address space, so this is only done without it.
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0) {
    const rlim_t cap = rlim_t{6} << 30;
    if (limit.rlim_cur == RLIM_INFINITY || limit.rlim_cur > cap) {
      limit.rlim_cur = cap;
      setrlimit(RLIMIT_AS, &limit);
    }
  }
#endif
  std::signal(SIGALRM, on_fatal_signal);
}

// ---------------------------------------------------------------------------------------------
// Settings

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 0);
  return end && *end == '\0' ? x : fallback;
}

std::uint64_t env_seed(bool& present) {
  const char* v = std::getenv("ARBORMESH_MUTATION_SEED");
  present = v && *v;
  return present ? std::strtoull(v, nullptr, 0) : 0;
}

/// Real files mutated by default; files found beside them are picked up by OtherFiles.
const std::vector<std::string>& known_files() {
  static const std::vector<std::string> files = {"mtg/agraf.mtg",
                                                 "mtg/code_file.mtg",
                                                 "mtg/code_file2.mtg",
                                                 "mtg/coffee.mtg",
                                                 "mtg/mappleT_1995_06_11.mtg",
                                                 "mtg/mappleT_F_0.mtg",
                                                 "mtg/monopodial_plant.mtg",
                                                 "mtg/mtg1.mtg",
                                                 "mtg/mtg2.mtg",
                                                 "mtg/mtg3.mtg",
                                                 "mtg/mtg4.mtg",
                                                 "mtg/mtg5.mtg",
                                                 "mtg/mtg_fig32.mtg",
                                                 "mtg/palm.mtg",
                                                 "mtg/reconstructed_appletree.mtg",
                                                 "mtg/simple_plant.mtg",
                                                 "mtg/walnut.mtg",
                                                 "mtg/wij10.mtg",
                                                 "qsm/aRchi_Tree_1_TreeQSM.txt",
                                                 "qsm/rTwig_QSM.csv",
                                                 "qsm/rTwig_QSM.mat",
                                                 "treetools/forest_trunks.txt",
                                                 "treetools/tree.txt"};
  return files;
}

/// Mutations per file: the total spread evenly (small files are as interesting as big ones,
/// and big ones are mostly mutated through a prefix, so each costs about the same).
int mutations_per_file() {
  constexpr long generated_bases = 4;  // MutationGenerated: .swc, .mtg, treetools .txt; the aRchi CSV
  const long total = std::max(1L, env_long("ARBORMESH_MUTATIONS", 3000));
  return static_cast<int>(std::max(1L, total / (static_cast<long>(known_files().size()) + generated_bases)));
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// ---------------------------------------------------------------------------------------------
// Mutations

/// Random numbers with our own mappings, so seeds reproduce with any standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, n); 0 when n == 0.
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(engine_() % n); }
  bool chance(double p) { return static_cast<double>(engine_() >> 11) * 0x1.0p-53 < p; }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }

 private:
  std::mt19937_64 engine_;
};

std::string printable(const std::string& s, std::size_t max = 40) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\t') out += "\\t";
    else if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > max) out += "...(" + std::to_string(s.size()) + " bytes)";
  return out;
}

/// Offsets where lines start (each line runs to its '\n', inclusive).
std::vector<std::size_t> line_starts(const std::string& t) {
  std::vector<std::size_t> starts{0};
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] == '\n' && i + 1 < t.size()) starts.push_back(i + 1);
  return starts;
}

struct LineSpan {
  std::size_t begin = 0, end = 0;  ///< [begin, end), end past the '\n' when there is one
  std::size_t index = 0;
};

LineSpan random_line(const std::string& t, Rng& rng) {
  const auto starts = line_starts(t);
  LineSpan s;
  s.index = rng.below(starts.size());
  s.begin = starts[s.index];
  s.end = s.index + 1 < starts.size() ? starts[s.index + 1] : t.size();
  return s;
}

std::string line_text(const std::string& t, const LineSpan& s) {
  std::string l = t.substr(s.begin, s.end - s.begin);
  if (!l.empty() && l.back() == '\n') l.pop_back();
  return l;
}

enum class Kind {
  none,
  flip_bit,
  replace_byte,
  delete_line,
  duplicate_line,
  swap_lines,
  truncate,
  insert_token,
  replace_number,
  huge_range,
  remove_header,
  nul_byte,
  non_utf8,
  long_line,
  line_endings,
  duplicate_block,
  delete_field,
  header_only,
  combo,
};

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::none: return "none";
    case Kind::flip_bit: return "flip_bit";
    case Kind::replace_byte: return "replace_byte";
    case Kind::delete_line: return "delete_line";
    case Kind::duplicate_line: return "duplicate_line";
    case Kind::swap_lines: return "swap_lines";
    case Kind::truncate: return "truncate";
    case Kind::insert_token: return "insert_token";
    case Kind::replace_number: return "replace_number";
    case Kind::huge_range: return "huge_range";
    case Kind::remove_header: return "remove_header";
    case Kind::nul_byte: return "nul_byte";
    case Kind::non_utf8: return "non_utf8";
    case Kind::long_line: return "long_line";
    case Kind::line_endings: return "line_endings";
    case Kind::duplicate_block: return "duplicate_block";
    case Kind::delete_field: return "delete_field";
    case Kind::header_only: return "header_only";
    case Kind::combo: return "combo";
  }
  return "?";
}

// Kinds drawn for a mutation, with repeats as weights: number and structure damage is what
// reaches the readers' deeper code, so it comes up more often than raw byte noise.
const std::vector<Kind>& kind_table() {
  static const std::vector<Kind> kinds = {
      Kind::flip_bit,       Kind::flip_bit,       Kind::replace_byte,    Kind::delete_line,
      Kind::delete_line,    Kind::duplicate_line, Kind::duplicate_line,  Kind::swap_lines,
      Kind::swap_lines,     Kind::truncate,       Kind::insert_token,    Kind::insert_token,
      Kind::insert_token,   Kind::replace_number, Kind::replace_number,  Kind::replace_number,
      Kind::replace_number, Kind::huge_range,     Kind::huge_range,      Kind::remove_header,
      Kind::remove_header,  Kind::nul_byte,       Kind::non_utf8,        Kind::long_line,
      Kind::line_endings,   Kind::duplicate_block, Kind::delete_field,   Kind::delete_field,
      Kind::header_only,    Kind::combo,          Kind::combo,           Kind::combo};
  return kinds;
}

// Each mutation edits `t` in place and returns a short description of what it did.
using Text = std::string;

std::string mutate_flip_bit(Text& t, Rng& rng) {
  if (t.empty()) return "empty";
  const std::size_t pos = rng.below(t.size());
  const int bit = static_cast<int>(rng.below(8));
  const char before = t[pos];
  t[pos] = static_cast<char>(t[pos] ^ (1 << bit));
  return "byte " + std::to_string(pos) + " '" + printable(std::string(1, before)) + "' -> '" +
         printable(std::string(1, t[pos])) + "'";
}

std::string mutate_replace_byte(Text& t, Rng& rng) {
  if (t.empty()) return "empty";
  const int n = 1 + static_cast<int>(rng.below(4));
  std::string d;
  for (int k = 0; k < n; ++k) {
    const std::size_t pos = rng.below(t.size());
    t[pos] = static_cast<char>(1 + rng.below(255));  // NUL has its own kind
    d += (k ? ", " : "") + std::to_string(pos) + "='" + printable(std::string(1, t[pos])) + "'";
  }
  return "bytes " + d;
}

std::string mutate_delete_line(Text& t, Rng& rng) {
  const int n = rng.chance(0.8) ? 1 : 1 + static_cast<int>(rng.below(20));
  const LineSpan s = random_line(t, rng);
  // Delete n consecutive lines from s.
  std::size_t end = s.begin;
  for (int k = 0; k < n && end < t.size(); ++k) {
    const std::size_t nl = t.find('\n', end);
    end = nl == std::string::npos ? t.size() : nl + 1;
  }
  const std::string gone = t.substr(s.begin, end - s.begin);
  t.erase(s.begin, end - s.begin);
  return std::to_string(n) + " line(s) from line " + std::to_string(s.index + 1) + ": '" + printable(gone) + "'";
}

std::string mutate_duplicate_line(Text& t, Rng& rng) {
  const LineSpan s = random_line(t, rng);
  std::string line = t.substr(s.begin, s.end - s.begin);
  if (line.empty() || line.back() != '\n') line += '\n';
  const int copies = rng.chance(0.8) ? 1 : 2 + static_cast<int>(rng.below(50));
  std::string block;
  for (int k = 0; k < copies; ++k) block += line;
  // Either right after itself or somewhere else.
  const std::size_t at = rng.chance(0.5) ? s.end : line_starts(t)[rng.below(line_starts(t).size())];
  t.insert(std::min(at, t.size()), block);
  return "line " + std::to_string(s.index + 1) + " x" + std::to_string(copies) + " at byte " +
         std::to_string(at) + ": '" + printable(line) + "'";
}

std::string mutate_swap_lines(Text& t, Rng& rng) {
  const auto starts = line_starts(t);
  if (starts.size() < 2) return "one line";
  std::size_t i = rng.below(starts.size());
  // Near neighbours are the interesting case (a child before its parent, `^<` before `+`).
  std::size_t j = rng.chance(0.6) ? std::min(starts.size() - 1, i + 1 + rng.below(3)) : rng.below(starts.size());
  if (i == j) return "same line";
  if (i > j) std::swap(i, j);
  auto span = [&](std::size_t k) {
    LineSpan s;
    s.index = k;
    s.begin = starts[k];
    s.end = k + 1 < starts.size() ? starts[k + 1] : t.size();
    return s;
  };
  const LineSpan a = span(i), b = span(j);
  const std::string la = line_text(t, a), lb = line_text(t, b);
  // Replace the later one first so the earlier offsets stay valid.
  t.replace(b.begin, lb.size(), la);
  t.replace(a.begin, la.size(), lb);
  return "lines " + std::to_string(i + 1) + " and " + std::to_string(j + 1);
}

std::string mutate_truncate(Text& t, Rng& rng) {
  std::size_t at = rng.below(t.size() + 1);
  // Sometimes cut at a line end, which looks like a file that was complete.
  if (rng.chance(0.3)) {
    const std::size_t nl = t.rfind('\n', at);
    at = nl == std::string::npos ? 0 : nl + 1;
  }
  t.resize(at);
  return "at byte " + std::to_string(at);
}

std::string mutate_insert_token(Text& t, Rng& rng) {
  static const std::vector<std::string> tokens = {
      "\t", "+", "<", "<<", "/", "^", "*", "^<", "^+", "+<", "<+", "//", "^^", "<<<", "++",
      "\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t\t", ",", ",,", " ", "-", "#", ":", "$", "=",
      "E", "E1", "/P1", "^/", "+E", "<E", "\t+", "\t<", "1", ".", "e", "(", ")", "\"", "'", "\\"};
  const int n = 1 + static_cast<int>(rng.below(3));
  std::string d;
  for (int k = 0; k < n; ++k) {
    const std::string& tok = rng.pick(tokens);
    std::size_t at;
    if (rng.chance(0.5)) {
      const auto starts = line_starts(t);
      at = starts[rng.below(starts.size())];  // at a line start: MTG's indentation and marks
    } else {
      at = rng.below(t.size() + 1);
    }
    t.insert(at, tok);
    d += (k ? ", " : "") + std::string("'") + printable(tok) + "' at " + std::to_string(at);
  }
  return d;
}

/// Finds a number (digits with sign, point, exponent) at or after `from`; npos when none.
std::pair<std::size_t, std::size_t> find_number(const Text& t, std::size_t from) {
  std::size_t i = from;
  while (i < t.size() && !(t[i] >= '0' && t[i] <= '9')) ++i;
  if (i >= t.size()) return {std::string::npos, 0};
  std::size_t b = i;
  while (b > 0 && (t[b - 1] == '.' || t[b - 1] == '-' || t[b - 1] == '+' || (t[b - 1] >= '0' && t[b - 1] <= '9'))) --b;
  std::size_t e = i;
  while (e < t.size() && ((t[e] >= '0' && t[e] <= '9') || t[e] == '.' || t[e] == 'e' || t[e] == 'E' ||
                          ((t[e] == '-' || t[e] == '+') && e > 0 && (t[e - 1] == 'e' || t[e - 1] == 'E'))))
    ++e;
  return {b, e - b};
}

std::string mutate_replace_number(Text& t, Rng& rng) {
  static const std::vector<std::string> values = {
      "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "-1", "0", "-0", "0.0", "1e308", "-1e308",
      "1e309", "-1e309", "1e-320", "4.9e-324", "99999999999999999999999", "9223372036854775807",
      "9223372036854775808", "-9223372036854775808", "-9223372036854775809", "2147483647",
      "2147483648", "-2147483649", "4294967296", "18446744073709551616", "1.5", "-2.5", "0x10",
      "1e", "--1", "1.2.3", "", "1,5", "12345678901234567890123456789012345678901234567890123456789012345678901234567890"};
  const int n = rng.chance(0.7) ? 1 : 2 + static_cast<int>(rng.below(30));
  const std::string& v = rng.pick(values);
  const bool same_value = rng.chance(0.5);
  std::string d;
  int done = 0;
  std::size_t from = rng.below(t.size() + 1);
  for (int k = 0; k < n; ++k) {
    auto [b, len] = find_number(t, from);
    if (b == std::string::npos) {
      std::tie(b, len) = find_number(t, 0);
      if (b == std::string::npos) break;
    }
    const std::string& value = same_value ? v : rng.pick(values);
    if (done < 3) d += (done ? ", " : "") + std::string("'") + t.substr(b, len) + "'->'" + printable(value) + "' at " + std::to_string(b);
    t.replace(b, len, value);
    ++done;
    from = b + value.size() + 1;
  }
  return std::to_string(done) + " number(s): " + d + (done > 3 ? ", ..." : "");
}

std::string mutate_huge_range(Text& t, Rng& rng) {
  // Absurd ends, ends around a reader's plausible-range limit (large but allowed), and ends
  // that do not go up.
  static const std::vector<std::string> ends = {"999999999", "2147483647", "2147483648", "4294967296",
                                                "99999999999999999999", "9223372036854775807", "99999",
                                                "100000", "100001", "5000", "0", "-5", "1"};
  const std::string end = rng.pick(ends);
  // Find an entity label: a letter followed by digits, after an MTG mark or at a line start.
  std::size_t from = rng.below(t.size() + 1);
  for (int pass = 0; pass < 2; ++pass, from = 0) {
    for (std::size_t i = from; i + 1 < t.size(); ++i) {
      const char c = t[i];
      const bool letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
      if (!letter || !(t[i + 1] >= '0' && t[i + 1] <= '9')) continue;
      const char before = i ? t[i - 1] : '\n';
      if (!(before == '/' || before == '<' || before == '+' || before == '^' || before == '\t' || before == '\n' ||
            before == ' '))
        continue;
      std::size_t e = i + 1;
      while (e < t.size() && t[e] >= '0' && t[e] <= '9') ++e;
      const std::string label = t.substr(i, e - i);
      const std::string range = label + "<<" + std::string(1, c) + end;
      t.replace(i, e - i, range);
      return "'" + label + "' -> '" + range + "' at byte " + std::to_string(i);
    }
  }
  // No label: add a line that is only a range.
  const auto starts = line_starts(t);
  const std::size_t at = starts[rng.below(starts.size())];
  const std::string line = "^<<E" + end + "\n";
  t.insert(at, line);
  return "line '" + printable(line) + "' at byte " + std::to_string(at);
}

bool is_header_line(const std::string& line) {
  std::size_t i = 0;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  if (i < line.size() && line[i] == '#') return true;
  std::size_t j = i;
  while (j < line.size() && ((line[j] >= 'A' && line[j] <= 'Z') || line[j] == '-' || line[j] == '_')) ++j;
  if (j - i >= 3) {
    std::size_t k = j;
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
    if (k < line.size() && line[k] == ':') return true;            // CODE :, CLASSES:, MTG :
    if (line.compare(i, 11, "ENTITY-CODE") == 0) return true;     // the MTG column header
    if (line.compare(i, 6, "SYMBOL") == 0 || line.compare(i, 4, "LEFT") == 0 || line.compare(i, 4, "NAME") == 0)
      return true;
  }
  // CSV / treetools column headers: letters and separators only.
  bool letters = false;
  for (char c : line) {
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_') letters = true;
    else if (!(c == ',' || c == ' ' || c == '\t' || c == '\r')) return false;
  }
  return letters;
}

std::string mutate_remove_header(Text& t, Rng& rng) {
  const auto starts = line_starts(t);
  std::vector<std::size_t> headers;
  for (std::size_t k = 0; k < starts.size() && headers.size() < 400; ++k) {
    LineSpan s{starts[k], k + 1 < starts.size() ? starts[k + 1] : t.size(), k};
    if (is_header_line(line_text(t, s))) headers.push_back(k);
  }
  if (headers.empty()) return "no header line";
  const std::size_t k = rng.pick(headers);
  std::size_t end = k + 1 < starts.size() ? starts[k + 1] : t.size();
  // Sometimes the whole section: up to the next header line.
  const bool section = rng.chance(0.3);
  if (section) {
    const auto next = std::upper_bound(headers.begin(), headers.end(), k);
    end = next == headers.end() ? t.size() : starts[*next];
  }
  const std::string gone = t.substr(starts[k], end - starts[k]);
  t.erase(starts[k], end - starts[k]);
  return std::string(section ? "section" : "header line") + " at line " + std::to_string(k + 1) + ": '" +
         printable(gone) + "'";
}

std::string mutate_nul_byte(Text& t, Rng& rng) {
  const std::size_t at = rng.below(t.size() + 1);
  if (rng.chance(0.5) && at < t.size()) t[at] = '\0';
  else t.insert(at, 1, '\0');
  return "NUL at byte " + std::to_string(at);
}

std::string mutate_non_utf8(Text& t, Rng& rng) {
  static const std::vector<std::string> bytes = {
      "\xff", "\xfe\xff", "\xc3", "\xc3\x28", "\x80", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xe2\x82",
      "\xef\xbb\xbf", "\xc0\xaf", "\xe9", "\xa0", "\xf0\x9f\x8c\xb3", "\xc2\xa0", "\xe2\x80\x8b"};
  const int n = 1 + static_cast<int>(rng.below(3));
  std::string d;
  for (int k = 0; k < n; ++k) {
    const std::string& b = rng.pick(bytes);
    const std::size_t at = rng.below(t.size() + 1);
    if (rng.chance(0.3) && at < t.size()) t.replace(at, 1, b);
    else t.insert(at, b);
    d += (k ? ", " : "") + std::string("'") + printable(b) + "' at " + std::to_string(at);
  }
  return d;
}

std::string mutate_long_line(Text& t, Rng& rng) {
  auto repeat = [](const std::string& s, std::size_t n) {
    std::string out;
    out.reserve(s.size() * n);
    for (std::size_t k = 0; k < n; ++k) out += s;
    return out;
  };
  std::string line;
  std::string what;
  switch (rng.below(8)) {
    case 0: line = std::string(1 << 20, 'E'); what = "1 MiB of 'E'"; break;
    case 1: line = repeat("1\t", 100000); what = "100000 tab-separated 1s"; break;
    case 2: line = std::string(200000, '\t') + "+E1"; what = "200000 tabs then '+E1'"; break;
    case 3: line = repeat("+E1", 100000); what = "'+E1' x 100000 (a 100000-deep chain on one line)"; break;
    case 4: line = std::string(300000, '9'); what = "a 300000-digit number"; break;
    case 5: line = repeat("0,0,0,1,-1, ", 50000); what = "50000 treetools groups"; break;
    case 6: line = repeat("<E1", 100000); what = "'<E1' x 100000"; break;
    default: {
      // Make an existing line very long by repeating its fields.
      const LineSpan s = random_line(t, rng);
      const std::string l = line_text(t, s);
      line = repeat(l.empty() ? std::string("1") : l + "\t", 200000 / (l.size() + 1) + 1);
      what = "line " + std::to_string(s.index + 1) + "'s content repeated to " + std::to_string(line.size()) + " bytes";
    }
  }
  const auto starts = line_starts(t);
  const std::size_t at = starts[rng.below(starts.size())];
  t.insert(at, line + "\n");
  return what + " at byte " + std::to_string(at);
}

std::string mutate_line_endings(Text& t, Rng& rng) {
  switch (rng.below(4)) {
    case 0: {  // old Mac: CR only
      std::replace(t.begin(), t.end(), '\n', '\r');
      return "all LF -> CR";
    }
    case 1: {  // CRLF everywhere (keeping existing CRs)
      std::string out;
      out.reserve(t.size() * 11 / 10);
      for (char c : t) {
        if (c == '\n') out += '\r';
        out += c;
      }
      t.swap(out);
      return "all LF -> CRLF";
    }
    case 2: {
      const std::size_t at = rng.below(t.size() + 1);
      t.insert(at, std::string(1 + rng.below(3), '\r'));
      return "CR at byte " + std::to_string(at);
    }
    default: {
      const std::size_t nl = t.find('\n', rng.below(t.size() + 1));
      if (nl == std::string::npos) return "no LF";
      t[nl] = '\r';
      return "one LF -> CR at byte " + std::to_string(nl);
    }
  }
}

std::string mutate_duplicate_block(Text& t, Rng& rng) {
  if (t.empty()) return "empty";
  const std::size_t a = rng.below(t.size());
  const std::size_t len = 1 + rng.below(std::min<std::size_t>(4096, t.size() - a));
  const std::string block = t.substr(a, len);
  const std::size_t at = rng.below(t.size() + 1);
  t.insert(at, block);
  return std::to_string(len) + " bytes from " + std::to_string(a) + " inserted at " + std::to_string(at);
}

std::string mutate_delete_field(Text& t, Rng& rng) {
  const LineSpan s = random_line(t, rng);
  const std::string l = line_text(t, s);
  std::vector<std::size_t> seps;
  for (std::size_t i = 0; i < l.size(); ++i)
    if (l[i] == '\t' || l[i] == ',' || l[i] == ' ') seps.push_back(i);
  if (seps.empty()) return "no separator on line " + std::to_string(s.index + 1);
  const std::size_t k = rng.below(seps.size());
  const std::size_t b = seps[k];
  const std::size_t e = k + 1 < seps.size() ? seps[k + 1] : l.size();
  const bool only_separator = rng.chance(0.4);  // shifts columns instead of losing a value
  const std::size_t len = only_separator ? 1 : e - b;
  t.erase(s.begin + b, len);
  return std::string(only_separator ? "separator" : "field") + " at column byte " + std::to_string(b) +
         " of line " + std::to_string(s.index + 1);
}

std::string mutate_header_only(Text& t, Rng& rng) {
  switch (rng.below(4)) {
    case 0: t.clear(); return "empty file";
    case 1: t = "\n\n\t \n"; return "blank lines only";
    default: {
      const auto starts = line_starts(t);
      const std::size_t keep = 1 + rng.below(std::min<std::size_t>(starts.size(), 60));
      t.resize(keep < starts.size() ? starts[keep] : t.size());
      return "first " + std::to_string(keep) + " line(s) only";
    }
  }
}

std::string apply(Kind kind, Text& t, Rng& rng);

std::string mutate_combo(Text& t, Rng& rng) {
  const int n = 2 + static_cast<int>(rng.below(5));
  std::string d;
  for (int k = 0; k < n; ++k) {
    Kind sub;
    do sub = rng.pick(kind_table());
    while (sub == Kind::combo || sub == Kind::nul_byte || sub == Kind::long_line || sub == Kind::header_only);
    d += (k ? "; " : "") + std::string(kind_name(sub)) + ": " + apply(sub, t, rng);
  }
  return d;
}

std::string apply(Kind kind, Text& t, Rng& rng) {
  switch (kind) {
    case Kind::none: return "unchanged";
    case Kind::flip_bit: return mutate_flip_bit(t, rng);
    case Kind::replace_byte: return mutate_replace_byte(t, rng);
    case Kind::delete_line: return mutate_delete_line(t, rng);
    case Kind::duplicate_line: return mutate_duplicate_line(t, rng);
    case Kind::swap_lines: return mutate_swap_lines(t, rng);
    case Kind::truncate: return mutate_truncate(t, rng);
    case Kind::insert_token: return mutate_insert_token(t, rng);
    case Kind::replace_number: return mutate_replace_number(t, rng);
    case Kind::huge_range: return mutate_huge_range(t, rng);
    case Kind::remove_header: return mutate_remove_header(t, rng);
    case Kind::nul_byte: return mutate_nul_byte(t, rng);
    case Kind::non_utf8: return mutate_non_utf8(t, rng);
    case Kind::long_line: return mutate_long_line(t, rng);
    case Kind::line_endings: return mutate_line_endings(t, rng);
    case Kind::duplicate_block: return mutate_duplicate_block(t, rng);
    case Kind::delete_field: return mutate_delete_field(t, rng);
    case Kind::header_only: return mutate_header_only(t, rng);
    case Kind::combo: return mutate_combo(t, rng);
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Inputs

/// The start of a big file, cut where the format stays well-formed, so that most mutations are
/// cheap to parse and still reach past the header. Files under 24 KiB are used whole.
std::string prefix_of(const std::string& text, InputFormat format) {
  constexpr std::size_t kPrefix = 16 * 1024;
  if (text.size() <= 24 * 1024) return text;
  if (format == InputFormat::treetools) {
    // One tree per line of `x,y,z,radius,parent, ` groups: cut between groups.
    const std::size_t cut = text.rfind(", ", kPrefix);
    if (cut != std::string::npos && cut > text.find('\n')) return text.substr(0, cut) + "\n";
  }
  const std::size_t nl = text.rfind('\n', kPrefix);
  return nl == std::string::npos ? text.substr(0, kPrefix) : text.substr(0, nl + 1);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<Tree> read_direct(InputFormat format, const std::string& text, const std::string& path) {
  const ReadOptions options;
  switch (format) {
    case InputFormat::mtg: return read_mtg(text, path, options);
    case InputFormat::swc: return read_swc(text, path, options);
    case InputFormat::treetools: return read_treetools(text, path, options);
    case InputFormat::treeqsm_txt: return read_treeqsm_txt(text, path, options);
    case InputFormat::qsm_csv: return read_qsm_csv(text, path, options);
    case InputFormat::ply_graph: return read_ply_graph(text, path, options);
    case InputFormat::obj_graph: return read_obj_graph(text, path, options);
    case InputFormat::treeqsm_mat:  // binary: run_mutations always sends it through a file
    case InputFormat::automatic: break;
  }
  return read_trees(path, options);
}

/// The contract on what a skeleton reader returned: trees that pass check_tree_invariants with
/// finite positions and positive radii. "" when it holds, else what is wrong; `outcome` gets
/// "trees: N".
std::string contract_problem(const std::vector<Tree>& trees, std::string& outcome) {
  for (std::size_t k = 0; k < trees.size(); ++k) {
    const Tree& tree = trees[k];
    try {
      check_tree_invariants(tree);
    } catch (const core::LogicError& e) {
      return "tree " + std::to_string(k) + " breaks an invariant: " + e.what();
    }
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
      const Node& n = tree.nodes[i];
      if (!n.position.allFinite() || !std::isfinite(n.radius) || !(n.radius > 0))
        return "tree " + std::to_string(k) + " node " + std::to_string(i) + " has a bad position or radius";
    }
  }
  outcome = "trees: " + std::to_string(trees.size());
  return {};
}

/// The contract on what a point-cloud reader returned: points, all finite (origin too), and an
/// intensity per point or none. `outcome` gets "cloud: N points".
std::string contract_problem(const PointCloud& cloud, std::string& outcome) {
  if (cloud.points.empty()) return "an empty cloud instead of an InputError";
  if (!cloud.origin.allFinite()) return "a non-finite origin";
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (!cloud.points[i].allFinite()) return "point " + std::to_string(i) + " is not finite";
  if (!cloud.intensity.empty() && cloud.intensity.size() != cloud.points.size())
    return std::to_string(cloud.intensity.size()) + " intensities for " + std::to_string(cloud.points.size()) + " points";
  for (const float v : cloud.intensity)
    if (!std::isfinite(v)) return "an intensity that is not finite";
  outcome = "cloud: " + std::to_string(cloud.points.size()) + " points";
  return {};
}

/// Checks the contract on what a reader did; returns "" when it holds, else what is wrong.
/// `outcome` gets what contract_problem says or "InputError: message" when the contract holds.
/// `lines`, when not 0, is the number of lines of the input: an error must not point past its end.
template <class Read>
std::string check_outcome(Read&& read, const std::string& path, std::string& outcome, long lines = 0) {
  try {
    return contract_problem(read(), outcome);
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    if (what.empty()) return "InputError with an empty message";
    if (what.compare(0, path.size(), path) != 0)
      return "InputError message does not start with the path '" + path + "': " + printable(what, 300);
    if (lines > 0 && e.line > lines)
      return "InputError names line " + std::to_string(e.line) + " of a text of " + std::to_string(lines) +
             " lines: " + printable(what, 300);
    outcome = "InputError: " + printable(what, 200);
    return {};
  } catch (const core::LogicError& e) {
    return std::string("LogicError (a reader bug): ") + printable(e.what(), 300);
  } catch (const std::bad_alloc&) {
    return "std::bad_alloc (the reader tried to allocate unbounded memory)";
  } catch (const core::Error& e) {
    return std::string("core::Error that is not an InputError: ") + printable(e.what(), 300);
  } catch (const std::exception& e) {
    return std::string("std::exception of type ") + typeid(e).name() + ": " + printable(e.what(), 300);
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

/// Whether an outcome that holds the contract loaded something (rather than an InputError).
bool loaded(const std::string& outcome) { return outcome.rfind("InputError", 0) != 0; }

struct RunSummary {
  int mutations = 0;
  int via_file = 0;
  int trees = 0;
  int errors = 0;
  int failures = 0;
  double seconds = 0;
  double slowest = 0;
  std::string slowest_what;
  std::map<std::string, int> per_kind;
};

/// Runs `count` mutations of `original`, a file's text. `relative` names it in messages and
/// seeds the mutations; `direct_path` is the path given to the per-format reader on the direct
/// route (the real file's, so that read_mtg finds a .drf beside it); `format` picks that reader
/// (automatic: read_trees only). `cloud`: a point cloud, every mutation read by read_point_cloud
/// from a file.
void run_mutations(const std::string& relative, const std::string& original, const std::string& direct_path,
                   InputFormat format, int count, RunSummary& summary, bool cloud = false) {
  install_crash_reporting();
  bool only_one = false;
  const std::uint64_t only_seed = env_seed(only_one);
  const double slow_limit = static_cast<double>(env_long("ARBORMESH_MUTATION_SLOW", 10));
  const unsigned watchdog = static_cast<unsigned>(std::max(60L, 6 * env_long("ARBORMESH_MUTATION_SLOW", 10)));

  const std::string prefix = prefix_of(original, format);
  const bool big = prefix.size() < original.size();
  // Scratch names carry the folder too ("treetools_tree", "generated_tree"): ctest runs the
  // files' tests in parallel, in one scratch folder.
  std::string stem = (std::filesystem::path(relative).parent_path() / std::filesystem::path(relative).stem()).string();
  std::replace(stem.begin(), stem.end(), '/', '_');
  const std::string ext = std::filesystem::path(relative).extension().string();
  const std::filesystem::path scratch = test::scratch_dir("mutation");
  const std::uint64_t base_seed = fnv1a(relative);
  int failures_shown = 0;
  const bool verbose = env_long("ARBORMESH_MUTATION_VERBOSE", 0) != 0;

  for (int i = -1; i < count; ++i) {
    // i = -1: the file as it is, through read_trees (the baseline).
    const std::uint64_t seed = i < 0 ? base_seed : base_seed ^ (static_cast<std::uint64_t>(i + 1) * 0x9E3779B97F4A7C15ULL);
    if (only_one && seed != only_seed) continue;
    Rng rng(seed);
    const bool use_prefix = i >= 0 && big && !rng.chance(0.1);
    Text text = use_prefix ? prefix : original;
    const Kind kind = i < 0 ? Kind::none : rng.pick(kind_table());
    const std::string detail = apply(kind, text, rng);
    const bool has_nul = text.find('\0') != std::string::npos;
    const bool via_file = i < 0 || has_nul || cloud || format == InputFormat::automatic ||
                          format == InputFormat::treeqsm_mat || i % 10 == 0;

    char seed_hex[32];
    std::snprintf(seed_hex, sizeof seed_hex, "0x%016llx", static_cast<unsigned long long>(seed));
    const std::string what = relative + " seed=" + seed_hex + " base=" + (use_prefix ? "prefix" : "full") +
                             " kind=" + kind_name(kind) +
                             " route=" + (cloud ? "read_point_cloud" : via_file ? "read_trees" : "direct") +
                             " (" + detail + ")";
    std::snprintf(g_current, sizeof g_current, "%s", what.c_str());

    std::string path = direct_path;
    if (via_file) {
      path = (scratch / (stem + "_" + std::to_string(i + 1) + ext)).string();
      std::ofstream(path, std::ios::binary) << text;
    }
    alarm(watchdog);
    const auto t0 = std::chrono::steady_clock::now();
    std::string outcome;
    // Lines as split_lines counts them (LF-separated), plus one for an unterminated last line.
    const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n')) + 1;
    std::string problem = cloud      ? check_outcome([&] { return read_point_cloud(path); }, path, outcome, lines)
                          : via_file ? check_outcome([&] { return read_trees(path); }, path, outcome, lines)
                                     : check_outcome([&] { return read_direct(format, text, path); }, path, outcome,
                                                     lines);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    alarm(0);
    if (problem.empty() && dt > slow_limit)
      problem = "took " + std::to_string(dt) + " s (limit ARBORMESH_MUTATION_SLOW=" + std::to_string(slow_limit) + ")";
    if (via_file) std::filesystem::remove(path);
    if (problem.empty()) ++(loaded(outcome) ? summary.trees : summary.errors);
    if (verbose) std::cout << what << "\n    -> " << (problem.empty() ? outcome : "FAILURE: " + problem) << "\n";

    ++summary.mutations;
    summary.via_file += via_file;
    summary.seconds += dt;
    ++summary.per_kind[kind_name(kind)];
    if (dt > summary.slowest) {
      summary.slowest = dt;
      summary.slowest_what = what;
    }
    if (!problem.empty()) {
      ++summary.failures;
      // Keep the text for reproduction with `arbormesh check`.
      const std::filesystem::path keep = scratch / ("failed_" + stem + "_" + seed_hex + ext);
      std::ofstream(keep, std::ios::binary) << text;
      if (failures_shown++ < 10)
        ADD_FAILURE() << problem << "\n  mutation: " << what << "\n  mutated text kept in: " << keep.string()
                      << "\n  rerun just this one: ARBORMESH_MUTATION_SEED=" << seed_hex
                      << " --gtest_filter='*Mutation*'";
    }
  }
  std::snprintf(g_current, sizeof g_current, "(no mutation running)");
}

/// Runs `count` mutations of the real file `relative` (under ../shared/data) at `full_path`.
void run_file_mutations(const std::string& relative, const std::string& full_path, int count, RunSummary& summary) {
  InputFormat format = InputFormat::automatic;
  try {
    format = detect_input_format(full_path);
  } catch (const core::InputError&) {
    format = InputFormat::automatic;  // only the file route then
  }
  run_mutations(relative, slurp(full_path), full_path, format, count, summary);
}

void print_summary(const std::string& name, const RunSummary& s) {
  std::cout << "[ mutations ] " << name << ": " << s.mutations << " mutations (" << s.via_file
            << " through read_trees), " << s.trees << " gave trees, " << s.errors << " InputErrors, " << s.failures
            << " failures, " << s.seconds << " s; slowest " << s.slowest << " s";
  if (s.slowest > 0.5) std::cout << " [" << s.slowest_what << "]";
  std::cout << "\n";
}

// ---------------------------------------------------------------------------------------------
// Tests

class Mutation : public ::testing::TestWithParam<std::string> {};

TEST_P(Mutation, CleanErrorOrValidTree) {
  AM_REQUIRE_DATA(path, GetParam());
  RunSummary summary;
  run_file_mutations(GetParam(), path, mutations_per_file(), summary);
  print_summary(GetParam(), summary);
  EXPECT_EQ(summary.failures, 0) << "see the failures above (at most 10 shown per file)";
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n;
  for (char c : info.param) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(RealFiles, Mutation, ::testing::ValuesIn(known_files()), test_name);

// Input files added to ../shared/data after this list was written are mutated too.
TEST(MutationOtherFiles, CleanErrorOrValidTree) {
  const std::string dir = test::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data not found (checkout outside the project's machines)";
  const std::set<std::string> known(known_files().begin(), known_files().end());
  int others = 0;
  RunSummary summary;
  for (const std::string sub : {"mtg", "qsm", "treetools"}) {
    const std::filesystem::path folder = std::filesystem::path(dir) / sub;
    if (!std::filesystem::is_directory(folder)) continue;
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      if (!entry.is_regular_file()) continue;
      const std::string rel = sub + "/" + entry.path().filename().string();
      if (sub == "mtg" && entry.path().extension() != ".mtg") continue;  // .drf dressing files
      if (!known.count(rel)) names.push_back(rel);
    }
    std::sort(names.begin(), names.end());
    for (const std::string& rel : names) {
      run_file_mutations(rel, (std::filesystem::path(dir) / rel).string(), std::max(20, mutations_per_file() / 2),
                         summary);
      ++others;
    }
  }
  if (others == 0) GTEST_SKIP() << "no input files beyond the " << known.size() << " listed ones";
  print_summary(std::to_string(others) + " other file(s)", summary);
  EXPECT_EQ(summary.failures, 0);
}

// ---------------------------------------------------------------------------------------------
// Generated inputs: the data folder has no SWC file, and none of its files was written by
// arbormesh, so a synthetic tree written by our own writers is mutated too.

/// A random tree of `n` nodes: chains with side branches, positive radii, one attribute.
Tree synthetic_tree(int n, std::uint64_t seed) {
  Rng rng(seed);
  Tree t;
  t.unit = "m";
  t.name = "synthetic";
  t.attribute_names = {"branch_order"};
  for (int i = 0; i < n; ++i) {
    Node node;
    node.parent = i == 0 ? -1 : static_cast<int>(i - 1 - rng.below(static_cast<std::size_t>(std::min(i, 6))));
    auto unit = [&](std::size_t n) { return static_cast<double>(rng.below(n)) / static_cast<double>(n); };
    const Eigen::Vector3d step(2.0 * unit(2000) - 1.0, 2.0 * unit(2000) - 1.0, 0.5 + unit(1000));
    if (node.parent >= 0) node.position = t.nodes[static_cast<std::size_t>(node.parent)].position + 0.1 * step;
    node.radius = 0.2 / (1.0 + 0.05 * i) + 1e-3;
    node.attributes = {std::to_string(node.parent < 0 ? 0 : static_cast<int>(rng.below(4)))};
    node.source.label = std::to_string(i);
    t.nodes.push_back(node);
    if (node.parent >= 0) t.nodes[static_cast<std::size_t>(node.parent)].children.push_back(i);
  }
  t.root = 0;
  return t;
}

/// `tree` as a skeleton graph, the way skeletonization tools write one: "ply" (ASCII), "ply-le"
/// and "ply-be" (binary, double coordinates, float radius, int edge pairs) or "obj"
/// (`v x y z r`, one `l` per edge).
std::string write_graph(const Tree& tree, const std::string& kind) {
  std::ostringstream out;
  out.precision(17);
  const std::size_t n = tree.nodes.size();
  if (kind == "obj") {
    out << "# skeleton graph\n";
    for (const Node& v : tree.nodes)
      out << "v " << v.position.x() << " " << v.position.y() << " " << v.position.z() << " " << v.radius << "\n";
    for (std::size_t i = 0; i < n; ++i)
      if (tree.nodes[i].parent >= 0) out << "l " << tree.nodes[i].parent + 1 << " " << i + 1 << "\n";
    return out.str();
  }
  const bool binary = kind != "ply", little = kind == "ply-le";
  out << "ply\nformat " << (binary ? (little ? "binary_little_endian" : "binary_big_endian") : "ascii")
      << " 1.0\ncomment skeleton graph\nelement vertex " << n
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty float radius\n"
      << "element edge " << (n - 1) << "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  std::string body;
  auto put = [&](const void* p, std::size_t size) {
    unsigned char b[8];
    std::memcpy(b, p, size);
    if (!little)
      for (std::size_t k = 0; k < size / 2; ++k) std::swap(b[k], b[size - 1 - k]);  // x86-64, aarch64: LE
    body.append(reinterpret_cast<const char*>(b), size);
  };
  for (const Node& v : tree.nodes) {
    if (!binary) {
      out << v.position.x() << " " << v.position.y() << " " << v.position.z() << " " << v.radius << "\n";
      continue;
    }
    for (int k = 0; k < 3; ++k) put(&v.position[k], 8);
    const float r = static_cast<float>(v.radius);
    put(&r, 4);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t a = tree.nodes[i].parent, b = static_cast<std::int32_t>(i);
    if (a < 0) continue;
    if (!binary) {
      out << a << " " << b << "\n";
      continue;
    }
    put(&a, 4);
    put(&b, 4);
  }
  return out.str() + body;
}

struct GeneratedBase {
  std::string name;  ///< e.g. "generated/tree.swc"
  InputFormat format;
};

class MutationGenerated : public ::testing::TestWithParam<GeneratedBase> {};

TEST_P(MutationGenerated, CleanErrorOrValidTree) {
  const GeneratedBase& base = GetParam();
  const Tree tree = synthetic_tree(400, 42);
  std::ostringstream out;
  switch (base.format) {
    case InputFormat::swc: write_swc(out, tree); break;
    case InputFormat::mtg: write_mtg(out, tree); break;
    case InputFormat::ply_graph: out << write_graph(tree, "ply"); break;
    case InputFormat::obj_graph: out << write_graph(tree, "obj"); break;
    default: write_treetools(out, {tree}); break;
  }
  const std::string path =
      (test::scratch_dir("mutation") / ("generated_" + std::filesystem::path(base.name).filename().string())).string();
  RunSummary summary;
  run_mutations(base.name, out.str(), path, base.format, mutations_per_file(), summary);
  print_summary(base.name, summary);
  EXPECT_EQ(summary.failures, 0) << "see the failures above (at most 10 shown)";
}

INSTANTIATE_TEST_SUITE_P(Written, MutationGenerated,
                         ::testing::Values(GeneratedBase{"generated/tree.swc", InputFormat::swc},
                                           GeneratedBase{"generated/tree.mtg", InputFormat::mtg},
                                           GeneratedBase{"generated/tree.txt", InputFormat::treetools},
                                           GeneratedBase{"generated/tree.ply", InputFormat::ply_graph},
                                           GeneratedBase{"generated/tree.obj", InputFormat::obj_graph}),
                         [](const ::testing::TestParamInfo<GeneratedBase>& info) {
                           switch (info.param.format) {
                             case InputFormat::swc: return std::string("swc");
                             case InputFormat::mtg: return std::string("mtg");
                             case InputFormat::ply_graph: return std::string("ply");
                             case InputFormat::obj_graph: return std::string("obj");
                             default: return std::string("treetools");
                           }
                         });

// The project's own small QSM table in aRchi's columns.
TEST(MutationProjectData, ArchiQsmCsv) {
  const std::string source = std::string(ARBORMESH_SOURCE_DIR) + "/tests/data/archi_qsm.csv";
  const std::string path = (test::scratch_dir("mutation") / "project_archi_qsm.csv").string();
  RunSummary summary;
  run_mutations("data/archi_qsm.csv", slurp(source), path, InputFormat::qsm_csv, mutations_per_file(),
                summary);
  print_summary("data/archi_qsm.csv", summary);
  EXPECT_GT(summary.trees, 0);
  EXPECT_EQ(summary.failures, 0) << "see the failures above (at most 10 shown)";
}

// ---------------------------------------------------------------------------------------------
// Binary mutations of .mat files

/// One binary mutation of `t`; returns what it did.
std::string mutate_binary(Text& t, Rng& rng, std::size_t cut_at) {
  if (cut_at != std::string::npos) {
    t.resize(std::min(cut_at, t.size()));
    return "cut at byte " + std::to_string(t.size());
  }
  if (t.empty()) return "empty";
  // The variables' headers sit in the first bytes of each element: aim there half the time.
  auto pos = [&](std::size_t width) {
    const std::size_t limit = t.size() >= width ? t.size() - width + 1 : 1;
    return rng.chance(0.5) ? rng.below(std::min<std::size_t>(limit, 512)) : rng.below(limit);
  };
  switch (rng.below(4)) {
    case 0: {
      const int n = 1 + static_cast<int>(rng.below(8));
      std::string d;
      for (int k = 0; k < n; ++k) {
        const std::size_t p = pos(1);
        t[p] = static_cast<char>(t[p] ^ (1 << rng.below(8)));
        d += (k ? "," : "") + std::to_string(p);
      }
      return "bit flips at " + d;
    }
    case 1: {
      static const std::vector<std::uint64_t> words = {
          0, ~0ULL, 0x7fffffffULL, 0x80000000ULL, 0xffffULL, 0x100000000ULL, 1, 2, 3, 0x0000000e00000000ULL};
      static const std::vector<std::size_t> widths = {1, 2, 4, 8};
      const std::size_t w = rng.pick(widths);
      if (t.size() < w) return "too short";
      const std::size_t p = pos(w) & ~(w - 1);  // matio's elements are 8-byte aligned
      const std::uint64_t v = rng.pick(words);
      std::memcpy(&t[p], &v, w);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%zu-byte word at %zu = 0x%llx", w, p,
                    static_cast<unsigned long long>(v));
      return buf;
    }
    case 2: {
      const std::size_t a = pos(1), len = 1 + rng.below(std::min<std::size_t>(64, t.size() - a));
      t.erase(a, len);
      return std::to_string(len) + " bytes deleted at " + std::to_string(a);
    }
    default: {
      const std::size_t a = pos(1), len = 1 + rng.below(std::min<std::size_t>(64, t.size() - a));
      const std::string block = t.substr(a, len);
      const std::size_t at = pos(1);
      t.insert(at, block);
      return std::to_string(len) + " bytes from " + std::to_string(a) + " repeated at " + std::to_string(at);
    }
  }
}

/// Runs `count` binary mutations of the .mat (or .ply, .las) `original`, every one through
/// read_trees (`cloud`: read_point_cloud), the first `cuts` of them truncations spread evenly
/// over the file. `loads`: the unmutated file must load (else it must give an InputError).
void run_binary_mutations(const std::string& relative, const std::string& original, int count, int cuts,
                          RunSummary& summary, bool cloud = false, bool loads = true) {
  install_crash_reporting();
  bool only_one = false;
  const std::uint64_t only_seed = env_seed(only_one);
  const unsigned watchdog = static_cast<unsigned>(std::max(60L, 6 * env_long("ARBORMESH_MUTATION_SLOW", 10)));
  const double slow_limit = static_cast<double>(env_long("ARBORMESH_MUTATION_SLOW", 10));
  std::string stem = relative;
  std::replace(stem.begin(), stem.end(), '/', '_');
  const std::filesystem::path scratch = test::scratch_dir("mutation");
  const std::string ext = std::filesystem::path(relative).extension().string();
  const std::string path = (scratch / ("binary_" + stem)).string();
  const std::uint64_t base_seed = fnv1a("binary " + relative);
  int shown = 0;
  for (int i = -1; i < count; ++i) {
    const std::uint64_t seed = base_seed ^ (static_cast<std::uint64_t>(i + 2) * 0x9E3779B97F4A7C15ULL);
    if (only_one && seed != only_seed) continue;
    Rng rng(seed);
    Text text = original;
    const std::size_t cut_at =
        i >= 0 && i < cuts ? original.size() * static_cast<std::size_t>(i) / static_cast<std::size_t>(cuts)
                           : std::string::npos;
    const std::string detail = i < 0 ? "unchanged" : mutate_binary(text, rng, cut_at);
    char seed_hex[32];
    std::snprintf(seed_hex, sizeof seed_hex, "0x%016llx", static_cast<unsigned long long>(seed));
    const std::string what = relative + " seed=" + seed_hex + " binary (" + detail + ")";
    std::snprintf(g_current, sizeof g_current, "%s", what.c_str());
    std::ofstream(path, std::ios::binary) << text;
    alarm(watchdog);
    const auto t0 = std::chrono::steady_clock::now();
    std::string outcome;
    std::string problem = cloud ? check_outcome([&] { return read_point_cloud(path); }, path, outcome)
                                : check_outcome([&] { return read_trees(path); }, path, outcome);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    alarm(0);
    if (i < 0 && problem.empty() && loaded(outcome) != loads)
      problem = loads ? "the unmutated file does not load: " + outcome : "the unmutated file loads: " + outcome;
    if (problem.empty() && dt > slow_limit) problem = "took " + std::to_string(dt) + " s";
    ++summary.mutations;
    ++summary.via_file;
    summary.seconds += dt;
    if (dt > summary.slowest) {
      summary.slowest = dt;
      summary.slowest_what = what;
    }
    if (problem.empty()) {
      ++(loaded(outcome) ? summary.trees : summary.errors);
      continue;
    }
    ++summary.failures;
    const std::filesystem::path keep = scratch / ("failed_binary_" + stem + "_" + seed_hex + ext);
    std::ofstream(keep, std::ios::binary) << text;
    if (shown++ < 10)
      ADD_FAILURE() << problem << "\n  mutation: " << what << "\n  mutated file kept in: " << keep.string()
                    << "\n  rerun just this one: ARBORMESH_MUTATION_SEED=" << seed_hex
                    << " --gtest_filter='*MutationMat*'";
  }
  std::filesystem::remove(path);
  std::snprintf(g_current, sizeof g_current, "(no mutation running)");
}

int binary_mutations() { return std::max(40, static_cast<int>(env_long("ARBORMESH_MUTATIONS", 3000) / 6)); }

TEST(MutationMat, RealTreeQsmFile) {
  AM_REQUIRE_DATA(path, "qsm/rTwig_QSM.mat");
  RunSummary summary;
  const int n = binary_mutations();
  run_binary_mutations("qsm/rTwig_QSM.mat", slurp(path), n, n / 4, summary);
  print_summary("qsm/rTwig_QSM.mat (binary)", summary);
  EXPECT_EQ(summary.failures, 0);
}

TEST(MutationMat, WrittenFiles) {
  const std::filesystem::path dir = test::scratch_dir("mutation");
  struct Base {
    const char* name;
    bool v2_0, compress;
  };
  RunSummary summary;
  for (const Base& b : {Base{"qsm_v5.mat", false, false}, Base{"qsm_v5_zlib.mat", false, true},
                        Base{"treeqsm_2_0.mat", true, false}}) {
    const std::string path = (dir / (std::string("written_") + b.name)).string();
    test::MatOptions o;
    o.compress = b.compress;
    ASSERT_TRUE(b.v2_0 ? test::write_treeqsm_2_0_mat(path, test::small_model(), b.compress)
                       : test::write_treeqsm_mat(path, {test::small_model(), test::small_model(3)}, o));
    const std::string bytes = slurp(path);
    std::filesystem::remove(path);
    const int n = binary_mutations() / 2;
    run_binary_mutations(std::string("written/") + b.name, bytes, n,
                         std::min<int>(n / 2, static_cast<int>(bytes.size())), summary);
  }
  print_summary("written .mat files (binary)", summary);
  EXPECT_GT(summary.trees, 0);
  EXPECT_EQ(summary.failures, 0);
}

// Binary PLY skeleton graphs of both byte orders: cuts, bit flips and overwritten words (the
// header's counts and the edges' indices among them).
TEST(MutationPly, BinaryGraphs) {
  const Tree tree = synthetic_tree(300, 7);
  RunSummary summary;
  for (const std::string kind : {"ply-le", "ply-be"}) {
    const std::string bytes = write_graph(tree, kind);
    const int n = binary_mutations() / 2;
    run_binary_mutations("written/graph_" + kind + ".ply", bytes, n, std::min<int>(n / 4, static_cast<int>(bytes.size())),
                         summary);
  }
  print_summary("written binary .ply graphs", summary);
  EXPECT_GT(summary.trees, 0);
  EXPECT_EQ(summary.failures, 0);
}

// A chain hundreds of thousands of nodes deep, in every format: a reader (or validation) that
// recurses once per level overflows the stack on it. ARBORMESH_DEEP_CHAIN sets the depth.
class MutationDeepChain : public ::testing::TestWithParam<std::string> {};

TEST_P(MutationDeepChain, ReadsOrFailsCleanly) {
  install_crash_reporting();
  const long depth = std::max(2L, env_long("ARBORMESH_DEEP_CHAIN", 200000));
  const std::string ext = GetParam();
  const std::filesystem::path path = test::scratch_dir("mutation") / ("deep_chain" + ext);
  {
    std::ofstream out(path, std::ios::binary);
    char row[256];
    if (ext == ".qsm.csv" || ext == ".treeqsm.txt") {
      const bool csv = ext == ".qsm.csv";
      if (csv) out << " ID, parentID, startX, startY, startZ, endX, endY, endZ, radius, length\n";
      for (long k = 0; k < depth; ++k) {
        const double z0 = 0.001 * static_cast<double>(k), z1 = z0 + 0.001;
        if (csv)
          std::snprintf(row, sizeof row, "%ld,%ld,0,0,%.6f,0,0,%.6f,0.01,0.001\n", k, k - 1, z0, z1);
        else  // radius length start axis parent extension added unmod branch order position
          std::snprintf(row, sizeof row, "0.01\t0.001\t0\t0\t%.6f\t0\t0\t1\t%ld\t0\t0\t0.01\t1\t0\t%ld\n", z0, k, k + 1);
        out << row;
      }
    } else {
      Tree chain;
      chain.unit = "m";
      chain.nodes.resize(static_cast<std::size_t>(depth));
      for (long k = 0; k < depth; ++k) {
        Node& n = chain.nodes[static_cast<std::size_t>(k)];
        n.position = Eigen::Vector3d(0, 0, 0.001 * static_cast<double>(k));
        n.radius = 0.01;
        n.parent = static_cast<int>(k - 1);
        if (k + 1 < depth) n.children = {static_cast<int>(k + 1)};
      }
      chain.root = 0;
      if (ext == ".swc") write_swc(out, chain);
      else if (ext == ".mtg") write_mtg(out, chain);
      else if (ext == ".ply") out << write_graph(chain, "ply");
      else if (ext == ".obj") out << write_graph(chain, "obj");
      else write_treetools(out, {chain});
    }
  }
  const std::string file = path.string();
  std::snprintf(g_current, sizeof g_current, "deep chain of %ld nodes in %s", depth, file.c_str());
  ReadOptions options;
  if (ext == ".qsm.csv") options.format = InputFormat::qsm_csv;
  if (ext == ".treeqsm.txt") options.format = InputFormat::treeqsm_txt;
  std::string outcome;
  const std::string problem = check_outcome([&] { return read_trees(file, options); }, file, outcome);
  std::snprintf(g_current, sizeof g_current, "(no mutation running)");
  EXPECT_EQ(problem, "") << "deep chain of " << depth << " nodes, " << file;
  std::cout << "[ deep chain ] " << depth << " nodes " << ext << ": " << printable(outcome, 200) << "\n";
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Formats, MutationDeepChain,
                         ::testing::Values(".swc", ".mtg", ".txt", ".qsm.csv", ".treeqsm.txt", ".ply", ".obj"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n;
                           for (char c : info.param) if (std::isalnum(static_cast<unsigned char>(c))) n += c;
                           return n;
                         });

// The mutation machinery itself: deterministic for a seed, and every kind changes the text or
// says why it could not.
TEST(MutationEngine, DeterministicPerSeed) {
  const std::string text = "CODE:\tFORM-A\nMTG:\nENTITY-CODE\tXX\tYY\n/P1/E1\t1.5\t2\n^<E2\t3\t4\n\t+E3\t5\t6\n";
  for (std::size_t k = 0; k < kind_table().size(); ++k) {
    const Kind kind = kind_table()[k];
    for (std::uint64_t seed = 1; seed < 30; ++seed) {
      Text a = text, b = text;
      Rng ra(seed), rb(seed);
      const std::string da = apply(kind, a, ra), db = apply(kind, b, rb);
      EXPECT_EQ(a, b) << kind_name(kind) << " seed " << seed;
      EXPECT_EQ(da, db);
      EXPECT_FALSE(da.empty());
    }
  }
}

// The contract checker itself: it accepts exactly trees and path-prefixed InputErrors.
TEST(MutationEngine, ContractChecker) {
  const std::string path = "/some/file.mtg";
  std::string outcome;
  auto check = [&](auto read) { return check_outcome(read, path, outcome); };
  EXPECT_EQ(check([] { return std::vector<Tree>{}; }), "");
  EXPECT_EQ(check([&]() -> std::vector<Tree> { throw core::InputError(path, 3, "bad"); }), "");
  EXPECT_EQ(outcome, "InputError: /some/file.mtg:3: bad");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw core::InputError("other.mtg", 3, "bad"); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw core::InputError(""); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw core::LogicError("x"); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw core::MeshingError("x"); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw std::out_of_range("x"); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw std::bad_alloc(); }), "");
  EXPECT_NE(check([]() -> std::vector<Tree> { throw 42; }), "");
  // A tree without a root, and one with a zero radius.
  EXPECT_NE(check([] { return std::vector<Tree>(1); }), "");
  EXPECT_NE(check([] {
              Tree t;
              t.nodes.resize(1);
              t.root = 0;
              return std::vector<Tree>{t};
            }),
            "");
}

// ---------------------------------------------------------------------------------------------
// Point clouds (cloud_io.h): text clouds get the text mutations, LAS and binary PLY clouds the
// binary ones, every one through read_point_cloud; a cloud that loads must hold finite points.

class MutationCloudText : public ::testing::TestWithParam<std::string> {};

TEST_P(MutationCloudText, CleanErrorOrValidCloud) {
  AM_REQUIRE_DATA(path, GetParam());
  RunSummary summary;
  run_mutations(GetParam(), slurp(path), path, InputFormat::automatic, mutations_per_file(), summary, true);
  print_summary(GetParam(), summary);
  EXPECT_EQ(summary.failures, 0) << "see the failures above (at most 10 shown)";
}

INSTANTIATE_TEST_SUITE_P(RealFiles, MutationCloudText,
                         ::testing::Values("clouds/rTwig_cloud.txt", "clouds/AdTree_tree1.xyz"), test_name);

struct BinaryCloud {
  std::string file;
  bool loads;
};

class MutationCloudBinary : public ::testing::TestWithParam<BinaryCloud> {};

TEST_P(MutationCloudBinary, CleanErrorOrValidCloud) {
  AM_REQUIRE_DATA(path, GetParam().file);
  RunSummary summary;
  const int n = binary_mutations() / 4;
  run_binary_mutations(GetParam().file, slurp(path), n, n / 4, summary, true, GetParam().loads);
  print_summary(GetParam().file + " (binary)", summary);
  EXPECT_EQ(summary.failures, 0);
}

INSTANTIATE_TEST_SUITE_P(RealFiles, MutationCloudBinary,
                         ::testing::Values(BinaryCloud{"clouds/aRchi_Tree_1_point_cloud.las", true},
                                           BinaryCloud{"clouds/arbor_slice_buttress.las", true},
                                           BinaryCloud{"clouds/rlas_example.las", true},
                                           BinaryCloud{"clouds/TreeLS_pine.laz", false}),
                         [](const ::testing::TestParamInfo<BinaryCloud>& info) {
                           std::string n;
                           for (char c : info.param.file) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

/// A small scan written at test time: points on a leaning cylinder, intensity rising with height.
std::vector<Eigen::Vector3d> cylinder_points(int n, const Eigen::Vector3d& at) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double t = 0.7 * i, z = 0.01 * i;
    p.push_back(at + Eigen::Vector3d(std::round(1e3 * (0.2 * std::cos(t) + 0.05 * z)) / 1e3,
                                     std::round(1e3 * 0.2 * std::sin(t)) / 1e3, std::round(1e3 * z) / 1e3));
  }
  return p;
}

std::string text_cloud(const std::vector<Eigen::Vector3d>& p) {
  std::ostringstream out;
  out.precision(12);
  out << "//X,Y,Z,Intensity,scalar_Deviation\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out << p[i].x() << "," << p[i].y() << "," << p[i].z() << "," << 100 + i % 50 << "," << 0.01 * (i % 7) << "\n";
  return out.str();
}

std::string ply_cloud(const std::vector<Eigen::Vector3d>& p, const std::string& kind) {
  PointCloud c;
  c.points = p;
  for (std::size_t i = 0; i < p.size(); ++i) c.intensity.push_back(static_cast<float>(i % 50));
  c.intensity_name = "intensity";
  const std::string file = (test::scratch_dir("mutation") / ("cloud_base_" + kind + ".ply")).string();
  write_point_cloud_ply(file, c, {{"tree", false, std::vector<double>(p.size(), 1.0)}});
  std::string bytes = slurp(file);
  std::filesystem::remove(file);
  if (kind == "ascii") {  // the same cloud as ASCII PLY, for the text mutations
    std::ostringstream out;
    out.precision(17);
    out << "ply\nformat ascii 1.0\nelement vertex " << p.size()
        << "\nproperty double x\nproperty double y\nproperty double z\nproperty float intensity\nend_header\n";
    for (std::size_t i = 0; i < p.size(); ++i) out << p[i].x() << " " << p[i].y() << " " << p[i].z() << " " << i % 50 << "\n";
    bytes = out.str();
  }
  return bytes;
}

TEST(MutationCloudWritten, TextAndAsciiPly) {
  const auto points = cylinder_points(300, {512000.5, 5400000.25, 300});
  RunSummary summary;
  const std::filesystem::path dir = test::scratch_dir("mutation");
  run_mutations("written/cloud.csv", text_cloud(points), (dir / "cloud_direct.csv").string(), InputFormat::automatic,
                mutations_per_file(), summary, true);
  run_mutations("written/cloud_ascii.ply", ply_cloud(points, "ascii"), (dir / "cloud_direct.ply").string(),
                InputFormat::automatic, mutations_per_file(), summary, true);
  print_summary("written text clouds", summary);
  EXPECT_GT(summary.trees, 0);
  EXPECT_EQ(summary.failures, 0);
}

TEST(MutationCloudWritten, LasAndBinaryPly) {
  const auto points = cylinder_points(200, {512000.5, 5400000.25, 300});
  test::LasSpec las14;
  las14.minor = 4;
  las14.format = 7;
  las14.points = points;
  las14.offset = {512000, 5400000, 0};
  las14.extra = {{"deviation", 9, 0, 0, std::vector<double>(points.size(), 0.5)},
                 {"amplitude", 4, 0.01, 0, std::vector<double>(points.size(), 3.0)}};
  test::LasSpec las10;
  las10.minor = 0;
  las10.format = 1;
  las10.points = points;
  las10.offset = {500000, 5000000, 0};
  for (std::size_t i = 0; i < points.size(); ++i) las10.intensity.push_back(static_cast<std::uint16_t>(i));
  RunSummary summary;
  const int n = binary_mutations() / 4;
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"written/cloud_14_f7.las", test::write_las(las14)},
           {"written/cloud_10_f1.las", test::write_las(las10)},
           {"written/cloud_le.ply", ply_cloud(points, "le")}})
    run_binary_mutations(name, bytes, n, std::min<int>(n / 4, static_cast<int>(bytes.size())), summary, true);
  print_summary("written LAS and binary PLY clouds", summary);
  EXPECT_GT(summary.trees, 0);
  EXPECT_EQ(summary.failures, 0);
}

}  // namespace
}  // namespace arbormesh::skeleton
