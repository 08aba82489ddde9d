// The Liu et al. (1999) / Lin (1998) crushed-rock dam break, as shipped
// (cases/porous_dambreak_liu1999.yaml, dx = 5 mm, the production scheme), against the measured
// free surfaces of shared/validation/porous_dambreak_liu1999 at t = 0.35 and 0.75 s: the RMS of
// eta_sim - eta_exp over the measured points under 10 % of the reservoir depth, and the surface
// at the left wall (the measured point x = 0) within 1 cm of the measured (issue 28 item 5;
// `make validate` covers all five times, and the fine case). eta as in
// tools/porosph_post/porous_dambreak.py: at each measured x the highest fluid particle within dx
// in x, plus half its vertical spacing dx / sqrt(n) / 2; particles with no fluid neighbour within
// 2 dx are ignored; 0 where no particle is within dx. The summation volume stays within 0.2 % of
// its value after the first step (the first row of timeseries.csv).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "../test_support_sim.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/io/case_loader.hpp"

namespace porosph {
namespace {

constexpr Real kReservoirDepth = 0.35;  // h0 [m]

struct SurfacePoint {
  Real x, top;
};

/// The tops (y + dx / sqrt(n) / 2) of the fluid particles with a fluid neighbour within 2 dx,
/// sorted by x.
std::vector<SurfacePoint> connected_tops(const ParticleStore& ps, Real dx) {
  std::vector<std::size_t> fluid;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::fluid) fluid.push_back(i);
  std::vector<SurfacePoint> out;
  for (const std::size_t i : fluid) {
    bool connected = false;
    for (const std::size_t j : fluid) {
      if (j != i && norm(ps.r[i] - ps.r[j]) <= 2 * dx) {
        connected = true;
        break;
      }
    }
    if (connected) out.push_back({ps.r[i][0], ps.r[i][1] + 0.5 * dx / std::sqrt(ps.n[i])});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.x < b.x; });
  return out;
}

/// eta at x: the highest top with x - dx <= x_p < x + dx, 0 if none.
Real surface_at(const std::vector<SurfacePoint>& tops, Real x, Real dx) {
  auto lo = std::lower_bound(tops.begin(), tops.end(), x - dx,
                             [](const SurfacePoint& p, Real v) { return p.x < v; });
  Real eta = 0;
  for (auto it = lo; it != tops.end() && it->x < x + dx; ++it) eta = std::max(eta, it->top);
  return eta;
}

class PorousDamBreak : public test::OneThreadTest {};

TEST_F(PorousDamBreak, FreeSurfaceAgainstLiu1999) {
  CaseSpec spec = load_case(std::string(POROSPH_SOURCE_DIR) + "/cases/porous_dambreak_liu1999.yaml");
  const Real dx = spec.numerics.dx;
  Simulation sim(spec);
  // The reference volume after the first step, the first row of timeseries.csv: at t = 0 the
  // densities are the reference n rho0, not yet kernel sums.
  sim.step(0.35);
  const Real volume0 = sim.totals().volume;
  for (const Real t : {0.35, 0.75}) {
    const auto ref = test::read_csv(test::shared_path(fmt::format(
        "validation/porous_dambreak_liu1999/liu1999_crushed_rock_free_surface_t{:.2f}s.csv", t)));
    ASSERT_GT(ref.size(), 20u) << "t = " << t;
    test::run_until(sim, t);
    const auto tops = connected_tops(sim.particles(), dx);
    Real sum = 0;
    for (const auto& row : ref) {
      const Real e = surface_at(tops, row[1], dx) - row[2];
      sum += e * e;
    }
    const Real rms = std::sqrt(sum / static_cast<Real>(ref.size()));
    // The measured point nearest the left wall (x = 0 in every table).
    const auto wall = std::min_element(ref.begin(), ref.end(),
                                       [](const auto& a, const auto& b) { return a[1] < b[1]; });
    const Real wall_error = surface_at(tops, (*wall)[1], dx) - (*wall)[2];

    fmt::print("Liu 1999 dam break, t = {} s: RMS {:.4f} m = {:.1f} % of h0 over {} points\n", t,
               rms, 100 * rms / kReservoirDepth, ref.size());
    EXPECT_LT(rms, 0.10 * kReservoirDepth) << "t = " << t;
    fmt::print("  at the left wall (x = {} m): {:+.4f} m\n", (*wall)[1], wall_error);
    EXPECT_LT(std::abs(wall_error), 0.01) << "t = " << t;
    const Real drift = sim.totals().volume / volume0 - 1;
    fmt::print("  summation volume {:+.3f} % of its start\n", 100 * drift);
    EXPECT_LT(std::abs(drift), 0.002) << "t = " << t;
  }
}

}  // namespace
}  // namespace porosph
