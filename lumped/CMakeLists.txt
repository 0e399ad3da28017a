# LAPACK's secular-equation solver for the rank-one mode updates of sweeps (src/rank_one.cpp).
find_package(LAPACK REQUIRED)
add_library(gearvib_lumped
  src/scene.cpp
  src/read_scene.cpp
  src/scene_template.cpp
  src/mesh_spring.cpp
  src/timoshenko.cpp
  src/gear_train.cpp
  src/system.cpp
  src/modes.cpp
  src/classify.cpp
  src/write_modes.cpp
  src/response.cpp
  src/receptance_kernel.cpp
  src/rank_one.cpp
  src/plot_svg.cpp
  src/shape_svg.cpp
  src/shape_vtu.cpp
  src/scene_path.cpp
  src/sweep.cpp
  src/calibration.cpp
  src/effective.cpp
  src/campbell.cpp)
add_library(gearvib::lumped ALIAS gearvib_lumped)
set_target_properties(gearvib_lumped PROPERTIES EXPORT_NAME lumped)
target_include_directories(gearvib_lumped PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gearvib_lumped
  PUBLIC Eigen3::Eigen gearvib::core gearvib::compare Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json LAPACK::LAPACK)
