add_executable(arbormesh
  main.cpp
  check_command.cpp
  convert_command.cpp
  input_options.cpp)
target_link_libraries(arbormesh PRIVATE arbormesh::skeleton CLI11::CLI11 nlohmann_json::nlohmann_json)
arbormesh_target_settings(arbormesh)
