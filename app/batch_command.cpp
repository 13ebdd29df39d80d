// `arbormesh batch INPUTS... -o OUTDIR [mesh options]`: every tree of every input meshed by
// `arbormesh mesh INPUT --tree K` in a process of its own (batch_jobs.cpp), a summary, resumable.
//
// The mesh options are the mesh command's own: they are registered here by asking
// add_mesh_command for its options (so an option added there is accepted here), collected as
// text, checked by parsing them with the mesh command's validators and by one dry `arbormesh
// mesh` run on a missing input before any tree starts, and passed to every child unchanged.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree.h"
#include "batch_jobs.h"
#include "commands.h"
#include "input_options.h"

namespace arbormesh::app {
namespace {
namespace fs = std::filesystem;

/// Mesh options batch decides itself (per tree), or that make no sense for many trees at once.
const std::map<std::string, std::string>& owned_mesh_options() {
  static const std::map<std::string, std::string> m = {
      {"--output", "batch names each tree's outputs itself: give the formats with --format"},
      {"--tree", "batch meshes every tree of every input; run 'arbormesh mesh INPUT --tree K' for one"},
      {"--report", "batch writes each tree's report to OUTDIR/<input>_<K>/report.json"},
      {"--debug-dir", "run 'arbormesh mesh INPUT --tree K --debug-dir DIR' on the tree to look into"},
      {"--preview", "give png in --format: OUTDIR/<input>_<K>/<input>_<K>.png"}};
  return m;
}

/// A mesh option's names as CLI11 writes them ("-o,--output").
std::string option_names(const CLI::Option& opt) {
  std::string s;
  for (const auto& n : opt.get_snames()) s += (s.empty() ? "-" : ",-") + n;
  for (const auto& n : opt.get_lnames()) s += (s.empty() ? "--" : ",--") + n;
  return s;
}

std::string long_name(const CLI::Option& opt) {
  return opt.get_lnames().empty() ? "-" + opt.get_snames().front() : "--" + opt.get_lnames().front();
}

/// The mesh command's options (but INPUT and those batch owns), from a scratch parser.
struct MeshOptionSpec {
  std::string names, name, description, group;
  bool flag = false;
};
std::vector<MeshOptionSpec> mesh_option_specs() {
  CLI::App scratch;
  add_mesh_command(scratch);
  std::vector<MeshOptionSpec> specs;
  for (const CLI::Option* opt : scratch.get_subcommand("mesh")->get_options()) {
    if (opt->get_positional() || (opt->get_lnames().empty() && opt->get_snames().empty())) continue;
    const std::string name = long_name(*opt);
    if (name == "--help" || owned_mesh_options().count(name)) continue;
    specs.push_back({option_names(*opt), name, opt->get_description(), opt->get_group(), opt->get_expected_max() == 0});
  }
  return specs;
}

/// Parses `args` as `arbormesh mesh INPUT -o x.FORMAT... args` with the mesh command's own parser.
/// @throws CLI::ParseError as the mesh command would
void check_mesh_args(const std::vector<std::string>& args, const std::vector<std::string>& formats) {
  CLI::App scratch;
  // The runner owns the options the parser writes into: it must outlive the parse.
  const CommandRunner runner = add_mesh_command(scratch);
  std::vector<std::string> argv = {"arbormesh", "mesh", "input.mtg"};
  for (const auto& a : batch::output_args(formats, "", "tree")) argv.push_back(a);
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<const char*> c;
  for (const auto& a : argv) c.push_back(a.c_str());
  scratch.parse(static_cast<int>(c.size()), c.data());
}

/// The input options (units, features, format) in `args`, for reading the trees here.
InputOptions input_options_of(const std::string& path, const std::vector<std::string>& args) {
  InputOptions io;
  CLI::App scratch;
  add_input_options(scratch, io);
  for (const auto& spec : mesh_option_specs()) {
    if (scratch.get_option_no_throw(spec.name)) continue;
    if (spec.flag)
      scratch.add_flag(spec.names);
    else
      scratch.add_option(spec.names)->type_size(1)->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  std::vector<std::string> argv = {"input", path};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<const char*> c;
  for (const auto& a : argv) c.push_back(a.c_str());
  scratch.parse(static_cast<int>(c.size()), c.data());
  return io;
}

/// The input options among `args` (for `arbormesh convert`, which takes no mesh options).
std::vector<std::string> input_args_of(const std::vector<std::string>& args) {
  InputOptions io;
  CLI::App scratch;
  add_input_options(scratch, io);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string name = args[i].substr(0, args[i].find('='));
    const CLI::Option* opt = name.rfind("-", 0) == 0 ? scratch.get_option_no_throw(name) : nullptr;
    if (!opt || opt->get_positional()) continue;
    out.push_back(args[i]);
    if (name == args[i] && opt->get_expected_max() != 0 && i + 1 < args.size()) out.push_back(args[++i]);
  }
  return out;
}

/// Splits a manifest line into words: blanks separate, '...' and "..." quote, # starts a comment.
std::vector<std::string> split_words(const std::string& line, const std::string& where) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '#' && !in_word) break;
    if (c == '\'' || c == '"') {
      const std::size_t end = line.find(c, i + 1);
      if (end == std::string::npos) throw core::InputError(where + ": unclosed quote " + std::string(1, c));
      w += line.substr(i + 1, end - i - 1);
      in_word = true;
      i = end;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(w);
  return words;
}

/// One input file with the options of its manifest line.
struct InputSpec {
  std::string path;
  std::vector<std::string> args;  ///< the manifest line's options (after the global ones)
  std::string where;              ///< "list.manifest:3" or the command line, for messages
};

bool is_manifest(const std::string& path) { return fs::path(path).extension() == ".manifest"; }

bool tree_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> known = {".mtg", ".swc", ".txt", ".csv", ".mat", ".ply", ".obj"};
  return known.count(e) > 0;
}

void expand(const std::string& path, const std::vector<std::string>& args, const std::string& where,
            std::vector<InputSpec>& out, int depth = 0);

void read_manifest(const std::string& path, std::vector<InputSpec>& out, int depth) {
  if (depth > 8) throw core::InputError(path, 0, "manifests include each other more than 8 deep");
  std::ifstream in(path);
  if (!in) throw core::InputError(path, 0, "cannot read the manifest");
  const fs::path base = fs::path(path).parent_path();
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = path + ":" + std::to_string(n);
    const auto words = split_words(line, where);
    if (words.empty()) continue;
    if (words[0].rfind("-", 0) == 0)
      throw core::InputError(path, n, "a line starts with the input file, then its options (found " + words[0] + ")");
    const fs::path p = fs::path(words[0]).is_absolute() ? fs::path(words[0]) : base / words[0];
    expand(p.lexically_normal().string(), {words.begin() + 1, words.end()}, where, out, depth + 1);
  }
}

void expand(const std::string& path, const std::vector<std::string>& args, const std::string& where,
            std::vector<InputSpec>& out, int depth) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    // A folder: its tree files (by extension; .txt/.csv whose content is no known format are
    // left out with a warning), sorted, not its subfolders.
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.' && tree_extension(e.path()))
        files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    std::size_t n = 0;
    for (const auto& f : files) {
      try {
        skeleton::detect_input_format(f);
      } catch (const core::InputError& e) {
        core::log_warning("batch", "left out " + f + ": " + e.what());
        continue;
      }
      out.push_back({f, args, where});
      ++n;
    }
    if (n == 0) throw core::InputError(path, 0, "the folder holds no tree file (.mtg, .swc, .txt, .csv, .mat, .ply, .obj)");
  } else if (is_manifest(path)) {
    read_manifest(path, out, depth);
  } else {
    if (!fs::exists(path, ec)) throw core::InputError(where + ": " + path + ": no such file or folder");
    out.push_back({path, args, where});
  }
}

/// Folder names: the file's stem, with parent folders prefixed where two stems are the same.
std::vector<std::string> unique_stems(const std::vector<InputSpec>& inputs) {
  auto clean = [](std::string s) {
    for (char& c : s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
    return s;
  };
  std::vector<std::string> names(inputs.size());
  std::vector<fs::path> rest(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const fs::path p = fs::absolute(inputs[i].path).lexically_normal();
    names[i] = clean(p.stem().string());
    rest[i] = p.parent_path();
  }
  for (int round = 0; round < 64; ++round) {
    std::map<std::string, std::vector<std::size_t>> by;
    for (std::size_t i = 0; i < names.size(); ++i) by[names[i]].push_back(i);
    bool clash = false;
    for (const auto& [name, idx] : by) {
      if (idx.size() < 2) continue;
      clash = true;
      for (std::size_t i : idx) {
        if (rest[i].filename().empty())
          throw core::InputError(inputs[i].where + ": " + inputs[i].path + " is given twice (also " +
                                 inputs[idx[0] == i ? idx[1] : idx[0]].where + ")");
        names[i] = clean(rest[i].filename().string()) + "_" + names[i];
        rest[i] = rest[i].parent_path();
      }
    }
    if (!clash) break;
  }
  return names;
}

/// Peak memory of `arbormesh mesh` on one tree, MiB: a base plus a share per joint (walnut,
/// 1,245 joints: 1 GB; a 10,000-joint tree: 7.9 GB; a 5-joint tree: ~100 MB). Corrected during
/// the run by the peaks measured (batch_jobs.cpp).
double estimate_memory_mib(std::size_t joints, std::size_t nodes) {
  return 120.0 + 0.8 * static_cast<double>(joints) + 0.002 * static_cast<double>(nodes);
}

/// Parses "8G", "512M", "2.5GiB", "1T" or a number of MiB.
double parse_memory(const std::string& s) {
  std::size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(s, &pos);
  } catch (const std::exception&) {
    throw core::InputError("--memory-limit: '" + s + "' is not a size (e.g. 8G, 512M)");
  }
  std::string unit = s.substr(pos);
  std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return std::toupper(c); });
  double f = 0;
  if (unit.empty() || unit == "M" || unit == "MB" || unit == "MIB") f = 1;
  else if (unit == "G" || unit == "GB" || unit == "GIB") f = 1024;
  else if (unit == "T" || unit == "TB" || unit == "TIB") f = 1024 * 1024;
  else if (unit == "K" || unit == "KB" || unit == "KIB") f = 1.0 / 1024;
  if (f == 0 || !(v > 0)) throw core::InputError("--memory-limit: '" + s + "' is not a size (e.g. 8G, 512M)");
  return v * f;
}

struct BatchCli {
  std::vector<std::string> inputs, manifests;
  std::string outdir;
  std::vector<std::string> formats = {"msh"};
  int jobs = 0;
  std::string memory_limit;
  double timeout_s = 0;
  bool force = false;
  bool plan = false;
  std::vector<std::string> mesh_args;  ///< the mesh options, as given
};

/// A dry `arbormesh mesh` with the options on a missing input: it checks what its parser
/// cannot (a --materials file, --binary against --msh-version, --parts against the formats)
/// and must then stop at the input. Anything else it says is a usage error.
void probe_mesh_options(const std::string& exe, const std::vector<std::string>& args,
                        const std::vector<std::string>& formats, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path missing = dir / "no-such-tree.swc";
  const fs::path log = dir / "probe.log";
  std::string cmd = "'" + exe + "' mesh '" + missing.string() + "'";
  auto quote = [](const std::string& a) {
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  for (const auto& a : batch::output_args(formats, dir.string(), "probe")) cmd += " " + quote(a);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " -q > " + quote(log.string()) + " 2>&1 < /dev/null";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (rc != -1 && WIFEXITED(rc) && WEXITSTATUS(rc) == 1 && text.find(missing.string()) != std::string::npos) return;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  const std::string prefix = "arbormesh: error: ";
  if (text.rfind(prefix, 0) == 0) text = text.substr(prefix.size());
  throw core::InputError("mesh options: " + (text.empty() ? std::string("arbormesh mesh refused them") : text));
}

}  // namespace

CommandRunner add_batch_command(CLI::App& app) {
  auto o = std::make_shared<BatchCli>();
  CLI::App* cmd = app.add_subcommand(
      "batch", "Mesh many trees, each in a process of its own: a summary, failures isolated, resumable");
  cmd->add_option("INPUTS", o->inputs,
                  "Tree files, folders (their tree files), manifests (*.manifest: one input per line, then its "
                  "options); every tree of a multi-tree file is a job")
      ->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder: OUTDIR/<input>_<K>/ per tree, summary.csv, summary.json")
      ->required();
  const char* group = "Batch";
  cmd->add_option("--manifest", o->manifests, "A manifest file (as an INPUT ending in .manifest)")->group(group);
  cmd->add_option("--format", o->formats,
                  "Output formats of each tree, comma-separated: msh, vtu, inp (volume), obj, ply, stl, off "
                  "(surface), png (the mesh command's --preview picture)")
      ->delimiter(',')
      ->check(CLI::IsMember({"msh", "vtu", "inp", "obj", "ply", "stl", "off", "png"}))
      ->group(group);
  cmd->add_option("-j,--jobs", o->jobs, "Trees meshed at once (0 = one per core)")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  cmd->add_option("--memory-limit", o->memory_limit,
                  "Memory the running trees may use together (e.g. 8G, 512M); a tree is started only when its "
                  "estimate fits (a tree larger than this runs alone). Default: 80% of the memory available")
      ->group(group);
  cmd->add_option("--timeout", o->timeout_s, "Seconds one tree may take before it is killed and failed (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  cmd->add_flag("--force", o->force, "Mesh every tree again, even those complete from an earlier run")->group(group);
  cmd->add_flag("--plan", o->plan,
                "Print the jobs as JSON (name, input, tree, nodes, joints, memory estimate, options) and mesh "
                "nothing (the Snakemake workflow reads this)")
      ->group(group);
  // The mesh options batch decides itself: accepted here only to say why they are refused.
  for (const auto& [name, why] : owned_mesh_options())
    if (name != "--output")
      cmd->add_option(name)
          ->type_size(1)
          ->expected(1)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
          ->each([o, name = name](const std::string& v) {
            o->mesh_args.push_back(name);
            o->mesh_args.push_back(v);
          })
          ->group("");
  // The mesh command's options, collected as text in the order given.
  for (const auto& spec : mesh_option_specs()) {
    if (cmd->get_option_no_throw(spec.name)) continue;
    const std::string name = spec.name;
    const std::string group_name = "Mesh (" + spec.group + ")";
    if (spec.flag) {
      cmd->add_flag_function(spec.names, [o, name](std::int64_t n) {
            for (std::int64_t i = 0; i < n; ++i) o->mesh_args.push_back(name);
          }, spec.description)->group(group_name);
    } else {
      cmd->add_option(spec.names)
          ->description(spec.description)
          ->type_size(1)
          ->expected(1)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
          ->each([o, name](const std::string& v) {
            o->mesh_args.push_back(name);
            o->mesh_args.push_back(v);
          })
          ->group(group_name);
    }
  }
  cmd->footer(
      "Each tree is 'arbormesh mesh INPUT --tree K' with the mesh options above, run in a process of its own "
      "(a crash or an out-of-memory kill loses that tree only), largest trees first. A rerun skips the trees "
      "whose outputs are complete for the same input and options (their hashes are checked) and redoes the "
      "rest. Exit status: 0 every tree meshed, 2 some failed (listed), 1 bad usage.\n"
      "Manifest lines: 'PATH [options]', e.g. 'plot3/oak.mtg --symbols E,B'; # starts a comment; paths are "
      "relative to the manifest.\n"
      "Examples:\n"
      "  arbormesh batch plot/ -o meshes                       # every tree file of a folder\n"
      "  arbormesh batch forest.txt -o meshes --format msh,inp  # every tree of a treetools forest\n"
      "  arbormesh batch trees.manifest -o meshes -j 2 --memory-limit 12G --segments-per-circumference 24");
  return [cmd, o]() {
    if (!cmd->parsed()) return -1;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [name, why] : owned_mesh_options())
      if (std::find(o->mesh_args.begin(), o->mesh_args.end(), name) != o->mesh_args.end())
        throw core::InputError(name + " is not a batch option: " + why);
    batch::RunOptions ro;
    ro.outdir = o->outdir;
    ro.formats = o->formats;
    {
      std::set<std::string> seen;
      ro.formats.clear();
      for (const auto& f : o->formats)
        if (seen.insert(f).second) ro.formats.push_back(f);
    }
    if (std::all_of(ro.formats.begin(), ro.formats.end(), [](const std::string& f) { return f == "png"; }))
      throw core::InputError("--format png: give a mesh format beside it (e.g. --format msh,png)");
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    ro.jobs = o->jobs > 0 ? o->jobs : static_cast<int>(cores);
    ro.threads_per_job = std::max(1, static_cast<int>(cores) / ro.jobs);
    ro.memory_limit_mib = o->memory_limit.empty() ? 0.8 * batch::available_memory_mib() : parse_memory(o->memory_limit);
    ro.timeout_s = o->timeout_s;
    ro.force = o->force;
    ro.quiet = core::log_level() == core::LogLevel::error;
    ro.terminal = !ro.quiet && ::isatty(2);
    ro.executable = batch::self_executable();

    // Inputs, then the options of every distinct manifest line, checked before any tree starts.
    std::vector<InputSpec> inputs;
    for (const auto& in : o->inputs) expand(in, {}, "command line", inputs);
    for (const auto& m : o->manifests) read_manifest(m, inputs, 0);
    std::map<std::vector<std::string>, std::string> checked;  // options -> where first seen
    try {
      check_mesh_args(o->mesh_args, ro.formats);
    } catch (const CLI::ParseError& e) {
      throw core::InputError(std::string("mesh options: ") + e.what());
    }
    probe_mesh_options(ro.executable, o->mesh_args, ro.formats, fs::path(ro.outdir) / (".batch-probe-" + std::to_string(::getpid())));
    checked[o->mesh_args] = "command line";
    for (auto& in : inputs) {
      std::vector<std::string> args = o->mesh_args;
      args.insert(args.end(), in.args.begin(), in.args.end());
      in.args = args;
      if (checked.count(args)) continue;
      for (const auto& [name, why] : owned_mesh_options())
        if (std::find(args.begin(), args.end(), name) != args.end())
          throw core::InputError(in.where + ": " + name + " is not a batch option: " + why);
      try {
        check_mesh_args(args, ro.formats);
      } catch (const CLI::ParseError& e) {
        throw core::InputError(in.where + ": mesh options: " + e.what());
      }
      checked[args] = in.where;
    }
    for (const auto& [args, where] : checked) {
        if (args == o->mesh_args) continue;
        try {
          probe_mesh_options(ro.executable, args, ro.formats, fs::path(ro.outdir) / (".batch-probe-" + std::to_string(::getpid())));
        } catch (const core::InputError& e) {
          throw core::InputError(where + ": " + e.what());
        }
      }

    // Jobs: every tree of every input (a file that cannot be read is one failed job).
    const auto stems = unique_stems(inputs);
    std::vector<batch::Job> jobs;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      batch::Job base;
      base.input = inputs[i].path;
      base.args = inputs[i].args;
      try {
        const InputOptions io = input_options_of(inputs[i].path, inputs[i].args);
        base.input_hash = batch::hash_file(inputs[i].path);
        // An MTG's dressing file beside it (its units) is part of the input.
        const fs::path drf = fs::path(inputs[i].path).replace_extension(".drf");
        std::error_code ec;
        if (fs::is_regular_file(drf, ec)) base.input_hash += "+" + batch::hash_file(drf.string());
        const auto trees = load_trees(io);
        for (std::size_t k = 0; k < trees.size(); ++k) {
          batch::Job job = base;
          job.tree = static_cast<int>(k);
          job.name = stems[i] + "_" + std::to_string(k);
          const auto stats = skeleton::compute_stats(trees[k]);
          job.nodes = stats.nodes;
          job.joints = stats.joints;
          job.memory_mib = estimate_memory_mib(stats.joints, stats.nodes);
          jobs.push_back(std::move(job));
        }
        if (trees.empty()) throw core::InputError(inputs[i].path, 0, "the file holds no tree");
      } catch (const core::Error& e) {
        batch::Job job = base;
        job.name = stems[i];
        job.read_error = e.what();
        jobs.push_back(std::move(job));
      }
    }
    if (o->plan) {
      nlohmann::json plan = nlohmann::json::array();
      std::vector<std::size_t> order(jobs.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return jobs[a].memory_mib > jobs[b].memory_mib; });
      for (std::size_t i : order) {
        const auto& j = jobs[i];
        nlohmann::json e = {{"name", j.name},   {"input", j.input},   {"tree", j.tree},
                            {"nodes", j.nodes}, {"joints", j.joints}, {"memory_mib", std::ceil(j.memory_mib)},
                            {"args", j.args},   {"input_args", input_args_of(j.args)},
                            {"input_hash", j.input_hash}};
        if (j.tree < 0) e["error"] = j.read_error;
        plan.push_back(e);
      }
      std::cout << nlohmann::json{{"jobs", plan}, {"formats", ro.formats}}.dump(2) << "\n";
      return 0;
    }
    bool interrupted = false;
    const auto results = batch::run_jobs(jobs, ro, interrupted);
    batch::write_summary(jobs, results, ro, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (interrupted) {
      std::cerr << "arbormesh: error: batch interrupted; the trees not done are left for a rerun\n";
      return 130;
    }
    const bool all_ok = std::all_of(results.begin(), results.end(),
                                    [](const batch::Result& r) { return r.status == "meshed" || r.status == "done before"; });
    return all_ok ? 0 : 2;
  };
}

}  // namespace arbormesh::app
