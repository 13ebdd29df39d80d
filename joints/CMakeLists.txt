# arbormesh::joints has no sources yet (see README.md); it is an interface target so that the
# module graph of DESIGN.md exists from the start.
add_library(arbormesh_joints INTERFACE)
add_library(arbormesh::joints ALIAS arbormesh_joints)
target_include_directories(arbormesh_joints INTERFACE include)
target_link_libraries(arbormesh_joints INTERFACE arbormesh::core)
