# Stage 3: the solvers. They receive a discretisation (particles, grid or mesh), sources and
# receivers, and hand results to an Observer; they link no VTK, gmsh or CGAL.
add_subdirectory(common)
add_subdirectory(hpm)
add_subdirectory(fdm)
add_subdirectory(fem)
