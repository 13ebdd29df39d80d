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

# The static libraries go into the Python package's shared module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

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
add_subdirectory(pipeline)
add_subdirectory(app)

# The Python package (pybind11 from Debian's python3-pybind11), on wherever pybind11 is found;
# built for Debian's python3 (numpy, meshio and gmsh come from Debian packages).
if(EXISTS /usr/bin/python3 AND NOT PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the package is built for")
endif()
find_package(pybind11 CONFIG QUIET)
option(ARBORMESH_PYTHON "Build the arbormesh Python package" ${pybind11_FOUND})
if(ARBORMESH_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: headers, the static libraries, the command line and a CMake package
# (find_package(arbormesh), target arbormesh::pipeline).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(arbormesh_libraries core skeleton joints branches quadpatch volume pipeline)
foreach(m IN LISTS arbormesh_libraries)
  set_target_properties(arbormesh_${m} PROPERTIES EXPORT_NAME ${m})
  install(TARGETS arbormesh_${m} EXPORT arbormeshTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${m}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS arbormesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(arbormesh_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/arbormesh)
install(EXPORT arbormeshTargets NAMESPACE arbormesh:: DESTINATION ${arbormesh_cmake_dir})
configure_package_config_file(cmake/arbormeshConfig.cmake.in ${CMAKE_BINARY_DIR}/arbormeshConfig.cmake
                              INSTALL_DESTINATION ${arbormesh_cmake_dir})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/arbormeshConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/arbormeshConfig.cmake ${CMAKE_BINARY_DIR}/arbormeshConfigVersion.cmake
              cmake/ArbormeshImportedLibraries.cmake DESTINATION ${arbormesh_cmake_dir})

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
