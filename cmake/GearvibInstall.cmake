# `cmake --install build --prefix PREFIX`: the libraries and their public headers, the two
# programs, the Python package (when built) and the CMake package gearvib, so that another
# project writes `find_package(gearvib)` and links gearvib::lumped, gearvib::compare,
# gearvib::fem or gearvib::studies (examples/verification/ is such a project).
include(CMakePackageConfigHelpers)

set(gearvib_libraries gearvib_core gearvib_compare gearvib_lumped)
set(gearvib_header_dirs core/include/ compare/include/ lumped/include/)
set(gearvib_programs gearvib)
if(GEARVIB_HAVE_FEM)
  list(APPEND gearvib_libraries gearvib_fem gearvib_studies)
  list(APPEND gearvib_header_dirs fem/include/ studies/include/)
  list(APPEND gearvib_programs gearvib-fem)
endif()

install(TARGETS ${gearvib_libraries} EXPORT gearvibTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir IN LISTS gearvib_header_dirs)
  install(DIRECTORY ${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endforeach()
# gearvib finds gearvib-fem beside itself, so both go to the same folder.
install(TARGETS ${gearvib_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

set(gearvib_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/gearvib)
install(EXPORT gearvibTargets NAMESPACE gearvib:: DESTINATION ${gearvib_cmake_dir})
# What the config file re-finds: the libraries are static, so their private dependencies are
# the consumer's link dependencies too.
set(GEARVIB_CONFIG_HAVE_FEM ${GEARVIB_HAVE_FEM})
set(GEARVIB_CONFIG_DEAL_II_DIR "${deal.II_DIR}")
configure_package_config_file(cmake/gearvibConfig.cmake.in ${PROJECT_BINARY_DIR}/gearvibConfig.cmake
                              INSTALL_DESTINATION ${gearvib_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gearvibConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gearvibConfig.cmake ${PROJECT_BINARY_DIR}/gearvibConfigVersion.cmake
        DESTINATION ${gearvib_cmake_dir})
