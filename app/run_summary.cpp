#include "run_summary.h"

#include <cstdio>

namespace arbormesh::app {
namespace {

constexpr std::size_t kTreesListed = 10;  // more trees: the first ten, then the totals

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::string count(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string tree_line(std::size_t k, const pipeline::MeshReport& r) {
  std::string s = "  tree " + std::to_string(k) + ": " + count(r.pieces.joints, "joint", "joints") + ", " +
                  count(r.pieces.branches, "branch", "branches");
  if (r.volume) {
    const auto& v = *r.volume;
    s += "; " + std::to_string(v.tetrahedra) + (r.order == 2 ? " 10-node" : "") + " tetrahedra, " +
         std::to_string(r.second_order ? v.nodes + r.second_order->edges : v.nodes) + " nodes";
    s += format("; dihedral angles %.1f-%.1f deg", v.quality.min_dihedral_deg, v.quality.max_dihedral_deg);
    s += format(", radius-edge ratio <= %.2f", v.quality.max_radius_edge);
    if (v.quality.below_5deg > 0) s += ", " + std::to_string(v.quality.below_5deg) + " below 5 deg";
  } else if (r.surface) {
    s += "; surface of " + std::to_string(r.surface->triangles) + " triangles";
  }
  return s + "\n";
}

}  // namespace

std::string run_summary(const std::vector<pipeline::MeshTreeResult>& results, double seconds, double peak_memory_mib,
                        const std::vector<std::string>& written) {
  std::string s = "arbormesh: meshed " + std::to_string(results.size()) + (results.size() == 1 ? " tree" : " trees") +
                  format(" in %.1f s (peak memory %.0f MiB)\n", seconds, peak_memory_mib);
  std::size_t tets = 0;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k].report;
    if (r.volume) tets += r.volume->tetrahedra;
    if (k < kTreesListed) s += tree_line(k, r);
  }
  if (results.size() > kTreesListed)
    s += "  ... and " + std::to_string(results.size() - kTreesListed) + " more trees; " + std::to_string(tets) +
         " tetrahedra in all\n";
  if (!written.empty()) {
    std::string line = "  wrote";
    for (std::size_t i = 0; i < written.size(); ++i) {
      const std::string item = (i ? ", " : " ") + written[i];
      if (line.size() + item.size() > 110) {
        s += line + (i ? ",\n" : "\n");
        line = "       " + written[i];
      } else {
        line += item;
      }
    }
    s += line + "\n";
  }
  return s;
}

}  // namespace arbormesh::app
