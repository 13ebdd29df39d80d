// arbormesh-lsystem: writes a synthetic L-system tree (see lsystem_tree.h) as MTG, SWC or a
// treetools file, for demos, tests and benchmarks.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/tree.h"
#include "arbormesh/skeleton/validate.h"
#include "lsystem_tree.h"

namespace {

using arbormesh::examples::LSystemOptions;

/// Declares every LSystemOptions field as an option, with its default shown in --help.
void add_generator_options(CLI::App& app, LSystemOptions& o) {
  app.add_option("--joints,-j", o.joints, "Exact number of branching nodes (0..100000)")->capture_default_str();
  app.add_option("--seed,-s", o.seed, "Random seed; the same seed gives the same tree")->capture_default_str();
  app.add_option("--children-min", o.children_min, "Fewest children of a branching node (2..5)")
      ->capture_default_str();
  app.add_option("--children-max", o.children_max, "Most children of a branching node (children-min..5)")
      ->capture_default_str();
  app.add_option("--trunk-radius", o.trunk_radius, "Trunk radius at the root [unit]")->capture_default_str();
  app.add_option("--trunk-length", o.trunk_length, "Trunk length up to the first branching node [unit]")
      ->capture_default_str();
  app.add_option("--internode-length", o.internode_length,
                 "Length of an internode as thick as the trunk [unit]; thinner ones are shorter")
      ->capture_default_str();
  app.add_option("--length-exponent", o.length_exponent,
                 "Internode length ~ (radius/trunk radius)^this (0..2)")
      ->capture_default_str();
  app.add_option("--curvature", o.curvature, "Largest random bend per internode segment [radians] (0..1)")
      ->capture_default_str();
  app.add_option("--branch-angle", o.branch_angle, "Angle of a lateral to its parent axis [degrees] (0..120)")
      ->capture_default_str();
  app.add_option("--branch-angle-jitter", o.branch_angle_jitter,
                 "Random spread added to the branch angle, +- [degrees] (0..60)")
      ->capture_default_str();
  app.add_option("--divergence", o.divergence_angle,
                 "Phyllotactic divergence between successive laterals [degrees]")
      ->capture_default_str();
  app.add_option("--apical-dominance", o.apical_dominance,
                 "Share of the parent's cross-section kept by the apical child (0..0.95]")
      ->capture_default_str();
  app.add_option("--radius-jitter", o.radius_jitter, "Random spread of the laterals' area shares (0..0.9)")
      ->capture_default_str();
  app.add_option("--short-internodes", o.short_internode_fraction,
                 "Fraction of internodes between joints made very short, forcing joint merging (0..1)")
      ->capture_default_str();
  app.add_option("--short-length", o.short_internode_factor,
                 "Length of a short internode [multiples of its radius] (0..10]")
      ->capture_default_str();
  app.add_option("--nodes-per-internode", o.nodes_per_internode,
                 "Intermediate nodes along each internode, making it a curved polyline (0..50)")
      ->capture_default_str();
  app.add_option("--gravitropism", o.gravitropism,
                 "Pull of each segment towards +z (>0, branches turn up) or -z (<0, they droop) (-1..1)")
      ->capture_default_str();
  app.add_option("--unit", o.unit, "Unit of all lengths and radii, written into the file (m, cm, mm, ...)")
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes a synthetic tree grown by a parametric L-system: an exact number of branching "
               "nodes, da Vinci radii (parent r^2 = sum of children r^2), spiral phyllotaxis, curved "
               "internodes and a share of very short internodes between joints."};
  LSystemOptions options;
  std::vector<std::string> outputs;
  bool quiet = false;
  app.add_option("-o,--output", outputs,
                 "Output file(s); format from the extension: .mtg, .swc, .txt/.csv (treetools)")
      ->required();
  add_generator_options(app, options);
  app.add_flag("-q,--quiet", quiet, "Do not print what was written");
  app.footer(
      "Lengths and radii are in --unit (default metres); angles in degrees except --curvature.\n"
      "Examples:\n"
      "  arbormesh-lsystem -o tree.mtg --joints 50 --seed 3\n"
      "  arbormesh-lsystem -o big.swc -o big.mtg --joints 10000 --seed 1 --children-max 4\n"
      "  arbormesh-lsystem -o weeping.swc --joints 200 --gravitropism -0.05 --branch-angle 60");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; the project's contract is exit status 1 for bad usage.
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    const arbormesh::skeleton::Tree tree = arbormesh::examples::generate_lsystem_tree(options);
    arbormesh::skeleton::check_tree_invariants(tree);
    const arbormesh::skeleton::TreeStats stats = arbormesh::skeleton::compute_stats(tree);
    for (const std::string& out : outputs) {
      for (const std::string& written : arbormesh::skeleton::write_trees(out, {tree}))
        if (!quiet)
          std::cout << written << ": " << stats.nodes << " nodes, " << stats.joints << " joints, "
                    << stats.tips << " tips, height " << stats.height << " " << tree.unit << "\n";
    }
  } catch (const arbormesh::core::InputError& e) {
    std::cerr << "arbormesh-lsystem: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "arbormesh-lsystem: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
