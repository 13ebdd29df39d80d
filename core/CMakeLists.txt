add_library(arbormesh_core
  src/error.cpp
  src/file_set.cpp
  src/largest_first.cpp
  src/log.cpp
  src/piece.cpp
  src/port.cpp
  src/port_disk.cpp
  src/progress.cpp
  src/surface_mesh.cpp
  src/thread_limit.cpp
  src/units.cpp)
add_library(arbormesh::core ALIAS arbormesh_core)
target_include_directories(arbormesh_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(TBB REQUIRED)
target_link_libraries(arbormesh_core PUBLIC Eigen3::Eigen PRIVATE TBB::tbb)
arbormesh_target_settings(arbormesh_core)
