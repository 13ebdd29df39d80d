# The joints benchmark (bench/bench_joints.sh runs it). Included from the top-level
# CMakeLists.txt with `include(bench/joints.cmake)` after the modules.
find_package(TBB REQUIRED)
add_executable(arbormesh_bench_joints ${CMAKE_CURRENT_LIST_DIR}/bench_joints.cpp)
target_link_libraries(arbormesh_bench_joints PRIVATE arbormesh::joints arbormesh::skeleton TBB::tbb)
target_compile_definitions(arbormesh_bench_joints PRIVATE ARBORMESH_SHARED_DATA_DIR="${ARBORMESH_SHARED_DATA_DIR}")
arbormesh_target_settings(arbormesh_bench_joints)
