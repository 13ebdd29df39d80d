add_executable(arbormesh
  main.cpp
  batch_command.cpp
  batch_jobs.cpp
  check_command.cpp
  cloud_options.cpp
  convert_command.cpp
  input_options.cpp
  mesh_command.cpp
  regularize_options.cpp
  config.cpp
  params_command.cpp
  run_summary.cpp
  skeleton_command.cpp)
find_package(TBB REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
target_link_libraries(arbormesh PRIVATE arbormesh::pipeline TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json
                                        tomlplusplus::tomlplusplus)
# The version's one place is project(VERSION) in the top CMakeLists.txt (config.cpp: version()).
target_compile_definitions(arbormesh PRIVATE ARBORMESH_VERSION="${PROJECT_VERSION}")
arbormesh_target_settings(arbormesh)
