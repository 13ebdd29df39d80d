#pragma once
// The arbormesh subcommands. Each registers its options on the parent app and returns the
// function that runs it (returning the exit status).

#include <CLI/CLI.hpp>
#include <functional>

namespace arbormesh::app {

using CommandRunner = std::function<int()>;

/// `arbormesh check INPUT [--json]`: parse, validate, print statistics.
CommandRunner add_check_command(CLI::App& app);
/// `arbormesh convert INPUT -o OUT.{swc,csv,mtg}`: write the skeleton in another format.
CommandRunner add_convert_command(CLI::App& app);
/// `arbormesh mesh INPUT -o OUT...`: surfaces and volume meshes.
CommandRunner add_mesh_command(CLI::App& app);
/// `arbormesh params [--json|--toml] [--config FILE]`: every option of the other commands with
/// its default and unit. Add it after them: it reads their options off `app`.
CommandRunner add_params_command(CLI::App& app);
/// `arbormesh skeleton CLOUD -o tree.swc ...`: a laser scan's trees as skeletons (paper §3).
CommandRunner add_skeleton_command(CLI::App& app);
/// `arbormesh batch INPUTS... -o OUTDIR [mesh options]`: one process per tree, a summary, resumable.
CommandRunner add_batch_command(CLI::App& app);

}  // namespace arbormesh::app
