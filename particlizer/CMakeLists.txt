# Stage 2: particles (reference positions, volumes, materials, surface flags) from a Domain.
add_library(hpmseis_particlizer particle_set.cpp lattice_fill.cpp conforming.cpp fitted_surface.cpp
            representation.cpp)
target_link_libraries(hpmseis_particlizer PUBLIC hpmseis_geometry hpmseis_core
                      PRIVATE CGAL::CGAL hpmseis_warnings)
