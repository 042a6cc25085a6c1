#pragma once
// gmsh models as domains, read with the gmsh C++ API (libgmsh 4.8). Naming convention
// (docs/scene.md, samples/gmsh/two_layers.geo):
//   Physical Curve("free_surface") = {...};   traction-free boundary curves
//   Physical Curve("absorbing") = {...};      boundary curves that get a sponge
//   Physical Surface("rock") = {...};         surfaces of the scene material named "rock"
// Every boundary curve must be in exactly one of the two curve groups and every surface in
// exactly one material group. Straight curves keep their end points; other curves (splines,
// arcs, meshed curves of a .msh file) become polylines with vertices at most h/4 apart.
#include <string>
#include <vector>

#include "geometry/domain.hpp"

namespace hpmseis::geometry {

/// Reads a 2D .geo or .msh (format 4) model. gmsh is initialised and finalised around the
/// read (its state is global): do not call this while holding a gmsh session of your own.
/// A .geo is a gmsh script; scripts that exit, wait, write or include files or run programs are refused. `materials` are the scene's material names, `spacing` the
/// particle spacing (for curve resolution). Throws InputError naming the file and the gmsh
/// entity (curve or surface tag) for any problem.
Domain read_gmsh_domain(const std::string& file, const std::vector<std::string>& materials,
                        double spacing);

}  // namespace hpmseis::geometry
