#include "geodesic.h"

#include <algorithm>
#include <limits>
#include <queue>
#include <set>
#include <utility>

namespace arbormesh::quadpatch::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }
constexpr double kInf = std::numeric_limits<double>::infinity();
using Entry = std::pair<double, int>;  // distance, vertex: ties by vertex index

}  // namespace

EdgeGraph::EdgeGraph(const core::SurfaceMesh& mesh) {
  std::vector<std::set<int>> adj(mesh.positions.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      adj[at(t[at(k)])].insert(t[at((k + 1) % 3)]);
      adj[at(t[at((k + 1) % 3)])].insert(t[at(k)]);
    }
  neighbours.resize(adj.size());
  lengths.resize(adj.size());
  for (std::size_t v = 0; v < adj.size(); ++v)
    for (int w : adj[v]) {
      neighbours[v].push_back(w);
      lengths[v].push_back((mesh.positions[v] - mesh.positions[at(w)]).norm());
    }
}

VoronoiRegions geodesic_voronoi(const EdgeGraph& graph, const std::vector<int>& sources) {
  VoronoiRegions r;
  r.distance.assign(graph.neighbours.size(), kInf);
  r.label.assign(graph.neighbours.size(), -1);
  std::priority_queue<std::pair<Entry, int>, std::vector<std::pair<Entry, int>>, std::greater<>> queue;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const int v = sources[s];
    if (r.label[at(v)] >= 0) continue;  // two tips on one vertex: the first keeps it
    r.distance[at(v)] = 0.0;
    r.label[at(v)] = static_cast<int>(s);
    queue.push({{0.0, v}, static_cast<int>(s)});
  }
  while (!queue.empty()) {
    const auto [entry, label] = queue.top();
    queue.pop();
    const auto [d, v] = entry;
    if (d > r.distance[at(v)] || label != r.label[at(v)]) continue;
    for (std::size_t k = 0; k < graph.neighbours[at(v)].size(); ++k) {
      const int w = graph.neighbours[at(v)][k];
      const double nd = d + graph.lengths[at(v)][k];
      if (nd < r.distance[at(w)] || (nd == r.distance[at(w)] && label < r.label[at(w)])) {
        r.distance[at(w)] = nd;
        r.label[at(w)] = label;
        queue.push({{nd, w}, label});
      }
    }
  }
  return r;
}

std::vector<int> shortest_path(const EdgeGraph& graph, int from, int to, const std::function<bool(int)>& allowed) {
  std::vector<double> dist(graph.neighbours.size(), kInf);
  std::vector<int> previous(graph.neighbours.size(), -1);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  dist[at(from)] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[at(v)]) continue;
    if (v == to) break;
    for (std::size_t k = 0; k < graph.neighbours[at(v)].size(); ++k) {
      const int w = graph.neighbours[at(v)][k];
      if (w != to && !allowed(w)) continue;
      const double nd = d + graph.lengths[at(v)][k];
      if (nd < dist[at(w)]) {
        dist[at(w)] = nd;
        previous[at(w)] = v;
        queue.push({nd, w});
      }
    }
  }
  if (dist[at(to)] == kInf) return {};
  std::vector<int> path{to};
  while (path.back() != from) path.push_back(previous[at(path.back())]);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace arbormesh::quadpatch::detail
