// The cloud-to-skeleton stage (paper §3) against synthetic scans of known trees
// (examples/synthetic_scan.h): isolation, wood classification, skeleton geometry, determinism.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/cloud_io.h"
#include "arbormesh/skeleton/cloud_skeleton.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/regularize.h"
#include "arbormesh/skeleton/validate.h"
#include "lsystem_tree.h"
#include "synthetic_scan.h"
#include "test_helpers.h"

namespace {

using namespace arbormesh;

examples::SyntheticScan make_scan(int trees, int joints, const examples::ScanOptions& scan_options = {}) {
  std::vector<skeleton::Tree> grown;
  std::vector<Eigen::Vector3d> positions;
  for (int t = 0; t < trees; ++t) {
    examples::LSystemOptions o;
    o.joints = joints;
    o.seed = 11 + static_cast<unsigned>(t);
    grown.push_back(examples::generate_lsystem_tree(o));
    positions.emplace_back(5.0 * t, 0.8 * (t % 2), 0.0);
  }
  return examples::scan_trees(grown, positions, scan_options);
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double distance_to_tree(const Eigen::Vector3d& p, const skeleton::Tree& tree) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& node : tree.nodes)
    best = std::min(best, node.parent >= 0
                              ? segment_distance(p, node.position, tree.nodes[static_cast<std::size_t>(node.parent)].position)
                              : (p - node.position).norm());
  return best;
}

// For each truth tree, the found tree whose trunk is nearest (-1 when none within 1 m).
std::vector<int> match_trees(const examples::SyntheticScan& scan, const skeleton::CloudSkeleton& found) {
  std::vector<int> match;
  for (const auto& truth : scan.trees) {
    const Eigen::Vector2d root = truth.nodes[static_cast<std::size_t>(truth.root)].position.head<2>();
    int best = -1;
    double best_d = 1.0;
    for (std::size_t f = 0; f < found.summaries.size(); ++f) {
      const double d = (found.summaries[f].position.head<2>() - root).norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(f);
      }
    }
    match.push_back(best);
  }
  return match;
}

struct Accuracy {
  double wrong_tree = 0, precision = 0, recall = 0, length_recovered = 0, median_radius_error = 0;
};

Accuracy measure(const examples::SyntheticScan& scan, const skeleton::CloudSkeleton& found,
                 const std::vector<int>& match) {
  Accuracy a;
  std::size_t given = 0, wrong = 0, predicted_wood = 0, true_positive = 0, truth_wood = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    const int truth = scan.tree_of_point[i];
    const int tree = found.tree_of_point[i];
    if (truth >= 0 && scan.wood_of_point[i]) ++truth_wood;
    if (tree < 0) continue;
    if (truth >= 0) {
      ++given;
      if (match[static_cast<std::size_t>(truth)] != tree) ++wrong;
    }
    if (found.label_of_point[i] == 1) {
      ++predicted_wood;
      if (scan.wood_of_point[i]) ++true_positive;
    }
  }
  a.wrong_tree = static_cast<double>(wrong) / static_cast<double>(std::max<std::size_t>(given, 1));
  a.precision = static_cast<double>(true_positive) / static_cast<double>(std::max<std::size_t>(predicted_wood, 1));
  a.recall = static_cast<double>(true_positive) / static_cast<double>(std::max<std::size_t>(truth_wood, 1));
  // Length of orders 0-1 within two radii of the found skeleton, sampled every centimetre.
  double total = 0, recovered = 0;
  std::vector<double> radius_errors;
  for (std::size_t t = 0; t < scan.trees.size(); ++t) {
    const skeleton::Tree& truth = scan.trees[t];
    if (match[t] < 0) continue;
    const skeleton::Tree& tree = found.trees[static_cast<std::size_t>(match[t])];
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const auto& node = truth.nodes[i];
      if (node.parent < 0 || std::stoi(truth.attribute(static_cast<int>(i), "branch_order")) > 1) continue;
      const auto& parent = truth.nodes[static_cast<std::size_t>(node.parent)];
      const double length = (node.position - parent.position).norm();
      const int steps = std::max(1, static_cast<int>(length / 0.01));
      for (int s = 0; s < steps; ++s) {
        const double f = (s + 0.5) / steps;
        const Eigen::Vector3d p = parent.position + f * (node.position - parent.position);
        const double r = parent.radius + f * (node.radius - parent.radius);
        total += length / steps;
        if (distance_to_tree(p, tree) <= 2 * r) recovered += length / steps;
      }
    }
    // Each skeleton node against the truth segment nearest to it (when within two radii).
    for (const auto& node : tree.nodes) {
      double best = std::numeric_limits<double>::infinity(), r_truth = 0;
      for (const auto& tn : truth.nodes) {
        if (tn.parent < 0) continue;
        const auto& tp = truth.nodes[static_cast<std::size_t>(tn.parent)];
        const double d = segment_distance(node.position, tp.position, tn.position);
        if (d < best) {
          best = d;
          r_truth = 0.5 * (tn.radius + tp.radius);
        }
      }
      if (best <= 2 * r_truth) radius_errors.push_back(std::abs(node.radius - r_truth) / r_truth);
    }
  }
  a.length_recovered = recovered / std::max(total, 1e-12);
  if (!radius_errors.empty()) {
    std::nth_element(radius_errors.begin(), radius_errors.begin() + static_cast<std::ptrdiff_t>(radius_errors.size() / 2),
                     radius_errors.end());
    a.median_radius_error = radius_errors[radius_errors.size() / 2];
  }
  return a;
}

void expect_accurate(const examples::SyntheticScan& scan, const skeleton::CloudSkeleton& found) {
  const std::vector<int> match = match_trees(scan, found);
  ASSERT_EQ(found.trees.size(), scan.trees.size());
  for (std::size_t t = 0; t < match.size(); ++t) EXPECT_GE(match[t], 0) << "truth tree " << t << " not found";
  const Accuracy a = measure(scan, found, match);
  std::cout << "wrong tree " << a.wrong_tree << ", wood precision " << a.precision << ", recall " << a.recall
            << ", orders 0-1 recovered " << a.length_recovered << ", median radius error " << a.median_radius_error
            << '\n';
  EXPECT_LE(a.wrong_tree, 0.01);
  EXPECT_GE(a.precision, 0.9);
  EXPECT_GE(a.recall, 0.8);
  EXPECT_GE(a.length_recovered, 0.9);
  EXPECT_LE(a.median_radius_error, 0.15);
  for (const auto& tree : found.trees) {
    ASSERT_GE(tree.root, 0);
    for (std::size_t i = 0; i < tree.size(); ++i) {
      EXPECT_GT(tree.nodes[i].radius, 0.0);
      if (static_cast<int>(i) != tree.root) {
        EXPECT_GE(tree.nodes[i].parent, 0);
      }
    }
    EXPECT_EQ(skeleton::preorder(tree).size(), tree.size()) << "every node reachable from the root";
    EXPECT_NO_THROW(skeleton::check_tree_invariants(tree));
    skeleton::Tree copy = tree;
    EXPECT_EQ(skeleton::merge_coincident_nodes(copy), 0u);
    // The existing regularization takes it as it takes any read tree.
    EXPECT_GT(skeleton::regularize_tree(tree, skeleton::RegularizeOptions{}).size(), 1u);
  }
}

TEST(CloudSkeleton, ThreeTreesSideBySide) {
  const examples::SyntheticScan scan = make_scan(3, 12);
  const skeleton::CloudSkeleton found = skeleton::skeletonize_cloud(scan.cloud);
  for (const auto& note : found.notes) std::cout << note << '\n';
  expect_accurate(scan, found);
  EXPECT_GT(found.ground_points, 0u);
}

TEST(CloudSkeleton, SparsityAloneWithoutIntensity) {
  examples::ScanOptions o;
  o.intensity = false;
  const examples::SyntheticScan scan = make_scan(2, 8, o);
  const skeleton::CloudSkeleton found = skeleton::skeletonize_cloud(scan.cloud);
  for (const auto& s : found.summaries) EXPECT_FALSE(s.used_intensity);
  bool said = false;
  for (const auto& note : found.notes) said = said || note.find("no intensity: sparsity alone") != std::string::npos;
  EXPECT_TRUE(said);
  expect_accurate(scan, found);
}

// A pole leaning at 45 degrees through the trunk slice is no trunk: one tree is found, and
// the pole's points, reachable from no trunk, are dropped.
TEST(CloudSkeleton, LeaningPoleIsNoTrunk) {
  examples::LSystemOptions o;
  o.joints = 6;
  skeleton::Tree pole;
  pole.unit = "m";
  pole.nodes.resize(2);
  pole.nodes[0].position = Eigen::Vector3d(0, 0, 0.3);
  pole.nodes[1].position = Eigen::Vector3d(2.0, 0, 2.3);
  pole.nodes[0].radius = pole.nodes[1].radius = 0.06;
  pole.nodes[1].parent = 0;
  pole.nodes[0].children = {1};
  pole.root = 0;
  const examples::SyntheticScan scan =
      examples::scan_trees({examples::generate_lsystem_tree(o), pole}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(3, 0, 0)}, {});
  const skeleton::CloudSkeleton found = skeleton::skeletonize_cloud(scan.cloud);
  ASSERT_EQ(found.trees.size(), 1u);
  EXPECT_LT((found.summaries[0].position.head<2>()).norm(), 0.2);
  std::size_t pole_points = 0, pole_given = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i)
    if (scan.tree_of_point[i] == 1) {
      ++pole_points;
      if (found.tree_of_point[i] >= 0) ++pole_given;
    }
  EXPECT_GT(pole_points, 1000u);
  EXPECT_EQ(pole_given, 0u);
  EXPECT_GE(static_cast<double>(found.dropped_points), 0.99 * static_cast<double>(pole_points));
}

// The same cloud gives the same skeletons and labels, on one thread as on all of them.
TEST(CloudSkeleton, Deterministic) {
  const examples::SyntheticScan scan = make_scan(2, 6);
  const skeleton::CloudSkeleton a = skeleton::skeletonize_cloud(scan.cloud);
  const skeleton::CloudSkeleton b = [&] {  // on one thread
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    return skeleton::skeletonize_cloud(scan.cloud);
  }();
  EXPECT_EQ(a.tree_of_point, b.tree_of_point);
  EXPECT_EQ(a.label_of_point, b.label_of_point);
  EXPECT_EQ(a.cluster_of_point, b.cluster_of_point);
  ASSERT_EQ(a.trees.size(), b.trees.size());
  for (std::size_t t = 0; t < a.trees.size(); ++t) {
    ASSERT_EQ(a.trees[t].size(), b.trees[t].size());
    for (std::size_t i = 0; i < a.trees[t].size(); ++i) {
      EXPECT_EQ(a.trees[t].nodes[i].position, b.trees[t].nodes[i].position);
      EXPECT_EQ(a.trees[t].nodes[i].radius, b.trees[t].nodes[i].radius);
      EXPECT_EQ(a.trees[t].nodes[i].parent, b.trees[t].nodes[i].parent);
    }
  }
}

TEST(CloudSkeleton, BadOptionsAndTinyClouds) {
  skeleton::PointCloud cloud;
  cloud.path = "tiny.xyz";
  cloud.points.assign(5, Eigen::Vector3d::Zero());
  EXPECT_THROW(skeleton::skeletonize_cloud(cloud), core::InputError);
  skeleton::CloudSkeletonOptions o;
  o.neighbours = 20;
  try {
    skeleton::validate_cloud_skeleton_options(o);
    FAIL() << "neighbours 20 accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neighbours"), std::string::npos);
  }
  const examples::SyntheticScan scan = make_scan(1, 2);
  cloud = scan.cloud;
  cloud.points[7].x() = std::nan("");
  EXPECT_THROW(skeleton::skeletonize_cloud(cloud), core::InputError);
}

// Figures compared between a skeleton made from a cloud and a QSM of the same tree. Branch
// orders by the same rule on both: at each node the child carrying the longest subtree
// continues the parent's order, the others start the next one.
struct TreeFigures {
  double height = 0, diameter_130 = 0, length_orders_01 = 0;
};

TreeFigures tree_figures(const skeleton::Tree& tree, double ground_z) {
  const std::vector<int> order_of_preorder = skeleton::preorder(tree);
  std::vector<double> below(tree.size(), 0.0);  // length of each node's subtree
  for (auto it = order_of_preorder.rbegin(); it != order_of_preorder.rend(); ++it) {
    const auto& node = tree.nodes[static_cast<std::size_t>(*it)];
    if (node.parent >= 0)
      below[static_cast<std::size_t>(node.parent)] +=
          below[static_cast<std::size_t>(*it)] +
          (node.position - tree.nodes[static_cast<std::size_t>(node.parent)].position).norm();
  }
  std::vector<int> order(tree.size(), 0);
  for (int i : order_of_preorder) {
    const auto& node = tree.nodes[static_cast<std::size_t>(i)];
    int main = -1;
    double longest = -1;
    for (int c : node.children) {
      const double l = below[static_cast<std::size_t>(c)] + (tree.nodes[static_cast<std::size_t>(c)].position - node.position).norm();
      if (l > longest) {
        longest = l;
        main = c;
      }
    }
    for (int c : node.children) order[static_cast<std::size_t>(c)] = order[static_cast<std::size_t>(i)] + (c == main ? 0 : 1);
  }
  TreeFigures f;
  const double breast = ground_z + 1.3;
  for (std::size_t i = 0; i < tree.size(); ++i) {
    const auto& node = tree.nodes[i];
    f.height = std::max(f.height, node.position.z() - ground_z);
    if (node.parent < 0 || order[i] > 1) continue;
    const auto& parent = tree.nodes[static_cast<std::size_t>(node.parent)];
    f.length_orders_01 += (node.position - parent.position).norm();
    if (order[i] == 0 && f.diameter_130 == 0 && (parent.position.z() - breast) * (node.position.z() - breast) <= 0 &&
        node.position.z() != parent.position.z()) {
      const double t = (breast - parent.position.z()) / (node.position.z() - parent.position.z());
      f.diameter_130 = 2 * (parent.radius + t * (node.radius - parent.radius));
    }
  }
  return f;
}

// A real cloud against the QSM of the same tree: trunk diameter at 1.3 m within 10%, height
// within 5%, total length of orders 0-1 within 25%. The cloud's heights are above the ground
// skeletonize_cloud found, the QSM's above its lowest node.
void compare_with_qsm(const std::string& cloud_file, const std::string& qsm_file) {
  const std::string cloud_path = test::data_file(cloud_file), qsm_path = test::data_file(qsm_file);
  if (cloud_path.empty() || qsm_path.empty()) GTEST_SKIP() << cloud_file << " or " << qsm_file << " not in ../shared/data";
  const skeleton::PointCloud cloud = skeleton::read_point_cloud(cloud_path);
  const skeleton::CloudSkeleton found = skeleton::skeletonize_cloud(cloud);
  for (const auto& note : found.notes) std::cout << note << '\n';
  ASSERT_FALSE(found.trees.empty());
  std::size_t main = 0;
  for (std::size_t t = 0; t < found.summaries.size(); ++t)
    if (found.summaries[t].points > found.summaries[main].points) main = t;
  const std::vector<skeleton::Tree> qsm = skeleton::read_trees(qsm_path);
  ASSERT_FALSE(qsm.empty());
  double qsm_base = std::numeric_limits<double>::infinity();
  for (const auto& node : qsm.front().nodes) qsm_base = std::min(qsm_base, node.position.z());
  const TreeFigures got = tree_figures(found.trees[main], found.summaries[main].position.z());
  const TreeFigures want = tree_figures(qsm.front(), qsm_base);
  std::cout << "cloud: height " << got.height << ", diameter at 1.3 m " << got.diameter_130 << ", orders 0-1 "
            << got.length_orders_01 << "; QSM: " << want.height << ", " << want.diameter_130 << ", "
            << want.length_orders_01 << '\n';
  EXPECT_NEAR(got.diameter_130, want.diameter_130, 0.10 * want.diameter_130);
  EXPECT_NEAR(got.height, want.height, 0.05 * want.height);
  EXPECT_NEAR(got.length_orders_01, want.length_orders_01, 0.25 * want.length_orders_01);
}

TEST(CloudSkeletonRealPair, ArchiTree1AgainstTreeQSM) {
  compare_with_qsm("clouds/aRchi_Tree_1_point_cloud.las", "qsm/aRchi_Tree_1_TreeQSM.txt");
}

TEST(CloudSkeletonRealPair, RTwigAgainstItsQSM) { compare_with_qsm("clouds/rTwig_cloud.txt", "qsm/rTwig_QSM.csv"); }

}  // namespace
