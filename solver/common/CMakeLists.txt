# What every solver shares: materials, wavelets, sources and receivers, the time-step rule,
# energy records, the Observer and the time-loop driver.
add_library(hpmseis_solver_common material.cpp material_grid.cpp simulation.cpp point_sources.cpp wavelet.cpp)
target_link_libraries(hpmseis_solver_common PUBLIC hpmseis_core PRIVATE hpmseis_warnings)
