gearvib_add_test(lumped_tests
  SOURCES
    lumped/scene_reader_test.cpp
    lumped/mesh_spring_test.cpp
    lumped/timoshenko_test.cpp
    lumped/modes_test.cpp
    lumped/classify_test.cpp
    lumped/test_scenes.cpp
    lumped/fuzz_regression_test.cpp
    lumped/response_test.cpp
    lumped/plot_svg_test.cpp
    lumped/shape_svg_test.cpp
    lumped/campbell_test.cpp
    lumped/system_test.cpp
    lumped/receptance_kernel_test.cpp
    lumped/rank_one_test.cpp
  LIBS gearvib::lumped)
# the private headers of the response kernel and the rank-one mode update (lumped/src/) for their unit tests
target_include_directories(lumped_tests PRIVATE ${PROJECT_SOURCE_DIR}/lumped/src)
# The stability suite's reference solves in 256-bit arithmetic (MPFR, Debian libmpfrc++-dev).
if(GEARVIB_HAVE_MPFR)
  gearvib_add_test(stability_tests
    SOURCES lumped/stability_test.cpp lumped/stability_cases.cpp lumped/test_scenes.cpp
    LIBS gearvib::lumped ${MPFR_LIBRARY} ${GMP_LIBRARY})
  target_include_directories(stability_tests PRIVATE ${MPREAL_INCLUDE_DIR})
else()
  message(WARNING "mpreal.h, libmpfr or libgmp not found: the stability suite is not built "
                  "(install libmpfrc++-dev)")
endif()
gearvib_add_test(core_tests SOURCES core/core_test.cpp LIBS gearvib::core)
gearvib_add_test(compare_tests SOURCES compare/mac_test.cpp compare/assignment_test.cpp compare/subspace_test.cpp compare/correlate_test.cpp compare/pair_modes_test.cpp compare/richardson_test.cpp LIBS gearvib::compare)
gearvib_add_test(cli_tests SOURCES apps/cli_test.cpp apps/hostile_input_test.cpp LIBS gearvib::lumped)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/cli_timeouts.cmake")
target_compile_definitions(cli_tests PRIVATE GEARVIB_EXECUTABLE="$<TARGET_FILE:gearvib>")
add_dependencies(cli_tests gearvib)

# A second implementation of the lumped model in pure Python (eq. 3 term by term, explicit T,
# Jacobi eigenvalues), against `gearvib modes --json` on random scenes.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME LumpedReference.RandomScenesAgreeTo1e-8
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reference/lumped_reference.py
                   $<TARGET_FILE:gearvib> 40 2026)
else()
  message(WARNING "python3 not found: the independent lumped reference test is skipped")
endif()

# The FE model (deal.II + Gmsh), built only with it.
if(GEARVIB_HAVE_FEM)
  gearvib_add_test(fem_tests OWN_MAIN
    SOURCES fem/fem_test_main.cpp fem/fem_test_support.cpp fem/beam_test.cpp fem/springs_test.cpp fem/mesh_file_test.cpp
            fem/curved_test.cpp
            fem/condensation_test.cpp
            fem/fem_cli_test.cpp
            fem/mpi_messages_test.cpp
    LIBS gearvib::fem gearvib::compare)
  # the private header of the MPI messages (fem/src/mpi_messages.hpp) for their unit test
  target_include_directories(fem_tests PRIVATE ${PROJECT_SOURCE_DIR}/fem/src)
  # zlib, to read the compressed arrays of the VTU files the FE writes (deal.II's own dependency)
  find_package(ZLIB REQUIRED)
  target_link_libraries(fem_tests PRIVATE ZLIB::ZLIB)
  # mpirun for the MPI runs (FemMpi.*): scripts/install-deps.sh installs OpenMPI's
  find_program(GEARVIB_MPIEXEC NAMES mpirun mpiexec)
  target_compile_definitions(fem_tests PRIVATE GEARVIB_EXECUTABLE="$<TARGET_FILE:gearvib>"
                             GEARVIB_MPIEXEC="${GEARVIB_MPIEXEC}")
  add_dependencies(fem_tests gearvib gearvib-fem)
  # The SLEPc eigensolver in this process: it starts MPI, whose runtime keeps allocations past
  # MPI_Finalize that scripts/lsan.supp names by library; the fast unwinder stops inside them
  # unnamed, so these tests unwind fully in the sanitizer job (ASAN_OPTIONS is ignored otherwise).
  gearvib_add_test(fem_slepc_tests OWN_MAIN
    SOURCES fem/fem_test_main.cpp fem/fem_test_support.cpp fem/slepc_test.cpp
    LIBS gearvib::fem gearvib::compare
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0")
  target_include_directories(fem_slepc_tests SYSTEM PRIVATE ${GEARVIB_DEAL_II_INCLUDE_DIRS})
  # The FE stability suite (docs/stability.md): its reference solves are dense long double.
  gearvib_add_test(fem_stability_tests OWN_MAIN
    SOURCES fem/fem_test_main.cpp fem/fem_test_support.cpp fem/stability_test.cpp
    LIBS gearvib::fem)
  target_include_directories(fem_stability_tests SYSTEM PRIVATE ${GEARVIB_DEAL_II_INCLUDE_DIRS})
  # Its long double references are Eigen templates of this file: optimised even in the Debug
  # (sanitizer) build, where -O0 would make them minutes per case.
  set_source_files_properties(fem/stability_test.cpp PROPERTIES COMPILE_OPTIONS "-O2")
  gearvib_add_test(studies_tests OWN_MAIN
    SOURCES fem/fem_test_main.cpp fem/fem_test_support.cpp studies/studies_test.cpp studies/calibration_test.cpp studies/attribution_test.cpp studies/update_test.cpp
    LIBS gearvib::studies)
  target_include_directories(fem_tests SYSTEM PRIVATE ${GEARVIB_DEAL_II_INCLUDE_DIRS} ${GMSH_INCLUDE_DIR})
  target_include_directories(studies_tests SYSTEM PRIVATE ${GEARVIB_DEAL_II_INCLUDE_DIRS})
endif()

# The Python module (tests/python, pytest) against the gearvib program of the same build, and the
# model-verification example a user copies (examples/verify_lumped_model.py).
if(GEARVIB_HAVE_PYTHON)
  set(python_test_environment "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "GEARVIB_EXECUTABLE=$<TARGET_FILE:gearvib>")
  set(pytest ${GEARVIB_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider)
  add_test(NAME Python.Lumped COMMAND ${pytest} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_lumped.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(python_tests Python.Lumped)
  if(GEARVIB_HAVE_FEM)
    add_test(NAME Python.Fem COMMAND ${pytest} -m "not heavy" ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fem.py
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    # compare on n = 2 and both n = 3 examples, from Python and from the program (minutes)
    add_test(NAME PythonHeavy.Fem COMMAND ${pytest} -m heavy ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fem.py
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME Python.VerificationExample COMMAND ${pytest} ${PROJECT_SOURCE_DIR}/examples/verify_lumped_model.py
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    list(APPEND python_tests Python.Fem PythonHeavy.Fem Python.VerificationExample)
  endif()
  set_tests_properties(${python_tests} PROPERTIES ENVIRONMENT "${python_test_environment}" TIMEOUT 1800)
  if(GEARVIB_HAVE_FEM)
    set_tests_properties(PythonHeavy.Fem PROPERTIES COST 1000)  # started first: 5.5 min on 2 cores
  endif()
endif()
