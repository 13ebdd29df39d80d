cmake_minimum_required(VERSION 3.25)
project(arbormesh VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARBORMESH_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(ARBORMESH_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(ARBORMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(ARBORMESH_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the real public input files used by tests")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(ArbormeshTarget)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(core)
add_subdirectory(skeleton)
add_subdirectory(joints)
add_subdirectory(branches)
add_subdirectory(quadpatch)
add_subdirectory(volume)
add_subdirectory(app)

# Benchmark programs (bench/*.sh run them; each is listed in its own .cmake file).
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/joints.cmake)
  include(${PROJECT_SOURCE_DIR}/bench/joints.cmake)
endif()

if(ARBORMESH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ARBORMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
