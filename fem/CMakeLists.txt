# The 3-D finite-element model (deal.II + Gmsh; CHOLMOD, Spectra, and MUMPS and SLEPc through PETSc). Built only when deal.II is
# found, so that the lumped solver and compare build and test without it; check.sh and CI pass
# GEARVIB_REQUIRE_FEM=ON so that a machine without it fails loudly instead of skipping.
option(GEARVIB_REQUIRE_FEM "Stop when the FE model's dependencies are missing" OFF)
find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
find_path(GMSH_INCLUDE_DIR gmsh.h)
find_library(GMSH_LIBRARY gmsh)
find_path(SPECTRA_INCLUDE_DIR Spectra/SymGEigsShiftSolver.h)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
if(deal.II_FOUND AND GMSH_INCLUDE_DIR AND GMSH_LIBRARY AND SPECTRA_INCLUDE_DIR AND CHOLMOD_INCLUDE_DIR
   AND CHOLMOD_LIBRARY)
  set(GEARVIB_HAVE_FEM ON)
else()
  set(GEARVIB_HAVE_FEM OFF)
  if(GEARVIB_REQUIRE_FEM)
    message(FATAL_ERROR "the FE model needs deal.II 9.4 (${deal.II_FOUND}), Gmsh (${GMSH_LIBRARY}), "
                        "Spectra (${SPECTRA_INCLUDE_DIR}) and CHOLMOD (${CHOLMOD_LIBRARY}): run "
                        "scripts/install-deps.sh")
  endif()
endif()
set(GEARVIB_HAVE_FEM ${GEARVIB_HAVE_FEM} PARENT_SCOPE)
# For the FE tests' main() (deal_II_exceptions): deal.II's headers, kept out of our public ones.
set(GEARVIB_DEAL_II_INCLUDE_DIRS ${DEAL_II_INCLUDE_DIRS} PARENT_SCOPE)
add_feature_info(fem GEARVIB_HAVE_FEM "3-D FE model (deal.II, Gmsh, CHOLMOD, Spectra): gearvib fem, gearvib mesh")
if(NOT GEARVIB_HAVE_FEM)
  return()
endif()

add_library(gearvib_fem
  src/mesh_data.cpp
  src/read_msh.cpp
  src/layout.cpp
  src/generate_mesh.cpp
  src/problem.cpp
  src/model.cpp
  src/dof_map.cpp
  src/ties.cpp
  src/rank_dofs.cpp
  src/pencil.cpp
  src/row_assembly.cpp
  src/mpi_messages.cpp
  src/mpi_runtime.cpp
  src/shifted_factor.cpp
  src/eigensolve.cpp
  src/spectra_lanczos.cpp
  src/accuracy.cpp
  src/condensation.cpp
  src/body_fit.cpp
  src/rank_modes.cpp
  src/slepc_eigensolver.cpp
  src/write_fem.cpp)
add_library(gearvib::fem ALIAS gearvib_fem)
set_target_properties(gearvib_fem PROPERTIES EXPORT_NAME fem)
target_include_directories(gearvib_fem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(gearvib_fem SYSTEM PRIVATE ${GMSH_INCLUDE_DIR} ${SPECTRA_INCLUDE_DIR} ${CHOLMOD_INCLUDE_DIR})
# deal_ii_setup_target uses the plain target_link_libraries signature, so this target does too.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  deal_ii_setup_target(gearvib_fem DEBUG)
else()
  deal_ii_setup_target(gearvib_fem RELEASE)
endif()
target_link_libraries(gearvib_fem gearvib_lumped nlohmann_json::nlohmann_json ${GMSH_LIBRARY}
                      ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
# The modal solve's dense kernels (block Lanczos, the long double bounds) at -O2 in Debug too, so
# that the sanitizer job's FE tests take seconds per solve, not minutes; ASan and UBSan still
# instrument it.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(src/model.cpp src/dof_map.cpp src/pencil.cpp src/row_assembly.cpp src/eigensolve.cpp
                              src/spectra_lanczos.cpp src/accuracy.cpp src/condensation.cpp src/body_fit.cpp
                              src/rank_modes.cpp src/rank_dofs.cpp src/ties.cpp PROPERTIES COMPILE_OPTIONS "-O2")
endif()
