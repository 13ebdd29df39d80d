add_library(arbormesh_pipeline
  src/joint_debug.cpp
  src/load.cpp
  src/mesh_tree.cpp
  src/outputs.cpp
  src/pieces.cpp
  src/quad_outputs.cpp
  src/quads.cpp
  src/render.cpp
  src/report_html.cpp
  src/sidecar.cpp)
add_library(arbormesh::pipeline ALIAS arbormesh_pipeline)
target_include_directories(arbormesh_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:include> PRIVATE src)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)  # PNG pictures (src/render.cpp)
target_link_libraries(arbormesh_pipeline
  PUBLIC arbormesh::skeleton arbormesh::joints arbormesh::branches arbormesh::volume arbormesh::quadpatch
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json ZLIB::ZLIB)
arbormesh_target_settings(arbormesh_pipeline)
