#include "cloud_graph.h"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <boost/pending/disjoint_sets.hpp>
#include <boost/property_map/property_map.hpp>
#include <cmath>
#include <nanoflann.hpp>
#include <numeric>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace arbormesh::skeleton::cloud {

namespace {

// nanoflann reads the points through this adaptor (no copy).
struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                                   PointsAdaptor, 3, Index>;

struct EdgeWeight {
  double weight;
};
using CsrGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeWeight,
                                                    boost::no_property, Index, Index>;

// Boost's disjoint sets over the indices 0..n-1, with their storage.
class IndexSets {
 public:
  explicit IndexSets(Index n)
      : rank_(n), parent_(n), sets_(boost::make_iterator_property_map(rank_.begin(), Identity()),
                                    boost::make_iterator_property_map(parent_.begin(), Identity())) {}
  void make_set(Index i) { sets_.make_set(i); }
  void union_set(Index a, Index b) { sets_.union_set(a, b); }
  Index find_set(Index i) { return sets_.find_set(i); }

 private:
  using Identity = boost::typed_identity_property_map<Index>;
  using Map = boost::iterator_property_map<std::vector<Index>::iterator, Identity>;
  std::vector<Index> rank_, parent_;
  boost::disjoint_sets<Map, Map> sets_;
};

struct Bridge {
  Index from = kNone, to = kNone;
  float length = std::numeric_limits<float>::infinity();
};

// Pieces of the point set that no k-nearest-neighbour link joins although they lie within
// max_edge of each other (dense clumps whose k nearest are all inside: the k-NN graph's usual
// blind spot) get one link each, to the nearest point of another piece, found by a radius
// search from each of their points; repeated while pieces merge. The largest piece searches
// never, a piece that found nothing searches again only once it has grown.
std::vector<Bridge> bridge_pieces(const std::vector<Eigen::Vector3d>& points, const KdTree& tree,
                                  const std::vector<Index>& knn, const std::vector<float>& knn_length,
                                  std::size_t k, double max_edge) {
  const auto n = static_cast<Index>(points.size());
  IndexSets sets(n);
  for (Index i = 0; i < n; ++i) sets.make_set(i);
  for (Index i = 0; i < n; ++i)
    for (std::size_t m = 0; m < k; ++m)
      if (knn[i * k + m] != kNone && knn_length[i * k + m] <= max_edge) sets.union_set(i, knn[i * k + m]);
  std::vector<Bridge> bridges;
  std::vector<char> searched_in_vain(n, 0);  // by root: found nothing at its present size
  const double radius_sq = max_edge * max_edge;
  for (int round = 0; round < 16; ++round) {
    std::vector<std::pair<Index, Index>> by_piece(n);  // (root, point)
    std::vector<Index> root_of(n);
    for (Index i = 0; i < n; ++i) {
      root_of[i] = sets.find_set(i);
      by_piece[i] = {root_of[i], i};
    }
    std::sort(by_piece.begin(), by_piece.end());
    std::vector<std::pair<std::size_t, std::size_t>> pieces;  // [begin, end) in by_piece
    std::size_t largest = 0;
    for (std::size_t a = 0; a < by_piece.size();) {
      std::size_t b = a;
      while (b < by_piece.size() && by_piece[b].first == by_piece[a].first) ++b;
      pieces.emplace_back(a, b);
      if (b - a > pieces[largest].second - pieces[largest].first) largest = pieces.size() - 1;
      a = b;
    }
    if (pieces.size() <= 1) break;
    std::vector<Bridge> found(pieces.size());
    tbb::parallel_for(std::size_t(0), pieces.size(), [&](std::size_t p) {
      const Index root = by_piece[pieces[p].first].first;
      if (p == largest || searched_in_vain[root]) return;
      std::vector<std::pair<Index, double>> near;
      Bridge best;
      for (std::size_t e = pieces[p].first; e < pieces[p].second; ++e) {
        const Index i = by_piece[e].second;
        near.clear();
        tree.radiusSearch(points[i].data(), radius_sq, near, nanoflann::SearchParams(32, 0, false));
        for (const auto& [j, d2] : near) {
          const auto len = static_cast<float>(std::sqrt(d2));
          if (len > best.length || (len == best.length && std::make_pair(i, j) > std::make_pair(best.from, best.to)))
            continue;
          if (root_of[j] == root) continue;  // same piece
          best = {i, j, len};
        }
      }
      found[p] = best;
    });
    bool merged = false;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      const Index root = by_piece[pieces[p].first].first;
      if (p == largest || searched_in_vain[root]) continue;
      if (found[p].from == kNone) {
        searched_in_vain[root] = 1;
        continue;
      }
      bridges.push_back(found[p]);
      sets.union_set(found[p].from, found[p].to);
      merged = true;
    }
    if (!merged) break;
    // Roots change as pieces merge: a grown piece may search again.
    for (Index i = 0; i < n; ++i)
      if (searched_in_vain[i] && sets.find_set(i) != i) searched_in_vain[i] = 0;
    for (const auto& b : bridges) searched_in_vain[sets.find_set(b.from)] = 0;
  }
  return bridges;
}

}  // namespace

NeighbourGraph build_neighbour_graph(const std::vector<Eigen::Vector3d>& points, int k, double max_edge) {
  const std::size_t n = points.size();
  const auto kk = static_cast<std::size_t>(k);
  PointsAdaptor adaptor{points};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  // Each point's k nearest others, nearest first. The point itself is asked for too (k + 1)
  // and left out by index, so that coincident points do not hide it.
  std::vector<Index> knn(n * kk);
  std::vector<float> knn_length(n * kk);
  NeighbourGraph g;
  g.sparsity.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Index> idx(kk + 1);
    std::vector<double> d2(kk + 1);
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::size_t found = tree.knnSearch(points[i].data(), kk + 1, idx.data(), d2.data());
      std::size_t m = 0;
      double sum = 0;
      for (std::size_t j = 0; j < found && m < kk; ++j) {
        if (idx[j] == i) continue;
        knn[i * kk + m] = idx[j];
        knn_length[i * kk + m] = static_cast<float>(std::sqrt(d2[j]));
        sum += knn_length[i * kk + m];
        ++m;
      }
      for (; m < kk; ++m) {  // fewer than k others (tiny clouds): no edge
        knn[i * kk + m] = kNone;
        knn_length[i * kk + m] = std::numeric_limits<float>::infinity();
      }
      g.sparsity[i] = static_cast<float>(sum / static_cast<double>(kk));
    }
  });
  if (max_edge <= 0) {
    std::vector<float> s = g.sparsity;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n / 2), s.end());
    max_edge = 8.0 * s[n / 2];
  }
  g.max_edge = max_edge;
  const std::vector<Bridge> bridges = bridge_pieces(points, tree, knn, knn_length, kk, max_edge);
  // Symmetrize: count, fill, then sort and deduplicate each row.
  std::vector<Index> degree(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t m = 0; m < kk; ++m) {
      const Index j = knn[i * kk + m];
      if (j == kNone || knn_length[i * kk + m] > max_edge) continue;
      ++degree[i];
      ++degree[j];
    }
  for (const auto& b : bridges) {
    ++degree[b.from];
    ++degree[b.to];
  }
  g.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) g.offsets[i + 1] = g.offsets[i] + degree[i];
  std::vector<Index> fill(g.offsets.begin(), g.offsets.end() - 1);
  g.targets.resize(g.offsets[n]);
  g.lengths.resize(g.offsets[n]);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t m = 0; m < kk; ++m) {
      const Index j = knn[i * kk + m];
      const float len = knn_length[i * kk + m];
      if (j == kNone || len > max_edge) continue;
      g.targets[fill[i]] = j;
      g.lengths[fill[i]++] = len;
      g.targets[fill[j]] = static_cast<Index>(i);
      g.lengths[fill[j]++] = len;
    }
  for (const auto& b : bridges) {
    g.targets[fill[b.from]] = b.to;
    g.lengths[fill[b.from]++] = b.length;
    g.targets[fill[b.to]] = b.from;
    g.lengths[fill[b.to]++] = b.length;
  }
  knn.clear();
  knn.shrink_to_fit();
  // Rows sorted by target; a pair found from both ends kept once. Compacted in place.
  Index write = 0;
  std::vector<std::pair<Index, float>> row;
  for (std::size_t i = 0; i < n; ++i) {
    row.clear();
    for (Index e = g.offsets[i]; e < g.offsets[i + 1]; ++e) row.emplace_back(g.targets[e], g.lengths[e]);
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end(), [](auto& a, auto& b) { return a.first == b.first; }), row.end());
    g.offsets[i] = write;
    for (const auto& [t, len] : row) {
      g.targets[write] = t;
      g.lengths[write++] = len;
    }
  }
  g.offsets[n] = write;
  g.targets.resize(write);
  g.lengths.resize(write);
  g.targets.shrink_to_fit();
  g.lengths.shrink_to_fit();
  return g;
}

SubGraph select_points(std::size_t n, const std::function<bool(Index)>& keep) {
  SubGraph sub;
  sub.local_of.assign(n, kNone);
  for (Index i = 0; i < n; ++i)
    if (keep(i)) {
      sub.local_of[i] = static_cast<Index>(sub.global.size());
      sub.global.push_back(i);
    }
  return sub;
}

ShortestPaths shortest_paths(const NeighbourGraph& graph, const SubGraph& sub, const std::vector<Index>& sources,
                             const std::function<double(Index)>& weight_factor) {
  const auto n = static_cast<Index>(sub.global.size());
  // Edges sorted by source; a virtual vertex n, listed last, reaches every source at weight 0.
  std::vector<std::pair<Index, Index>> edges;
  std::vector<EdgeWeight> weights;
  for (Index v = 0; v < n; ++v) {
    const Index gv = sub.global[v];
    for (Index e = graph.offsets[gv]; e < graph.offsets[gv + 1]; ++e) {
      const Index u = sub.local_of[graph.targets[e]];
      if (u == kNone) continue;
      edges.emplace_back(v, u);
      weights.push_back({graph.lengths[e] * (weight_factor ? weight_factor(u) : 1.0)});
    }
  }
  for (Index s : sources) {
    edges.emplace_back(n, s);
    weights.push_back({0.0});
  }
  CsrGraph g(boost::edges_are_sorted, edges.begin(), edges.end(), weights.begin(), n + 1);
  edges.clear();
  edges.shrink_to_fit();
  std::vector<double> distance(n + 1);
  std::vector<Index> predecessor(n + 1);
  boost::dijkstra_shortest_paths(
      g, n,
      boost::weight_map(boost::get(&EdgeWeight::weight, g))
          .distance_map(boost::make_iterator_property_map(distance.begin(), boost::get(boost::vertex_index, g)))
          .predecessor_map(boost::make_iterator_property_map(predecessor.begin(), boost::get(boost::vertex_index, g))));
  ShortestPaths out;
  out.distance.assign(distance.begin(), distance.end() - 1);
  out.predecessor.resize(n);
  const double inf = std::numeric_limits<double>::max();
  for (Index v = 0; v < n; ++v) {
    const Index p = predecessor[v];
    if (out.distance[v] >= inf) out.distance[v] = std::numeric_limits<double>::infinity();
    out.predecessor[v] = (p == v || p == n || !std::isfinite(out.distance[v])) ? kNone : p;
  }
  return out;
}

std::vector<Index> order_by_distance(const ShortestPaths& paths) {
  std::vector<Index> order(paths.distance.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](Index a, Index b) { return paths.distance[a] < paths.distance[b]; });
  return order;
}

std::vector<int> components(const NeighbourGraph& graph, const SubGraph& sub, const std::function<bool(Index)>& member,
                            const std::function<bool(Index, Index, float)>& link, int* count) {
  const auto n = static_cast<Index>(sub.global.size());
  IndexSets sets(n);
  std::vector<char> in(n);
  for (Index v = 0; v < n; ++v) {
    in[v] = member(v) ? 1 : 0;
    if (in[v]) sets.make_set(v);
  }
  for (Index v = 0; v < n; ++v) {
    if (!in[v]) continue;
    const Index gv = sub.global[v];
    for (Index e = graph.offsets[gv]; e < graph.offsets[gv + 1]; ++e) {
      const Index u = sub.local_of[graph.targets[e]];
      if (u == kNone || u <= v || !in[u]) continue;
      if (link && !link(v, u, graph.lengths[e])) continue;
      sets.union_set(v, u);
    }
  }
  std::vector<int> id(n, -1), id_of_root(n, -1);
  int next = 0;
  for (Index v = 0; v < n; ++v) {
    if (!in[v]) continue;
    const Index r = sets.find_set(v);
    if (id_of_root[r] < 0) id_of_root[r] = next++;
    id[v] = id_of_root[r];
  }
  if (count) *count = next;
  return id;
}

Circle fit_circle(const std::vector<Eigen::Vector2d>& points) {
  Circle c;
  if (points.size() < 3) return c;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  // x^2 + y^2 + D x + E y + F = 0 in least squares, in coordinates centred on the mean.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d q = p - mean;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    a += row * row.transpose();
    b -= row * q.squaredNorm();
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  if (!x.allFinite()) return c;
  const Eigen::Vector2d centre(-x[0] / 2, -x[1] / 2);
  const double r2 = centre.squaredNorm() - x[2];
  if (!(r2 > 0)) return c;
  c.centre = centre + mean;
  c.radius = std::sqrt(r2);
  for (const auto& p : points) c.mean_residual += std::abs((p - c.centre).norm() - c.radius);
  c.mean_residual /= static_cast<double>(points.size());
  c.ok = std::isfinite(c.radius);
  return c;
}

}  // namespace arbormesh::skeleton::cloud
