add_library(arbormesh_core
  src/error.cpp
  src/log.cpp
  src/piece.cpp
  src/port.cpp
  src/port_disk.cpp
  src/progress.cpp
  src/surface_mesh.cpp
  src/units.cpp)
add_library(arbormesh::core ALIAS arbormesh_core)
target_include_directories(arbormesh_core PUBLIC include)
target_link_libraries(arbormesh_core PUBLIC Eigen3::Eigen)
arbormesh_target_settings(arbormesh_core)
