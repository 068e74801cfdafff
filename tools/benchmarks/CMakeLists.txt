# Google Benchmark programs: every tools/benchmarks/*_benchmark.cpp becomes its own executable
# (named after the file), linked to pipelay_core (which brings pipelay_solver) and to a shared
# main (benchmark_main.cpp) that brings up MPI/Kokkos through ParallelSession.
find_package(benchmark REQUIRED)

add_library(pipelay_benchmark_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/benchmark_main.cpp)
target_link_libraries(pipelay_benchmark_main PUBLIC pipelay_core benchmark::benchmark)
target_compile_options(pipelay_benchmark_main PRIVATE -Wall -Wextra)

file(GLOB PIPELAY_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source ${PIPELAY_BENCHMARK_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} $<TARGET_OBJECTS:pipelay_benchmark_main>)
  target_link_libraries(${name} PRIVATE pipelay_core benchmark::benchmark)
  add_dependencies(${name} pipelay_optional_solvers pipelay_checkpoints)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endforeach()
