// The pipeline as a library (pipeline/mesh_tree.h): what mesh_tree returns agrees with itself and
// with its report, the report's JSON says the same figures, the named steps give the same pieces,
// the result does not depend on the thread count, and write_outputs is all or nothing.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/pipeline/load.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "checks.h"
#include "test_helpers.h"

namespace arbormesh {
namespace {

skeleton::Tree five_joint_tree() {
  pipeline::InputOptions in;
  in.path = std::string(ARBORMESH_SOURCE_DIR) + "/tests/data/lsystem_5_joints_seed_4.mtg";
  auto trees = pipeline::load_trees(in);
  EXPECT_EQ(trees.size(), 1u);
  return trees.front();
}

pipeline::MeshTreeOptions volume_and_surface(int threads) {
  pipeline::MeshTreeOptions o;
  o.build_surface = true;
  o.build_volume = true;
  o.threads = threads;
  return o;
}

// One meshing of the tree, shared by the tests that only read it.
const pipeline::MeshTreeResult& meshed() {
  static const pipeline::MeshTreeResult r = pipeline::mesh_tree(five_joint_tree(), volume_and_surface(0));
  return r;
}

TEST(Pipeline, ResultAgreesWithItselfAndWithItsReport) {
  const auto& r = meshed();
  const auto& rep = r.report;
  ASSERT_TRUE(r.volume && r.surface && r.piece_info);
  const auto& mesh = r.volume->mesh;
  EXPECT_EQ(r.pieces.size(), r.model.joints.size() + r.model.branches.size());
  EXPECT_EQ(rep.pieces.joints, r.model.joints.size());
  EXPECT_EQ(rep.pieces.branches, r.model.branches.size());
  EXPECT_EQ(r.piece_info->size(), r.pieces.size());
  // Joints first, then branches: the index of a piece is its tet tag.
  for (std::size_t i = 0; i < r.pieces.size(); ++i)
    EXPECT_EQ(r.pieces[i].kind == core::PieceKind::joint, i < r.model.joints.size()) << r.pieces[i].name;
  ASSERT_TRUE(rep.volume && rep.surface);
  EXPECT_EQ(rep.volume->tetrahedra, mesh.tets.size());
  EXPECT_EQ(rep.volume->nodes, mesh.positions.size());
  EXPECT_EQ(rep.volume->boundary_faces, mesh.boundary.size());
  EXPECT_EQ(rep.surface->triangles, r.surface->mesh.triangles.size());
  EXPECT_EQ(rep.surface->vertices, r.surface->mesh.positions.size());
  EXPECT_TRUE(rep.surface->closed);
  // Every tetrahedron tagged with an existing piece, every piece has tetrahedra, and the volume
  // is the one the closed surface encloses.
  std::set<int> tags(mesh.tet_tags.begin(), mesh.tet_tags.end());
  ASSERT_EQ(mesh.tet_tags.size(), mesh.tets.size());
  EXPECT_EQ(*tags.begin(), 0);
  EXPECT_EQ(*tags.rbegin(), static_cast<int>(r.pieces.size()) - 1);
  EXPECT_EQ(tags.size(), r.pieces.size());
  double volume = 0.0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) volume += core::tet_volume(mesh, t);
  EXPECT_NEAR(volume / rep.surface->enclosed_volume, 1.0, 1e-9);
  EXPECT_NEAR(rep.volume->volume, volume, 1e-9 * volume);
  EXPECT_EQ(r.volume->fibre.size(), mesh.tets.size());
  // Stages in the order they ran, each timed once.
  std::vector<std::string> stages;
  for (const auto& s : rep.seconds) stages.push_back(s.stage);
  const std::vector<std::string> first = {"regularize", "model", "joints", "branches"};
  ASSERT_GE(stages.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(stages.begin(), stages.begin() + 4), first);
  EXPECT_EQ(std::set<std::string>(stages.begin(), stages.end()).size(), stages.size());
}

TEST(Pipeline, ReportJsonSaysWhatTheTypedReportSays) {
  const auto& rep = meshed().report;
  const auto j = nlohmann::json::parse(pipeline::report_json(rep));
  EXPECT_EQ(j["input"]["nodes"].get<std::size_t>(), rep.input.nodes);
  EXPECT_EQ(j["input"]["joints"].get<std::size_t>(), rep.input.joints);
  EXPECT_EQ(j["regularized_nodes"].get<std::size_t>(), rep.regularized_nodes);
  EXPECT_EQ(j["pieces"]["joints"].get<std::size_t>(), rep.pieces.joints);
  EXPECT_EQ(j["pieces"]["branches"].get<std::size_t>(), rep.pieces.branches);
  EXPECT_EQ(j["pieces"]["handles"].get<int>(), rep.pieces.handles);
  EXPECT_EQ(j["surface"]["triangles"].get<std::size_t>(), rep.surface->triangles);
  EXPECT_DOUBLE_EQ(j["surface"]["enclosed_volume"].get<double>(), rep.surface->enclosed_volume);
  EXPECT_DOUBLE_EQ(j["surface"]["volume_ratio"].get<double>(), rep.surface->volume_ratio);
  EXPECT_EQ(j["volume"]["tetrahedra"].get<std::size_t>(), rep.volume->tetrahedra);
  EXPECT_EQ(j["volume"]["nodes"].get<std::size_t>(), rep.volume->nodes);
  EXPECT_DOUBLE_EQ(j["volume"]["volume"].get<double>(), rep.volume->volume);
  EXPECT_DOUBLE_EQ(j["quality"]["min_dihedral_deg"].get<double>(), rep.volume->quality.min_dihedral_deg);
  EXPECT_EQ(j["quality"]["tets_below_5deg"].get<std::size_t>(), rep.volume->quality.below_5deg);
  // Per piece, by name, the tetrahedra of the mesh.
  std::size_t total = 0;
  for (const auto& [name, count] : j["quality"]["tetrahedra_per_piece"].items()) total += count.get<std::size_t>();
  EXPECT_EQ(total, rep.volume->tetrahedra);
  EXPECT_EQ(j["quality"]["tetrahedra_per_piece"].size(), meshed().pieces.size());
  EXPECT_EQ(j["order"].get<int>(), 1);
  ASSERT_TRUE(rep.fibre.has_value());
  // Indented and compact JSON are the same document.
  EXPECT_EQ(nlohmann::json::parse(pipeline::report_json(rep, 2)), j);
}

TEST(Pipeline, NamedStepsGiveMeshTreesPieces) {
  const skeleton::Tree tree = five_joint_tree();
  const auto o = volume_and_surface(0);
  const pipeline::PreparedTree prepared = pipeline::prepare_tree(tree, o);
  EXPECT_EQ(prepared.model.joints.size(), meshed().model.joints.size());
  const std::vector<core::Piece> pieces = pipeline::build_pieces(prepared.model, o);
  ASSERT_EQ(pieces.size(), meshed().pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_EQ(pieces[i].name, meshed().pieces[i].name);
    EXPECT_EQ(pieces[i].surface.triangles, meshed().pieces[i].surface.triangles) << pieces[i].name;
    EXPECT_EQ(pieces[i].surface.positions, meshed().pieces[i].surface.positions) << pieces[i].name;
  }
}

TEST(Pipeline, OneThreadGivesTheSameMeshAsAll) {
  const auto one = pipeline::mesh_tree(five_joint_tree(), volume_and_surface(1));
  const auto& all = meshed();
  EXPECT_EQ(one.volume->mesh.positions, all.volume->mesh.positions);
  EXPECT_EQ(one.volume->mesh.tets, all.volume->mesh.tets);
  EXPECT_EQ(one.volume->mesh.tet_tags, all.volume->mesh.tet_tags);
  EXPECT_EQ(one.volume->fibre, all.volume->fibre);
  EXPECT_EQ(one.surface->mesh.triangles, all.surface->mesh.triangles);
}

TEST(Pipeline, WriteOutputsIsAllOrNothing) {
  const auto dir = test::scratch_dir("Pipeline.AllOrNothing");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "tree.msh").string();
  const std::string bad = (dir / "no_such_folder" / "tree.vtu").string();
  try {
    pipeline::write_outputs({{&meshed(), good}, {&meshed(), bad}}, {});
    ADD_FAILURE() << "an output in a missing folder was written";
  } catch (const core::OutputError& e) {
    EXPECT_CONTAINS(e.what(), "no_such_folder");
  }
  EXPECT_FALSE(std::filesystem::exists(good));
  EXPECT_FALSE(std::filesystem::exists(pipeline::sidecar_path(good)));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    ADD_FAILURE() << "left behind: " << entry.path();
  // A volume file from a surface-only result is the caller's mistake, named.
  pipeline::MeshTreeResult surface_only;
  surface_only.surface = meshed().surface;
  surface_only.piece_info = meshed().piece_info;
  EXPECT_THROW(pipeline::write_outputs({{&surface_only, good}}, {}), core::InputError);
  EXPECT_FALSE(std::filesystem::exists(good));
  // Both written when both can be.
  pipeline::write_outputs({{&meshed(), good}, {&meshed(), (dir / "tree.vtu").string()}}, {});
  EXPECT_TRUE(std::filesystem::exists(good));
  EXPECT_TRUE(std::filesystem::exists(dir / "tree.vtu"));
  EXPECT_TRUE(std::filesystem::exists(pipeline::sidecar_path(good)));
}

}  // namespace
}  // namespace arbormesh
