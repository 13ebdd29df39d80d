#pragma once
// Options as data: what `arbormesh params` lists, what `--config FILE` sets and what the report
// and the parts sidecar record as the effective configuration. Everything is read off the
// subcommand's own CLI11 options (names, groups, types, defaults, validators), so an option
// added to a command is listed, configurable and recorded without a second table; only its unit
// is kept here (option_unit), and `params` shows a missing one as "?" (the tests fail on it).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace arbormesh::app {

/// The arbormesh version (project(VERSION) in the top CMakeLists.txt).
const char* version();

/// One option of a subcommand, as `params` shows it and a config file sets it.
struct OptionSpec {
  std::string key;          ///< long name without dashes: the config key ("segments-per-circumference")
  std::string flags;        ///< as --help shows them: "-o,--output"
  std::string group;        ///< the --help group ("Sizing")
  std::string table;        ///< the config table of the group ("sizing")
  std::string type;         ///< "number", "integer", "string", "boolean" (a flag) or "list" (of strings)
  std::string unit;         ///< option_unit(key); "" when unknown
  std::string description;  ///< the --help text
  nlohmann::json default_value;  ///< typed; null when the option has none
  bool configurable = true;      ///< false for the files a run writes and --config itself
  CLI::Option* option = nullptr;
};

/// The unit (or kind of value) of an option by its key: "degrees", "input length unit",
/// "points per ring", "file", "-" (a choice or a pure number), ...; "" for an unknown key.
std::string option_unit(const std::string& key);

/// The named options of a subcommand in --help order (not --help itself, not positionals).
std::vector<OptionSpec> describe_options(CLI::App& command);

/// Sets the options of `command` from a TOML (.toml) or JSON (.json) file, or from the
/// "configuration" of an arbormesh report or parts sidecar. Keys are option names without
/// dashes ('_' for '-' accepted), at the top level or in the table of their group. Options
/// given on the command line (already parsed) keep their value. Values go through the
/// options' own validators.
/// @throws core::InputError `FILE:LINE: key: what is wrong` for a file that cannot be read or
///         parsed, an unknown key or table, a value of the wrong type or out of range, a key
///         set twice or a key that names an output file
void apply_config_file(CLI::App& command, const std::string& path);

/// The configurable options' current values (command line, config file or default), as
/// {table: {key: value}}.
nlohmann::json effective_configuration(CLI::App& command);

/// The same as a TOML file that --config reads back, with each option's description and unit
/// as a comment. `title` is the first comment line.
std::string configuration_toml(CLI::App& command, const std::string& title);

}  // namespace arbormesh::app
