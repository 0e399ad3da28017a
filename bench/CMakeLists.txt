add_executable(bench_modes bench_modes.cpp)
target_link_libraries(bench_modes PRIVATE gearvib::lumped benchmark::benchmark)
target_include_directories(bench_modes PRIVATE ${PROJECT_SOURCE_DIR}/tests/lumped)
target_sources(bench_modes PRIVATE ${PROJECT_SOURCE_DIR}/tests/lumped/test_scenes.cpp)

if(GEARVIB_HAVE_MPFR)
  add_executable(stability_report stability_report.cpp
    ${PROJECT_SOURCE_DIR}/tests/lumped/stability_cases.cpp ${PROJECT_SOURCE_DIR}/tests/lumped/test_scenes.cpp)
  target_link_libraries(stability_report PRIVATE gearvib::lumped ${MPFR_LIBRARY} ${GMP_LIBRARY})
  target_include_directories(stability_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/lumped ${MPREAL_INCLUDE_DIR})
endif()
