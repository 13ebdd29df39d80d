# arbormesh::joints: skin-surface joint pieces (see README.md). CGAL stays private: only
# skin_complex.cpp (Regular_triangulation_3), skin_surface.cpp (Skin_surface_3), remesh.cpp
# (Surface_mesh) and surface_checks.cpp (self-intersections) include it, so those compile in
# parallel with the plain C++ sources.
find_package(CGAL REQUIRED)

add_library(arbormesh_joints
  src/closest_point.cpp
  src/joint_skin.cpp
  src/mesh_topology.cpp
  src/mixed_complex.cpp
  src/opening.cpp
  src/remesh.cpp
  src/size_field.cpp
  src/skin_complex.cpp
  src/skin_joint.cpp
  src/skin_surface.cpp
  src/surface_checks.cpp)
add_library(arbormesh::joints ALIAS arbormesh_joints)
target_include_directories(arbormesh_joints PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(arbormesh_joints PUBLIC arbormesh::skeleton PRIVATE CGAL::CGAL)
arbormesh_target_settings(arbormesh_joints)
