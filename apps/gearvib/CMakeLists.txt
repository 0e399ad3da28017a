add_executable(gearvib main.cpp modes_command.cpp response_command.cpp sweep_command.cpp campbell_command.cpp init_command.cpp common.cpp)
target_link_libraries(gearvib PRIVATE gearvib::lumped CLI11::CLI11 nlohmann_json::nlohmann_json)
