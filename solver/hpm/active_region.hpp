#pragma once
// Active region: the particles a step has to update ("skip what a scene doesn't need").
//
// A particle changes in a step only if something within two neighbour rings of it is not at
// rest: pass 1 reads u of the first ring, pass 2 reads M of the first ring, and a particle whose
// u, v and a are exactly zero with a zero two-ring neighbourhood gets M = 0, f = 0 and stays at
// exactly +0 (v + dt/2 (+-0) = +0). So the step is skipped for every particle outside the
// two-ring dilation of the particles that are not exactly at rest, and the results are bitwise
// those of updating everything. (The fourth-order time scheme also evaluates the linearised
// force of the accelerations: its step reaches four rings, and `rings` says so.)
// Bookkeeping is by blocks of kBlock consecutive particles:
//   live    a block with some nonzero u, v or a (sources are live from the start);
//   active  a block within two (four) rings of a live block (grows monotonically; updated every step).
// After each step only the active blocks that are not yet live (the frontier) are scanned.
//
// How far ahead of the physical wave front this reaches is set by the discrete operator, not by
// vp t: the stencil carries information two rings per step, and with flush-to-zero the values
// ahead of the front are exactly 0 only where they fall below 2.2e-308. Measured on the paper's
// model (docs/performance.md) the nonzero region grows at about 3.3 vp. Skipping particles by
// distance vp t + margin instead drops those values and changes the results slightly, so it is
// only an option (Wavefront below, scene key hpm.active_region_margin): a block becomes active
// once t + dt >= (d - margin) / vp_max, d its smallest distance from a source; the exact-zero
// tracking is then not used.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/state_io.hpp"
#include "core/vec2.hpp"
#include "solver/hpm/hpm_model.hpp"

namespace hpmseis::solver {

/// What one step updates: pieces of the model's interior runs (same neighbour offsets), the
/// irregular particles (positions into HpmModel::irregular) and contiguous index ranges for the
/// per-particle kick and drift.
struct ActiveWork {
  std::vector<RegularRun> runs;
  std::vector<std::int32_t> irregular;
  std::vector<std::int32_t> range_begin, range_end;
};

/// The optional distance rule: not bitwise identical to updating everything (docs/performance.md
/// gives the measured change).
struct Wavefront {
  std::vector<Vec2> sources;  ///< m
  double vp_max = 0.0;        ///< m/s
  double margin = 0.0;        ///< m, ahead of vp_max t
};

class ActiveRegion {
 public:
  /// Particles per block (consecutive indices). Small, because a live block activates whole
  /// blocks two rings around it: 16 overshoots the exact two rings by at most 32 particles
  /// along a lattice row.
  static constexpr std::int32_t kBlock = 16;

  /// `seeds`: particles that are live from the start (the sources' particles). With `wavefront`
  /// the distance rule replaces the exact-zero tracking. `rings`: how many neighbour rings one
  /// step reaches (2 for Verlet; 4 for the fourth-order scheme, whose second force evaluation
  /// reads the accelerations of two more rings).
  ActiveRegion(const HpmModel& model, const std::vector<std::size_t>& seeds,
               const Wavefront* wavefront = nullptr, int rings = 2);

  /// True once every block is active: the caller then uses the plain full loops.
  bool everything() const { return everything_; }
  const ActiveWork& work() const { return work_; }
  std::size_t active_particles() const { return n_active_particles_; }

  /// After a step that ended at time t: frontier blocks holding a nonzero value become live and
  /// activate their rings (or, with the distance rule, the blocks the front reaches by
  /// t_next, the end of the next step). All arrays have model.size() entries.
  void update(const double* ux, const double* uy, const double* vx, const double* vy,
              const double* ax, const double* ay, double t_next);

  /// Checkpoints: the block flags and the frontier, so a resumed run updates exactly the
  /// particles the uninterrupted one would.
  void save(StateWriter& w) const;
  void load(StateReader& r);

 private:
  void make_live(std::int32_t block);
  void activate(std::int32_t block);
  void rebuild_work();

  const HpmModel& model_;
  std::int32_t n_blocks_ = 0;
  std::vector<std::int64_t> adj_begin_;  ///< CSR: blocks holding a neighbour of a particle of b
  std::vector<std::int32_t> adj_;
  std::vector<char> live_, active_;
  std::vector<std::int32_t> frontier_;  ///< active, not live
  std::vector<std::int32_t> scan_;      ///< the frontier being scanned (reused: no allocation per step)
  bool distance_rule_ = false;
  int rings_ = 2;
  std::vector<std::int32_t> reach_, next_reach_;  ///< make_live's ring-by-ring scratch
  std::vector<std::pair<double, std::int32_t>> pending_;  ///< distance rule: (time, block), sorted
  std::size_t next_pending_ = 0;
  std::int32_t n_active_blocks_ = 0;
  std::size_t n_active_particles_ = 0;
  bool everything_ = false, changed_ = false;
  ActiveWork work_;
};

}  // namespace hpmseis::solver
