# Runnable examples. `arbormesh-lsystem` writes synthetic L-system trees (MTG and SWC) used by the
# README demo, the tests and the benchmarks.
add_executable(arbormesh-lsystem lsystem_tree_main.cpp)
target_link_libraries(arbormesh-lsystem PRIVATE arbormesh_lsystem CLI11::CLI11)
arbormesh_target_settings(arbormesh-lsystem)

add_library(arbormesh_lsystem lsystem_tree.cpp)
target_include_directories(arbormesh_lsystem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arbormesh_lsystem PUBLIC arbormesh::skeleton)
arbormesh_target_settings(arbormesh_lsystem)

# Synthetic laser scans of known trees with the truth per point (tests and bench of the
# cloud-to-skeleton stage), and `arbormesh-scan`, which writes one or times its skeletons.
add_library(arbormesh_synthetic_scan synthetic_scan.cpp)
target_include_directories(arbormesh_synthetic_scan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arbormesh_synthetic_scan PUBLIC arbormesh::skeleton)
arbormesh_target_settings(arbormesh_synthetic_scan)
add_executable(arbormesh-scan synthetic_scan_main.cpp)
target_link_libraries(arbormesh-scan PRIVATE arbormesh_synthetic_scan arbormesh_lsystem CLI11::CLI11)
arbormesh_target_settings(arbormesh-scan)
