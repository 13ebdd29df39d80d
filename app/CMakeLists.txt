add_executable(arbormesh
  main.cpp
  batch_command.cpp
  batch_jobs.cpp
  check_command.cpp
  convert_command.cpp
  input_options.cpp
  mesh_command.cpp
  regularize_options.cpp)
find_package(TBB REQUIRED)
target_link_libraries(arbormesh PRIVATE arbormesh::pipeline TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json)
arbormesh_target_settings(arbormesh)
