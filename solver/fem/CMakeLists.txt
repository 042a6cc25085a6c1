# The Q4 explicit finite-element reference on quadrilateral meshes (mesher/).
add_library(hpmseis_fem fem_model.cpp fem_simulation.cpp)
target_link_libraries(hpmseis_fem PUBLIC hpmseis_solver_common hpmseis_mesher hpmseis_core OpenMP::OpenMP_CXX
                      PRIVATE Eigen3::Eigen hpmseis_warnings)
