# Runnable examples. `arbormesh-lsystem` writes synthetic L-system trees (MTG and SWC) used by the
# README demo, the tests and the benchmarks.
add_executable(arbormesh-lsystem lsystem_tree_main.cpp)
target_link_libraries(arbormesh-lsystem PRIVATE arbormesh_lsystem CLI11::CLI11)
arbormesh_target_settings(arbormesh-lsystem)

add_library(arbormesh_lsystem lsystem_tree.cpp)
target_include_directories(arbormesh_lsystem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arbormesh_lsystem PUBLIC arbormesh::skeleton)
arbormesh_target_settings(arbormesh_lsystem)
