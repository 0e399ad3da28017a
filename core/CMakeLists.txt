# The plumbing every library shares (C++17 standard library only): the input-error type, the
# status of a numerical outcome, number formatting, escaping, one table writer (CSV, Markdown,
# HTML), one report document (Markdown and HTML from the same blocks), safe output files and
# VTK XML files (.vtu, .pvd).
add_library(gearvib_core src/error.cpp src/status.cpp src/format.cpp src/text.cpp src/table.cpp src/document.cpp src/output.cpp
  src/vtk.cpp)
add_library(gearvib::core ALIAS gearvib_core)
set_target_properties(gearvib_core PROPERTIES EXPORT_NAME core)
target_include_directories(gearvib_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
