# The staggered-grid velocity-stress finite-difference reference (Virieux 1986, Levander 1988).
add_library(hpmseis_fdm fdm_model.cpp fdm_simulation.cpp)
target_link_libraries(hpmseis_fdm PUBLIC hpmseis_solver_common hpmseis_core OpenMP::OpenMP_CXX
                      PRIVATE hpmseis_warnings)
