cmake_minimum_required(VERSION 3.20)
# C is enabled because VTK 9.1's MPI link interface needs find_package(MPI COMPONENTS C)
project(hpmseis VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "2D seismic wave simulation with the Hamiltonian Particle Method")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HPMSEIS_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(HPMSEIS_BUILD_TESTS "Build the test suite" ON)
option(HPMSEIS_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(HPMSEIS_WITH_VTK "ParaView snapshot output through VTK" ON)
option(HPMSEIS_MIXED_PRECISION
       "Store HPM's per-particle stress matrices between the passes in single precision" OFF)
option(HPMSEIS_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan and UBSan on everything)" OFF)

include(cmake/CompilerFlags.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(particlizer)
add_subdirectory(mesher)
add_subdirectory(solver)
add_subdirectory(postproc)
add_subdirectory(cli)

if(HPMSEIS_BUILD_TESTS OR HPMSEIS_BUILD_BENCH)
  # The stability map's particle sets and energy run (bench/stability_limit, tests/stress).
  add_library(hpmseis_stability_cases STATIC bench/stability_cases.cpp)
  target_link_libraries(hpmseis_stability_cases PUBLIC hpmseis_hpm hpmseis_particlizer
                        hpmseis_geometry PRIVATE hpmseis_warnings)
  target_include_directories(hpmseis_stability_cases PUBLIC ${PROJECT_SOURCE_DIR})
  # The dispersion analysis of the HPM operator (bench/dispersion, tests/verification).
  add_library(hpmseis_dispersion STATIC bench/dispersion/dispersion.cpp)
  target_link_libraries(hpmseis_dispersion PUBLIC hpmseis_hpm hpmseis_particlizer
                        hpmseis_geometry hpmseis_postproc Eigen3::Eigen PRIVATE hpmseis_warnings)
  target_include_directories(hpmseis_dispersion PUBLIC ${PROJECT_SOURCE_DIR})
  # GCC 12 flags Eigen's AVX-512 complex kernels (a false positive inside the intrinsics);
  # complex products without the C99 inf/nan recovery (__muldc3): the matrices are finite.
  target_compile_options(hpmseis_dispersion PRIVATE -Wno-maybe-uninitialized -fcx-limited-range)
endif()
if(HPMSEIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)   # after enable_testing(): it registers the fuzz.corpus_* tests
if(HPMSEIS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
