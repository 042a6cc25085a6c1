#include "solver/hpm/active_region.hpp"

#include <algorithm>
#include <cmath>

#include "solver/hpm/surface_closure.hpp"

namespace hpmseis::solver {

ActiveRegion::ActiveRegion(const HpmModel& model, const std::vector<std::size_t>& seeds,
                           const Wavefront* wavefront, int rings)
    : model_(model), distance_rule_(wavefront != nullptr), rings_(rings) {
  const std::size_t n = model.size();
  n_blocks_ = static_cast<std::int32_t>((n + kBlock - 1) / kBlock);
  // Block adjacency from the neighbour lists (each block is adjacent to itself).
  std::vector<std::int32_t> nb;
  // The consistent surface couples particles beyond the neighbour lists: its blocks join too.
  std::vector<std::vector<std::int32_t>> extra(static_cast<std::size_t>(n_blocks_));
  if (model.closure)
    model.closure->for_each_coupling([&](std::size_t i, std::size_t j) {
      extra[i / kBlock].push_back(static_cast<std::int32_t>(j / kBlock));
    });
  adj_begin_.assign(static_cast<std::size_t>(n_blocks_) + 1, 0);
  for (std::int32_t b = 0; b < n_blocks_; ++b) {
    nb.clear();
    nb.push_back(b);
    const std::size_t end = std::min(n, static_cast<std::size_t>(b + 1) * kBlock);
    for (std::size_t i = static_cast<std::size_t>(b) * kBlock; i < end; ++i)
      model.for_each_neighbour(i, [&](std::size_t j, double, double, double, double, double) {
        nb.push_back(static_cast<std::int32_t>(j / kBlock));
      });
    nb.insert(nb.end(), extra[static_cast<std::size_t>(b)].begin(),
              extra[static_cast<std::size_t>(b)].end());
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    adj_.insert(adj_.end(), nb.begin(), nb.end());
    adj_begin_[static_cast<std::size_t>(b) + 1] = static_cast<std::int64_t>(adj_.size());
  }
  live_.assign(static_cast<std::size_t>(n_blocks_), 0);
  active_.assign(static_cast<std::size_t>(n_blocks_), 0);
  for (std::size_t i : seeds) make_live(static_cast<std::int32_t>(i / kBlock));
  if (distance_rule_) {
    // Activation time of each block: (smallest source distance - margin) / vp_max.
    frontier_.clear();
    for (std::int32_t b = 0; b < n_blocks_; ++b) {
      double d2 = INFINITY;
      const std::size_t end = std::min(n, static_cast<std::size_t>(b + 1) * kBlock);
      for (std::size_t i = static_cast<std::size_t>(b) * kBlock; i < end; ++i)
        for (const Vec2& s : wavefront->sources) {
          const double dx = model.ref_x[i] - s.x, dy = model.ref_y[i] - s.y;
          d2 = std::min(d2, dx * dx + dy * dy);
        }
      const double t = (std::sqrt(d2) - wavefront->margin) / wavefront->vp_max;
      if (t <= 0.0)
        activate(b);
      else
        pending_.emplace_back(t, b);
    }
    std::sort(pending_.begin(), pending_.end());
  }
  rebuild_work();
}

void ActiveRegion::activate(std::int32_t block) {
  if (active_[static_cast<std::size_t>(block)]) return;
  active_[static_cast<std::size_t>(block)] = 1;
  ++n_active_blocks_;
  changed_ = true;
}

void ActiveRegion::make_live(std::int32_t block) {
  live_[static_cast<std::size_t>(block)] = 1;
  // rings_ rings: every block reached from `block` in rings_ adjacency steps.
  reach_.assign(1, block);
  auto visit = [&](std::int32_t d) {
    if (active_[static_cast<std::size_t>(d)]) return;
    active_[static_cast<std::size_t>(d)] = 1;
    ++n_active_blocks_;
    if (!live_[static_cast<std::size_t>(d)]) frontier_.push_back(d);
    changed_ = true;
  };
  for (int ring = 0; ring < rings_; ++ring) {
    next_reach_.clear();
    for (std::int32_t c : reach_)
      for (std::int64_t p = adj_begin_[static_cast<std::size_t>(c)];
           p < adj_begin_[static_cast<std::size_t>(c) + 1]; ++p) {
        const std::int32_t d = adj_[static_cast<std::size_t>(p)];
        next_reach_.push_back(d);
        visit(d);
      }
    std::sort(next_reach_.begin(), next_reach_.end());
    next_reach_.erase(std::unique(next_reach_.begin(), next_reach_.end()), next_reach_.end());
    reach_.swap(next_reach_);
  }
}

void ActiveRegion::update(const double* ux, const double* uy, const double* vx, const double* vy,
                          const double* ax, const double* ay, double t_next) {
  if (everything_) return;
  if (distance_rule_) {
    while (next_pending_ < pending_.size() && pending_[next_pending_].first <= t_next)
      activate(pending_[next_pending_++].second);
    if (changed_) rebuild_work();
    return;
  }
  const std::size_t n = model_.size();
  // Scan the frontier as it was before this update (make_live appends new blocks to it).
  scan_.swap(frontier_);
  frontier_.clear();
  for (std::int32_t b : scan_) {
    if (live_[static_cast<std::size_t>(b)]) continue;  // made live by a seed after queuing
    const std::size_t begin = static_cast<std::size_t>(b) * kBlock;
    const std::size_t end = std::min(n, begin + kBlock);
    bool nonzero = false;
    for (std::size_t i = begin; i < end && !nonzero; ++i)
      nonzero = ux[i] != 0.0 || uy[i] != 0.0 || vx[i] != 0.0 || vy[i] != 0.0 || ax[i] != 0.0 ||
                ay[i] != 0.0;
    if (nonzero)
      make_live(b);
    else
      frontier_.push_back(b);
  }
  if (changed_) rebuild_work();
}

void ActiveRegion::save(StateWriter& w) const {
  w.array("active.live", live_);
  w.array("active.active", active_);
  w.array("active.frontier", frontier_);
  w.value("active.next_pending", static_cast<std::uint64_t>(next_pending_));
  w.value("active.n_active_blocks", n_active_blocks_);
}

void ActiveRegion::load(StateReader& r) {
  r.array("active.live", live_);
  r.array("active.active", active_);
  r.array("active.frontier", frontier_, true);
  std::uint64_t next = 0;
  r.value("active.next_pending", next);
  if (next > pending_.size()) r.mismatch("the active region's schedule");
  next_pending_ = static_cast<std::size_t>(next);
  r.value("active.n_active_blocks", n_active_blocks_);
  everything_ = false;
  rebuild_work();
}

void ActiveRegion::rebuild_work() {
  changed_ = false;
  const std::size_t n = model_.size();
  if (n_active_blocks_ == n_blocks_) {
    everything_ = true;
    n_active_particles_ = n;
    work_ = ActiveWork{};
    frontier_.clear();
    return;
  }
  // Pieces of at most kChunk particles: long enough to stream (a lattice row is typically
  // 500-2000 particles), short enough for the static schedule to spread them over threads.
  constexpr std::int32_t kChunk = 256 * kBlock;
  auto active_at = [&](std::int32_t i) { return active_[static_cast<std::size_t>(i / kBlock)] != 0; };
  work_.runs.clear();
  for (const RegularRun& r : model_.runs) {
    std::int32_t i = r.begin;
    while (i < r.end) {
      // Skip to the next active block, then take the active stretch.
      if (!active_at(i)) {
        i = std::min(r.end, (i / kBlock + 1) * kBlock);
        continue;
      }
      std::int32_t e = i;
      while (e < r.end && active_at(e) && e - i < kChunk) e = std::min(r.end, (e / kBlock + 1) * kBlock);
      work_.runs.push_back({i, e, r.down, r.up});
      i = e;
    }
  }
  work_.irregular.clear();
  for (std::size_t p = 0; p < model_.irregular.size(); ++p)
    if (active_at(model_.irregular[p])) work_.irregular.push_back(static_cast<std::int32_t>(p));
  work_.range_begin.clear();
  work_.range_end.clear();
  n_active_particles_ = 0;
  const auto n32 = static_cast<std::int32_t>(n);
  for (std::int32_t b = 0; b < n_blocks_;) {
    if (!active_[static_cast<std::size_t>(b)]) {
      ++b;
      continue;
    }
    const std::int32_t begin = b * kBlock;
    while (b < n_blocks_ && active_[static_cast<std::size_t>(b)] && (b * kBlock - begin) < kChunk) ++b;
    const std::int32_t end = std::min(n32, b * kBlock);
    work_.range_begin.push_back(begin);
    work_.range_end.push_back(end);
    n_active_particles_ += static_cast<std::size_t>(end - begin);
  }
}

}  // namespace hpmseis::solver
