// Paper §3.2, classification of woody structures: seed clusters within both trunk-sampled
// limits, grown within the neighbourhood distance limit regardless of intensity, then every
// wood point's shortest path to the root absorbed.
#include <algorithm>
#include <deque>

#include "arbormesh/core/format_number.h"
#include "cloud_stages.h"

namespace arbormesh::skeleton::cloud {

std::vector<char> classify_wood(const PointCloud& cloud, const NeighbourGraph& graph, const TreePoints& tree,
                                const TrunkLimits& limits, const CloudSkeletonOptions& o,
                                std::vector<std::string>& notes) {
  const auto n = static_cast<Index>(tree.sub.global.size());
  auto dense = [&](Index v) { return graph.sparsity[tree.sub.global[v]] <= limits.sparsity_limit; };
  auto bright = [&](Index v) {
    if (!limits.used_intensity) return true;
    const float i = cloud.intensity[tree.sub.global[v]];
    return i >= limits.intensity_low && i <= limits.intensity_high;
  };
  // Stage 1: points inside both limits, clustered through their k-nearest-neighbour links;
  // clusters under min_cluster_points are outliers.
  int count = 0;
  const std::vector<int> cluster =
      components(graph, tree.sub, [&](Index v) { return dense(v) && bright(v); }, nullptr, &count);
  std::vector<std::size_t> size(static_cast<std::size_t>(count), 0);
  for (Index v = 0; v < n; ++v)
    if (cluster[v] >= 0) ++size[static_cast<std::size_t>(cluster[v])];
  std::vector<char> wood(n, 0);
  std::deque<Index> front;
  std::size_t seeds = 0;
  for (Index v = 0; v < n; ++v)
    if (cluster[v] >= 0 && size[static_cast<std::size_t>(cluster[v])] >= o.min_cluster_points) {
      wood[v] = 1;
      front.push_back(v);
      ++seeds;
    }
  for (Index v : tree.root_points)
    if (!wood[v]) {
      wood[v] = 1;
      front.push_back(v);
    }
  // Stage 2: creep outwards to dense points within the neighbourhood distance limit,
  // whatever their intensity.
  std::size_t grown = 0;
  while (!front.empty()) {
    const Index v = front.front();
    front.pop_front();
    const Index g = tree.sub.global[v];
    for (Index e = graph.offsets[g]; e < graph.offsets[g + 1]; ++e) {
      const Index u = tree.sub.local_of[graph.targets[e]];
      if (u == kNone || wood[u] || graph.lengths[e] > limits.sparsity_limit || !dense(u)) continue;
      wood[u] = 1;
      ++grown;
      front.push_back(u);
    }
  }
  // Stage 3: the shortest path from each wood point down to the root; the points on it are
  // wood too. Edges into points not yet wood weigh path_leaf_penalty times their length, so
  // that paths keep to the wood found so far where it leads down.
  const ShortestPaths paths = shortest_paths(graph, tree.sub, tree.root_points, [&](Index u) {
    return wood[u] ? 1.0 : o.path_leaf_penalty;
  });
  std::vector<char> traced(n, 0);
  std::size_t absorbed = 0, unreachable = 0;
  for (Index v = 0; v < n; ++v) {
    if (!wood[v] || traced[v]) continue;
    if (!std::isfinite(paths.distance[v])) {
      ++unreachable;
      wood[v] = 0;
      continue;
    }
    for (Index u = v; u != kNone && !traced[u]; u = paths.predecessor[u]) {
      traced[u] = 1;
      if (!wood[u]) {
        wood[u] = 2;  // absorbed; marked apart so that it does not start a path of its own
        ++absorbed;
      }
    }
  }
  for (auto& w : wood) w = w ? 1 : 0;
  notes.push_back("classification: " + std::to_string(seeds) + " seed point(s) in clusters of " +
                  std::to_string(o.min_cluster_points) + "+, " + std::to_string(grown) +
                  " grown within the distance limit, " + std::to_string(absorbed) +
                  " absorbed from the paths to the root" +
                  (unreachable ? ", " + std::to_string(unreachable) + " unreachable left out" : std::string()));
  return wood;
}

}  // namespace arbormesh::skeleton::cloud
