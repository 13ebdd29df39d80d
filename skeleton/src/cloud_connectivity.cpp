// Paper §3.3, forming branch connectivity: the wood points binned by their distance to the
// root, clusters per bin by connectivity, each cluster's downward link by majority vote of its
// points' paths, and a node per cluster at its centre with the thickness of its points around
// the local direction.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cloud_stages.h"

namespace arbormesh::skeleton::cloud {

namespace {

struct Cluster {
  std::vector<Index> points;  // local indices of the wood subgraph
  double level = 0.0;         // smallest distance to the root of its points
  Index lowest = kNone;       // the point at that distance
  int parent = -1;
  std::vector<int> children;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Orthonormal u, v spanning the plane normal to d.
void plane_frame(const Eigen::Vector3d& d, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d a = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = d.cross(a).normalized();
  v = d.cross(u);
}

}  // namespace

Tree connect_clusters(const PointCloud& cloud, const NeighbourGraph& graph, const TreePoints& tree,
                      const std::vector<char>& wood, const CloudSkeletonOptions& o, std::vector<int>& cluster_of_local) {
  const SubGraph ws = select_points(cloud.size(), [&](Index g) {
    const Index v = tree.sub.local_of[g];
    return v != kNone && wood[v];
  });
  const auto n = static_cast<Index>(ws.global.size());
  std::vector<Index> sources;
  for (Index v : tree.root_points) sources.push_back(ws.local_of[tree.sub.global[v]]);
  const ShortestPaths paths = shortest_paths(graph, ws, sources);
  std::vector<long> bin(n, -1);
  for (Index v = 0; v < n; ++v)
    if (std::isfinite(paths.distance[v])) bin[v] = static_cast<long>(paths.distance[v] / tree.bin_width);
  int count = 0;
  std::vector<int> id = components(graph, ws, [&](Index v) { return bin[v] >= 0; },
                                   [&](Index a, Index b, float) { return bin[a] == bin[b]; }, &count);
  // The root points form one cluster, the root's.
  const int root_cluster = id[sources.front()];
  std::vector<char> at_root(static_cast<std::size_t>(count), 0);
  for (Index s : sources) at_root[static_cast<std::size_t>(id[s])] = 1;
  for (auto& x : id)
    if (x >= 0 && at_root[static_cast<std::size_t>(x)]) x = root_cluster;
  std::vector<Cluster> clusters(static_cast<std::size_t>(count));
  const std::vector<Index> order = order_by_distance(paths);
  // Each point's exit: the first cluster other than its own on its path to the root.
  std::vector<int> exit(n, -1);
  for (Index v : order) {
    if (id[v] < 0) continue;
    Cluster& c = clusters[static_cast<std::size_t>(id[v])];
    if (c.lowest == kNone) {
      c.lowest = v;
      c.level = paths.distance[v];
    }
    c.points.push_back(v);
    const Index p = paths.predecessor[v];
    if (p != kNone) exit[v] = id[p] != id[v] ? id[p] : exit[p];
  }
  // Downward link by majority vote among the clusters below (a lower level, which rules out
  // cycles); ties to the lower id. Failing that, the cluster its lowest point's path enters.
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    Cluster& cl = clusters[c];
    if (static_cast<int>(c) == root_cluster || cl.points.empty()) continue;
    std::vector<int> votes;
    for (Index v : cl.points)
      if (exit[v] >= 0 && clusters[static_cast<std::size_t>(exit[v])].level < cl.level) votes.push_back(exit[v]);
    std::sort(votes.begin(), votes.end());
    int best = -1;
    std::size_t best_count = 0;
    for (std::size_t i = 0; i < votes.size();) {
      std::size_t j = i;
      while (j < votes.size() && votes[j] == votes[i]) ++j;
      if (j - i > best_count) {
        best_count = j - i;
        best = votes[i];
      }
      i = j;
    }
    if (best < 0) best = id[paths.predecessor[cl.lowest]];
    cl.parent = best;
  }
  // Clusters too small to make a node join the cluster below them (parents come first in
  // order of level, so an alias always points to a kept cluster).
  std::vector<int> by_level;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    if (!clusters[c].points.empty()) by_level.push_back(static_cast<int>(c));
  std::stable_sort(by_level.begin(), by_level.end(), [&](int a, int b) {
    return clusters[static_cast<std::size_t>(a)].level < clusters[static_cast<std::size_t>(b)].level;
  });
  std::vector<int> alias(clusters.size(), -1), node_of(clusters.size(), -1);
  std::vector<int> kept;
  for (int c : by_level) {
    Cluster& cl = clusters[static_cast<std::size_t>(c)];
    if (c != root_cluster && cl.points.size() < o.min_cluster_points) {
      const int a = alias[static_cast<std::size_t>(cl.parent)];
      alias[static_cast<std::size_t>(c)] = a;
      auto& target = clusters[static_cast<std::size_t>(a)].points;
      target.insert(target.end(), cl.points.begin(), cl.points.end());
      cl.points.clear();
      continue;
    }
    alias[static_cast<std::size_t>(c)] = c;
    if (c != root_cluster) cl.parent = alias[static_cast<std::size_t>(cl.parent)];
    node_of[static_cast<std::size_t>(c)] = static_cast<int>(kept.size());
    kept.push_back(c);
  }
  auto centre = [&](Cluster& cl) {
    cl.centroid.setZero();
    for (Index v : cl.points) cl.centroid += cloud.points[ws.global[v]];
    cl.centroid /= static_cast<double>(cl.points.size());
  };
  // A branch that ends (no cluster above its tip) beside the cluster it starts from rather
  // than beyond it -- its tip's centroid within that cluster's reach plus one bin -- is a patch
  // of the same surface cut off by the bins (a hole or an occlusion edge bends the distance to
  // the root), not a branch: its clusters join the one it starts from. A branch here is a
  // chain of clusters with one cluster above each, from a tip down to a cluster with several
  // above it (or the root's). From the top down, so that patches on patches fold up.
  std::vector<double> reach(clusters.size(), 0.0);
  std::vector<int> above_count(clusters.size(), 0);
  for (int c : kept) {
    Cluster& cl = clusters[static_cast<std::size_t>(c)];
    centre(cl);
    for (Index v : cl.points)
      reach[static_cast<std::size_t>(c)] =
          std::max(reach[static_cast<std::size_t>(c)], (cloud.points[ws.global[v]] - cl.centroid).norm());
    if (cl.parent >= 0) ++above_count[static_cast<std::size_t>(cl.parent)];
  }
  std::vector<char> folded(clusters.size(), 0);
  for (auto it = kept.rbegin(); it != kept.rend(); ++it) {
    const int tip = *it;
    Cluster& cl = clusters[static_cast<std::size_t>(tip)];
    if (cl.parent < 0 || folded[static_cast<std::size_t>(tip)] || above_count[static_cast<std::size_t>(tip)] > 0)
      continue;
    std::vector<int> chain{tip};
    int base = cl.parent;
    while (clusters[static_cast<std::size_t>(base)].parent >= 0 && above_count[static_cast<std::size_t>(base)] == 1) {
      chain.push_back(base);
      base = clusters[static_cast<std::size_t>(base)].parent;
    }
    Cluster& start = clusters[static_cast<std::size_t>(base)];
    if ((cl.centroid - start.centroid).norm() >= reach[static_cast<std::size_t>(base)] + tree.bin_width) continue;
    for (int c : chain) {
      auto& points = clusters[static_cast<std::size_t>(c)].points;
      start.points.insert(start.points.end(), points.begin(), points.end());
      points.clear();
      folded[static_cast<std::size_t>(c)] = 1;
    }
    --above_count[static_cast<std::size_t>(base)];
  }
  std::vector<int> unfolded;
  for (int c : kept)
    if (!folded[static_cast<std::size_t>(c)]) {
      node_of[static_cast<std::size_t>(c)] = static_cast<int>(unfolded.size());
      unfolded.push_back(c);
    }
  kept.swap(unfolded);
  for (int c : kept) {
    Cluster& cl = clusters[static_cast<std::size_t>(c)];
    if (cl.parent >= 0) clusters[static_cast<std::size_t>(cl.parent)].children.push_back(c);
    centre(cl);
  }
  // Nodes: centre and thickness from the points projected on the plane through the centroid
  // normal to the local direction (from the cluster below to the clusters above). The paper's
  // thickness is the projected points' mean distance to the centroid; where they fit a circle
  // closely (a branch seen from one side too) the circle gives the centre and the radius.
  Tree out;
  out.nodes.resize(kept.size());
  out.attribute_names = {"points"};
  cluster_of_local.assign(tree.sub.global.size(), -1);
  const double floor_radius = 0.25 * graph.max_edge / 8.0;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const Cluster& cl = clusters[static_cast<std::size_t>(kept[k])];
    Eigen::Vector3d above = Eigen::Vector3d::Zero();
    for (int ch : cl.children) above += clusters[static_cast<std::size_t>(ch)].centroid;
    const Eigen::Vector3d below = cl.parent >= 0 ? clusters[static_cast<std::size_t>(cl.parent)].centroid : cl.centroid;
    above = cl.children.empty() ? cl.centroid : Eigen::Vector3d(above / static_cast<double>(cl.children.size()));
    Eigen::Vector3d dir = above - below;
    if (dir.norm() < 1e-12) dir = Eigen::Vector3d::UnitZ();
    dir.normalize();
    Eigen::Vector3d u, w;
    plane_frame(dir, u, w);
    std::vector<Eigen::Vector2d> flat;
    double mean_distance = 0, spread = 0;
    for (Index v : cl.points) {
      const Eigen::Vector3d q = cloud.points[ws.global[v]] - cl.centroid;
      flat.emplace_back(q.dot(u), q.dot(w));
      mean_distance += flat.back().norm();
      spread = std::max(spread, flat.back().norm());
    }
    mean_distance /= static_cast<double>(flat.size());
    Node& node = out.nodes[k];
    node.position = cl.centroid;
    node.radius = mean_distance;
    if (flat.size() >= 6) {
      const Circle c = fit_circle(flat);
      if (c.ok && c.radius <= 1.5 * spread && c.centre.norm() <= spread && c.mean_residual <= 0.25 * c.radius) {
        node.position = cl.centroid + c.centre.x() * u + c.centre.y() * w;
        // The radius: the median distance of the points from the fitted centre, so that the
        // points of a twig or of leaves beside the stem do not widen it as they pull the fit.
        std::vector<double> distance;
        distance.reserve(flat.size());
        for (const Eigen::Vector2d& q : flat) distance.push_back((q - c.centre).norm());
        const auto middle = distance.begin() + static_cast<std::ptrdiff_t>(distance.size() / 2);
        std::nth_element(distance.begin(), middle, distance.end());
        node.radius = *middle;
      }
    }
    node.radius = std::max(node.radius, floor_radius);
    node.parent = cl.parent >= 0 ? node_of[static_cast<std::size_t>(cl.parent)] : -1;
    for (int ch : cl.children) node.children.push_back(node_of[static_cast<std::size_t>(ch)]);
    node.source.label = std::to_string(k);
    node.attributes = {std::to_string(cl.points.size())};
    for (Index v : cl.points) cluster_of_local[tree.sub.local_of[ws.global[v]]] = static_cast<int>(k);
  }
  out.root = node_of[static_cast<std::size_t>(root_cluster)];
  // No node above the trunk band (the lowest trunk_sample_fraction of the height, §3.1) is
  // thicker than the thickest node in it: a clump of leaves taken for wood in the crown would
  // otherwise give a branch thicker than the trunk.
  const double band_top = out.nodes[static_cast<std::size_t>(out.root)].position.z() + o.trunk_sample_fraction * tree.height;
  double trunk_radius = 0;
  for (const auto& node : out.nodes)
    if (node.position.z() <= band_top) trunk_radius = std::max(trunk_radius, node.radius);
  for (auto& node : out.nodes)
    if (node.position.z() > band_top) node.radius = std::min(node.radius, trunk_radius);
  return out;
}

}  // namespace arbormesh::skeleton::cloud
