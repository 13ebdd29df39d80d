// The HTML report (report_html.h). Raster views come from render.h as PNG data URIs inside
// inline SVG, so that markers and labels are drawn over them as vectors; charts and skeleton
// drawings are SVG. A Content-Security-Policy of `default-src 'none'` (images from data: only,
// inline style) makes a browser refuse any fetch, should one ever slip in.

#include "arbormesh/pipeline/report_html.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/pipeline/render.h"
#include "arbormesh/volume/quality.h"

namespace arbormesh::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- text ---------------------------------------------------------------------------------

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string num(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return v > 0 ? "inf" : v < 0 ? "-inf" : "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string exact(double v) { return num(v, "%.17g"); }
std::string exact(std::size_t v) { return std::to_string(v); }
std::string exact(int v) { return std::to_string(v); }
std::string px(double v) { return num(v, "%.1f"); }

/// A table row of a figure the JSON report also has: its JSON path and exact value ride along.
template <class T>
std::string figure_row(const std::string& label, const std::string& key, T value, const std::string& shown,
                       const std::string& unit = "") {
  return "<tr><th>" + escape(label) + "</th><td data-key=\"" + escape(key) + "\" data-value=\"" + exact(value) +
         "\">" + escape(shown) + (unit.empty() ? "" : " " + escape(unit)) + "</td></tr>\n";
}
std::string figure_row(const std::string& label, const std::string& key, std::size_t value) {
  return figure_row(label, key, value, std::to_string(value));
}

std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const std::uint32_t a = data[i], b = i + 1 < data.size() ? data[i + 1] : 0, c = i + 2 < data.size() ? data[i + 2] : 0;
    const std::uint32_t v = (a << 16) | (b << 8) | c;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[v & 63] : '=';
  }
  return out;
}

std::string css(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

// ---- per-element quality ------------------------------------------------------------------

struct ElementQuality {
  std::vector<float> min_dihedral, max_dihedral, radius_edge;  ///< per tetrahedron
  std::vector<int> worst;  ///< tetrahedra by increasing smallest dihedral angle (the first few)
};

ElementQuality element_quality(const core::TetMesh& m, int keep) {
  ElementQuality q;
  const std::size_t n = m.tets.size();
  q.min_dihedral.resize(n), q.max_dihedral.resize(n), q.radius_edge.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      double lo = 0, hi = 0;
      volume::dihedral_range_deg(m, t, lo, hi);
      q.min_dihedral[t] = static_cast<float>(lo), q.max_dihedral[t] = static_cast<float>(hi);
      q.radius_edge[t] = static_cast<float>(volume::radius_edge_ratio(m, t));
    }
  });
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(keep, 0)));
  auto by_quality = [&](int a, int b) {
    const float qa = q.min_dihedral[static_cast<std::size_t>(a)], qb = q.min_dihedral[static_cast<std::size_t>(b)];
    return qa != qb ? qa < qb : a < b;
  };
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(), by_quality);
  q.worst.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
  return q;
}

Eigen::Vector3d tet_centroid(const core::TetMesh& m, int t) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : m.tets[static_cast<std::size_t>(t)]) c += m.positions[static_cast<std::size_t>(v)];
  return c / 4.0;
}

/// The smallest and largest angle of a triangle, degrees.
std::pair<double, double> triangle_angles(const core::SurfaceMesh& s, std::size_t f) {
  const auto& t = s.triangles[f];
  double lo = 180, hi = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& a = s.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    const Eigen::Vector3d& b = s.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])];
    const Eigen::Vector3d& c = s.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 2) % 3)])];
    const double angle = std::atan2((b - a).cross(c - a).norm(), (b - a).dot(c - a)) * 180.0 / M_PI;
    lo = std::min(lo, angle), hi = std::max(hi, angle);
  }
  return {lo, hi};
}

// ---- pictures -----------------------------------------------------------------------------

struct Marker {
  Eigen::Vector3d at;
  std::string label, title;
};

/// A raster view inside an SVG, with numbered markers over it.
std::string picture(const Image& image, const Projection& proj, const std::vector<Marker>& markers,
                    const std::string& caption, const std::string& name) {
  std::string s = "<figure><svg class=\"view\" data-view=\"" + escape(name) + "\" width=\"" +
                  std::to_string(image.width) + "\" height=\"" + std::to_string(image.height) + "\" viewBox=\"0 0 " +
                  std::to_string(image.width) + " " + std::to_string(image.height) +
                  "\" xmlns=\"http://www.w3.org/2000/svg\"><image width=\"" + std::to_string(image.width) +
                  "\" height=\"" + std::to_string(image.height) + "\" href=\"data:image/png;base64," +
                  base64(encode_png(image)) + "\"/>";
  for (const Marker& m : markers) {
    const Eigen::Vector2d p = proj.to_pixel(m.at);
    s += "<g class=\"marker\"><title>" + escape(m.title) + "</title><circle cx=\"" + px(p.x()) + "\" cy=\"" +
         px(p.y()) + "\" r=\"9\" fill=\"none\" stroke=\"#d000d0\" stroke-width=\"2\"/><text x=\"" + px(p.x() + 10) +
         "\" y=\"" + px(p.y() - 8) + "\" fill=\"#a000a0\" font-size=\"12\">" + escape(m.label) + "</text></g>";
  }
  return s + "</svg><figcaption>" + escape(caption) + "</figcaption></figure>\n";
}

std::string legend(const std::vector<std::pair<Rgb, std::string>>& items) {
  std::string s = "<p class=\"legend\">";
  for (const auto& [c, label] : items)
    s += "<span><i style=\"background:" + css(c) + "\"></i>" + escape(label) + "</span>";
  return s + "</p>\n";
}

std::string quality_legend(const std::string& what, double ideal) {
  std::vector<std::pair<Rgb, std::string>> items;
  for (double share : {0.0, 10 / 70.5288, 20 / 70.5288, 30 / 70.5288, 45 / 70.5288, 1.0})
    items.push_back({quality_colour(share), num(share * ideal, "%.0f") + "\u00b0"});
  return "<p class=\"note\">" + escape(what) + "</p>" + legend(items);
}

// ---- charts ---------------------------------------------------------------------------------

struct Series {
  std::string name;
  Rgb colour;
  std::vector<double> values;
};

/// A histogram of one or more series over [lo, hi) in `bins` bins; values beyond go to the
/// first or last bin (counted, so the bars add up to the values given).
std::string histogram(const std::string& id, const std::string& title, const std::string& axis,
                      const std::vector<Series>& series, double lo, double hi, int bins) {
  const int W = 460, H = 200, left = 48, right = 10, top = 22, bottom = 34;
  std::vector<std::vector<std::size_t>> counts(series.size(), std::vector<std::size_t>(static_cast<std::size_t>(bins), 0));
  std::size_t peak = 1;
  for (std::size_t k = 0; k < series.size(); ++k) {
    for (double v : series[k].values) {
      int b = std::isfinite(v) ? static_cast<int>(std::floor((v - lo) / (hi - lo) * bins)) : (v < 0 ? 0 : bins - 1);
      b = std::clamp(b, 0, bins - 1);
      ++counts[k][static_cast<std::size_t>(b)];
    }
    for (std::size_t c : counts[k]) peak = std::max(peak, c);
  }
  const double bw = static_cast<double>(W - left - right) / bins, ph = H - top - bottom;
  std::string s = "<figure><svg class=\"chart\" data-histogram=\"" + escape(id) + "\"";
  for (std::size_t k = 0; k < series.size(); ++k) {
    s += " data-count-" + std::to_string(k) + "=\"" + std::to_string(series[k].values.size()) + "\"";
    if (!series[k].values.empty()) {
      const auto [mn, mx] = std::minmax_element(series[k].values.begin(), series[k].values.end());
      s += " data-min-" + std::to_string(k) + "=\"" + exact(*mn) + "\" data-max-" + std::to_string(k) + "=\"" +
           exact(*mx) + "\"";
    }
  }
  s += " width=\"" + std::to_string(W) + "\" height=\"" + std::to_string(H) + "\" viewBox=\"0 0 " + std::to_string(W) +
       " " + std::to_string(H) + "\" xmlns=\"http://www.w3.org/2000/svg\" font-size=\"11\">";
  s += "<text x=\"" + std::to_string(left) + "\" y=\"14\" font-weight=\"bold\">" + escape(title) + "</text>";
  s += "<line x1=\"" + std::to_string(left) + "\" y1=\"" + std::to_string(H - bottom) + "\" x2=\"" +
       std::to_string(W - right) + "\" y2=\"" + std::to_string(H - bottom) + "\" stroke=\"#444\"/>";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const std::string fill = css(series[k].colour);
    for (int b = 0; b < bins; ++b) {
      const std::size_t c = counts[k][static_cast<std::size_t>(b)];
      if (c == 0) continue;
      const double h = ph * static_cast<double>(c) / static_cast<double>(peak);
      s += "<rect x=\"" + px(left + b * bw) + "\" y=\"" + px(H - bottom - h) + "\" width=\"" + px(std::max(bw - 0.5, 0.5)) +
           "\" height=\"" + px(h) + "\" fill=\"" + fill + "\" fill-opacity=\"" + (series.size() > 1 ? "0.7" : "1") +
           "\"><title>" + escape(series[k].name) + ": " + num(lo + b * (hi - lo) / bins) + " to " +
           num(lo + (b + 1) * (hi - lo) / bins) + ": " + std::to_string(c) + "</title></rect>";
    }
  }
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + t * (hi - lo) / 4, x = left + t * (W - left - right) / 4.0;
    s += "<text x=\"" + px(x) + "\" y=\"" + std::to_string(H - bottom + 14) + "\" text-anchor=\"middle\">" + num(v) +
         "</text>";
  }
  s += "<text x=\"" + std::to_string(W / 2) + "\" y=\"" + std::to_string(H - 4) + "\" text-anchor=\"middle\">" +
       escape(axis) + "</text>";
  s += "<text x=\"4\" y=\"" + std::to_string(top + 10) + "\">" + std::to_string(peak) + "</text>";
  s += "<text x=\"4\" y=\"" + std::to_string(H - bottom) + "\">0</text>";
  for (std::size_t k = 0; k < series.size(); ++k)
    s += "<rect x=\"" + std::to_string(W - 170) + "\" y=\"" + std::to_string(6 + 14 * k) +
         "\" width=\"10\" height=\"10\" fill=\"" + css(series[k].colour) + "\"/><text x=\"" + std::to_string(W - 156) +
         "\" y=\"" + std::to_string(15 + 14 * k) + "\">" + escape(series[k].name) + "</text>";
  return s + "</svg></figure>\n";
}

struct Bar {
  std::string label, key;
  double value = 0;
};

/// Horizontal bars, one per entry, with the value written after each.
std::string bars(const std::string& title, const std::string& unit, const std::vector<Bar>& entries, Rgb colour) {
  const int W = 460, row = 18, left = 120, top = 22;
  const int H = top + row * static_cast<int>(entries.size()) + 6;
  double peak = 0;
  for (const Bar& b : entries) peak = std::max(peak, b.value);
  if (!(peak > 0)) peak = 1;
  std::string s = "<figure><svg class=\"chart\" width=\"" + std::to_string(W) + "\" height=\"" + std::to_string(H) +
                  "\" viewBox=\"0 0 " + std::to_string(W) + " " + std::to_string(H) +
                  "\" xmlns=\"http://www.w3.org/2000/svg\" font-size=\"11\"><text x=\"4\" y=\"14\" font-weight=\"bold\">" +
                  escape(title) + "</text>";
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Bar& b = entries[k];
    const double y = top + row * static_cast<double>(k), w = (W - left - 80) * b.value / peak;
    s += "<text x=\"" + std::to_string(left - 4) + "\" y=\"" + px(y + 12) + "\" text-anchor=\"end\">" + escape(b.label) +
         "</text><rect x=\"" + std::to_string(left) + "\" y=\"" + px(y + 2) + "\" width=\"" + px(std::max(w, 0.5)) +
         "\" height=\"" + std::to_string(row - 5) + "\" fill=\"" + css(colour) + "\"/><text x=\"" + px(left + w + 4) +
         "\" y=\"" + px(y + 12) + "\"" + (b.key.empty() ? "" : " data-key=\"" + escape(b.key) + "\" data-value=\"" + exact(b.value) + "\"") +
         ">" + num(b.value) + " " + escape(unit) + "</text>";
  }
  return s + "</svg></figure>\n";
}

// ---- skeletons ------------------------------------------------------------------------------

struct SkeletonMark {
  int node = -1;
  Rgb colour;
  double radius_px = 4;
  std::string label, title;
};

/// The skeleton of `tree` as SVG segments (width from the radius, at least a hairline), grey,
/// or in the colour `segment_colour` gives (by child node; {} for the default), with marks.
std::string skeleton_view(const skeleton::Tree& tree, View view, int height,
                          const std::vector<std::pair<Rgb, std::string>>& segment_style,
                          const std::vector<int>& segment_class, const std::vector<SkeletonMark>& marks,
                          const std::string& caption) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  for (const auto& n : tree.nodes) {
    lo = lo.cwiseMin(n.position - Eigen::Vector3d::Constant(n.radius));
    hi = hi.cwiseMax(n.position + Eigen::Vector3d::Constant(n.radius));
  }
  if (tree.nodes.empty()) lo = hi = Eigen::Vector3d::Zero();
  const auto size = view_size(view, lo, hi, height, 2 * height);
  const Projection proj = fit_view(view, lo, hi, size[0], size[1]);
  // Segments grouped by class and width (one path each: a few bytes a segment).
  std::map<std::pair<int, int>, std::string> paths;
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const auto& n = tree.nodes[i];
    if (n.parent < 0) continue;
    const auto& p = tree.nodes[static_cast<std::size_t>(n.parent)];
    const int width = std::clamp(static_cast<int>(std::lround(2.0 * 0.5 * (n.radius + p.radius) * proj.scale * 2)), 1, 40);
    const int cls = segment_class.empty() ? 0 : segment_class[i];
    const Eigen::Vector2d a = proj.to_pixel(p.position), b = proj.to_pixel(n.position);
    paths[{cls, width}] += "M" + px(a.x()) + " " + px(a.y()) + "L" + px(b.x()) + " " + px(b.y());
  }
  std::string s = "<figure><svg class=\"skeleton\" width=\"" + std::to_string(size[0]) + "\" height=\"" +
                  std::to_string(size[1]) + "\" viewBox=\"0 0 " + std::to_string(size[0]) + " " +
                  std::to_string(size[1]) + "\" xmlns=\"http://www.w3.org/2000/svg\" font-size=\"11\">";
  for (const auto& [k, d] : paths) {
    const Rgb c = segment_style.empty() ? Rgb{150, 150, 150} : segment_style[static_cast<std::size_t>(k.first)].first;
    s += "<path d=\"" + d + "\" stroke=\"" + css(c) + "\" stroke-width=\"" + std::to_string(k.second / 2.0).substr(0, 4) +
         "\" stroke-linecap=\"round\" fill=\"none\"/>";
  }
  for (const SkeletonMark& m : marks) {
    const Eigen::Vector2d p = proj.to_pixel(tree.nodes[static_cast<std::size_t>(m.node)].position);
    s += "<g class=\"mark\"><title>" + escape(m.title) + "</title><circle cx=\"" + px(p.x()) + "\" cy=\"" + px(p.y()) +
         "\" r=\"" + px(m.radius_px) + "\" fill=\"" + css(m.colour) + "\" fill-opacity=\"0.75\" stroke=\"#000\" stroke-width=\"0.5\"/>";
    if (!m.label.empty())
      s += "<text x=\"" + px(p.x() + m.radius_px + 2) + "\" y=\"" + px(p.y() - 2) + "\">" + escape(m.label) + "</text>";
    s += "</g>";
  }
  return s + "</svg><figcaption>" + escape(caption) + "</figcaption></figure>\n";
}

std::string node_description(const skeleton::Tree& tree, int i) {
  const auto& n = tree.nodes[static_cast<std::size_t>(i)];
  std::string d = "node " + std::to_string(i);
  if (!n.source.label.empty()) d += " (" + n.source.label + ")";
  if (n.source.line > 0) d += ", line " + std::to_string(n.source.line);
  d += ", at (" + num(n.position.x()) + ", " + num(n.position.y()) + ", " + num(n.position.z()) + "), radius " +
       num(n.radius);
  return d;
}

/// The tree's nodes in breadth-first order from the root (parents before children; no recursion:
/// measured skeletons have chains of 100 000 nodes).
std::vector<int> breadth_first(const skeleton::Tree& tree) {
  std::vector<int> order;
  if (tree.root < 0) return order;
  order.push_back(tree.root);
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int c : tree.nodes[static_cast<std::size_t>(order[k])].children) order.push_back(c);
  return order;
}

// ---- regularization -------------------------------------------------------------------------

/// For each input node, the node of the meshed tree it became (-1: removed), by source (line and
/// label) where those tell the nodes apart, else by exact position.
std::vector<int> match_nodes(const skeleton::Tree& input, const skeleton::Tree& meshed) {
  std::map<std::pair<long, std::string>, int> by_source;
  bool unique = true;
  for (std::size_t i = 0; i < input.nodes.size() && unique; ++i) {
    const auto& src = input.nodes[i].source;
    unique = (src.line > 0 || !src.label.empty()) && by_source.emplace(std::make_pair(src.line, src.label), 0).second;
  }
  std::vector<int> match(input.nodes.size(), -1);
  if (unique) {
    by_source.clear();
    for (std::size_t i = 0; i < meshed.nodes.size(); ++i)
      by_source.emplace(std::make_pair(meshed.nodes[i].source.line, meshed.nodes[i].source.label), static_cast<int>(i));
    for (std::size_t i = 0; i < input.nodes.size(); ++i) {
      const auto it = by_source.find({input.nodes[i].source.line, input.nodes[i].source.label});
      if (it != by_source.end()) match[i] = it->second;
    }
  } else {
    std::map<std::array<double, 3>, int> by_position;
    for (std::size_t i = 0; i < meshed.nodes.size(); ++i) {
      const auto& p = meshed.nodes[i].position;
      by_position.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<int>(i));
    }
    for (std::size_t i = 0; i < input.nodes.size(); ++i) {
      const auto& p = input.nodes[i].position;
      const auto it = by_position.find({p.x(), p.y(), p.z()});
      if (it != by_position.end()) match[i] = it->second;
    }
  }
  return match;
}

std::string regularization_section(const ReportTree& rt, const std::string& key, int height) {
  const MeshTreeResult& r = *rt.result;
  std::string s = "<h3>What regularization changed</h3>\n";
  s += "<table class=\"figures\">" +
       figure_row("nodes after regularization", key + "regularized_nodes", r.report.regularized_nodes) + "</table>\n";
  auto lines = [&](const std::vector<std::string>& items, const std::string& none) {
    if (items.empty()) return "<p class=\"note\">" + escape(none) + "</p>\n";
    std::string l = "<ul>";
    for (const auto& i : items) l += "<li>" + escape(i) + "</li>";
    return l + "</ul>\n";
  };
  s += lines(r.report.regularization, "Regularization changed nothing.");
  if (!r.report.collisions.empty()) s += "<p>Collisions:</p>" + lines(r.report.collisions, "");
  if (!rt.input) {
    s += "<p class=\"note\">The tree as read was not given: the meshed skeleton is drawn alone.</p>";
    return s + skeleton_view(r.tree, View::front, height, {}, {}, {}, "skeleton meshed (front)");
  }
  const skeleton::Tree& in = *rt.input;
  const std::vector<int> match = match_nodes(in, r.tree);
  // kept below: the node or one of its descendants is in the meshed tree.
  const std::vector<int> order = breadth_first(in);
  std::vector<char> kept_below(in.nodes.size(), 0);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const auto i = static_cast<std::size_t>(*it);
    if (match[i] >= 0) kept_below[i] = 1;
    const int p = in.nodes[i].parent;
    if (kept_below[i] && p >= 0) kept_below[static_cast<std::size_t>(p)] = 1;
  }
  enum { kept = 0, pruned = 1, merged = 2, filtered = 3 };
  std::vector<int> cls(in.nodes.size(), kept);
  std::vector<SkeletonMark> marks;
  std::vector<std::string> pruned_list, merged_list;
  std::vector<std::pair<double, int>> changes;
  std::size_t pruned_nodes = 0;
  for (int i : order) {
    const auto u = static_cast<std::size_t>(i);
    const int p = in.nodes[u].parent;
    if (match[u] < 0 && !kept_below[u]) {
      cls[u] = pruned;
      ++pruned_nodes;
      if (p >= 0 && kept_below[static_cast<std::size_t>(p)]) {  // where a pruned part was cut off
        std::size_t size = 0;
        std::vector<int> stack{i};
        while (!stack.empty()) {
          const int k = stack.back();
          stack.pop_back();
          ++size;
          for (int c : in.nodes[static_cast<std::size_t>(k)].children) stack.push_back(c);
        }
        pruned_list.push_back(node_description(in, i) + ": " + std::to_string(size) + " node(s) removed");
        marks.push_back({i, {215, 25, 28}, 4, "", "pruned here: " + pruned_list.back()});
      }
    } else if (match[u] < 0) {
      cls[u] = merged;
      merged_list.push_back(node_description(in, i));
      marks.push_back({i, {255, 140, 0}, 3.5, "", "merged into a neighbour or removed at a bend: " + merged_list.back()});
    } else {
      const double r0 = in.nodes[u].radius, r1 = r.tree.nodes[static_cast<std::size_t>(match[u])].radius;
      const double change = r0 > 0 ? r1 / r0 - 1.0 : 0.0;
      if (std::abs(change) > 0.01) {
        cls[u] = filtered;
        changes.push_back({-std::abs(change), i});
      }
    }
  }
  std::sort(changes.begin(), changes.end());
  std::vector<std::string> change_list;
  for (std::size_t k = 0; k < changes.size(); ++k) {
    const int i = changes[k].second;
    const auto u = static_cast<std::size_t>(i);
    const double r1 = r.tree.nodes[static_cast<std::size_t>(match[u])].radius;
    const std::string text = node_description(in, i) + ": radius " + num(in.nodes[u].radius) + " -> " + num(r1);
    if (k < 12) change_list.push_back(text);
    marks.push_back({i, {40, 100, 220}, 2 + std::min(6.0, 20 * std::abs(changes[k].first)), "", "radius filtered: " + text});
  }
  const std::vector<std::pair<Rgb, std::string>> style = {{{150, 150, 150}, "kept"},
                                                           {{215, 25, 28}, "pruned (regularization or collisions)"},
                                                           {{255, 140, 0}, "merged / removed at a bend"},
                                                           {{40, 100, 220}, "radius changed by more than 1%"}};
  s += "<div class=\"row\">" +
       skeleton_view(in, View::front, height, style, cls, marks, "the tree as read, front: what was changed") +
       skeleton_view(in, View::side, height, style, cls, marks, "side") + "</div>\n" + legend(style);
  s += "<p>" + std::to_string(pruned_list.size()) + " part(s) pruned (" + std::to_string(pruned_nodes) + " nodes), " +
       std::to_string(merged_list.size()) + " node(s) merged or removed at bends, " + std::to_string(changes.size()) +
       " radius(es) changed by more than 1%.</p>\n";
  auto capped = [&](std::vector<std::string> items, const std::string& title) {
    if (items.empty()) return std::string();
    const std::size_t n = items.size();
    if (n > 12) items.resize(12), items.push_back("... and " + std::to_string(n - 12) + " more");
    return "<p>" + escape(title) + ":</p>" + lines(items, "");
  };
  s += capped(pruned_list, "Pruned");
  s += capped(merged_list, "Merged or removed at a bend");
  s += capped(change_list, "Largest radius changes");
  return s;
}

// ---- warnings -------------------------------------------------------------------------------

std::string warnings_section(const ReportTree& rt, int height) {
  const MeshTreeResult& r = *rt.result;
  const skeleton::Tree& tree = rt.input ? *rt.input : r.tree;
  std::vector<std::string> all = r.report.input_warnings;
  all.insert(all.end(), r.model.warnings.begin(), r.model.warnings.end());
  std::string s = "<h3>Warnings</h3>\n";
  if (all.empty()) return s + "<p class=\"note\">No warnings.</p>\n";
  std::multimap<long, int> by_line;
  std::map<std::string, int> by_label;
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    if (tree.nodes[i].source.line > 0) by_line.emplace(tree.nodes[i].source.line, static_cast<int>(i));
    if (!tree.nodes[i].source.label.empty()) by_label.emplace(tree.nodes[i].source.label, static_cast<int>(i));
  }
  // "FILE:17: ...", "line 17", "node 5 (E12)" and "node 5 (line 17)" name nodes.
  static const std::regex line_re(R"((?:^|[^0-9])(?::(\d+):|\blines? (\d+)))");
  static const std::regex label_re(R"(\bnode -?\d+ \(([^)\s]+)\))");
  std::vector<SkeletonMark> marks;
  std::string list = "<ol class=\"warnings\">";
  for (std::size_t w = 0; w < all.size(); ++w) {
    std::set<int> nodes;
    std::set<long> named_lines;
    for (std::sregex_iterator it(all[w].begin(), all[w].end(), line_re), end; it != end; ++it) {
      const std::string digits = (*it)[1].matched ? (*it)[1].str() : (*it)[2].str();
      const long line = std::stol(digits);
      named_lines.insert(line);
      const auto range = by_line.equal_range(line);
      for (auto i = range.first; i != range.second; ++i) nodes.insert(i->second);
    }
    for (std::sregex_iterator it(all[w].begin(), all[w].end(), label_re), end; it != end; ++it) {
      const std::string label = (*it)[1].str();
      if (label.rfind("line", 0) == 0) continue;
      const auto i = by_label.find(label);
      if (i != by_label.end()) nodes.insert(i->second);
    }
    list += "<li>" + escape(all[w]);
    if (!named_lines.empty()) {
      list += "<br><span class=\"note\">input line(s):";
      for (long l : named_lines) list += " " + std::to_string(l);
      list += "</span>";
    }
    if (!nodes.empty()) {
      list += "<br><span class=\"note\">skeleton node(s): ";
      std::size_t k = 0;
      for (int n : nodes) {
        if (k++ == 6) {
          list += "; ... (" + std::to_string(nodes.size()) + " in all)";
          break;
        }
        list += (k > 1 ? "; " : "") + escape(node_description(tree, n));
        marks.push_back({n, {160, 0, 200}, 4, std::to_string(w + 1), "warning " + std::to_string(w + 1) + ": " + all[w]});
      }
      list += "</span>";
    }
    list += "</li>";
  }
  list += "</ol>\n";
  if (!marks.empty())
    s += "<div class=\"row\">" +
         skeleton_view(tree, View::front, height, {}, {}, marks, "nodes the warnings name (numbered as below), front") +
         "</div>\n";
  return s + list;
}

// ---- one tree -------------------------------------------------------------------------------

std::string tree_section(const ReportTree& rt, std::size_t index, const HtmlReportOptions& o) {
  const MeshTreeResult& r = *rt.result;
  const MeshReport& rep = r.report;
  const std::string key = "trees/" + std::to_string(index) + "/";
  const TreeSurface surface = tree_surface(r);
  const core::SurfaceMesh& mesh = surface.mesh;
  const bool has_volume = static_cast<bool>(r.volume);
  ElementQuality q;
  if (has_volume) q = element_quality(r.volume->mesh, o.worst_elements);

  std::string s = "<section id=\"tree-" + std::to_string(index) + "\"><h2>Tree " + std::to_string(index) +
                  (r.tree.name.empty() ? "" : ": " + escape(r.tree.name)) + "</h2>\n";

  // Figures.
  const std::string unit = rep.unit.empty() ? "(unit undeclared)" : rep.unit;
  std::string fig = "<table class=\"figures\"><caption>Input and pieces</caption>";
  fig += figure_row("skeleton nodes", key + "input/nodes", rep.input.nodes);
  fig += figure_row("joints (branching nodes)", key + "input/joints", rep.input.joints);
  fig += figure_row("branches", key + "input/branches", rep.input.branches);
  fig += figure_row("tips", key + "input/tips", rep.input.tips);
  fig += figure_row("height", key + "input/height", rep.input.height, num(rep.input.height), unit);
  fig += figure_row("joint pieces", key + "pieces/joints", rep.pieces.joints);
  fig += figure_row("branch pieces", key + "pieces/branches", rep.pieces.branches);
  fig += figure_row("ports", key + "pieces/ports", rep.pieces.ports);
  fig += figure_row("piece surface triangles", key + "pieces/surface_triangles", rep.pieces.surface_triangles);
  fig += figure_row("handles (genus)", key + "pieces/handles", rep.pieces.handles, std::to_string(rep.pieces.handles));
  if (rep.surface) {
    fig += figure_row("surface vertices", key + "surface/vertices", rep.surface->vertices);
    fig += figure_row("surface triangles", key + "surface/triangles", rep.surface->triangles);
    if (rep.surface->closed)
      fig += figure_row("enclosed / skeleton volume", key + "surface/volume_ratio", rep.surface->volume_ratio,
                        num(rep.surface->volume_ratio));
  }
  fig += "</table>";
  if (rep.quads) {
    const auto& qd = *rep.quads;
    fig += "<table class=\"figures\"><caption>All-quad surface (" + std::string(qd.closed ? "closed" : "open") +
           ")</caption>";
    fig += figure_row("quads", key + "quads/quads", qd.quads);
    fig += figure_row("quad vertices", key + "quads/vertices", qd.vertices);
    fig += figure_row("smallest scaled Jacobian", key + "quads/min_scaled_jacobian", qd.min_scaled_jacobian,
                      num(qd.min_scaled_jacobian));
    fig += figure_row("scaled Jacobian, 1st percentile", key + "quads/scaled_jacobian_percentiles/p1",
                      qd.scaled_jacobian_p1, num(qd.scaled_jacobian_p1));
    fig += figure_row("quads below 0.3", key + "quads/quads_below_0_3", qd.below_0_3);
    fig += "</table>";
  }
  if (rep.volume) {
    const auto& v = *rep.volume;
    const auto& qq = v.quality;
    fig += "<table class=\"figures\"><caption>Volume mesh</caption>";
    fig += figure_row("nodes", key + "volume/nodes", v.nodes);
    fig += figure_row("tetrahedra", key + "volume/tetrahedra", v.tetrahedra);
    fig += figure_row("boundary faces", key + "volume/boundary_faces", v.boundary_faces);
    fig += figure_row("volume", key + "volume/volume", v.volume, num(v.volume), unit + "^3");
    fig += figure_row("smallest dihedral angle", key + "quality/min_dihedral_deg", qq.min_dihedral_deg,
                      num(qq.min_dihedral_deg), "deg");
    fig += figure_row("largest dihedral angle", key + "quality/max_dihedral_deg", qq.max_dihedral_deg,
                      num(qq.max_dihedral_deg), "deg");
    fig += figure_row("smallest dihedral, 1st percentile", key + "quality/min_dihedral_percentiles_deg/p1",
                      qq.dihedral_p01, num(qq.dihedral_p01), "deg");
    fig += figure_row("smallest dihedral, 5th percentile", key + "quality/min_dihedral_percentiles_deg/p5",
                      qq.dihedral_p05, num(qq.dihedral_p05), "deg");
    fig += figure_row("smallest dihedral, median", key + "quality/min_dihedral_percentiles_deg/p50", qq.dihedral_p50,
                      num(qq.dihedral_p50), "deg");
    fig += figure_row("largest radius-edge ratio", key + "quality/max_radius_edge", qq.max_radius_edge,
                      num(qq.max_radius_edge));
    fig += figure_row("radius-edge ratio, 99th percentile", key + "quality/radius_edge_percentiles/p99",
                      qq.radius_edge_p99, num(qq.radius_edge_p99));
    fig += figure_row("tetrahedra below 5 deg", key + "quality/tets_below_5deg", qq.below_5deg);
    fig += "</table>";
    if (!v.pieces_meshed_after_a_failure.empty()) {
      fig += "<p>Pieces meshed only by a later attempt:</p><ul>";
      for (const auto& l : v.pieces_meshed_after_a_failure) fig += "<li>" + escape(l) + "</li>";
      fig += "</ul>";
    }
  }
  s += "<div class=\"row\">" + fig + "</div>\n";

  // Whole-tree views in three colourings.
  std::vector<Rgb> by_kind(mesh.triangles.size()), by_order(mesh.triangles.size()), by_quality(mesh.triangles.size());
  std::vector<double> face_quality(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto piece = static_cast<std::size_t>(mesh.face_tags[f]);
    const core::Piece* p = piece < r.pieces.size() ? &r.pieces[piece] : nullptr;
    by_kind[f] = part_kind_colour(p ? static_cast<int>(p->kind) : 1);
    by_order[f] = branch_order_colour(p ? p->branch_order : 0);
    if (has_volume && surface.tet[f] >= 0) {
      face_quality[f] = q.min_dihedral[static_cast<std::size_t>(surface.tet[f])];
      by_quality[f] = dihedral_colour(face_quality[f]);
    } else {
      face_quality[f] = triangle_angles(mesh, f).first;
      by_quality[f] = quality_colour(face_quality[f] / 60.0);
    }
  }
  std::vector<Marker> worst_markers;
  std::string worst_table;
  if (has_volume) {
    const core::TetMesh& tm = r.volume->mesh;
    worst_table = "<table class=\"list\"><caption>Worst elements (smallest dihedral angle)</caption><tr><th>#</th>"
                  "<th>tetrahedron</th><th>piece</th><th>smallest / largest dihedral (deg)</th><th>radius-edge</th>"
                  "<th>centroid</th></tr>";
    for (std::size_t k = 0; k < q.worst.size(); ++k) {
      const int t = q.worst[k];
      const auto u = static_cast<std::size_t>(t);
      const Eigen::Vector3d c = tet_centroid(tm, t);
      const auto piece = static_cast<std::size_t>(tm.tet_tags[u]);
      const std::string name = piece < r.pieces.size() ? r.pieces[piece].name : "?";
      worst_markers.push_back({c, std::to_string(k + 1),
                               "element " + std::to_string(t) + " in " + name + ": " + num(q.min_dihedral[u]) + " deg"});
      worst_table += "<tr><td>" + std::to_string(k + 1) + "</td><td>" + std::to_string(t) + "</td><td>" + escape(name) +
                     "</td><td>" + num(q.min_dihedral[u]) + " / " + num(q.max_dihedral[u]) + "</td><td>" +
                     num(q.radius_edge[u]) + "</td><td>(" + num(c.x()) + ", " + num(c.y()) + ", " + num(c.z()) +
                     ")</td></tr>";
    }
    worst_table += "</table>\n";
  }
  s += "<h3>Views</h3>\n";
  struct Colouring {
    const char* name;
    const std::vector<Rgb>* colours;
    std::string legend;
  };
  std::vector<std::pair<Rgb, std::string>> kinds = {{part_kind_colour(0), "trunk"}, {part_kind_colour(1), "branch"},
                                                    {part_kind_colour(2), "joint"}};
  int max_order = 0;
  for (const auto& p : r.pieces) max_order = std::max(max_order, p.branch_order);
  std::vector<std::pair<Rgb, std::string>> orders;
  for (int k = 0; k <= std::min(max_order, 7); ++k)
    orders.push_back({branch_order_colour(k), "order " + std::to_string(k) + (k == 7 && max_order > 7 ? "+" : "")});
  const std::vector<Colouring> colourings = {
      {"part kind", &by_kind, legend(kinds)},
      {"branch order", &by_order, legend(orders)},
      {"element quality", &by_quality,
       has_volume ? quality_legend("Each boundary face coloured by the smallest dihedral angle of its tetrahedron; "
                                   "the worst elements are circled and numbered (listed below).",
                                   70.5288)
                  : quality_legend("Each surface triangle coloured by its smallest angle (60 deg: equilateral).", 60.0)}};
  for (const Colouring& c : colourings) {
    s += "<div class=\"row\">";
    for (View v : {View::front, View::side, View::top}) {
      const int h = v == View::top ? o.view_height * 3 / 4 : o.view_height;
      const auto size = view_size(v, surface.lo, surface.hi, h, 2 * o.view_height);
      const Projection proj = fit_view(v, surface.lo, surface.hi, size[0], size[1]);
      const bool quality = c.colours == &by_quality;
      s += picture(render_surface(mesh, *c.colours, proj), proj, quality ? worst_markers : std::vector<Marker>{},
                   std::string(view_name(v)) + ", " + c.name, std::string(view_name(v)) + " " + c.name);
    }
    s += "</div>\n" + c.legend;
  }
  s += worst_table;

  // The worst joint, close up.
  int worst_piece = -1, worst_tet = -1;
  if (has_volume) {
    const core::TetMesh& tm = r.volume->mesh;
    for (int pass = 0; pass < 2 && worst_piece < 0; ++pass) {  // a joint first, else any piece
      double best = kInf;
      for (std::size_t t = 0; t < tm.tets.size(); ++t) {
        const auto piece = static_cast<std::size_t>(tm.tet_tags[t]);
        if (pass == 0 && (piece >= r.pieces.size() || r.pieces[piece].kind != core::PieceKind::joint)) continue;
        if (q.min_dihedral[t] < best) best = q.min_dihedral[t], worst_piece = static_cast<int>(piece), worst_tet = static_cast<int>(t);
      }
    }
  } else {
    for (int pass = 0; pass < 2 && worst_piece < 0; ++pass) {
      double best = kInf;
      for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        const auto piece = static_cast<std::size_t>(mesh.face_tags[f]);
        if (pass == 0 && (piece >= r.pieces.size() || r.pieces[piece].kind != core::PieceKind::joint)) continue;
        if (face_quality[f] < best) best = face_quality[f], worst_piece = static_cast<int>(piece);
      }
    }
  }
  if (worst_piece >= 0 && static_cast<std::size_t>(worst_piece) < r.pieces.size()) {
    const core::Piece& piece = r.pieces[static_cast<std::size_t>(worst_piece)];
    std::vector<int> faces;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      if (mesh.face_tags[f] == worst_piece) {
        faces.push_back(static_cast<int>(f));
        for (int v : mesh.triangles[f]) {
          lo = lo.cwiseMin(mesh.positions[static_cast<std::size_t>(v)]);
          hi = hi.cwiseMax(mesh.positions[static_cast<std::size_t>(v)]);
        }
      }
    s += "<h3>Close-up: " + escape(piece.name) + "</h3>\n<p>" +
         std::string(piece.kind == core::PieceKind::joint ? "The joint" : "The piece") + " holding the " +
         (has_volume ? "element with the smallest dihedral angle (" + num(q.min_dihedral[static_cast<std::size_t>(worst_tet)]) +
                           " deg, element " + std::to_string(worst_tet) + ")"
                     : std::string("surface triangle with the smallest angle")) +
         "; skeleton nodes";
    for (std::size_t k = 0; k < piece.skeleton_nodes.size() && k < 12; ++k) {
      const int n = piece.skeleton_nodes[k];
      const auto& src = r.tree.nodes.at(static_cast<std::size_t>(n)).source;
      s += " " + std::to_string(n) + (src.label.empty() ? "" : " (" + escape(src.label) + ")") +
           (src.line > 0 ? " line " + std::to_string(src.line) : "") + (k + 1 < piece.skeleton_nodes.size() ? "," : "");
    }
    if (piece.skeleton_nodes.size() > 12) s += " ...";
    s += ".</p>\n<div class=\"row\">";
    std::vector<Marker> m;
    if (worst_tet >= 0) m.push_back({tet_centroid(r.volume->mesh, worst_tet), "worst", "element " + std::to_string(worst_tet)});
    RenderOptions ro;
    ro.edges = true;
    ro.shading = Shading::flat;
    for (View v : {View::front, View::side}) {
      const auto size = view_size(v, lo, hi, o.view_height, 2 * o.view_height);
      const Projection proj = fit_view(v, lo, hi, size[0], size[1], 0.08);
      s += picture(render_surface(mesh, by_quality, proj, ro, faces), proj, m,
                   std::string(view_name(v)) + ", element quality, edges drawn", std::string("close-up ") + view_name(v));
    }
    if (worst_tet >= 0) {
      // The worst element among its neighbours (the elements sharing a vertex with it) that lie
      // behind it, so that nothing hides it: an exploded cut through the mesh at that element.
      const core::TetMesh& tm = r.volume->mesh;
      const auto& w = tm.tets[static_cast<std::size_t>(worst_tet)];
      const Projection probe = fit_view(View::front, lo, hi, 10, 10);
      const double front = probe.depth(tet_centroid(tm, worst_tet));
      core::SurfaceMesh cluster;
      std::vector<Rgb> colours;
      std::map<int, int> vertex;
      auto add_tet = [&](std::size_t t) {
        const auto& e = tm.tets[t];
        static const int face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
        for (const auto& f : face) {
          std::array<int, 3> tri{};
          for (int k = 0; k < 3; ++k) {
            const int g = e[static_cast<std::size_t>(f[k])];
            const auto it = vertex.emplace(g, static_cast<int>(cluster.positions.size()));
            if (it.second) cluster.positions.push_back(tm.positions[static_cast<std::size_t>(g)]);
            tri[static_cast<std::size_t>(k)] = it.first->second;
          }
          cluster.triangles.push_back(tri);
          colours.push_back(dihedral_colour(q.min_dihedral[t]));
        }
      };
      add_tet(static_cast<std::size_t>(worst_tet));
      for (std::size_t t = 0; t < tm.tets.size(); ++t) {
        if (static_cast<int>(t) == worst_tet) continue;
        const auto& e = tm.tets[t];
        const bool touches = std::any_of(e.begin(), e.end(), [&](int v) { return std::find(w.begin(), w.end(), v) != w.end(); });
        if (touches && probe.depth(tet_centroid(tm, static_cast<int>(t))) <= front) add_tet(t);
      }
      Eigen::Vector3d clo = Eigen::Vector3d::Constant(kInf), chi = -clo;
      for (const auto& p : cluster.positions) clo = clo.cwiseMin(p), chi = chi.cwiseMax(p);
      const int side = o.view_height * 3 / 4;
      const Projection proj = fit_view(View::front, clo, chi, side, side, 0.08);
      s += picture(render_surface(cluster, colours, proj, ro), proj,
                   {{tet_centroid(tm, worst_tet), "worst", "element " + std::to_string(worst_tet)}},
                   "the worst element and its neighbours behind it (front)", "worst element");
    }
    s += "</div>\n";
  }

  // Histograms.
  s += "<h3>Quality histograms</h3>\n<div class=\"row\">";
  if (has_volume) {
    Series lo{"smallest per element", {215, 25, 28}, {}}, hi{"largest per element", {63, 136, 197}, {}};
    Series re{"per element", {89, 161, 79}, {}};
    lo.values.assign(q.min_dihedral.begin(), q.min_dihedral.end());
    hi.values.assign(q.max_dihedral.begin(), q.max_dihedral.end());
    re.values.assign(q.radius_edge.begin(), q.radius_edge.end());
    s += histogram("dihedral", "Dihedral angles of the tetrahedra", "degrees", {lo, hi}, 0, 180, 90);
    s += histogram("radius_edge", "Radius-edge ratio (regular: 0.61)",
                   "circumradius / shortest edge (the last bar: 3 and above)", {re}, 0.5, 3.0, 50);
  }
  Series tlo{"smallest per triangle", {215, 25, 28}, {}}, thi{"largest per triangle", {63, 136, 197}, {}};
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto a = triangle_angles(mesh, f);
    tlo.values.push_back(a.first), thi.values.push_back(a.second);
  }
  s += histogram("triangle_angles", std::string("Triangle angles of the ") + (has_volume ? "boundary" : "surface"), "degrees",
                 {tlo, thi}, 0, 180, 90);
  s += "</div>\n";

  // Stages.
  std::vector<Bar> time, memory;
  for (const auto& st : rep.seconds) {
    time.push_back({st.stage, key + "seconds/" + st.stage, st.seconds});
    memory.push_back({st.stage, key + "stage_peak_memory_mib/" + st.stage, st.peak_memory_mib});
  }
  s += "<h3>Stages</h3>\n<div class=\"row\">" + bars("Time per stage", "s", time, {78, 121, 167}) +
       bars("Peak memory at the end of each stage (this process)", "MiB", memory, {242, 142, 43}) + "</div>\n";

  s += regularization_section(rt, key, o.view_height);
  s += warnings_section(rt, o.view_height);
  return s + "</section>\n";
}

const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1500px}"
    "h2{border-bottom:2px solid #8b5a2b;padding-bottom:.2em;margin-top:2em}"
    ".row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}"
    "figure{margin:0 0 8px 0}figcaption{font-size:12px;color:#555;text-align:center}"
    "table{border-collapse:collapse;font-size:13px;margin:4px 12px 8px 0}"
    "caption{font-weight:bold;text-align:left;padding:2px 0}"
    "th,td{border:1px solid #ccc;padding:2px 6px;text-align:left}td[data-key]{text-align:right}"
    ".legend span{margin-right:14px;font-size:12px}.legend i{display:inline-block;width:12px;height:12px;"
    "margin-right:4px;vertical-align:middle;border:1px solid #888}"
    ".note{color:#555;font-size:13px}svg.view,svg.skeleton{border:1px solid #ddd;background:#fff}"
    "ol.warnings li{margin-bottom:6px}";

}  // namespace

std::string report_html(const std::vector<ReportTree>& trees, const ReportRun& run, const HtmlReportOptions& o) {
  std::string s =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src "
      "'unsafe-inline'\">"
      "<title>arbormesh report: " +
      escape(run.input) + "</title><style>" + kStyle + "</style></head><body>\n";
  s += "<h1>arbormesh mesh report</h1>\n<p>Input: <code>" + escape(run.input) + "</code>";
  if (!run.outputs.empty()) {
    s += "<br>Written:";
    for (const auto& out : run.outputs) s += " <code>" + escape(out) + "</code>";
  }
  s += "</p>\n<table class=\"figures\"><caption>Run</caption>";
  s += figure_row("trees", "trees", trees.size());
  s += figure_row("reading", "seconds_read", run.seconds_read, num(run.seconds_read), "s");
  s += figure_row("writing the outputs", "seconds_export", run.seconds_export, num(run.seconds_export), "s");
  s += figure_row("total", "seconds_total", run.seconds_total, num(run.seconds_total), "s");
  s += figure_row("peak memory", "peak_memory_mib", run.peak_memory_mib, num(run.peak_memory_mib), "MiB");
  s += figure_row("peak memory of the mesher processes", "peak_memory_mesher_mib", run.peak_memory_mesher_mib,
                  num(run.peak_memory_mesher_mib), "MiB");
  s += "</table>\n";
  if (trees.size() > 1) {
    s += "<p>Trees:";
    for (std::size_t k = 0; k < trees.size(); ++k)
      s += " <a href=\"#tree-" + std::to_string(k) + "\">" + std::to_string(k) +
           (trees[k].result && !trees[k].result->tree.name.empty() ? " (" + escape(trees[k].result->tree.name) + ")" : "") +
           "</a>";
    s += "</p>\n";
  }
  for (std::size_t k = 0; k < trees.size(); ++k) {
    if (!trees[k].result) throw core::LogicError("report_html: a tree without a result");
    s += tree_section(trees[k], k, o);
  }
  s += "<h2>Options</h2>\n<table class=\"list\">";
  for (const auto& [name, value] : run.options)
    s += "<tr><th>" + escape(name) + "</th><td>" + escape(value) + "</td></tr>";
  s += "</table>\n";
  if (!run.json.empty()) {
    // The JSON report of the same run, for machines (a data block: browsers do not run it).
    std::string json = run.json;
    for (std::size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3) json.replace(at, 2, "<\\/");
    s += "<script type=\"application/json\" id=\"arbormesh-report-json\">" + json + "</script>\n";
  }
  s += "<p class=\"note\">Made by arbormesh. Pictures drawn by arbormesh's own rasterizer; this file "
       "fetches nothing.</p>\n</body></html>\n";
  return s;
}

std::vector<std::pair<std::string, std::string>> describe_options(const MeshTreeOptions& o) {
  auto d = [](double v) { return num(v, "%.6g"); };
  auto b = [](bool v) { return std::string(v ? "on" : "off"); };
  const auto& rg = o.regularization;
  std::vector<std::pair<std::string, std::string>> out = {
      {"segments-per-circumference", std::to_string(o.model.segments_per_circumference)},
      {"min-segments", std::to_string(o.model.min_segments)},
      {"shrink", d(o.model.skin_shrink)},
      {"max-skin-excess", d(o.joint.max_skin_excess)},
      {"max-shrink", d(o.joint.max_shrink)},
      {"max-joint-balls", std::to_string(o.joint.max_balls)},
      {"tip-cap-height", d(o.branch.tip_cap_height)},
      {"regularize", b(o.regularize)},
      {"min-radius", d(rg.min_radius)},
      {"merge-fraction", d(rg.merge_fraction)},
      {"max-bend", d(rg.max_bend_deg) + " deg"},
      {"max-joint-angle", d(rg.max_joint_angle_deg) + " deg"},
      {"taper", b(rg.taper)},
      {"da-vinci-tolerance", d(rg.da_vinci_tolerance)},
      {"on-collision", o.on_collision == skeleton::CollisionPolicy::fail ? "fail" : "prune"},
      {"parts", o.parts == Parts::all ? "all" : o.parts == Parts::joints ? "joints" : "branches"},
      {"mesher", o.volume.tet.mesher == volume::Mesher::gmsh ? "gmsh" : "tetgen"},
      {"max-radius-edge", d(o.volume.tet.max_radius_edge)},
      {"min-dihedral", d(o.volume.tet.min_dihedral_deg) + " deg"},
      {"size-factor", d(o.volume.tet.size_factor)},
      {"order", std::to_string(o.order)},
      {"materials", o.materials ? "rules given" : "default (green wood)"},
      {"threads", o.threads == 0 ? "all cores" : std::to_string(o.threads)}};
  return out;
}

}  // namespace arbormesh::pipeline
