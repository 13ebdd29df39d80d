# Imported targets for the libraries Debian ships without a CMake package: TetGen 1.5
# (libtet1.5-dev) and Gmsh 4.8 (libgmsh-dev). Used by the build and by the installed
# arbormeshConfig.cmake (a consumer links them through arbormesh's static libraries).
if(NOT TARGET TetGen::TetGen)
  find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
  find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
  add_library(TetGen::TetGen UNKNOWN IMPORTED)
  set_target_properties(TetGen::TetGen PROPERTIES IMPORTED_LOCATION "${TETGEN_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}"
                        INTERFACE_COMPILE_DEFINITIONS TETLIBRARY)
endif()
if(NOT TARGET Gmsh::Gmsh)
  find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
  find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
  add_library(Gmsh::Gmsh UNKNOWN IMPORTED)
  set_target_properties(Gmsh::Gmsh PROPERTIES IMPORTED_LOCATION "${GMSH_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")
endif()
