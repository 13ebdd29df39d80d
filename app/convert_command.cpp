#include <iostream>
#include <memory>

#include "arbormesh/core/log.h"
#include "arbormesh/skeleton/formats.h"
#include "commands.h"
#include "input_options.h"

namespace arbormesh::app {
namespace {
struct ConvertOptions {
  InputOptions input;
  std::vector<std::string> outputs;
};
}  // namespace

CommandRunner add_convert_command(CLI::App& app) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "Write a tree file's skeleton in another format");
  add_input_options(*cmd, opts->input);
  cmd->add_option("-o,--output", opts->outputs,
                  "Output file(s): .swc, .csv or .txt (treetools tree file), .mtg; several trees give "
                  "one .swc/.mtg per tree named with _<K>")
      ->required();
  cmd->footer(
      "Examples:\n"
      "  arbormesh convert walnut.mtg -o walnut.swc\n"
      "  arbormesh convert aRchi_Tree_1_TreeQSM.txt -o tree.mtg -o tree.csv");
  return [cmd, opts]() {
    if (!cmd->parsed()) return -1;
    const auto trees = load_trees(opts->input);
    for (const auto& out : opts->outputs)
      for (const auto& written : skeleton::write_trees(out, trees))
        core::log_info("convert", "wrote " + written);
    return 0;
  };
}

}  // namespace arbormesh::app
