// arbormesh-scan: a synthetic laser scan of L-system trees side by side (synthetic_scan.h),
// written as a text cloud `x y z intensity`, and optionally turned into skeletons here with
// the seconds of each stage (bench/bench_cloud.sh).

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/cloud_skeleton.h"
#include "lsystem_tree.h"
#include "synthetic_scan.h"

int main(int argc, char** argv) {
  using namespace arbormesh;
  CLI::App app{"Synthetic laser scan of L-system trees side by side, with the truth per point.\n"
               "Example: arbormesh-scan --trees 3 --joints 20 -o scan.txt"};
  int trees = 3;
  double gap = 6.0;
  examples::LSystemOptions tree_options;
  examples::ScanOptions scan_options;
  std::string output, truth;
  bool skeletonize = false;
  app.add_option("--trees", trees, "Trees in a row (1..1000)")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--gap", gap, "Distance between neighbouring trees [m]")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--joints,-j", tree_options.joints, "Branching nodes per tree (0..100000)")->capture_default_str();
  app.add_option("--seed,-s", scan_options.seed, "Random seed of the scan; tree i grows from seed + i")
      ->capture_default_str();
  app.add_option("--spacing", scan_options.wood_spacing, "Point spacing on the bark at the ground [m]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--leaf-points", scan_options.leaf_points_per_length,
                 "Leaf points per metre of terminal internode")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("-o,--output", output, "Text cloud to write: x y z intensity per line");
  app.add_option("--truth", truth, "Text file to write: tree (-1 ground), wood (1/0), segment node per point");
  app.add_flag("--skeletonize", skeletonize, "Run the cloud-to-skeleton stage and print seconds per stage");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<skeleton::Tree> grown;
    std::vector<Eigen::Vector3d> positions;
    for (int t = 0; t < trees; ++t) {
      tree_options.seed = scan_options.seed + static_cast<unsigned>(t);
      grown.push_back(examples::generate_lsystem_tree(tree_options));
      positions.emplace_back(gap * t, 0.0, 0.0);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const examples::SyntheticScan scan = examples::scan_trees(grown, positions, scan_options);
    const double generation = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << scan.cloud.size() << " points (" << generation << " s)\n";
    if (!output.empty()) {
      std::ofstream out(output);
      char line[160];
      for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
        const auto& p = scan.cloud.points[i];
        std::snprintf(line, sizeof line, "%.5f %.5f %.5f %.4f\n", p.x(), p.y(), p.z(), scan.cloud.intensity[i]);
        out << line;
      }
      if (!out) throw core::OutputError(output, "cannot write");
    }
    if (!truth.empty()) {
      std::ofstream out(truth);
      for (std::size_t i = 0; i < scan.cloud.size(); ++i)
        out << scan.tree_of_point[i] << ' ' << scan.wood_of_point[i] << ' ' << scan.node_of_point[i] << '\n';
      if (!out) throw core::OutputError(truth, "cannot write");
    }
    if (skeletonize) {
      const skeleton::CloudSkeleton result = skeleton::skeletonize_cloud(scan.cloud);
      double total = 0;
      for (const auto& [stage, seconds] : result.stage_seconds) {
        std::cout << "stage " << stage << ' ' << seconds << '\n';
        total += seconds;
      }
      std::cout << "stage total " << total << '\n';
      std::cout << "trees " << result.trees.size() << '\n';
      for (const auto& note : result.notes) std::cout << "note " << note << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "arbormesh-scan: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
