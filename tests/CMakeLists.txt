# Unit and regression tests. Every *_test.cpp joins one GoogleTest program whose tests ctest lists
# one by one; *_mpi_test.cpp files form a second program that ctest runs under `mpirun -np 2`.
file(GLOB PIPELAY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB PIPELAY_MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_mpi_test.cpp)
list(REMOVE_ITEM PIPELAY_TEST_SOURCES ${PIPELAY_MPI_TEST_SOURCES})

add_executable(pipelay_tests ${PIPELAY_TEST_SOURCES} test_main.cpp)
target_link_libraries(pipelay_tests PRIVATE pipelay_core GTest::gtest)
target_compile_options(pipelay_tests PRIVATE ${PIPELAY_WARNINGS})
target_compile_definitions(pipelay_tests PRIVATE PIPELAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           PIPELAY_BINARY="$<TARGET_FILE:pipelay>"
                           PIPELAY_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(pipelay_tests pipelay)
include(GoogleTest)
gtest_discover_tests(pipelay_tests DISCOVERY_TIMEOUT 60)

if(PIPELAY_MPI_TEST_SOURCES)
  add_executable(pipelay_mpi_tests ${PIPELAY_MPI_TEST_SOURCES} test_main.cpp)
  target_link_libraries(pipelay_mpi_tests PRIVATE pipelay_core GTest::gtest)
  target_compile_options(pipelay_mpi_tests PRIVATE ${PIPELAY_WARNINGS})
  target_compile_definitions(pipelay_mpi_tests PRIVATE PIPELAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(pipelay_mpi_tests pipelay_optional_solvers pipelay_checkpoints)
  add_test(NAME mpi.two_ranks
           COMMAND ${MPIEXEC_EXECUTABLE} -np 2 --allow-run-as-root --oversubscribe
                   $<TARGET_FILE:pipelay_mpi_tests>)
endif()

# The whole program on 1 and on 2 ranks (run as a script: mpirun must not start from inside an
# MPI process).
add_test(NAME mpi.scene_two_ranks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/two_ranks.sh $<TARGET_FILE:pipelay>
                 ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR}/inputs/hanging_pipe_catenary.yaml
                 02_slacken)

# Checkpoints written on 2 ranks resumed on 2 and on 1 rank (a script, for the same reason).
add_test(NAME mpi.restart_ranks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/restart_ranks.sh $<TARGET_FILE:pipelay>
                 ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR}/inputs/paper/jlay_dynamic_8_5.yaml)

# One mpirun at a time: Open MPI 4's mpirun makes its session directory under a per-user one in
# /tmp (/tmp/ompi.HOST.UID) and removes that when it ends, so a second mpirun started meanwhile by
# ctest -j2 can fail in orte_init ("unable to create the desired directory").
set_tests_properties(mpi.scene_two_ranks mpi.restart_ranks PROPERTIES RESOURCE_LOCK mpirun)
if(PIPELAY_MPI_TEST_SOURCES)
  set_tests_properties(mpi.two_ranks PROPERTIES RESOURCE_LOCK mpirun)
endif()
