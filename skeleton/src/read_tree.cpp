#include "arbormesh/skeleton/read_tree.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/units.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/validate.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;

InputFormat parse_input_format(const std::string& name) {
  const std::string n = detail::to_lower(name);
  if (n == "mtg") return InputFormat::mtg;
  if (n == "swc") return InputFormat::swc;
  if (n == "treetools" || n == "tree") return InputFormat::treetools;
  if (n == "treeqsm" || n == "treeqsm-txt" || n == "qsm-txt") return InputFormat::treeqsm_txt;
  if (n == "qsm-csv" || n == "qsm") return InputFormat::qsm_csv;
  if (n == "treeqsm-mat" || n == "mat") return InputFormat::treeqsm_mat;
  if (n == "ply" || n == "ply-graph") return InputFormat::ply_graph;
  if (n == "obj" || n == "obj-graph") return InputFormat::obj_graph;
  throw InputError("unknown input format '" + name +
                   "' (known: mtg, swc, treetools, treeqsm, qsm-csv, treeqsm-mat, ply, obj)");
}

namespace {

// Looks at the first non-comment line of a .txt/.csv file to tell the text formats apart.
InputFormat sniff_text_format(const std::string& path) {
  const std::string text = detail::read_text_file(path);
  const auto lines = detail::split_lines(text);
  for (std::size_t i = 0; i < lines.size() && i < 50; ++i) {
    const std::string_view line = detail::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const std::string lower = detail::to_lower(line);
    if (lower.rfind("x,y,z,radius", 0) == 0 || lower.find(",x,y,z,radius") != std::string::npos)
      return InputFormat::treetools;
    // A header naming columns: a QSM cylinder CSV.
    if (lower.find("radius") != std::string::npos && lower.find("parent") != std::string::npos)
      return InputFormat::qsm_csv;
    // Numbers only: TreeQSM's headerless cylinder table (>= 9 columns) or a 7-column SWC.
    const auto fields = detail::split_any(line, " \t,");
    double v = 0;
    bool numeric = !fields.empty();
    for (const auto& f : fields) numeric = numeric && detail::parse_double(f, v);
    if (numeric && fields.size() == 7) return InputFormat::swc;
    if (numeric && fields.size() >= 9) return InputFormat::treeqsm_txt;
    break;
  }
  throw InputError(path, 0,
                   "cannot tell the format of this file from its extension or first lines; name it "
                   "with --input-format (mtg, swc, treetools, treeqsm, qsm-csv, treeqsm-mat, ply, obj)");
}

// The whole file as bytes.
std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "cannot read the file");
  return ss.str();
}

}  // namespace

InputFormat detect_input_format(const std::string& path) {
  const std::string ext = detail::to_lower(std::filesystem::path(path).extension().string());
  if (ext == ".mtg") return InputFormat::mtg;
  if (ext == ".swc") return InputFormat::swc;
  if (ext == ".mat") return InputFormat::treeqsm_mat;
  if (ext == ".ply") return InputFormat::ply_graph;
  if (ext == ".obj") return InputFormat::obj_graph;
  if (ext == ".txt" || ext == ".csv") return sniff_text_format(path);
  throw InputError(
      path, 0,
      "unknown input extension '" + ext +
          "' (known: .mtg, .swc, .txt/.csv tree or QSM files, .mat TreeQSM models, .ply/.obj skeleton graphs; or "
          "use --input-format)");
}

std::vector<MtgClassSummary> summarize_entity_classes(const std::string& path, const ReadOptions& options) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such file");
  const InputFormat format =
      options.format == InputFormat::automatic ? detect_input_format(path) : options.format;
  if (format != InputFormat::mtg) return {};
  return summarize_mtg_classes(detail::read_text_file(path), path, options);
}

std::vector<Tree> read_trees(const std::string& path, const ReadOptions& options) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such file");
  if (std::filesystem::is_directory(path)) throw InputError(path, 0, "is a directory, not a file");
  const InputFormat format =
      options.format == InputFormat::automatic ? detect_input_format(path) : options.format;
  std::vector<Tree> trees;
  // .mat files are read by matio from the file, PLY from its bytes (it may be binary); the
  // others take its text.
  std::string text;
  if (format == InputFormat::ply_graph) text = read_bytes(path);
  else if (format != InputFormat::treeqsm_mat) text = detail::read_text_file(path);
  switch (format) {
    case InputFormat::mtg: trees = read_mtg(text, path, options); break;
    case InputFormat::swc: trees = read_swc(text, path, options); break;
    case InputFormat::treetools: trees = read_treetools(text, path, options); break;
    case InputFormat::treeqsm_txt: trees = read_treeqsm_txt(text, path, options); break;
    case InputFormat::qsm_csv: trees = read_qsm_csv(text, path, options); break;
    case InputFormat::treeqsm_mat: trees = read_treeqsm_mat(path, options); break;
    case InputFormat::ply_graph: trees = read_ply_graph(text, path, options); break;
    case InputFormat::obj_graph: trees = read_obj_graph(text, path, options); break;
    case InputFormat::automatic: AM_ASSERT(false, "format not resolved");
  }
  if (trees.empty()) throw InputError(path, 0, "no tree found");
  for (Tree& tree : trees) {
    // Units the user declared override the file's; radii given in another unit are brought
    // into the length unit so that a Tree has one unit.
    if (!options.length_unit.empty()) {
      if (!core::metres_per_unit(options.length_unit))
        throw InputError("--length-unit: unknown unit '" + options.length_unit + "' (known: " +
                         core::known_units_help() + ")");
      tree.unit = options.length_unit;
    }
    if (!options.radius_unit.empty() && options.radius_unit != tree.unit) {
      if (tree.unit.empty())
        throw InputError("--radius-unit " + options.radius_unit +
                         " needs the unit of the coordinates too: give --length-unit");
      const double f = core::unit_conversion_factor(options.radius_unit, tree.unit);
      scale_tree(tree, 1.0, f, tree.unit);
    }
    if (options.merge_coincident) merge_coincident_nodes(tree);
    check_tree_invariants(tree);
  }
  return trees;
}

}  // namespace arbormesh::skeleton
