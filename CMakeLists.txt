cmake_minimum_required(VERSION 3.20)
project(pipelay LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(Trilinos 13.2 REQUIRED COMPONENTS NOX Belos Tpetra Stratimikos Thyra
             ThyraTpetraAdapters Ifpack2 Amesos2 Teuchos)

# Wider vectors where the build machine has them. The code is built on the machine that runs it
# (tools/setup.sh), so it takes the widest of these levels that this processor supports:
#  - x86-64-v4 (AVX-512): 7 % less time per J-lay time step than v3 on the EPYC sandbox;
#  - x86-64-v3 (AVX2, FMA): a fifth fewer instructions per time step than generic x86-64 (Eigen's
#    fixed-size products, the sea's component loops, the LU);
#  - else generic x86-64.
# PIPELAY_X86_64_LEVEL caps the level: 3 for callgrind (valgrind cannot run AVX-512; the costs in
# README are counted on such a build), 0 for a generic build.
set(PIPELAY_X86_64_LEVEL 4 CACHE STRING "Highest x86-64 microarchitecture level to build for (0, 3 or 4), when the build machine supports it")
include(CheckCXXSourceRuns)
foreach(level 4 3)
  if(PIPELAY_X86_64_LEVEL GREATER_EQUAL ${level})
    set(CMAKE_REQUIRED_FLAGS -march=x86-64-v${level})
    check_cxx_source_runs("
      int main() {
        __builtin_cpu_init();
        return __builtin_cpu_supports(\"x86-64-v${level}\") ? 0 : 1;
      }" PIPELAY_HAS_X86_64_V${level})
    unset(CMAKE_REQUIRED_FLAGS)
    if(PIPELAY_HAS_X86_64_V${level})
      add_compile_options(-march=x86-64-v${level})
      # GCC 12.0-12.2 (Debian 12's) warns about the deliberately undefined operands inside its own
      # AVX-512 intrinsics, hundreds of times through Eigen (GCC bug 105593, fixed in 12.3).
      if(level EQUAL 4 AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND
         CMAKE_CXX_COMPILER_VERSION VERSION_LESS 12.3)
        add_compile_options(-Wno-uninitialized -Wno-maybe-uninitialized)
      endif()
      break()
    endif()
  endif()
endforeach()

# Project code is warning-clean; third-party headers are SYSTEM so their warnings stay out.
# -Wno-psabi: without AVX-512 (an x86-64-v3 build for valgrind) GCC notes at every use of the
# 64-byte Lanes (physics/lanes.h) that such a vector is passed differently than with AVX-512; the
# whole program is built with one set of flags, so no call between differently built code does.
set(PIPELAY_WARNINGS -Wall -Wextra -Wno-psabi)

# Everything except the solver layer: model, assembly, physics, scene input, output. No Trilinos here,
# so these translation units compile in about a second each.
file(GLOB PIPELAY_CORE_SOURCES CONFIGURE_DEPENDS
     src/model/*.cpp src/assembly/*.cpp src/stages/*.cpp src/timing/*.cpp
     physics/*.cpp physics/*/*.cpp io/*.cpp restart/*.cpp)
add_library(pipelay_core STATIC ${PIPELAY_CORE_SOURCES})
target_include_directories(pipelay_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/physics)
target_link_libraries(pipelay_core PUBLIC Eigen3::Eigen yaml-cpp MPI::MPI_CXX Threads::Threads
                      pipelay_plugins)
# The stage drivers call the solver through its Trilinos-free header (nox_solver.h).
target_link_libraries(pipelay_core PUBLIC pipelay_solver)
target_compile_options(pipelay_core PRIVATE ${PIPELAY_WARNINGS})
# The loops over wave components (sine_cosine.h, exponential.h: the sea's, the vessel's response)
# vectorise only with the dynamic cost model; -O2's "very cheap" one leaves them scalar, at three
# times the cost.
set_source_files_properties(physics/waves/wave_field.cpp physics/vessel/vessel_motion.cpp
                            PROPERTIES COMPILE_OPTIONS "-ftree-vectorize;-fvect-cost-model=dynamic")
# The element loops and the assembly run at every Newton iteration: -O3 unrolls and inlines their
# fixed-size Eigen products, which -O2 leaves as loops and calls. Nothing reads errno after a math
# function: without it sqrt is one instruction, not a call on the error path (the same results,
# 0.7 % of a J-lay time step).
target_compile_options(pipelay_core PRIVATE -O3 -fno-math-errno)

# Plugins (src/plugins/plugin_library.h): parts built as shared libraries of their own, loaded when
# first needed, from the program's folder or else (for the programs inside it) this build folder.
add_library(pipelay_plugins STATIC src/plugins/plugin_library.cpp)
target_include_directories(pipelay_plugins PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(pipelay_plugins PRIVATE PIPELAY_PLUGIN_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(pipelay_plugins PUBLIC ${CMAKE_DL_LIBS})
target_compile_options(pipelay_plugins PRIVATE ${PIPELAY_WARNINGS})

# The solver layer: the only code that includes Trilinos headers. The libraries of NOX, Thyra and
# Tpetra only: the optional linear solvers (Amesos2, Belos, Ifpack2) are a plugin.
file(GLOB PIPELAY_SOLVER_SOURCES CONFIGURE_DEPENDS src/solver/*.cpp)
add_library(pipelay_solver STATIC ${PIPELAY_SOLVER_SOURCES})
target_include_directories(pipelay_solver SYSTEM PUBLIC ${Trilinos_INCLUDE_DIRS}
                           ${Trilinos_TPL_INCLUDE_DIRS})
target_include_directories(pipelay_solver PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(pipelay_solver PUBLIC ${Trilinos_LIBRARIES} ${Trilinos_TPL_LIBRARIES} Eigen3::Eigen
                      MPI::MPI_CXX pipelay_plugins)
target_compile_options(pipelay_solver PRIVATE ${PIPELAY_WARNINGS})

add_library(pipelay_optional_solvers MODULE src/solver/optional/optional_solvers.cpp
            src/solver/optional/ifpack2_preconditioner.cpp)
target_include_directories(pipelay_optional_solvers SYSTEM PRIVATE ${Trilinos_INCLUDE_DIRS}
                           ${Trilinos_TPL_INCLUDE_DIRS})
target_include_directories(pipelay_optional_solvers PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(pipelay_optional_solvers PRIVATE ${Trilinos_LIBRARIES} ${Trilinos_TPL_LIBRARIES}
                      MPI::MPI_CXX)
target_compile_options(pipelay_optional_solvers PRIVATE ${PIPELAY_WARNINGS})
set_target_properties(pipelay_optional_solvers PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The block-tridiagonal LU's 6x6 products, as the element loops above.
set_source_files_properties(src/solver/banded_solver.cpp PROPERTIES COMPILE_OPTIONS -O3)

# The checkpoint files: the only code that links HDF5.
add_library(pipelay_checkpoints MODULE restart/hdf5/hdf5_checkpoint_file.cpp)
target_include_directories(pipelay_checkpoints PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(pipelay_checkpoints PRIVATE HDF5::HDF5 MPI::MPI_C)
target_compile_options(pipelay_checkpoints PRIVATE ${PIPELAY_WARNINGS})
set_target_properties(pipelay_checkpoints PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(pipelay src/app/main.cpp)
target_link_libraries(pipelay PRIVATE pipelay_core pipelay_solver)
add_dependencies(pipelay pipelay_optional_solvers pipelay_checkpoints)
target_compile_options(pipelay PRIVATE ${PIPELAY_WARNINGS})

enable_testing()
add_subdirectory(tests)
if(EXISTS ${CMAKE_SOURCE_DIR}/tools/benchmarks/CMakeLists.txt)
  add_subdirectory(tools/benchmarks)
endif()
