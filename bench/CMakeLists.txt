# Benchmarks print machine-readable JSON lines; results are recorded in docs/performance.md.
add_executable(hpm_throughput hpm_throughput.cpp)
target_link_libraries(hpm_throughput PRIVATE hpmseis_hpm hpmseis_particlizer hpmseis_warnings)

add_executable(stability_limit stability_limit.cpp)
target_link_libraries(stability_limit PRIVATE hpmseis_stability_cases hpmseis_warnings)

add_executable(fill_throughput fill_throughput.cpp)
target_link_libraries(fill_throughput PRIVATE hpmseis_particlizer hpmseis_geometry hpmseis_warnings)

add_executable(time_dispersion_cost time_dispersion_cost.cpp)
target_link_libraries(time_dispersion_cost PRIVATE hpmseis_postproc hpmseis_warnings)
# Phase velocities of P, S and Rayleigh waves of the HPM operator (docs/method.md).
add_executable(dispersion dispersion/main.cpp)
target_link_libraries(dispersion PRIVATE hpmseis_dispersion hpmseis_warnings)
if(HPMSEIS_BUILD_TESTS)
  # The analysis against an independent re-implementation and the convergence measured today.
  add_test(NAME dispersion.validate COMMAND dispersion --validate)
  set_tests_properties(dispersion.validate PROPERTIES LABELS dispersion
                       ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 120)
endif()
