add_subdirectory(plot)

add_executable(vine_cli
  vine/main.cpp
  vine/cli_support.cpp
  vine/kinematics_command.cpp
  vine/workspace_output.cpp
)
set_target_properties(vine_cli PROPERTIES OUTPUT_NAME vine)
target_link_libraries(vine_cli PRIVATE vine::vine vine::io vine::plot CLI11::CLI11
                      nlohmann_json::nlohmann_json vine_warnings)
