#pragma once
/// @file formats.h
/// Readers and writers of each skeleton format. Most users call read_trees() (read_tree.h);
/// these are the per-format entry points it dispatches to. Every reader takes the text of the
/// file (as read by read_text_file) and the path used in messages.

#include <iosfwd>
#include <string>
#include <vector>

#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

/// OpenAlea MTG text (FORM-A). One Tree per plant (top-level entity) that carries geometry.
/// Geometry comes from the finest scale with XX/YY/ZZ (each entity's end point); radius from
/// ReadOptions::radius_feature / diameter_feature or the usual feature names. Units from a
/// `.drf` dressing file beside `path` when present. Organs: ReadOptions::symbols and
/// drop_symbols select entity classes; without them, classes at the geometric scale that never
/// carry a diameter while others do are left out, with a warning.
/// @throws InputError for syntax errors and for files without coordinates (saying what the
///         file has and what is missing)
std::vector<Tree> read_mtg(const std::string& text, const std::string& path, const ReadOptions& options);

/// The entity classes of an MTG file with their counts, in CLASSES order (classes without
/// entities included). Same options and errors as read_mtg up to the choice of features.
std::vector<MtgClassSummary> summarize_mtg_classes(const std::string& text, const std::string& path,
                                                   const ReadOptions& options);

/// SWC: `id type x y z radius parent` per line, `#` comments. One Tree per root.
std::vector<Tree> read_swc(const std::string& text, const std::string& path, const ReadOptions& options);

/// raycloudtools/treetools tree file: one tree per line, `x,y,z,radius,parent_id[,...]` groups.
/// A trunks-only file (`x,y,z,radius` per line, no parent_id) holds no branch structure and is
/// rejected with an InputError saying so.
std::vector<Tree> read_treetools(const std::string& text, const std::string& path, const ReadOptions& options);

/// TreeQSM cylinder text output (tab/space separated, no header, 1-based parent, 0 = none).
std::vector<Tree> read_treeqsm_txt(const std::string& text, const std::string& path, const ReadOptions& options);

/// QSM cylinder CSV with a header: SimpleForest / rTwig (ID, parentID, startX.., endX.., radius)
/// or TreeQSM exports (radius, length, start_x.., axis_x.., parent).
std::vector<Tree> read_qsm_csv(const std::string& text, const std::string& path, const ReadOptions& options);

/// TreeQSM's MATLAB output (.mat as MATLAB's default -v7 and -v6 saves write it, read with
/// libmatio; binary, so it takes the path; v7.3 HDF5 files are refused with a message saying
/// how to save a v7 one):
/// a struct with a `cylinder` struct (TreeQSM 2.3+: `qsm`, `QSM`, `OptQSM`, ...; each model of
/// a struct array is its own tree) or TreeQSM 2.0's top-level arrays Rad, Len, Sta, Axe, CPar.
/// Cylinders are converted like read_treeqsm_txt's.
/// @throws InputError naming the variable, field and cylinder of the first problem (no line:
///         `FILE: OptQSM.cylinder.radius(17) must be a positive number, found -0.1`)
std::vector<Tree> read_treeqsm_mat(const std::string& path, const ReadOptions& options);

/// Skeleton graph as a PLY file (ASCII, binary little or big endian; pass the file's bytes):
/// `element vertex` with x, y, z and a radius (`radius`, `r`, `radii`; or `diameter`, `width`
/// as twice the radius; or the property ReadOptions::radius_feature / diameter_feature names),
/// `element edge` with `vertex1 vertex2` (also `v1 v2`, or a `vertex_indices` list, a longer
/// list being a polyline). Without vertex radii, a radius on the edges is used: each vertex
/// takes its edge to the parent's, the root its thickest edge's. Other scalar vertex
/// properties are kept as attributes.
/// The graph becomes trees: one per connected component, the largest (most vertices) first;
/// the root is the component's lowest vertex (smallest z) of degree 1; parents by a
/// breadth-first walk from it. Vertices on no edge are left out and an edge given twice kept
/// once, both with a warning.
/// @throws InputError for a cycle (naming two of its vertices and the edge that closes it), a
///         self-loop, missing radii (saying which property is needed), a point cloud (no
///         edges: the point-cloud front end is the way for those) or a surface mesh
std::vector<Tree> read_ply_graph(const std::string& bytes, const std::string& path, const ReadOptions& options);

/// Skeleton graph as an OBJ line set: `v x y z radius` (the 4th value is the radius; a vertex
/// line of 3 values has none, 6 or 7 are colours) and `l a b [c ...]` polylines (1-based,
/// negative indices relative, `a/t` texture indices ignored, `\` continues a line). Faces are
/// ignored with a warning; a file of faces only is refused as a surface mesh. Trees as
/// read_ply_graph; vertex labels are OBJ's 1-based indices.
/// @throws InputError as read_ply_graph, naming the line
std::vector<Tree> read_obj_graph(const std::string& text, const std::string& path, const ReadOptions& options);

/// Writers. Each writes the tree in its unit and records it in a `# unit: <name>` comment.
void write_swc(std::ostream& out, const Tree& tree);
void write_treetools(std::ostream& out, const std::vector<Tree>& trees);
void write_mtg(std::ostream& out, const Tree& tree);

/// `path` for tree k of n: unchanged when n == 1, else `_<k>` (0-based, as --tree K) before the
/// extension: `out.swc` -> `out_0.swc`, `out_1.swc`.
std::string per_tree_path(const std::string& path, std::size_t k, std::size_t n);

/// Writes `trees` to `path` in the format of its extension (.swc, .csv/.txt treetools, .mtg).
/// An .swc or .mtg with several trees writes one file per tree (per_tree_path). Files are
/// written to temporaries and renamed only when all succeeded.
/// @returns the paths written
std::vector<std::string> write_trees(const std::string& path, const std::vector<Tree>& trees);

}  // namespace arbormesh::skeleton
