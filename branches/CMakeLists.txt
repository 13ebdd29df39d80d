# arbormesh::branches has no sources yet (see README.md); it is an interface target so that the
# module graph of DESIGN.md exists from the start.
add_library(arbormesh_branches INTERFACE)
add_library(arbormesh::branches ALIAS arbormesh_branches)
target_include_directories(arbormesh_branches INTERFACE include)
target_link_libraries(arbormesh_branches INTERFACE arbormesh::core)
