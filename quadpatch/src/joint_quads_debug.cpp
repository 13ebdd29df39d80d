#include <fstream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/quadpatch/joint_quads.h"

namespace arbormesh::quadpatch {

namespace {

/// A legacy-VTK polydata file: points, then POLYGONS or LINES, then optional fields.
class VtkPolyData {
 public:
  explicit VtkPolyData(const std::string& path) : path_(path), out_(path) {
    if (!out_) throw core::OutputError(path, "cannot be written");
    out_ << "# vtk DataFile Version 3.0\narbormesh joint quad layout\nASCII\nDATASET POLYDATA\n";
  }
  void points(const std::vector<Eigen::Vector3d>& p) {
    out_ << "POINTS " << p.size() << " double\n";
    for (const auto& x : p) out_ << core::format_exact(x.x()) << ' ' << core::format_exact(x.y()) << ' ' << core::format_exact(x.z()) << '\n';
  }
  template <class Cells>
  void cells(const char* kind, const Cells& cells) {
    std::size_t size = 0;
    for (const auto& c : cells) size += c.size() + 1;
    out_ << kind << ' ' << cells.size() << ' ' << size << '\n';
    for (const auto& c : cells) {
      out_ << c.size();
      for (int v : c) out_ << ' ' << v;
      out_ << '\n';
    }
  }
  void field(const char* where, std::size_t count, const char* name, const std::vector<int>& values) {
    out_ << where << ' ' << count << "\nSCALARS " << name << " int 1\nLOOKUP_TABLE default\n";
    for (int v : values) out_ << v << '\n';
  }
  void finish() {
    out_.close();
    if (!out_) throw core::OutputError(path_, "could not be written completely");
  }

 private:
  std::string path_;
  std::ofstream out_;
};

/// Polylines as one point list and one line cell each.
void write_polylines(const std::string& path, const std::vector<std::vector<Eigen::Vector3d>>& lines,
                     const std::vector<int>& kind) {
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::vector<int>> cells;
  for (const auto& l : lines) {
    cells.emplace_back();
    for (const auto& x : l) cells.back().push_back(static_cast<int>(pts.size())), pts.push_back(x);
  }
  VtkPolyData f(path);
  f.points(pts);
  f.cells("LINES", cells);
  f.field("CELL_DATA", cells.size(), "kind", kind);
  f.finish();
}

/// A surface with one integer field on its points or cells.
template <class Cells>
void write_surface(const std::string& path, const std::vector<Eigen::Vector3d>& points, const Cells& cells,
                   const char* where, const char* name, const std::vector<int>& values) {
  VtkPolyData f(path);
  f.points(points);
  f.cells("POLYGONS", cells);
  f.field(where, std::string(where) == "POINT_DATA" ? points.size() : cells.size(), name, values);
  f.finish();
}

}  // namespace

std::vector<std::string> write_joint_quad_debug(const JointQuads& quads, int joint_id, const std::string& directory) {
  const JointQuadStages& st = quads.stages;
  const std::string stem = directory + "/joint_" + std::to_string(joint_id);
  std::vector<std::string> written;
  written.push_back(stem + "_voronoi.vtk");
  write_surface(written.back(), st.skin.positions, st.skin.triangles, "POINT_DATA", "region", st.voronoi_label);
  {
    std::vector<std::vector<Eigen::Vector3d>> lines;
    for (const auto& e : st.delaunay_edges) lines.push_back({st.tips.at(static_cast<std::size_t>(e[0])), st.tips.at(static_cast<std::size_t>(e[1]))});
    written.push_back(stem + "_delaunay.vtk");
    write_polylines(written.back(), lines, std::vector<int>(lines.size(), 0));
  }
  {
    std::vector<std::vector<Eigen::Vector3d>> lines = st.paths;
    std::vector<int> kind(lines.size(), 0);
    for (const auto& p : st.trimmed_paths) lines.push_back(p), kind.push_back(1);
    written.push_back(stem + "_paths.vtk");
    write_polylines(written.back(), lines, kind);
  }
  written.push_back(stem + "_patches.vtk");
  write_surface(written.back(), quads.mesh.positions, quads.mesh.quads, "CELL_DATA", "patch", st.quad_patch);
  return written;
}

}  // namespace arbormesh::quadpatch
