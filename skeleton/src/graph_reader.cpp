// Skeleton graphs: PLY and OBJ line sets, as skeletonization tools write them.
//
// A skeleton graph is vertices (position, radius) joined by undirected edges. The file says
// nothing about which way is up the tree, so the reader decides (formats.h documents it):
//  - each connected component is one tree, the largest (most vertices) first, ties in the
//    order of their first vertex; vertices on no edge are left out with a warning;
//  - the root of a component is its lowest vertex (smallest z) of degree 1, ties by index;
//  - parents come from a breadth-first walk from the root;
//  - an edge given twice is kept once (with a warning); a cycle is refused naming a vertex on
//    it: breaking it would mean guessing which edge is wrong.
// Both readers are iterative and check every count against the data before reserving memory:
// a corrupted header must give an InputError, never a huge allocation or a hang.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <queue>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "ply_format.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;
using detail::PlyBody;
using detail::PlyElement;
using detail::PlyProperty;

namespace {

// ---------------------------------------------------------------------------------------------
// The graph both readers fill, and its conversion into trees

struct GraphVertex {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< NaN when the file gives none for this vertex
  long line = 0;        ///< 0 in binary files
  std::vector<std::string> attributes;
};

struct GraphEdge {
  std::size_t a = 0, b = 0;
  double radius = std::nan("");  ///< an edge's own radius, when the file gives one
  long line = 0;
};

struct Graph {
  std::vector<GraphVertex> vertices;
  std::vector<GraphEdge> edges;
  std::vector<std::string> attribute_names;
  /// 1 for OBJ (labels as the file numbers vertices), 0 for PLY.
  long long first_index = 0;
  /// What the file should have for radii, for the missing-radius message.
  std::string radius_help;
  std::vector<std::string> warnings;
};


std::string number_text(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

std::vector<Tree> graph_to_trees(Graph& g, const std::string& path) {
  const std::size_t n = g.vertices.size();
  if (n == 0) throw InputError(path, 0, "no vertices found");
  if (g.edges.empty())
    throw InputError(path, 0, "no edges found: a skeleton graph needs edges joining its " + std::to_string(n) +
                                  " vertices");
  auto label = [&](std::size_t v) { return std::to_string(static_cast<long long>(v) + g.first_index); };
  auto vertex_name = [&](std::size_t v) {
    const long line = g.vertices[v].line;
    return "vertex " + label(v) + (line > 0 ? " (line " + std::to_string(line) + ")" : "");
  };

  // Adjacency without self-loops and repeated edges.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> adjacent(n);  // (vertex, edge)
  std::set<std::pair<std::size_t, std::size_t>> seen;
  std::size_t repeated = 0;
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const GraphEdge& edge = g.edges[e];
    if (edge.a == edge.b)
      throw InputError(path, edge.line,
                       "edge joins " + vertex_name(edge.a) + " to itself: a tree skeleton has no loops");
    if (!seen.insert({std::min(edge.a, edge.b), std::max(edge.a, edge.b)}).second) {
      ++repeated;
      continue;
    }
    adjacent[edge.a].push_back({edge.b, e});
    adjacent[edge.b].push_back({edge.a, e});
  }
  if (repeated > 0)
    g.warnings.push_back(std::to_string(repeated) + " edge(s) given more than once were kept once");

  // Components.
  std::vector<long long> component(n, -1);
  std::vector<std::vector<std::size_t>> members;
  std::size_t isolated = 0;
  for (std::size_t s = 0; s < n; ++s) {
    if (component[s] >= 0) continue;
    if (adjacent[s].empty()) {
      ++isolated;
      continue;
    }
    const long long c = static_cast<long long>(members.size());
    members.emplace_back();
    std::vector<std::size_t> stack{s};
    component[s] = c;
    while (!stack.empty()) {
      const std::size_t v = stack.back();
      stack.pop_back();
      members.back().push_back(v);
      for (const auto& [w, e] : adjacent[v])
        if (component[w] < 0) {
          component[w] = c;
          stack.push_back(w);
        }
    }
  }
  if (isolated > 0)
    g.warnings.push_back(std::to_string(isolated) + " vertex(es) on no edge were left out");
  std::vector<std::size_t> order(members.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  // Components were found in order of their first vertex, so a stable sort keeps ties in it.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return members[a].size() > members[b].size(); });

  // Radii: the vertices' own, else the edges'.
  bool any_vertex_radius = false;
  for (const GraphVertex& v : g.vertices) any_vertex_radius = any_vertex_radius || !std::isnan(v.radius);
  bool any_edge_radius = false;
  for (const GraphEdge& e : g.edges) any_edge_radius = any_edge_radius || !std::isnan(e.radius);
  if (!any_vertex_radius && !any_edge_radius)
    throw InputError(path, 0, "the skeleton graph has no radii: " + g.radius_help);

  TreeBuilder builder(path, "", g.attribute_names);
  std::vector<long long> parent(n, -1);
  std::vector<std::size_t> parent_edge(n, 0);
  std::vector<char> visited(n, 0);
  for (const std::size_t c : order) {
    // The root: the lowest vertex of degree 1. A component without one is all cycles.
    std::size_t root = n;
    for (const std::size_t v : members[c]) {
      if (adjacent[v].size() != 1) continue;
      if (root == n || g.vertices[v].position.z() < g.vertices[root].position.z() ||
          (g.vertices[v].position.z() == g.vertices[root].position.z() && v < root))
        root = v;
    }
    if (root == n) root = *std::min_element(members[c].begin(), members[c].end());
    std::queue<std::size_t> queue;
    queue.push(root);
    visited[root] = 1;
    while (!queue.empty()) {
      const std::size_t v = queue.front();
      queue.pop();
      for (const auto& [w, e] : adjacent[v]) {
        if (static_cast<long long>(w) == parent[v] && e == parent_edge[v]) continue;
        if (visited[w])
          throw InputError(path, g.edges[e].line,
                           "the skeleton graph has a cycle through " + vertex_name(w) + " and " + vertex_name(v) +
                               " (this edge closes it): a tree has none; remove an edge of the cycle");
        visited[w] = 1;
        parent[w] = static_cast<long long>(v);
        parent_edge[w] = e;
        queue.push(w);
      }
      const GraphVertex& gv = g.vertices[v];
      NodeRecord r;
      r.id = static_cast<long long>(v);
      r.has_parent = parent[v] >= 0;
      r.parent_id = parent[v];
      r.position = gv.position;
      r.radius = gv.radius;
      if (std::isnan(r.radius)) {
        if (any_vertex_radius)
          throw InputError(path, gv.line, vertex_name(v) + " has no radius while other vertices have one");
        // Radii on edges only: a vertex takes its edge to the parent's, the root its thickest.
        if (r.has_parent) {
          r.radius = g.edges[parent_edge[v]].radius;
        } else {
          for (const auto& [w, e] : adjacent[v])
            if (!std::isnan(g.edges[e].radius) && !(g.edges[e].radius <= r.radius)) r.radius = g.edges[e].radius;
        }
        if (std::isnan(r.radius))
          throw InputError(path, r.has_parent ? g.edges[parent_edge[v]].line : gv.line,
                           "the edge to " + vertex_name(v) + " has no radius while other edges have one");
      }
      r.source.line = gv.line;
      r.source.label = label(v);
      r.attributes = gv.attributes;
      builder.add(std::move(r));
    }
  }
  std::vector<Tree> trees = builder.build();
  for (std::size_t k = 0; k < trees.size(); ++k) {
    trees[k].name = "component " + std::to_string(k);
    trees[k].warnings.insert(trees[k].warnings.end(), g.warnings.begin(), g.warnings.end());
    if (trees.size() > 1 && k == 0)
      trees[k].warnings.push_back("the graph has " + std::to_string(trees.size()) +
                                  " components: one tree each, the largest first (--tree K picks one)");
  }
  return trees;
}

// Which names mean a radius, a diameter (twice the radius) or a vertex index list.
bool is_radius_name(const std::string& name, const ReadOptions& options) {
  if (!options.radius_feature.empty()) return detail::iequals(name, options.radius_feature);
  return detail::iequals(name, "radius") || detail::iequals(name, "r") || detail::iequals(name, "radii");
}
bool is_diameter_name(const std::string& name, const ReadOptions& options) {
  if (!options.diameter_feature.empty()) return detail::iequals(name, options.diameter_feature);
  if (!options.radius_feature.empty()) return false;
  return detail::iequals(name, "diameter") || detail::iequals(name, "width");
}

}  // namespace

/// PLY skeleton graph. See formats.h.
std::vector<Tree> read_ply_graph(const std::string& bytes, const std::string& path, const ReadOptions& options) {
  const detail::PlyHeader header = detail::parse_ply_header(bytes, path);
  const std::vector<PlyElement>& elements = header.elements;

  const PlyElement* vertex_el = nullptr;
  const PlyElement* edge_el = nullptr;
  bool has_faces = false;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex" && !vertex_el) vertex_el = &e;
    if (e.name == "edge" && !edge_el) edge_el = &e;
    if (e.name == "face" && e.count > 0) has_faces = true;
  }
  if (!vertex_el) throw InputError(path, 0, "the PLY file has no 'element vertex'");
  if (!edge_el || edge_el->count == 0) {
    if (has_faces)
      throw InputError(path, 0,
                       "a surface mesh (faces, no edges), not a skeleton graph: arbormesh reads a tree's skeleton "
                       "as a PLY with 'element edge' (vertex1 vertex2) and radii on its vertices");
    throw InputError(path, 0,
                     "a point cloud (" + std::to_string(vertex_el->count) +
                         " vertices, no edges), not a skeleton graph: point clouds go through the point-cloud "
                         "front end, `arbormesh skeleton FILE -o tree.swc` (or `arbormesh mesh FILE -o tree.msh`); a "
                         "skeleton graph as PLY needs 'element edge' with vertex1 vertex2 (or a vertex_indices list)");
  }

  Graph g;
  g.first_index = 0;
  g.radius_help =
      "give the vertices a 'radius' (or 'r'; 'diameter' or 'width' as twice the radius) property, or name it "
      "with --radius-feature / --diameter-feature";
  // Which vertex properties are what.
  int ix = -1, iy = -1, iz = -1, iradius = -1;
  bool radius_is_diameter = false;
  for (std::size_t k = 0; k < vertex_el->properties.size(); ++k) {
    const PlyProperty& p = vertex_el->properties[k];
    if (p.is_list) continue;
    const int i = static_cast<int>(k);
    if (detail::iequals(p.name, "x")) ix = i;
    else if (detail::iequals(p.name, "y")) iy = i;
    else if (detail::iequals(p.name, "z")) iz = i;
    else if (iradius < 0 && is_radius_name(p.name, options)) iradius = i;
    else if (iradius < 0 && is_diameter_name(p.name, options)) {
      iradius = i;
      radius_is_diameter = true;
    } else {
      g.attribute_names.push_back(p.name);
    }
  }
  if (ix < 0 || iy < 0 || iz < 0)
    throw InputError(path, vertex_el->line, "the vertex element needs x, y and z properties");
  int ia = -1, ib = -1, ilist = -1, iedge_radius = -1;
  bool edge_radius_is_diameter = false;
  for (std::size_t k = 0; k < edge_el->properties.size(); ++k) {
    const PlyProperty& p = edge_el->properties[k];
    const int i = static_cast<int>(k);
    if (p.is_list) {
      if (ilist < 0 && (detail::iequals(p.name, "vertex_indices") || detail::iequals(p.name, "vertex_index") ||
                        detail::iequals(p.name, "vertices")))
        ilist = i;
    } else if (detail::iequals(p.name, "vertex1") || detail::iequals(p.name, "v1")) {
      ia = i;
    } else if (detail::iequals(p.name, "vertex2") || detail::iequals(p.name, "v2")) {
      ib = i;
    } else if (iedge_radius < 0 && is_radius_name(p.name, options)) {
      iedge_radius = i;
    } else if (iedge_radius < 0 && is_diameter_name(p.name, options)) {
      iedge_radius = i;
      edge_radius_is_diameter = true;
    }
  }
  if ((ia < 0 || ib < 0) && ilist < 0)
    throw InputError(path, edge_el->line,
                     "the edge element needs vertex1 and vertex2 properties (or a vertex_indices list)");
  if (iradius < 0 && iedge_radius < 0)
    throw InputError(path, vertex_el->line, "the skeleton graph has no radii: " + g.radius_help);

  PlyBody body(bytes, header, path);
  const long long nvertices = vertex_el->count;
  for (const PlyElement& el : elements) {
    if (el.properties.empty()) continue;  // nothing to read, whatever its count
    body.check_fits(el);
    const bool is_vertex = &el == vertex_el, is_edge = &el == edge_el;
    if (is_vertex) g.vertices.reserve(static_cast<std::size_t>(el.count));
    if (is_edge) g.edges.reserve(static_cast<std::size_t>(el.count));
    for (long long item = 0; item < el.count; ++item) {
      body.begin_instance(el, item);
      GraphVertex v;
      std::vector<double> list;
      double edge_radius = std::nan("");
      double a = -1, b = -1;
      for (std::size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& p = el.properties[k];
        const int i = static_cast<int>(k);
        if (p.is_list) {
          const double count = body.read(p, true);
          if (count < 0 || count > static_cast<double>(body.capacity(ply_type_size(p.type))))
            throw InputError(path, body.line(),
                             body.what() + " " + p.name + ": list of " + number_text(count) +
                                 " values, more than the rest of the file holds");
          const bool keep = is_edge && i == ilist;
          for (long long c = 0; c < static_cast<long long>(count); ++c) {
            const double x = body.read(p);
            if (keep) list.push_back(x);
          }
          continue;
        }
        const double x = body.read(p);
        if (is_vertex) {
          if (i == ix) v.position.x() = x;
          else if (i == iy) v.position.y() = x;
          else if (i == iz) v.position.z() = x;
          else if (i == iradius) v.radius = radius_is_diameter ? x / 2 : x;
          else v.attributes.push_back(number_text(x));
          v.line = body.line();
        } else if (is_edge) {
          if (i == ia) a = x;
          else if (i == ib) b = x;
          else if (i == iedge_radius) edge_radius = edge_radius_is_diameter ? x / 2 : x;
        }
      }
      body.end_instance();
      if (is_vertex) {
        if (iradius < 0) v.radius = std::nan("");
        if (iradius >= 0 && std::isnan(v.radius))
          throw InputError(path, v.line, body.what() + ": the radius is not a number");
        g.vertices.push_back(std::move(v));
      } else if (is_edge) {
        if (ilist < 0) list = {a, b};
        if (list.size() < 2)
          throw InputError(path, body.line(), body.what() + ": an edge needs two vertices, found " +
                                                  std::to_string(list.size()));
        for (const double x : list)
          if (!(x >= 0 && x < static_cast<double>(nvertices)) || std::floor(x) != x)
            throw InputError(path, body.line(),
                             body.what() + ": vertex index " + number_text(x) + " is not one of the " +
                                 std::to_string(nvertices) + " vertices (0-based)");
        // A list of more than two is a polyline: consecutive pairs.
        for (std::size_t k = 0; k + 1 < list.size(); ++k) {
          GraphEdge e;
          e.a = static_cast<std::size_t>(list[k]);
          e.b = static_cast<std::size_t>(list[k + 1]);
          e.radius = edge_radius;
          e.line = body.line();
          g.edges.push_back(e);
        }
      }
    }
  }
  if (iradius < 0)
    g.warnings.push_back("radii from the edges (the vertices have none): each vertex takes its edge to the parent's");
  return graph_to_trees(g, path);
}

/// OBJ line set. See formats.h.
std::vector<Tree> read_obj_graph(const std::string& text, const std::string& path, const ReadOptions& /*options*/) {
  Graph g;
  g.first_index = 1;
  g.radius_help = "give each vertex its radius as a 4th value: 'v x y z radius'";
  const auto lines = detail::split_lines(text);
  long faces_line = 0;
  std::size_t with_radius = 0;
  long first_without = 0, first_with = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    // A backslash at the end of a line continues it (OBJ spec); messages name the first line.
    std::string joined;
    std::string_view line = lines[i];
    auto continued = [](std::string_view s) {
      s = detail::trim(s);
      return !s.empty() && s.back() == '\\';
    };
    while (continued(line) && i + 1 < lines.size()) {
      const std::string_view t = detail::trim(line);
      joined.append(t.substr(0, t.size() - 1));
      joined += ' ';
      line = lines[++i];
    }
    if (!joined.empty()) {
      joined.append(line);
      line = joined;
    }
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    const auto f = detail::split_ws(line);
    if (f.empty()) continue;
    if (f[0] == "v") {
      // v x y z [radius]; 6 or 7 values are x y z r g b (colours), not a radius.
      if (f.size() < 4) throw InputError(path, line_no, "expected 'v x y z radius'");
      GraphVertex v;
      v.line = line_no;
      v.position.x() = detail::require_double(f[1], path, line_no, "x");
      v.position.y() = detail::require_double(f[2], path, line_no, "y");
      v.position.z() = detail::require_double(f[3], path, line_no, "z");
      v.radius = std::nan("");
      if (f.size() == 5) {
        v.radius = detail::require_double(f[4], path, line_no, "radius");
        if (std::isnan(v.radius)) throw InputError(path, line_no, "radius: expected a number, found 'nan'");
        ++with_radius;
        if (first_with == 0) first_with = line_no;
      } else if (first_without == 0) {
        first_without = line_no;
      }
      g.vertices.push_back(std::move(v));
    } else if (f[0] == "l") {
      if (f.size() < 3) throw InputError(path, line_no, "a line ('l') needs at least two vertices");
      std::vector<std::size_t> ids;
      for (std::size_t k = 1; k < f.size(); ++k) {
        // `l v/vt`: the vertex is before the slash. Negative indices count back from the last
        // vertex defined so far.
        const std::string_view field = f[k].substr(0, f[k].find('/'));
        long long id = 0;
        if (!detail::parse_int(field, id))
          throw InputError(path, line_no, "vertex index: expected an integer, found '" + std::string(field) + "'");
        const long long count = static_cast<long long>(g.vertices.size());
        const long long index = id < 0 ? count + id : id - 1;
        if (id == 0 || index < 0 || index >= count)
          throw InputError(path, line_no,
                           "vertex index " + std::to_string(id) + " is not one of the " + std::to_string(count) +
                               " vertices defined so far (1-based)");
        ids.push_back(static_cast<std::size_t>(index));
      }
      for (std::size_t k = 0; k + 1 < ids.size(); ++k) {
        GraphEdge e;
        e.a = ids[k];
        e.b = ids[k + 1];
        e.line = line_no;
        g.edges.push_back(e);
      }
    } else if (f[0] == "f" && faces_line == 0) {
      faces_line = line_no;
    }
    // Other statements (vt, vn, o, g, usemtl, ...) do not matter for a skeleton.
  }
  if (g.edges.empty() && faces_line > 0)
    throw InputError(path, faces_line,
                     "a surface mesh (faces, no 'l' lines), not a skeleton graph: arbormesh reads a tree's skeleton "
                     "as an OBJ line set, 'v x y z radius' and 'l a b ...'");
  if (faces_line > 0) g.warnings.push_back("line " + std::to_string(faces_line) + ": faces ('f') are ignored");
  if (with_radius == 0 && !g.vertices.empty() && !g.edges.empty())
    throw InputError(path, first_without, "the skeleton graph has no radii: " + g.radius_help);
  if (with_radius > 0 && first_without > 0)
    throw InputError(path, first_without,
                     "vertex without a radius (line " + std::to_string(first_with) +
                         " gives one): every vertex needs 'v x y z radius'");
  return graph_to_trees(g, path);
}

}  // namespace arbormesh::skeleton
