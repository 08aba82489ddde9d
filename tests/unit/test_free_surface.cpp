// Free-surface detection (boundary/free_surface.hpp): the density threshold with the scan
// region of Marrone et al. (2010). On lattices whose surface is known by construction: the top
// row of a tank and the rim of a cavity wider than the support are surface; the neighbours of a
// vacancy or of a gap narrower than the support, short of density but with water all round, are
// not (issue 28 item 4).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <utility>

#include "porosph/boundary/free_surface.hpp"
#include "porosph/neighbors/cell_list.hpp"

namespace porosph {
namespace {

constexpr Real kDx = 0.01, kRho0 = 1000.0, kThreshold = 0.9;
constexpr int kColumns = 40, kRows = 20, kWallRows = 3;

/// A lattice tank: kColumns x kRows of water over kWallRows of bed, periodic along x, the
/// lattice sites for which `keep(column, row)` is false left empty. Then the summation density
/// and the flags of mark_free_surface (or of mark_free_surface_porous, porous = true).
struct Tank {
  ParticleStore ps;
  std::vector<std::pair<int, int>> site;  // (column, row) of each slot; rows < 0: the bed
  std::size_t flags = 0;

  Tank(const std::function<bool(int, int)>& keep, bool porous) {
    std::int64_t id = 0;
    for (int j = -kWallRows; j < kRows; ++j) {
      for (int i = 0; i < kColumns; ++i) {
        if (j >= 0 && !keep(i, j)) continue;
        const VecD x{{(i + 0.5) * kDx, (j + 0.5) * kDx}};
        ps.push_back(x, VecD{}, kRho0 * kDx * kDx,
                     j < 0 ? ParticleKind::wall : ParticleKind::fluid, id++);
        site.emplace_back(i, j);
      }
    }
    Periodicity per;
    per.lo = VecD{{0.0, -1.0}};
    per.hi = VecD{{kColumns * kDx, 1.0}};
    per.periodic = {true, false};
    const Kernel kernel = CubicSpline(1.3 * kDx);
    const Real support = kernel_support(kernel);
    const CellGrid grid(per, support);
    NeighborList nl;
    nl.build(grid, per, ps.r, support);
    const PairContext ctx{nl, per, ps.r, support};
    visit_kernel(kernel, [&](const auto& k) {
      for (std::size_t i = 0; i < ps.size(); ++i) ps.rho[i] = density_summation(k, ctx, ps.m, i);
    });
    flags = porous ? mark_free_surface_porous(kernel, ctx, ps, kRho0, kThreshold)
                   : mark_free_surface(kernel, ctx, ps, kRho0, kThreshold);
  }

  /// The (column, row) sites of the flagged particles.
  [[nodiscard]] std::set<std::pair<int, int>> flagged() const {
    std::set<std::pair<int, int>> out;
    for (std::size_t k = 0; k < ps.size(); ++k)
      if (ps.surface[k]) out.insert(site[k]);
    return out;
  }
  [[nodiscard]] Real rho_at(int column, int row) const {
    for (std::size_t k = 0; k < ps.size(); ++k)
      if (site[k] == std::pair<int, int>{column, row}) return ps.rho[k];
    return 0.0;
  }
};

std::set<std::pair<int, int>> top_row() {
  std::set<std::pair<int, int>> out;
  for (int i = 0; i < kColumns; ++i) out.insert({i, kRows - 1});
  return out;
}

class FreeSurface : public ::testing::TestWithParam<bool> {};

TEST_P(FreeSurface, FlagsExactlyTheTopRowOfAFullTank) {
  const Tank t([](int, int) { return true; }, GetParam());
  EXPECT_EQ(t.flagged(), top_row());
  EXPECT_EQ(t.flags, static_cast<std::size_t>(kColumns));
}

TEST_P(FreeSurface, FlagsNoNeighbourOfAVacancy) {
  // One missing particle at mid-depth: its eight neighbours fall below the threshold (the
  // density test alone flags them) but have water on every side.
  const int ci = 20, cj = 10;
  const Tank t([&](int i, int j) { return !(i == ci && j == cj); }, GetParam());
  EXPECT_LT(t.rho_at(ci + 1, cj), kThreshold * kRho0) << "the test needs a short neighbour";
  EXPECT_EQ(t.flagged(), top_row());
}

TEST_P(FreeSurface, FlagsNoParticleBesideAGapNarrowerThanTheSupport) {
  // A slot one column wide through five rows, the water across it 2 dx away, within the 2 h =
  // 2.6 dx of the scan region (a zone's face off the lattice rows leaves such gaps, 1.5-1.9 dx
  // across). Two columns (3 dx across) would be a cavity, its sides surface.
  const Tank t([](int i, int j) { return !(i == 20 && j >= 6 && j <= 10); }, GetParam());
  EXPECT_LT(t.rho_at(19, 8), kThreshold * kRho0) << "the test needs a short neighbour";
  EXPECT_EQ(t.flagged(), top_row());
}

TEST_P(FreeSurface, FlagsTheRimOfACavityWiderThanTheSupport) {
  // A 6 x 6 cavity (air) at mid-depth, 6 dx across against a support of 2.6 dx: the particles
  // that face it across its middle are its surface; those at the top row stay flagged too.
  const int i0 = 17, i1 = 22, j0 = 7, j1 = 12;
  const Tank t([&](int i, int j) { return !(i >= i0 && i <= i1 && j >= j0 && j <= j1); },
               GetParam());
  const auto f = t.flagged();
  for (int j = j0 + 1; j < j1; ++j) {
    EXPECT_TRUE(f.count({i0 - 1, j})) << "left rim, row " << j;
    EXPECT_TRUE(f.count({i1 + 1, j})) << "right rim, row " << j;
  }
  for (int i = i0 + 1; i < i1; ++i) {
    EXPECT_TRUE(f.count({i, j0 - 1})) << "floor of the cavity, column " << i;
    EXPECT_TRUE(f.count({i, j1 + 1})) << "roof of the cavity, column " << i;
  }
  for (const auto& s : top_row()) EXPECT_TRUE(f.count(s));
  // No flag more than a row away from the cavity or off the top row.
  for (const auto& [i, j] : f) {
    if (j == kRows - 1) continue;
    EXPECT_TRUE(i >= i0 - 1 && i <= i1 + 1 && j >= j0 - 1 && j <= j1 + 1)
        << "flag at (" << i << ", " << j << ")";
  }
}

TEST_P(FreeSurface, OpensAVacancyBelowTheTopRowToTheAir) {
  // A vacancy in the second row: its neighbours short of density have water above them (their
  // scan regions are not empty) but a surface particle beside them, and are flagged; nothing
  // else off the top row is.
  const int ci = 20, cj = kRows - 2;
  const Tank t([&](int i, int j) { return !(i == ci && j == cj); }, GetParam());
  const auto f = t.flagged();
  std::size_t below_top = 0;
  for (const auto& [i, j] : f) {
    if (j == kRows - 1) continue;
    ++below_top;
    EXPECT_TRUE(std::abs(i - ci) <= 1 && std::abs(j - cj) <= 1)
        << "flag at (" << i << ", " << j << ")";
    EXPECT_LT(t.rho_at(i, j), kThreshold * kRho0);
  }
  EXPECT_GE(below_top, 2u);
  for (const auto& s : top_row()) EXPECT_TRUE(f.count(s));
}

TEST_P(FreeSurface, FlagsEveryParticleOfASheetOneParticleThick) {
  // A sheet of water one row thick over the bed: all of it is
  // surface (its scan regions face up into air).
  const Tank t([](int, int j) { return j == 0; }, GetParam());
  EXPECT_EQ(t.flags, static_cast<std::size_t>(kColumns));
}

INSTANTIATE_TEST_SUITE_P(ClearAndPorousTests, FreeSurface, ::testing::Values(false, true),
                         [](const auto& param_info) { return param_info.param ? "porous" : "clear"; });

}  // namespace
}  // namespace porosph
