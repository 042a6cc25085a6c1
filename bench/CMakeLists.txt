# Benchmarks print machine-readable JSON lines; results are recorded in docs/performance.md.
add_executable(hpm_throughput hpm_throughput.cpp)
target_link_libraries(hpm_throughput PRIVATE hpmseis_hpm hpmseis_particlizer hpmseis_warnings)

add_executable(stability_limit stability_limit.cpp)
target_link_libraries(stability_limit PRIVATE hpmseis_stability_cases hpmseis_warnings)

add_executable(fill_throughput fill_throughput.cpp)
target_link_libraries(fill_throughput PRIVATE hpmseis_particlizer hpmseis_geometry hpmseis_warnings)
