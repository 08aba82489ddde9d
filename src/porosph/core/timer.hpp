#pragma once
// Wall-clock phase timers for the run summary (where the time goes).

#include <array>
#include <chrono>
#include <string_view>

namespace porosph {

enum class Phase {
  neighbors,
  predictor,
  density,
  ppe_assembly,
  ppe_solve,
  corrector,
  shifting,
  diagnostics,
  output,
  count
};

inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> kPhaseNames{
    "neighbors", "predictor", "density",     "ppe_assembly", "ppe_solve",
    "corrector", "shifting",  "diagnostics", "output"};

class PhaseTimers {
 public:
  void add(Phase p, double seconds) { s_[static_cast<int>(p)] += seconds; }
  [[nodiscard]] double seconds(Phase p) const { return s_[static_cast<int>(p)]; }

 private:
  std::array<double, static_cast<int>(Phase::count)> s_{};
};

/// Adds the lifetime of the scope to one phase.
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimers& t, Phase p) : t_(t), p_(p), start_(std::chrono::steady_clock::now()) {}
  ~ScopedPhase() {
    t_.add(p_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimers& t_;
  Phase p_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace porosph
