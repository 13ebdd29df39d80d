// The arbormesh Python package's native part (pybind11): read trees, mesh them through
// pipeline::mesh_tree, hand the results over as numpy arrays, write every format the command
// line writes. The GIL is released while a tree is meshed or written.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/core/log.h"
#include "arbormesh/pipeline/load.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/pipeline/report_html.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/tetrahedralize.h"

namespace py = pybind11;
using namespace arbormesh;

namespace {

using Result = std::shared_ptr<const pipeline::MeshTreeResult>;

template <class T>
py::array_t<T> array(std::vector<T> values, std::vector<py::ssize_t> shape) {
  auto* owner = new std::vector<T>(std::move(values));
  py::capsule free_it(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owner->data(), free_it);
}

py::array_t<double> points3(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>* b = nullptr) {
  std::vector<double> v;
  v.reserve(3 * (a.size() + (b ? b->size() : 0)));
  for (const auto& p : a) v.insert(v.end(), {p.x(), p.y(), p.z()});
  if (b)
    for (const auto& p : *b) v.insert(v.end(), {p.x(), p.y(), p.z()});
  const auto n = static_cast<py::ssize_t>(v.size() / 3);
  return array(std::move(v), {n, 3});
}

/// Per tetrahedron (TetMesh order), the piece facts the writers put on every element.
struct ElementData {
  std::vector<int> part_id, part_kind, branch_order, material_id, physical;
  std::vector<double> radius, fibre;
};

ElementData element_data(const pipeline::MeshTreeResult& r) {
  ElementData d;
  const auto& m = r.volume->mesh;
  const auto& info = *r.piece_info;
  const auto& mat = r.volume->materials;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const auto i = static_cast<std::size_t>(m.tet_tags[t]);
    d.part_id.push_back(static_cast<int>(i));
    d.part_kind.push_back(static_cast<int>(info[i].kind));
    d.branch_order.push_back(info[i].branch_order);
    d.radius.push_back(info[i].radius);
    // Each element's own fibre (the fibre field), else its piece's.
    const Eigen::Vector3d f = r.volume->fibre.size() == m.tets.size() ? r.volume->fibre[t] : info[i].fibre;
    d.fibre.insert(d.fibre.end(), {f.x(), f.y(), f.z()});
    const int mi = mat.piece_material.empty() ? 0 : mat.piece_material[i];
    d.material_id.push_back(mi);
    d.physical.push_back(mat.from_rules ? mi + 1 : static_cast<int>(i) + 1);
  }
  return d;
}

void require_volume(const pipeline::MeshTreeResult& r) {
  if (!r.volume) throw py::value_error("this result has no volume mesh (mesh(..., volume=False)?)");
}

pipeline::MeshTreeOptions mesh_options(const py::kwargs& kw) {
  pipeline::MeshTreeOptions o;
  o.build_volume = true;
  o.build_surface = true;
  for (const auto& item : kw) {
    const std::string k = py::cast<std::string>(item.first);
    const py::handle v = item.second;
    if (k == "segments_per_circumference") o.model.segments_per_circumference = py::cast<int>(v);
    else if (k == "min_segments") o.model.min_segments = py::cast<int>(v);
    else if (k == "shrink") o.model.skin_shrink = py::cast<double>(v);
    else if (k == "max_skin_excess") o.joint.max_skin_excess = py::cast<double>(v);
    else if (k == "max_shrink") o.joint.max_shrink = py::cast<double>(v);
    else if (k == "max_joint_balls") o.joint.max_balls = py::cast<int>(v);
    else if (k == "max_joint_memory") o.joint.max_memory_mib = py::cast<double>(v);
    else if (k == "regularize") o.regularize = py::cast<bool>(v);
    else if (k == "min_radius") o.regularization.min_radius = py::cast<double>(v);
    else if (k == "merge_fraction") o.regularization.merge_fraction = py::cast<double>(v);
    else if (k == "max_bend") o.regularization.max_bend_deg = py::cast<double>(v);
    else if (k == "max_joint_angle") o.regularization.max_joint_angle_deg = py::cast<double>(v);
    else if (k == "taper") o.regularization.taper = py::cast<bool>(v);
    else if (k == "da_vinci_tolerance") o.regularization.da_vinci_tolerance = py::cast<double>(v);
    else if (k == "on_collision") {
      const auto s = py::cast<std::string>(v);
      if (s != "prune" && s != "fail") throw core::InputError("on_collision must be 'prune' or 'fail', not '" + s + "'");
      o.on_collision = s == "fail" ? skeleton::CollisionPolicy::fail : skeleton::CollisionPolicy::prune;
    } else if (k == "mesher") {
      const auto s = py::cast<std::string>(v);
      if (s != "tetgen" && s != "gmsh") throw core::InputError("mesher must be 'tetgen' or 'gmsh', not '" + s + "'");
      o.volume.tet.mesher = s == "gmsh" ? volume::Mesher::gmsh : volume::Mesher::tetgen;
    } else if (k == "max_radius_edge") o.volume.tet.max_radius_edge = py::cast<double>(v);
    else if (k == "min_dihedral") o.volume.tet.min_dihedral_deg = py::cast<double>(v);
    else if (k == "size_factor") o.volume.tet.size_factor = py::cast<double>(v);
    else if (k == "threads") o.threads = py::cast<int>(v);
    else if (k == "order") o.order = py::cast<int>(v);
    else if (k == "tip_cap_height") o.branch.tip_cap_height = py::cast<double>(v);
    else if (k == "materials") {
      if (!v.is_none())
        o.materials = std::make_shared<const volume::MaterialRules>(volume::read_material_rules(py::cast<std::string>(v)));
    } else if (k == "debug_dir") o.debug_dir = py::cast<std::string>(v);
    else if (k == "volume") o.build_volume = py::cast<bool>(v);
    else if (k == "surface") o.build_surface = py::cast<bool>(v);
    else if (k == "parts") {
      const auto s = py::cast<std::string>(v);
      if (s != "all" && s != "joints" && s != "branches")
        throw core::InputError("parts must be 'all', 'joints' or 'branches', not '" + s + "'");
      o.parts = s == "joints" ? pipeline::Parts::joints : s == "branches" ? pipeline::Parts::branches : pipeline::Parts::all;
      if (o.parts != pipeline::Parts::all) o.build_volume = false;
    } else
      throw py::type_error("mesh() got an unexpected option '" + k + "' (see arbormesh.MESH_OPTIONS)");
  }
  return o;
}

const char* const kMeshOptions[] = {
    "segments_per_circumference", "min_segments", "shrink", "max_skin_excess", "max_shrink", "max_joint_balls", "max_joint_memory", "regularize",
    "min_radius", "merge_fraction", "max_bend", "max_joint_angle", "taper", "da_vinci_tolerance", "on_collision",
    "mesher", "max_radius_edge", "min_dihedral", "size_factor", "threads", "order", "tip_cap_height", "materials",
    "debug_dir", "volume", "surface", "parts"};

}  // namespace

PYBIND11_MODULE(_arbormesh, m) {
  m.doc() = "arbormesh: tree skeletons to tagged finite-element meshes (native part)";
  // Mesher workers are forked while the process is small and before any thread pool exists.
  volume::start_mesher_workers(0);
  core::set_log_level(core::LogLevel::warning);

  static py::exception<core::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<core::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<core::OutputError> output_error(m, "OutputError", PyExc_OSError);
  static py::exception<core::MeshingError> meshing_error(m, "MeshingError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const core::InputError& e) {
      input_error(e.what());
      PyObject *type, *value, *trace;
      PyErr_Fetch(&type, &value, &trace);
      PyErr_NormalizeException(&type, &value, &trace);
      if (value) {
        py::handle(value).attr("file") = e.file;
        py::handle(value).attr("line") = e.line;
      }
      PyErr_Restore(type, value, trace);
    } catch (const core::OutputError& e) {
      output_error(e.what());
      PyObject *type, *value, *trace;
      PyErr_Fetch(&type, &value, &trace);
      PyErr_NormalizeException(&type, &value, &trace);
      if (value) py::handle(value).attr("file") = e.file;
      PyErr_Restore(type, value, trace);
    } catch (const core::MeshingError& e) {
      meshing_error(e.what());
    } catch (const core::Error& e) {
      error(e.what());
    }
  });

  py::class_<skeleton::Tree, std::shared_ptr<skeleton::Tree>>(m, "Tree", "One skeleton tree as read from a file")
      .def_property_readonly("name", [](const skeleton::Tree& t) { return t.name; })
      .def_property_readonly("unit", [](const skeleton::Tree& t) { return t.unit; })
      .def_property_readonly("source_file", [](const skeleton::Tree& t) { return t.source_file; })
      .def_property_readonly("root", [](const skeleton::Tree& t) { return t.root; })
      .def_property_readonly("warnings", [](const skeleton::Tree& t) { return t.warnings; })
      .def_property_readonly("positions",
                             [](const skeleton::Tree& t) {
                               std::vector<Eigen::Vector3d> p;
                               for (const auto& n : t.nodes) p.push_back(n.position);
                               return points3(p);
                             })
      .def_property_readonly("radii",
                             [](const skeleton::Tree& t) {
                               std::vector<double> r;
                               for (const auto& n : t.nodes) r.push_back(n.radius);
                               return array(std::move(r), {static_cast<py::ssize_t>(t.nodes.size())});
                             })
      .def_property_readonly("parents",
                             [](const skeleton::Tree& t) {
                               std::vector<int> p;
                               for (const auto& n : t.nodes) p.push_back(n.parent);
                               return array(std::move(p), {static_cast<py::ssize_t>(t.nodes.size())});
                             })
      .def_property_readonly("lines",
                             [](const skeleton::Tree& t) {
                               std::vector<long> l;
                               for (const auto& n : t.nodes) l.push_back(n.source.line);
                               return array(std::move(l), {static_cast<py::ssize_t>(t.nodes.size())});
                             })
      .def_property_readonly("attributes",
                             [](const skeleton::Tree& t) {
                               py::dict d;
                               for (std::size_t a = 0; a < t.attribute_names.size(); ++a) {
                                 py::list values;
                                 for (const auto& n : t.nodes) values.append(a < n.attributes.size() ? n.attributes[a] : "");
                                 d[py::str(t.attribute_names[a])] = values;
                               }
                               return d;
                             })
      .def("__len__", [](const skeleton::Tree& t) { return t.nodes.size(); })
      .def("__repr__", [](const skeleton::Tree& t) {
        return "<arbormesh.Tree '" + t.name + "': " + std::to_string(t.nodes.size()) + " nodes, unit '" + t.unit + "'>";
      });

  m.def(
      "_read",
      [](const std::string& path, const std::string& input_format, const std::string& radius_feature,
         const std::string& diameter_feature, const std::string& length_unit, const std::string& radius_unit,
         const std::string& to_unit, int tree, const std::vector<std::string>& symbols,
         const std::vector<std::string>& drop_symbols) {
        pipeline::InputOptions o;
        o.path = path;
        o.input_format = input_format;
        o.radius_feature = radius_feature;
        o.diameter_feature = diameter_feature;
        o.length_unit = length_unit;
        o.radius_unit = radius_unit;
        o.to_unit = to_unit;
        o.tree = tree;
        o.symbols = symbols;
        o.drop_symbols = drop_symbols;
        std::vector<skeleton::Tree> trees;
        {
          py::gil_scoped_release release;
          trees = pipeline::load_trees(o);
        }
        std::vector<std::shared_ptr<skeleton::Tree>> out;
        for (auto& t : trees) out.push_back(std::make_shared<skeleton::Tree>(std::move(t)));
        return out;
      },
      py::arg("path"), py::arg("input_format"), py::arg("radius_feature"), py::arg("diameter_feature"),
      py::arg("length_unit"), py::arg("radius_unit"), py::arg("to_unit"), py::arg("tree"), py::arg("symbols"),
      py::arg("drop_symbols"));

  py::class_<pipeline::MeshTreeResult, std::shared_ptr<pipeline::MeshTreeResult>>(m, "_Result")
      .def_property_readonly("has_volume", [](const pipeline::MeshTreeResult& r) { return static_cast<bool>(r.volume); })
      .def_property_readonly("has_surface", [](const pipeline::MeshTreeResult& r) { return static_cast<bool>(r.surface); })
      .def_property_readonly("unit", [](const pipeline::MeshTreeResult& r) { return r.tree.unit; })
      .def_property_readonly("order", [](const pipeline::MeshTreeResult& r) { return r.report.order; })
      .def_property_readonly("report_json", [](const pipeline::MeshTreeResult& r) { return pipeline::report_json(r.report); })
      .def_property_readonly("piece_names",
                             [](const pipeline::MeshTreeResult& r) {
                               std::vector<std::string> names;
                               for (const auto& p : *r.piece_info) names.push_back(p.name);
                               return names;
                             })
      .def_property_readonly("physical_volume_names",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               std::vector<std::string> names;
                               const auto& mat = r.volume->materials;
                               if (mat.from_rules)
                                 for (const auto& x : mat.materials) names.push_back(x.name);
                               else
                                 for (const auto& p : *r.piece_info) names.push_back(p.name);
                               return names;
                             })
      .def_property_readonly("points",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               return points3(r.volume->mesh.positions, &r.volume->quadratic.positions);
                             })
      .def_property_readonly("tetrahedra",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               const auto& v = *r.volume;
                               const bool quad = !v.quadratic.empty();
                               std::vector<int> c;
                               for (std::size_t t = 0; t < v.mesh.tets.size(); ++t) {
                                 for (int k : v.mesh.tets[t]) c.push_back(k);
                                 if (quad)
                                   for (int k : v.quadratic.tet_edges[t]) c.push_back(k);
                               }
                               const py::ssize_t w = quad ? 10 : 4;
                               return array(std::move(c), {static_cast<py::ssize_t>(v.mesh.tets.size()), w});
                             })
      .def_property_readonly("boundary",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               const auto& v = *r.volume;
                               const bool quad = !v.quadratic.empty();
                               std::vector<int> c;
                               for (std::size_t f = 0; f < v.mesh.boundary.size(); ++f) {
                                 for (int k : v.mesh.boundary[f]) c.push_back(k);
                                 if (quad)
                                   for (int k : v.quadratic.face_edges[f]) c.push_back(k);
                               }
                               const py::ssize_t w = quad ? 6 : 3;
                               return array(std::move(c), {static_cast<py::ssize_t>(v.mesh.boundary.size()), w});
                             })
      .def_property_readonly("boundary_kind",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               std::vector<int> k(r.volume->mesh.boundary_tags.begin(), r.volume->mesh.boundary_tags.end());
                               return array(std::move(k), {static_cast<py::ssize_t>(r.volume->mesh.boundary.size())});
                             })
      .def_property_readonly("boundary_part_id",
                             [](const pipeline::MeshTreeResult& r) {
                               require_volume(r);
                               // mesh_volume lists every piece's faces, piece by piece, in order.
                               std::vector<int> part;
                               for (std::size_t i = 0; i < r.pieces.size(); ++i)
                                 part.insert(part.end(), r.pieces[i].surface.triangles.size(), static_cast<int>(i));
                               if (part.size() != r.volume->mesh.boundary.size())
                                 throw core::LogicError("boundary faces do not follow the pieces' faces");
                               return array(std::move(part), {static_cast<py::ssize_t>(r.volume->mesh.boundary.size())});
                             })
      .def("_element_data",
           [](const pipeline::MeshTreeResult& r) {
             require_volume(r);
             ElementData d = element_data(r);
             const auto n = static_cast<py::ssize_t>(d.part_id.size());
             py::dict out;
             out["part_id"] = array(std::move(d.part_id), {n});
             out["part_kind"] = array(std::move(d.part_kind), {n});
             out["branch_order"] = array(std::move(d.branch_order), {n});
             out["radius"] = array(std::move(d.radius), {n});
             out["fibre"] = array(std::move(d.fibre), {n, 3});
             out["material_id"] = array(std::move(d.material_id), {n});
             out["physical"] = array(std::move(d.physical), {n});
             return out;
           })
      .def_property_readonly("surface_points",
                             [](const pipeline::MeshTreeResult& r) {
                               if (!r.surface) throw py::value_error("this result has no surface");
                               return points3(r.surface->mesh.positions);
                             })
      .def_property_readonly("surface_triangles",
                             [](const pipeline::MeshTreeResult& r) {
                               if (!r.surface) throw py::value_error("this result has no surface");
                               std::vector<int> c;
                               for (const auto& t : r.surface->mesh.triangles) c.insert(c.end(), t.begin(), t.end());
                               return array(std::move(c), {static_cast<py::ssize_t>(r.surface->mesh.triangles.size()), 3});
                             })
      .def_property_readonly("surface_part_id",
                             [](const pipeline::MeshTreeResult& r) {
                               if (!r.surface) throw py::value_error("this result has no surface");
                               std::vector<int> p(r.surface->mesh.face_tags.begin(), r.surface->mesh.face_tags.end());
                               return array(std::move(p), {static_cast<py::ssize_t>(p.size())});
                             })
      .def(
          "_write",
          [](const std::shared_ptr<pipeline::MeshTreeResult>& r, const std::vector<std::string>& paths, int msh_version,
             bool binary) {
            volume::ExportOptions ex;
            ex.msh_version = msh_version;
            ex.binary = binary;
            std::vector<pipeline::Output> outputs;
            for (const auto& p : paths) outputs.push_back({r.get(), p});
            py::gil_scoped_release release;
            pipeline::write_outputs(outputs, ex);
          },
          py::arg("paths"), py::arg("msh_version"), py::arg("binary"));

  m.def(
      "_mesh",
      [](const std::shared_ptr<skeleton::Tree>& tree, const py::kwargs& kw) {
        const pipeline::MeshTreeOptions o = mesh_options(kw);
        auto result = std::make_shared<pipeline::MeshTreeResult>();
        {
          py::gil_scoped_release release;
          *result = pipeline::mesh_tree(*tree, o);
        }
        return result;
      },
      py::arg("tree"));
  // The HTML report of `arbormesh mesh --report r.html` (pipeline/report_html.h) for these
  // results; inputs: the trees they were meshed from, to draw what regularization changed.
  m.def(
      "_write_report",
      [](const std::vector<std::shared_ptr<pipeline::MeshTreeResult>>& results,
         const std::vector<std::shared_ptr<skeleton::Tree>>& inputs, const std::string& path) {
        if (!inputs.empty() && inputs.size() != results.size())
          throw py::value_error("one input tree per result, or none");
        std::vector<pipeline::ReportTree> trees;
        for (std::size_t k = 0; k < results.size(); ++k)
          trees.push_back({results[k].get(), inputs.empty() ? nullptr : inputs[k].get()});
        pipeline::ReportRun run;
        run.input = inputs.empty() ? std::string() : inputs[0]->source_file;
        py::gil_scoped_release release;
        const std::string html = pipeline::report_html(trees, run);
        core::write_file_atomically(path, [&](std::ostream& out) { out << html; });
      },
      py::arg("results"), py::arg("inputs"), py::arg("path"));
  std::vector<std::string> names(std::begin(kMeshOptions), std::end(kMeshOptions));
  m.attr("MESH_OPTIONS") = names;
}
