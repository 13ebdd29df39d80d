# TetGen has no CMake package on Debian: one imported target for it here.
include(ArbormeshImportedLibraries)

find_package(TBB REQUIRED)

add_library(arbormesh_volume
  src/assemble.cpp
  src/fibre_field.cpp
  src/inp_writer.cpp
  src/materials.cpp
  src/mesher_process.cpp
  src/quality.cpp
  src/second_order.cpp
  src/gmsh_backend.cpp
  src/tetgen_backend.cpp
  src/writers.cpp
  src/tetrahedralize.cpp)
add_library(arbormesh::volume ALIAS arbormesh_volume)
target_include_directories(arbormesh_volume PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(arbormesh_volume PUBLIC arbormesh::core PRIVATE nlohmann_json::nlohmann_json TetGen::TetGen Gmsh::Gmsh TBB::tbb)
arbormesh_target_settings(arbormesh_volume)
