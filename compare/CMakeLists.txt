# Correlation of mode sets. Eigen and gearvib::core only: it takes mode sets as matrices and never
# sees deal.II.
add_library(gearvib_compare src/mac.cpp src/assignment.cpp src/subspace.cpp src/correlate.cpp src/richardson.cpp)
add_library(gearvib::compare ALIAS gearvib_compare)
set_target_properties(gearvib_compare PROPERTIES EXPORT_NAME compare)
target_include_directories(gearvib_compare PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gearvib_compare PUBLIC Eigen3::Eigen gearvib::core)
