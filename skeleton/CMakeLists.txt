add_library(arbormesh_skeleton
  src/ball_placement.cpp
  src/cloud_readers.cpp
  src/graph_reader.cpp
  src/las_reader.cpp
  src/mtg_reader.cpp
  src/mtg_writer.cpp
  src/mat_reader.cpp
  src/ply_format.cpp
  src/qsm_reader.cpp
  src/regularize.cpp
  src/read_tree.cpp
  src/swc_io.cpp
  src/text_file.cpp
  src/tree.cpp
  src/tree_builder.cpp
  src/tree_edit.cpp
  src/collisions.cpp
  src/cloud_skeleton.cpp
  src/cloud_graph.cpp
  src/cloud_isolation.cpp
  src/cloud_trunk_sampling.cpp
  src/cloud_classification.cpp
  src/cloud_connectivity.cpp
  src/tree_model.cpp
  src/union_volume.cpp
  src/treetools_io.cpp
  src/validate.cpp
  src/write_trees.cpp)
add_library(arbormesh::skeleton ALIAS arbormesh_skeleton)
target_include_directories(arbormesh_skeleton PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
find_package(TBB REQUIRED)
# TreeQSM's .mat files (mat_reader.cpp): matio reads them, zlib inflates v5 variables for the
# structure check before it. GLOBAL: the tests write .mat files with matio too.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
find_package(ZLIB REQUIRED)
target_link_libraries(arbormesh_skeleton PUBLIC arbormesh::core PRIVATE TBB::tbb PkgConfig::MATIO ZLIB::ZLIB)
arbormesh_target_settings(arbormesh_skeleton)
