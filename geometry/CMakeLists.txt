# Stage 1: the ground model as a domain with tagged boundaries and material regions; readers for
# boxes, topography profiles, gmsh models, and DEM cross-sections (GDAL, PROJ geodesics).
add_library(hpmseis_geometry domain.cpp validate.cpp profile.cpp dem_profile.cpp gmsh_session.cpp
  gmsh_domain.cpp)
target_link_libraries(hpmseis_geometry PUBLIC hpmseis_core
                      PRIVATE CGAL::CGAL GDAL::GDAL PROJ::proj hpmseis_gmsh hpmseis_warnings)
