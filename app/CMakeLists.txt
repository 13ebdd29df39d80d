add_executable(arbormesh
  main.cpp
  check_command.cpp
  convert_command.cpp
  input_options.cpp
  joint_debug.cpp
  mesh_command.cpp
  regularize_options.cpp
  sidecar.cpp
  pipeline.cpp)
find_package(TBB REQUIRED)
target_link_libraries(arbormesh PRIVATE arbormesh::skeleton arbormesh::joints arbormesh::branches arbormesh::volume TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json)
arbormesh_target_settings(arbormesh)
