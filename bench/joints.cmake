# The benchmark programs (bench/bench_joints.sh and bench_mesh.sh run them). Included from the top-level
# CMakeLists.txt with `include(bench/joints.cmake)` after the modules.
find_package(TBB REQUIRED)
add_executable(arbormesh_bench_joints ${CMAKE_CURRENT_LIST_DIR}/bench_joints.cpp)
target_link_libraries(arbormesh_bench_joints PRIVATE arbormesh::pipeline TBB::tbb)
target_compile_definitions(arbormesh_bench_joints PRIVATE ARBORMESH_SHARED_DATA_DIR="${ARBORMESH_SHARED_DATA_DIR}")
arbormesh_target_settings(arbormesh_bench_joints)

# TetGen on a whole tree surface in one call (bench/bench_mesh.sh's reference figure).
add_executable(arbormesh_bench_whole_surface ${CMAKE_CURRENT_LIST_DIR}/bench_whole_surface.cpp)
target_link_libraries(arbormesh_bench_whole_surface PRIVATE arbormesh::volume)
# --tetgen-direct calls the piece backend's TetGen run (volume/'s private header) in-process.
target_include_directories(arbormesh_bench_whole_surface PRIVATE ${PROJECT_SOURCE_DIR}/volume/src)
arbormesh_target_settings(arbormesh_bench_whole_surface)
