# The Hamiltonian particle method: neighbour lists, the precomputed operator, the force
# kernel, the stability estimate, MLS point coupling and the kick-drift-kick stepper.
add_library(hpmseis_hpm
  neighbours.cpp
  hpm_model.cpp
  stabiliser.cpp
  surface_closure.cpp
  hpm_kernel.cpp
  stability.cpp
  point_coupling.cpp
  active_region.cpp
  hpm_pml.cpp
  hpm_simulation.cpp)
target_link_libraries(hpmseis_hpm PUBLIC hpmseis_solver_common hpmseis_particles hpmseis_core
                      OpenMP::OpenMP_CXX PRIVATE Eigen3::Eigen hpmseis_warnings)
# Mixed precision (off by default): M_i in float between the passes (docs/performance.md).
if(HPMSEIS_MIXED_PRECISION)
  target_compile_definitions(hpmseis_hpm PUBLIC HPMSEIS_MIXED_PRECISION)
endif()
# GCC 12 reports uninitialised values inside Eigen's AVX-512 complex code (a false positive).
set_source_files_properties(surface_closure.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
