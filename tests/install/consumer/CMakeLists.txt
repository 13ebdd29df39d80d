# A project outside arbormesh that uses the installed package: find_package(arbormesh) and
# arbormesh::pipeline, nothing else (tests/install/install_test.sh builds and runs it).
cmake_minimum_required(VERSION 3.25)
project(arbormesh_consumer LANGUAGES CXX)
find_package(arbormesh 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE arbormesh::pipeline)
