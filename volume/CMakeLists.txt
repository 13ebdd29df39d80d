# TetGen has no CMake package on Debian: one imported target for it here.
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
if(NOT TARGET TetGen::TetGen)
  add_library(TetGen::TetGen UNKNOWN IMPORTED)
  set_target_properties(TetGen::TetGen PROPERTIES IMPORTED_LOCATION "${TETGEN_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}"
                        INTERFACE_COMPILE_DEFINITIONS TETLIBRARY)
endif()

# Gmsh has no CMake package on Debian either.
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
if(NOT TARGET Gmsh::Gmsh)
  add_library(Gmsh::Gmsh UNKNOWN IMPORTED)
  set_target_properties(Gmsh::Gmsh PROPERTIES IMPORTED_LOCATION "${GMSH_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")
endif()

find_package(TBB REQUIRED)

add_library(arbormesh_volume
  src/assemble.cpp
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
target_include_directories(arbormesh_volume PUBLIC include PRIVATE src)
target_link_libraries(arbormesh_volume PUBLIC arbormesh::core PRIVATE nlohmann_json::nlohmann_json TetGen::TetGen Gmsh::Gmsh TBB::tbb)
arbormesh_target_settings(arbormesh_volume)
