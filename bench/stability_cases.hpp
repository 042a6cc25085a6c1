#pragma once
// Particle sets of the stability map (docs/stability.md), shared by bench/stability_limit and the
// stress tests (tests/stress): a free lattice block and free-surface features on a block built
// as domains with the project's geometry and particlizer code, plus the run that measures the
// energy error at a given Courant number.
//
// Geometries (h = 1 m, every boundary free, vp = 4000 m/s max, rho = 2700 kg/m^3):
//   block          size x size lattice block (flat surfaces, four 90-degree corners)
//   slopeA         size x size/2 block whose top rises by 12 h at A degrees (A = 30, 60, 80, ...)
//                  from a flat surface to a plateau (a convex and a concave edge)
//   conformingA    the slopeA domain with conforming free-surface particles (Voronoi volumes)
//   peak1          one particle on top of the flat surface of a size x size/2 block
//   ridgeN         a 45-degree staircase ridge 10 h tall on the block, N + 1 particles per row
//                  (N = 1: the thinnest staircase HPM can represent, 1.4 h across the ridge),
//                  its top squared off so the tip particle has 3 neighbours
//   columnN        a vertical column N particles wide and 4 tall on the block;
//   columnNxH      the same H particles tall (a one-wide column taller than 2 has collinear
//                  neighbours at every r_e <= 3 h: the fill removes all of it but its base)
//   cavity         a circular hole of radius 3 h whose top is 2 h below the top of the block
//   contrast10     size x size block, the upper half a soft material with 1/10 of the impedance
//                  (vp 800 m/s, rho 1350 kg/m^3; same Poisson ratio) over the rock
// Steep terrain the user brings (the fixtures tests/cli/scenes/steep_*.csv at h = 1 m, the
// width `size`), each with a suffix _fitted or _conforming for those surfaces (none: staircase):
//   wavyA          y = A' sin(2 pi x / (size/2)) with slopes up to A degrees, ending on its
//                  steepest slope at both sides, bottom 10 h below its lowest point
//   peaks          a flat surface with a peak one particle wide and 5 h tall and a spike 0.4 h
//                  wide and 15 h tall (no lattice point in it), 20 h deep
//   cliffends      a flat surface that starts and ends on a cliff 20 h tall and 0.2 h / 0.25 h
//                  wide, 20 h deep
#include <string>
#include <vector>

#include "particlizer/particle_set.hpp"
#include "solver/common/material.hpp"
#include "solver/common/simulation.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::stability_cases {

constexpr double kVp = 4000.0, kRho = 2700.0;

/// The rock: vp = kVp, vs for Poisson's ratio nu: vs/vp = sqrt((1 - 2 nu) / (2 (1 - nu))).
solver::Material material_of(double nu);

struct Case {
  particles::ParticleSet particles;
  std::vector<solver::Material> materials;
  std::string description;  ///< one line for the JSON output
};

/// Builds a geometry (names above) for Poisson ratio nu; jitter j displaces every particle
/// uniformly by up to j h in x and y (seed 7). `radius` (in h) is the influence radius for the
/// conforming fill's neighbourhood check. Throws InputError for an unknown name.
Case build_case(const std::string& geometry, double nu, int size = 40, double jitter = 0.0,
                double radius = 1.9);

/// Largest |H - H0| / H0 over `steps` steps at Courant number kVp dt / h from a broadband
/// initial velocity (smooth modes plus white noise); INFINITY once above 1 (a blow-up).
double energy_error(const solver::HpmModel& m, double courant, int steps,
                    solver::TimeScheme scheme = solver::TimeScheme::verlet);

}  // namespace hpmseis::stability_cases
