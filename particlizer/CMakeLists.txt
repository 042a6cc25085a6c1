# Stage 2: particles (reference positions, volumes, materials, surface flags) from a Domain.
# hpmseis_particles is the particle set alone (what the HPM solver reads; core only);
# hpmseis_particlizer fills it from a Domain (geometry, CGAL).
add_library(hpmseis_particles particle_set.cpp)
target_link_libraries(hpmseis_particles PUBLIC hpmseis_core PRIVATE hpmseis_warnings)
add_library(hpmseis_particlizer lattice_fill.cpp conforming.cpp fitted_surface.cpp
            representation.cpp)
target_link_libraries(hpmseis_particlizer PUBLIC hpmseis_particles hpmseis_geometry hpmseis_core
                      PRIVATE CGAL::CGAL hpmseis_warnings)
