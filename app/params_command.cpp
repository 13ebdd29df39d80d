// `arbormesh params`: every option of mesh (and what check and convert add) with its default and
// unit, grouped as --help groups them; --json for programs, --toml for a config file to edit.

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"
#include "commands.h"
#include "config.h"

namespace arbormesh::app {
namespace {

struct ParamsOptions {
  bool json = false;
  bool toml = false;
  std::string config;
};

const char* kCommands[] = {"mesh", "check", "convert"};

std::string value_text(const nlohmann::json& v) {
  if (v.is_null()) return "(none)";
  if (v.is_string()) return v.get<std::string>().empty() ? "\"\"" : v.get<std::string>();
  if (v.is_array() && v.empty()) return "[]";
  return v.dump();
}

/// `text` wrapped at `width` columns, every line indented by `indent` spaces.
std::string wrap(const std::string& text, std::size_t indent, std::size_t width) {
  std::istringstream words(text);
  std::string out, line, w;
  while (words >> w) {
    if (!line.empty() && indent + line.size() + 1 + w.size() > width) {
      out += std::string(indent, ' ') + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + w;
  }
  if (!line.empty()) out += std::string(indent, ' ') + line + "\n";
  return out;
}

/// One entry per option: flags, default, unit, then the description; with `headings`, each
/// --help group opens with its name and config table.
void print_options(std::ostream& out, const std::vector<OptionSpec>& specs, bool headings) {
  std::string group = "\x1f";
  for (const auto& s : specs) {
    if (headings && s.group != group) {
      group = s.group;
      out << "\n" << group << "   [" << s.table << "]\n";
    }
    std::string head = "  " + s.flags;
    head.resize(std::max<std::size_t>(head.size() + 2, 32), ' ');
    std::string def = value_text(s.default_value);
    head += def;
    head.resize(std::max<std::size_t>(head.size() + 2, 48), ' ');
    head += s.unit.empty() ? "?" : s.unit;
    if (!s.configurable) head += "   (command line only)";
    out << head << "\n" << wrap(s.description, 6, 110);
  }
}

nlohmann::json spec_json(const OptionSpec& s) {
  return {{"key", s.key},           {"flags", s.flags},
          {"group", s.group},       {"table", s.table},
          {"type", s.type},         {"default", s.default_value},
          {"unit", s.unit.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.unit)},
          {"description", s.description}, {"configurable", s.configurable}};
}

}  // namespace

CommandRunner add_params_command(CLI::App& app) {
  auto o = std::make_shared<ParamsOptions>();
  CLI::App* cmd = app.add_subcommand("params", "Print every option with its default and unit (mesh, check, convert)");
  cmd->add_flag("--json", o->json,
                "Print JSON: {\"version\", \"commands\": {\"mesh\": [{\"key\", \"flags\", \"group\", \"table\", \"type\", "
                "\"default\", \"unit\", \"description\", \"configurable\"}], \"check\": [...], \"convert\": [...]}}");
  cmd->add_flag("--toml", o->toml, "Print mesh's configuration as a TOML file for --config, each option commented");
  cmd->add_option("--config", o->config,
                  "Show the values of this config file (TOML, JSON, or an arbormesh report or .parts.json) over "
                  "the defaults; with --toml, the file to give --config to make that mesh again");
  cmd->footer(
      "A config file sets mesh's options by name without dashes, at the top level or in the [table] of their "
      "group; the command line wins over it.\n"
      "Examples:\n"
      "  arbormesh params\n"
      "  arbormesh params --toml > tree.toml            # edit, then: arbormesh mesh tree.mtg -o t.msh --config tree.toml\n"
      "  arbormesh params --config t.parts.json --toml  # the configuration that made t.msh");
  CLI::App* parent = &app;
  return [cmd, o, parent]() {
    if (!cmd->parsed()) return -1;
    if (o->json && o->toml) throw core::InputError("--json and --toml: give one of them");
    CLI::App* mesh = parent->get_subcommand("mesh");
    if (!o->config.empty()) apply_config_file(*mesh, o->config);
    if (o->toml) {
      std::cout << configuration_toml(*mesh, o->config.empty() ? "arbormesh mesh: the defaults"
                                                               : "arbormesh mesh: the configuration of " + o->config);
      return 0;
    }
    if (o->json) {
      nlohmann::json j;
      j["version"] = version();
      for (const char* name : kCommands) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& s : describe_options(*parent->get_subcommand(name))) {
          nlohmann::json e = spec_json(s);
          if (!o->config.empty() && std::string(name) == "mesh" && s.option->count() > 0) {
            nlohmann::json v = effective_configuration(*mesh)[s.table][s.key];
            e["value"] = v;
          }
          list.push_back(std::move(e));
        }
        j["commands"][name] = list;
      }
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::cout << "arbormesh " << version() << ": the options of 'arbormesh mesh', their defaults and units\n"
              << wrap("Set them on the command line or in a --config FILE (TOML or JSON): keys are the option names "
                      "without dashes, at the top level or in the [table] of their group; the command line wins "
                      "over the file. 'arbormesh params --toml' writes the defaults as a config file.",
                      0, 100);
    const auto mesh_specs = describe_options(*mesh);
    if (!o->config.empty()) {
      std::cout << "\nSet by " << o->config << ":\n";
      const nlohmann::json eff = effective_configuration(*mesh);
      for (const auto& s : mesh_specs)
        if (s.option->count() > 0) std::cout << "  " << s.key << " = " << value_text(eff[s.table][s.key]) << "\n";
    }
    print_options(std::cout, mesh_specs, true);
    std::set<std::pair<std::string, std::string>> in_mesh;
    for (const auto& s : mesh_specs) in_mesh.insert({s.flags, s.description});
    for (const char* name : {"check", "convert"}) {
      std::vector<OptionSpec> own;
      for (auto& s : describe_options(*parent->get_subcommand(name)))
        if (!in_mesh.count({s.flags, s.description})) own.push_back(std::move(s));
      std::cout << "\narbormesh " << name << ": the Input options above"
                << (own.empty() ? ", nothing else\n" : ", and:\n");
      print_options(std::cout, own, false);
    }
    return 0;
  };
}

}  // namespace arbormesh::app
