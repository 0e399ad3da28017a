# The studies that combine the models: the lumped-vs-FE comparison with its reasons, the
# convergence ladder with its Richardson limits, and their reports. Each is a function with an
# options struct and a result struct; the programs only parse, call and write. Built with the
# FE model only (it needs gearvib::fem).
add_library(gearvib_studies
  src/mode_sets.cpp
  src/health.cpp
  src/assumptions.cpp
  src/calibration.cpp
  src/diagnosis.cpp
  src/attribution.cpp
  src/update.cpp
  src/comparison.cpp
  src/compare_report.cpp
  src/update_report.cpp
  src/convergence.cpp
  src/convergence_report.cpp)
add_library(gearvib::studies ALIAS gearvib_studies)
set_target_properties(gearvib_studies PROPERTIES EXPORT_NAME studies)
target_include_directories(gearvib_studies PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gearvib_studies PUBLIC gearvib::fem gearvib::lumped gearvib::compare gearvib::core
                      PRIVATE nlohmann_json::nlohmann_json)
