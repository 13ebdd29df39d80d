#pragma once
/// @file report_html.h
/// The HTML report of `arbormesh mesh --report report.html`: one self-contained file (pictures
/// as inline PNG data and SVG, no scripts, nothing fetched) covering every tree of a run:
/// shaded views (front, side, top) coloured by part kind, branch order and element quality
/// with the worst elements marked, a close-up of the worst joint, histograms of dihedral
/// angles, radius-edge ratios and triangle angles, per-stage time and memory, what
/// regularization changed drawn on the skeleton, the warnings with the nodes and input lines
/// they name, and the options. Every figure the JSON report also has carries its JSON path and
/// full-precision value (`data-key`, `data-value`), so the two can be checked against each
/// other. Deterministic: the same results give the same bytes.

#include <string>
#include <utility>
#include <vector>

#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::pipeline {

/// One tree of a report.
struct ReportTree {
  const MeshTreeResult* result = nullptr;
  /// The tree as read, before regularization: what regularization changed is drawn against
  /// it. Null: the regularized tree is drawn alone.
  const skeleton::Tree* input = nullptr;
};

/// The run around the trees (the top-level figures of the JSON report of `arbormesh mesh`).
struct ReportRun {
  std::string input;                 ///< the input file
  std::vector<std::string> outputs;  ///< the files written
  double seconds_read = 0.0, seconds_export = 0.0, seconds_total = 0.0;
  double peak_memory_mib = 0.0;         ///< this process
  double peak_memory_mesher_mib = 0.0;  ///< the mesher processes (TetGen, Gmsh)
  /// Option names and values, shown in this order (describe_options gives the pipeline's).
  std::vector<std::pair<std::string, std::string>> options;
  /// The JSON report of the same run, embedded as a data block (`<script type="application/json"
  /// id="arbormesh-report-json">`, never run) for machines; empty: none.
  std::string json;
};

struct HtmlReportOptions {
  int view_height = 420;   ///< pixels of each whole-tree view
  int worst_elements = 8;  ///< elements marked on the quality views and listed
};

/// The report as HTML text.
/// @throws core::InputError when a tree has neither a volume mesh nor a surface
std::string report_html(const std::vector<ReportTree>& trees, const ReportRun& run,
                        const HtmlReportOptions& options = {});

/// The effective options of a mesh_tree run, named as `arbormesh mesh` names them (without the
/// leading dashes), with their values: sizing, regularization, collisions, joints, branches,
/// the volume mesher and its bounds, the order, materials and threads.
std::vector<std::pair<std::string, std::string>> describe_options(const MeshTreeOptions& options);

}  // namespace arbormesh::pipeline
