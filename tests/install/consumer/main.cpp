// Meshes a tree through the installed library and prints what a caller can check.
#include <cstdio>

#include "arbormesh/pipeline/load.h"
#include "arbormesh/pipeline/mesh_tree.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: consumer INPUT OUT.msh\n");
    return 1;
  }
  try {
    arbormesh::pipeline::InputOptions in;
    in.path = argv[1];
    const auto trees = arbormesh::pipeline::load_trees(in);
    arbormesh::pipeline::MeshTreeOptions options;
    const arbormesh::pipeline::MeshTreeResult result = arbormesh::pipeline::mesh_tree(trees.at(0), options);
    arbormesh::pipeline::write_outputs({{&result, argv[2]}}, {});
    std::printf("tetrahedra %zu pieces %zu\n", result.volume->mesh.tets.size(), result.pieces.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
