# Stage 2 for the FEM reference: quadrilateral meshes of a Domain with the gmsh C++ API.
add_library(hpmseis_mesher quad_mesh.cpp)
target_link_libraries(hpmseis_mesher PUBLIC hpmseis_geometry hpmseis_core
                      PRIVATE hpmseis_gmsh hpmseis_warnings)
