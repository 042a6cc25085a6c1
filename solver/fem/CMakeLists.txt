# The Q4 explicit finite-element reference on quadrilateral meshes (mesher/). It uses only the
# QuadMesh struct of mesher/quad_mesh.hpp (a header), so it does not link the gmsh mesher.
add_library(hpmseis_fem fem_model.cpp fem_simulation.cpp)
target_link_libraries(hpmseis_fem PUBLIC hpmseis_solver_common hpmseis_core OpenMP::OpenMP_CXX
                      PRIVATE Eigen3::Eigen hpmseis_warnings)
