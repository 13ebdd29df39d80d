add_library(arbormesh_quadpatch
  src/quad_mesh.cpp
  src/tree_quads.cpp
  src/tube_quads.cpp
  src/geodesic.cpp
  src/joint_layout.cpp
  src/joint_quads.cpp
  src/joint_quads_debug.cpp
  src/patch_patterns.cpp
)
add_library(arbormesh::quadpatch ALIAS arbormesh_quadpatch)
target_include_directories(arbormesh_quadpatch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(arbormesh_quadpatch PUBLIC arbormesh::core)
target_link_libraries(arbormesh_quadpatch PUBLIC arbormesh::skeleton PRIVATE arbormesh::joints)
target_link_libraries(arbormesh_quadpatch PUBLIC arbormesh::branches)
arbormesh_target_settings(arbormesh_quadpatch)
