# client/: graspctl, the command-line tool (offline subcommands now, server ones later).
add_library(graspctl_lib STATIC
  graspctl/command_line.cc graspctl/result_json.cc graspctl/solver_flags.cc
  graspctl/quality_command.cc graspctl/plan_command.cc)
target_link_libraries(graspctl_lib PUBLIC graspd_core nlohmann_json::nlohmann_json
  absl::str_format)
graspd_set_warnings(graspctl_lib)

add_executable(graspctl graspctl/main.cc)
target_link_libraries(graspctl PRIVATE graspctl_lib)
graspd_set_warnings(graspctl)
