add_library(arbormesh_skeleton
  src/ball_placement.cpp
  src/mtg_reader.cpp
  src/mtg_writer.cpp
  src/qsm_reader.cpp
  src/regularize.cpp
  src/read_tree.cpp
  src/swc_io.cpp
  src/text_file.cpp
  src/tree.cpp
  src/tree_builder.cpp
  src/tree_edit.cpp
  src/collisions.cpp
  src/tree_model.cpp
  src/union_volume.cpp
  src/treetools_io.cpp
  src/validate.cpp
  src/write_trees.cpp)
add_library(arbormesh::skeleton ALIAS arbormesh_skeleton)
target_include_directories(arbormesh_skeleton PUBLIC include PRIVATE src)
find_package(TBB REQUIRED)
target_link_libraries(arbormesh_skeleton PUBLIC arbormesh::core PRIVATE TBB::tbb)
arbormesh_target_settings(arbormesh_skeleton)
