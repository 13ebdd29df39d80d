// arbormesh: tree skeletons to finite-element meshes. This file only parses the command line,
// runs the chosen subcommand and maps errors to exit statuses (0 ok, 1 bad usage or input,
// 2 meshing failed).

#include <CLI/CLI.hpp>
#include <iostream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/progress.h"
#include "commands.h"
#include "config.h"

int main(int argc, char** argv) {
  using namespace arbormesh;
  CLI::App app{
      "arbormesh: turn a tree (MTG, SWC, QSM cylinders, treetools, a laser scan) into a tagged finite-element mesh"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", std::string("arbormesh ") + app::version());
  bool quiet = false;
  int verbose = 0;
  app.fallthrough();  // -q and -v work before or after the subcommand
  app.add_flag("-q,--quiet", quiet, "Print errors only; no progress bars");
  app.add_flag("-v,--verbose", verbose, "More messages (-vv for debug)");
  app.footer(
      "Examples:\n"
      "  arbormesh check walnut.mtg\n"
      "  arbormesh convert walnut.mtg -o walnut.swc\n"
      "  arbormesh mesh walnut.mtg -o walnut.msh -o walnut.vtu --report walnut.json\n"
      "  arbormesh batch plot/ -o meshes --format msh,inp\n"
      "  arbormesh skeleton scan.las -o tree.swc --classified labels.ply   # a laser scan's trees\n"
      "  arbormesh params                 # every option, its default and unit\n"
      "Run 'arbormesh COMMAND --help' for the options of a command.");
  std::vector<app::CommandRunner> commands = {app::add_check_command(app), app::add_convert_command(app),
                                              app::add_mesh_command(app), app::add_batch_command(app),
                                              app::add_skeleton_command(app)};
  commands.push_back(app::add_params_command(app));  // after the others: it lists their options
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error is status 1, as DESIGN.md fixes.
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;
  }
  core::set_log_level(quiet ? core::LogLevel::error
                            : verbose >= 2 ? core::LogLevel::debug
                            : verbose == 1 ? core::LogLevel::info
                                           : core::LogLevel::warning);
  core::set_progress_enabled(!quiet);
  core::set_progress_lines(!quiet);  // a non-terminal gets one line per stage
  try {
    for (auto& run : commands) {
      const int status = run();
      if (status >= 0) return status;
    }
    return 1;
  } catch (const core::InputError& e) {
    std::cerr << "arbormesh: error: " << e.what() << "\n";
    return 1;
  } catch (const core::OutputError& e) {
    std::cerr << "arbormesh: error: " << e.what() << "\n";
    return 1;
  } catch (const core::MeshingError& e) {
    std::cerr << "arbormesh: error: meshing failed: " << e.what() << "\n";
    return 2;
  } catch (const core::Error& e) {
    std::cerr << "arbormesh: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "arbormesh: error: out of memory\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "arbormesh: error: " << e.what() << "\n";
    return 2;
  }
}
