add_executable(grainscale_cli
  main.cpp
  cli_support.cpp
  collide_command.cpp
  simulate_command.cpp
  materials_command.cpp
  accuracy_command.cpp
  scale_command.cpp
  match_command.cpp
  plan_command.cpp
  fit_damping_command.cpp
)
set_target_properties(grainscale_cli PROPERTIES OUTPUT_NAME grainscale)
target_link_libraries(grainscale_cli PRIVATE grainscale::grainscale grainscale_warnings
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
