#pragma once
// The neighbours of one time step: the skin neighbour list, when it is rebuilt, and the pair
// list of each stage of fixed positions (operators/pair_list.hpp). The stages of a step
// (solver/stages.hpp) ask it for a PairContext; it owns every piece of neighbour state.
//
// The skin list (radius: the largest pair support plus a skin of h/2) serves until a particle
// has moved half the skin; at each rebuild the store is re-sorted by cell. Within a stage whose
// positions do not move, the loops walk the pairs within support listed once (pairs_); every
// change of positions or of the skin list releases that list first.

#include <vector>

#include "porosph/core/timer.hpp"
#include "porosph/neighbors/cell_list.hpp"
#include "porosph/operators/pair_list.hpp"
#include "porosph/operators/sph_operators.hpp"
#include "porosph/particles/particle_store.hpp"
#include "porosph/solver/solver_params.hpp"

namespace porosph {

class StepNeighbors {
 public:
  /// Keeps references to p's periodicity and to timers (its rebuilds count as Phase::neighbors).
  StepNeighbors(const SolverParams& p, const Kernel& kernel, PhaseTimers& timers);

  /// The neighbours for the loops at the current positions: the stage's pair list while it is
  /// live and serves ps.r, else the skin list. With numerics.h_scaling the factors
  /// s_i = n_i^-1/2 are refreshed from ps.n, so a context always matches the store's current
  /// order and porosities.
  [[nodiscard]] PairContext pair_context(const ParticleStore& ps) const {
    PairContext ctx = skin_context(ps);
    if (pairs_.serves(ps.r)) ctx.pairs = &pairs_;
    return ctx;
  }
  /// Radius of the skin list: the largest pair support plus the skin.
  [[nodiscard]] Real list_radius() const { return support_ * max_h_scale_ + skin_; }

  /// The start of a step: re-sorts the store and rebuilds the skin list if it is due (the
  /// first step, after reset()) or a particle moved half the skin.
  void begin_step(ParticleStore& ps);
  /// Rebuilds the skin list (no re-sorting) if a particle moved more than half the skin.
  void ensure_current(const ParticleStore& ps);
  /// Rebuilds the skin list at the current positions (no re-sorting).
  void refresh(const ParticleStore& ps);

  /// Lists the pairs at the current positions for the loops of a stage that does not move
  /// particles.
  void build_pairs(const ParticleStore& ps);
  /// The pairs at r_n: the last step's list if it still matches, else a new one.
  void resume_or_build_pairs(const ParticleStore& ps);
  /// Ends the pair list's life, checking that the stage left positions and s_i as they were;
  /// called before particles move.
  void release_pairs(const ParticleStore& ps);
  /// Keeps the list dormant between steps (the next step's stages at r_n take it back).
  void suspend_pairs(const ParticleStore& ps);
  /// Ends the list's life unchecked (a step that threw midway).
  void drop_pairs() { pairs_.drop(); }
  /// The next step re-sorts the store and rebuilds every list (checkpoint, restore).
  void reset() {
    pairs_.drop();
    rebuild_due_ = true;
  }

 private:
  /// A context on the skin list (no pair list), s_i refreshed as in pair_context().
  [[nodiscard]] PairContext skin_context(const ParticleStore& ps) const;
  /// A particle moved more than half the skin since the list was built (or none was built).
  [[nodiscard]] bool stale(const ParticleStore& ps) const;
  void rebuild(ParticleStore& ps);

  const Periodicity& per_;
  bool h_scaled_;
  Real support_;      ///< kernel support at s = 1 [m]
  Real max_h_scale_;  ///< the largest s_i of the run
  Real skin_;
  PhaseTimers& timers_;
  CellGrid grid_;
  NeighborList nl_;
  std::vector<VecD> r_at_build_;       ///< positions at the last skin-list build
  mutable std::vector<Real> h_scale_;  ///< s_i of numerics.h_scaling (skin_context)
  PairList pairs_;
  bool rebuild_due_ = true;
};

}  // namespace porosph
