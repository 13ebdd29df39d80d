# arbormesh::volume has no sources yet (see README.md); it is an interface target so that the
# module graph of DESIGN.md exists from the start.
add_library(arbormesh_volume INTERFACE)
add_library(arbormesh::volume ALIAS arbormesh_volume)
target_include_directories(arbormesh_volume INTERFACE include)
target_link_libraries(arbormesh_volume INTERFACE arbormesh::core)
