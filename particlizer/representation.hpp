#pragma once
// What the particles of a fill represent of the domain, for every surface mode: particles
// whose moment matrix A_i would be singular or ill-conditioned (the tips of features one
// particle wide) are removed; ground farther than kRepresentedRadius h from every particle (a
// feature thinner than h, the tip of a sharp corner) is measured and located; and a model that
// cannot be represented at all (particles that fall apart into pieces, a region or layer that
// holds no particle) is refused with one InputError.
#include <cstddef>
#include <vector>

#include "geometry/domain.hpp"
#include "particlizer/lattice_fill.hpp"
#include "particlizer/particle_set.hpp"

namespace hpmseis::particles {

/// Ground farther than this many spacings from every particle is not represented. A lattice
/// fill keeps every point of a resolved boundary within h sqrt(5)/2 = 1.12 h of a particle.
constexpr double kRepresentedRadius = 1.5;

/// Removes the particles whose A_i (the weighted moment matrix of their neighbours within
/// spec.influence_radius h, with spec.weight) has fewer than 3 neighbours, all neighbours on
/// one line, or cond(A_i) > spec.max_condition_number, and the particles with also_bad[i] set
/// (may be empty). Removing one re-checks its neighbours, so a one-particle-wide column goes
/// down to its base in one call. Afterwards every particle has at least 3 neighbours and a
/// well-conditioned A_i, so none is isolated. Adds the count and the first positions to
/// `report`; returns the number removed.
std::size_t remove_unsupported(const LatticeSpec& spec, const std::vector<char>& also_bad,
                               ParticleSet& ps, FillReport& report);

/// Removes the pieces of the particle set (particles linked when closer than the influence
/// radius) other than the largest whose particles all lie within one spacing of the boundary
/// (kFreeSurface or kAbsorbingEdge): slivers cut off from the rest, such as the tip of a wedge,
/// that would move freely. Adds the count and the first positions to `report`; returns the
/// number removed. Throws InputError when another piece holds interior particles: a body
/// joined to the rest only through ground thinner than h, which would move freely.
std::size_t remove_detached(const LatticeSpec& spec, ParticleSet& ps, FillReport& report);

/// Throws InputError when a material region, or a layer under an interface (or above all of
/// them), covers ground but holds no particle: it vanished at this spacing.
void check_materials_represented(const geometry::Domain& domain, const LatticeSpec& spec,
                                 const ParticleSet& ps);

/// Measures the ground farther than kRepresentedRadius h from every particle (on sub-cells of
/// h/8, each clipped to the domain exactly and judged by its centre, or by 64 parts where a
/// 1.5 h circle crosses it: resolved to h/64) into report.lost and
/// report.lost_area. In fitted mode the volume of a column's top particle (its strip of the
/// column, up to the surface) gives that ground back, so that the volumes hold only the
/// ground the particles represent.
void measure_lost_ground(const geometry::Domain& domain, const LatticeSpec& spec, ParticleSet& ps,
                         FillReport& report);

}  // namespace hpmseis::particles
