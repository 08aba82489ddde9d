#include "porosph/solver/step_neighbors.hpp"

#include <algorithm>
#include <cmath>

namespace porosph {

StepNeighbors::StepNeighbors(const SolverParams& p, const Kernel& kernel, PhaseTimers& timers)
    : per_(p.periodicity),
      h_scaled_(p.h_scaling == HScalingKind::porosity),
      support_(kernel_support(kernel)),
      max_h_scale_(p.max_h_scale()),
      skin_(0.5 * p.h),
      timers_(timers),
      grid_(p.periodicity, support_ * max_h_scale_ + skin_) {}

PairContext StepNeighbors::skin_context(const ParticleStore& ps) const {
  PairContext ctx{nl_, per_, ps.r, support_};
  if (h_scaled_) {
    h_scale_.resize(ps.size());
    for_each_particle(ps.size(), [&](std::size_t i) { h_scale_[i] = 1.0 / std::sqrt(ps.n[i]); });
    ctx.scale = &h_scale_;
  }
  return ctx;
}

bool StepNeighbors::stale(const ParticleStore& ps) const {
  if (r_at_build_.size() != ps.size()) return true;
  Real moved = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::fluid)
      moved = std::max(moved, norm(per_.delta(ps.r[i], r_at_build_[i])));
  return moved > 0.5 * skin_;
}

void StepNeighbors::rebuild(ParticleStore& ps) {
  release_pairs(ps);
  ScopedPhase timer(timers_, Phase::neighbors);
  ps.permute(cell_sorted_order(grid_, ps.r));
  nl_.build(grid_, per_, ps.r, list_radius());
  r_at_build_ = ps.r;
}

void StepNeighbors::begin_step(ParticleStore& ps) {
  if (rebuild_due_ || stale(ps)) rebuild(ps);
  rebuild_due_ = false;
}

void StepNeighbors::refresh(const ParticleStore& ps) {
  release_pairs(ps);
  nl_.build(grid_, per_, ps.r, list_radius());
  r_at_build_ = ps.r;
}

void StepNeighbors::ensure_current(const ParticleStore& ps) {
  ScopedPhase timer(timers_, Phase::neighbors);
  if (stale(ps)) refresh(ps);
}

void StepNeighbors::build_pairs(const ParticleStore& ps) {
  ScopedPhase timer(timers_, Phase::neighbors);
  pairs_.build(skin_context(ps));
}

void StepNeighbors::resume_or_build_pairs(const ParticleStore& ps) {
  if (!pairs_.resume(skin_context(ps))) build_pairs(ps);
}

void StepNeighbors::release_pairs(const ParticleStore& ps) { pairs_.release(skin_context(ps)); }

void StepNeighbors::suspend_pairs(const ParticleStore& ps) { pairs_.suspend(skin_context(ps)); }

}  // namespace porosph
