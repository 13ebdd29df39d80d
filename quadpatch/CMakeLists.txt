# arbormesh::quadpatch has no sources yet (see README.md); it is an interface target so that the
# module graph of DESIGN.md exists from the start.
add_library(arbormesh_quadpatch INTERFACE)
add_library(arbormesh::quadpatch ALIAS arbormesh_quadpatch)
target_include_directories(arbormesh_quadpatch INTERFACE include)
target_link_libraries(arbormesh_quadpatch INTERFACE arbormesh::core)
