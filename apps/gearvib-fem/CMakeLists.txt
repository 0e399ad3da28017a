# The FE subcommands live in their own program beside gearvib (same folder), so that the lumped
# commands never load deal.II or Gmsh.
add_executable(gearvib-fem main.cpp fem_commands.cpp compare_command.cpp convergence_command.cpp update_command.cpp
                           ../gearvib/common.cpp)
set_target_properties(gearvib-fem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps/gearvib)
target_link_libraries(gearvib-fem gearvib::studies CLI11::CLI11 nlohmann_json::nlohmann_json)
