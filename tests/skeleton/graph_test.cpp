// Skeleton graphs as PLY and OBJ line sets (skeleton/src/graph_reader.cpp): the files below are
// written here, in the shapes skeletonization tools write (a vertex element with x y z and a
// radius or diameter, an edge element with vertex1 vertex2 or a vertex_indices list; OBJ
// `v x y z r` and `l` polylines), ASCII and binary of both byte orders.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/validate.h"
#include "checks.h"
#include "test_helpers.h"

namespace arbormesh::skeleton {
namespace {

using arbormesh::test::input_error;

// A Y: trunk 0 -> 1 (the fork) -> 2 and 3, the trunk's base listed last (vertex 4 -> 0).
//   index   x    y    z    radius
//   0       0    0    1    0.3
//   1       0    0    2    0.2
//   2       1    0    3    0.1
//   3      -1    0    3    0.1
//   4       0    0    0    0.4
struct Y {
  std::vector<std::array<double, 4>> v = {
      {0, 0, 1, 0.3}, {0, 0, 2, 0.2}, {1, 0, 3, 0.1}, {-1, 0, 3, 0.1}, {0, 0, 0, 0.4}};
  std::vector<std::array<int, 2>> e = {{0, 1}, {1, 2}, {3, 1}, {4, 0}};
};

std::string ascii_ply(const std::string& radius_name = "radius", double radius_factor = 1.0) {
  const Y y;
  std::string s = "ply\nformat ascii 1.0\ncomment a Y\nelement vertex 5\nproperty float x\nproperty float y\n"
                  "property float z\nproperty float " + radius_name + "\nelement edge 4\nproperty int vertex1\n"
                  "property int vertex2\nend_header\n";
  for (const auto& v : y.v)
    s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " " +
         std::to_string(v[3] * radius_factor) + "\n";
  for (const auto& e : y.e) s += std::to_string(e[0]) + " " + std::to_string(e[1]) + "\n";
  return s;
}

template <class T>
void put(std::string& out, T value, bool little) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  // The test machine is little endian (x86-64, aarch64).
  if (!little)
    for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// The Y in binary, double coordinates, float radius, edges as a uchar-counted int list.
std::string binary_ply(bool little) {
  const Y y;
  std::string s = std::string("ply\nformat ") + (little ? "binary_little_endian" : "binary_big_endian") +
                  " 1.0\nelement vertex 5\nproperty double x\nproperty double y\nproperty double z\n"
                  "property float radius\nproperty uchar label\nelement edge 4\n"
                  "property list uchar int vertex_indices\nend_header\n";
  for (const auto& v : y.v) {
    for (int k = 0; k < 3; ++k) put<double>(s, v[static_cast<std::size_t>(k)], little);
    put<float>(s, static_cast<float>(v[3]), little);
    put<std::uint8_t>(s, 7, little);
  }
  for (const auto& e : y.e) {
    put<std::uint8_t>(s, 2, little);
    put<std::int32_t>(s, e[0], little);
    put<std::int32_t>(s, e[1], little);
  }
  return s;
}

std::vector<Tree> ply(const std::string& bytes, const ReadOptions& options = {}) {
  return read_ply_graph(bytes, "g.ply", options);
}
std::vector<Tree> obj(const std::string& text) { return read_obj_graph(text, "g.obj", ReadOptions{}); }

std::string write(const std::string& name, const std::string& bytes) {
  const std::string path = (test::scratch_dir("graph") / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// Checks that `t` is the Y: rooted at the base (input index 4), the fork's children the tips.
void expect_y(const Tree& t, double tol = 1e-6) {
  ASSERT_EQ(t.nodes.size(), 5u);
  check_tree_invariants(t);
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.source.label, "4");
  EXPECT_NEAR(root.radius, 0.4, tol);
  ASSERT_EQ(root.children.size(), 1u);
  const Node& first = t.nodes[static_cast<std::size_t>(root.children[0])];
  EXPECT_EQ(first.source.label, "0");
  ASSERT_EQ(first.children.size(), 1u);
  const Node& fork = t.nodes[static_cast<std::size_t>(first.children[0])];
  EXPECT_EQ(fork.source.label, "1");
  EXPECT_NEAR(fork.position.z(), 2.0, tol);
  EXPECT_EQ(fork.children.size(), 2u);
  for (const int c : fork.children) EXPECT_NEAR(t.nodes[static_cast<std::size_t>(c)].radius, 0.1, tol);
}

TEST(PlyGraph, AsciiRootIsTheLowestTip) {
  const auto trees = ply(ascii_ply());
  ASSERT_EQ(trees.size(), 1u);
  expect_y(trees[0]);
  EXPECT_EQ(trees[0].nodes[static_cast<std::size_t>(trees[0].root)].source.line, 17);  // the base's line
}

TEST(PlyGraph, DiameterOrWidthIsTwiceTheRadius) {
  expect_y(ply(ascii_ply("diameter", 2.0)).at(0));
  expect_y(ply(ascii_ply("width", 2.0)).at(0));
  expect_y(ply(ascii_ply("r")).at(0));
  ReadOptions named;
  named.radius_feature = "thickness";
  expect_y(ply(ascii_ply("thickness"), named).at(0));
  EXPECT_CONTAINS(input_error([&] { ply(ascii_ply("thickness")); }), "g.ply:");
  EXPECT_CONTAINS(input_error([&] { ply(ascii_ply("thickness")); }), "no radii");
  EXPECT_CONTAINS(input_error([&] { ply(ascii_ply("thickness")); }), "'radius'");
}

TEST(PlyGraph, BinaryBothByteOrders) {
  for (const bool little : {true, false}) {
    SCOPED_TRACE(little ? "little endian" : "big endian");
    const auto trees = ply(binary_ply(little));
    ASSERT_EQ(trees.size(), 1u);
    expect_y(trees[0]);
    // The other scalar property is kept.
    EXPECT_EQ(trees[0].attribute(trees[0].root, "label"), "7");
  }
}

TEST(PlyGraph, BinaryCutOrHugeCountsGiveInputErrors) {
  const std::string bytes = binary_ply(true);
  const std::size_t body = bytes.find("end_header\n") + 11;
  for (std::size_t cut = body; cut < bytes.size(); cut += 3)
    EXPECT_CONTAINS(input_error([&] { ply(bytes.substr(0, cut)); }), "g.ply:");
  std::string huge = bytes;
  huge.replace(huge.find("vertex 5"), 8, "vertex 999999999999");
  EXPECT_CONTAINS(input_error([&] { ply(huge); }), "more than the rest of the file can hold");
  std::string list = bytes;
  list[list.size() - 9] = static_cast<char>(250);  // the last edge's list count
  EXPECT_CONTAINS(input_error([&] { ply(list); }), "g.ply");
}

TEST(PlyGraph, PolylinesAndEdgeRadii) {
  // One polyline 0-1-2 and an edge 1-3; radii on the edges only.
  const std::string s =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element edge 2\nproperty list uchar int vertex_indices\nproperty float radius\nend_header\n"
      "0 0 0\n0 0 1\n0 0 2\n1 0 1.5\n3 0 1 2 0.2\n2 1 3 0.05\n";
  const auto trees = ply(s);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.nodes.size(), 4u);
  // Root: vertex 0 (z = 0, degree 1) takes its edge's radius; vertex 3 its edge's.
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].source.label, "0");
  EXPECT_NEAR(t.nodes[static_cast<std::size_t>(t.root)].radius, 0.2, 1e-6);
  for (const Node& n : t.nodes)
    if (n.source.label == "3") {
      EXPECT_NEAR(n.radius, 0.05, 1e-6);
    }
  bool warned = false;
  for (const auto& w : t.warnings) warned = warned || w.find("radii from the edges") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(PlyGraph, CycleIsRefusedNamingItsVertices) {
  std::string s = ascii_ply();
  s.replace(s.find("element edge 4"), 14, "element edge 5");
  s += "2 3\n";  // closes the fork's two tips: 1-2-3-1
  const std::string e = input_error([&] { ply(s); });
  EXPECT_CONTAINS(e, "g.ply:22: ");  // the edge that closes it
  EXPECT_CONTAINS(e, "cycle");
  EXPECT_CONTAINS(e, "vertex 3 (line 16) and vertex 2 (line 15)");
  std::string self = ascii_ply();
  self.replace(self.find("element edge 4"), 14, "element edge 5");
  self += "2 2\n";
  EXPECT_CONTAINS(input_error([&] { ply(self); }), "g.ply:22: edge joins vertex 2 (line 15) to itself");
}

TEST(PlyGraph, ComponentsLargestFirstAndRepeatedEdges) {
  // A chain of 2 (vertices 0, 1), then the Y shifted to indices 2..6; an edge repeated; an
  // isolated vertex 7.
  const Y y;
  std::string s = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                  "property float radius\nelement edge 6\nproperty int vertex1\nproperty int vertex2\nend_header\n"
                  "5 5 0 0.1\n5 5 1 0.1\n";
  for (const auto& v : y.v)
    s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " " +
         std::to_string(v[3]) + "\n";
  s += "9 9 9 0.1\n0 1\n";
  for (const auto& e : y.e) s += std::to_string(e[0] + 2) + " " + std::to_string(e[1] + 2) + "\n";
  s += "1 0\n";
  const auto trees = ply(s);
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[0].nodes.size(), 5u);
  EXPECT_EQ(trees[1].nodes.size(), 2u);
  EXPECT_EQ(trees[0].name, "component 0");
  std::string all;
  for (const auto& w : trees[0].warnings) all += w + "\n";
  EXPECT_CONTAINS(all, "1 edge(s) given more than once");
  EXPECT_CONTAINS(all, "1 vertex(es) on no edge");
  EXPECT_CONTAINS(all, "2 components");
  EXPECT_CONTAINS(all, "--tree K");
}

TEST(PlyGraph, PointCloudAndSurfaceAreRefusedSayingWhatToUse) {
  const std::string cloud =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 1 1\n";
  const std::string e = input_error([&] { ply(cloud); });
  EXPECT_CONTAINS(e, "g.ply: a point cloud (2 vertices, no edges)");
  EXPECT_CONTAINS(e, "arbormesh skeleton");
  EXPECT_CONTAINS(e, "point-cloud front end");
  const std::string mesh =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_CONTAINS(input_error([&] { ply(mesh); }), "a surface mesh");
}

TEST(PlyGraph, BadHeadersAndValuesNameTheLine) {
  std::string s = ascii_ply();
  EXPECT_CONTAINS(input_error([&] { ply("plx\n"); }), "g.ply:1: not a PLY file");
  std::string bad_index = s;
  bad_index.replace(bad_index.rfind("4 0"), 3, "4 9");
  EXPECT_CONTAINS(input_error([&] { ply(bad_index); }), "g.ply:21: edge 3: vertex index 9 is not one of the 5");
  std::string bad_number = s;
  bad_number.replace(bad_number.find("0.300000"), 8, "0.3x");
  EXPECT_CONTAINS(input_error([&] { ply(bad_number); }), "g.ply:13: vertex 0 radius: expected a number");
  std::string zero = s;
  zero.replace(zero.find("0.300000"), 8, "0");
  EXPECT_CONTAINS(input_error([&] { ply(zero); }), "g.ply:13: node 0: radius must be a positive number");
  std::string type = s;
  type.replace(type.find("property float x"), 16, "property quad x");
  EXPECT_CONTAINS(input_error([&] { ply(type); }), "g.ply:5: expected 'property TYPE NAME'");
  EXPECT_CONTAINS(input_error([&] { ply(s.substr(0, s.find("end_header"))); }), "no end_header");
  EXPECT_CONTAINS(input_error([&] { ply(s.substr(0, s.size() - 3)); }), "g.ply:21: edge 3 vertex2: the file ends");
}

TEST(ObjGraph, LinesWithRadii) {
  const std::string s =
      "# a Y\no tree\nv 0 0 1 0.3\nv 0 0 2 0.2\nv 1 0 3 0.1\nv -1 0 3 0.1\nv 0 0 0 0.4\n"
      "l 5 1 2 3\nl -2/1 2\nvn 0 0 1\n";
  const auto trees = obj(s);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  ASSERT_EQ(t.nodes.size(), 5u);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].source.label, "5");  // 1-based as in the file
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].source.line, 7);
  EXPECT_NEAR(t.nodes[static_cast<std::size_t>(t.root)].radius, 0.4, 1e-12);
  check_tree_invariants(t);
  // A line continued with a backslash.
  EXPECT_EQ(obj("v 0 0 0 1\nv 0 0 1 1\nv 0 0 2 1\nl 1 \\\n 2 3\n").at(0).nodes.size(), 3u);
}

TEST(ObjGraph, MissingRadiiFacesAndIndices) {
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0\nv 0 0 1\nl 1 2\n"); }), "g.obj:1: the skeleton graph has no radii");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0\nv 0 0 1\nl 1 2\n"); }), "'v x y z radius'");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0 1\nv 0 0 1\nl 1 2\n"); }), "g.obj:2: vertex without a radius");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0 1\nv 0 0 1 1\nl 1 3\n"); }),
                  "g.obj:3: vertex index 3 is not one of the 2");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n"); }),
                  "g.obj:4: a surface mesh");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0 1\nv 0 0 1 1\nv 0 1 1 1\nl 1 2 3 1\n"); }),
                  "g.obj:4: the skeleton graph has a cycle");
  EXPECT_CONTAINS(input_error([&] { obj("v 0 0 0 1\n"); }), "g.obj: no edges found");
}

TEST(GraphFiles, ReadTreesByExtensionAndFormatName) {
  expect_y(read_trees(write("y.ply", binary_ply(false))).at(0));
  expect_y(read_trees(write("y_ascii.PLY", ascii_ply())).at(0));
  EXPECT_EQ(read_trees(write("y.obj", "v 0 0 0 1\nv 0 0 1 1\nl 1 2\n")).at(0).nodes.size(), 2u);
  ReadOptions o;
  o.format = parse_input_format("ply");
  expect_y(read_trees(write("y.graph", ascii_ply()), o).at(0));
  EXPECT_EQ(parse_input_format("obj"), InputFormat::obj_graph);
  EXPECT_CONTAINS(input_error([] { parse_input_format("stl"); }), "ply, obj");
}

}  // namespace
}  // namespace arbormesh::skeleton
