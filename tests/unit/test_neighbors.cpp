// Neighbour-search tests: the cell-linked list against the brute-force O(N^2) pair list, with and
// without periodic wrap; Periodicity's minimum image and wrap; CellGrid's checks; the cell order;
// the per-stage pair list against the brute-force pairs within each pair's support.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "porosph/core/error.hpp"
#include "porosph/neighbors/cell_list.hpp"
#include "porosph/operators/sph_operators.hpp"

namespace porosph {
namespace {

Periodicity box(bool px, bool py) {
  Periodicity per;
  per.lo = VecD{{-0.5, 0.25}};
  per.hi = VecD{{1.5, 1.75}};  // 2.0 x 1.5
  per.periodic = {px, py};
  return per;
}

/// Random particles in the box, plus particles exactly on its edges (just inside hi along a
/// periodic axis, where hi itself is the image of lo) and pairs straddling each seam.
std::vector<VecD> particles(const Periodicity& per, Real radius, std::size_t n) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<Real> ux(per.lo[0], per.hi[0]), uy(per.lo[1], per.hi[1]);
  std::vector<VecD> r;
  for (std::size_t i = 0; i < n; ++i) r.push_back(VecD{{ux(rng), uy(rng)}});
  const Real top_x = per.periodic[0] ? std::nextafter(per.hi[0], per.lo[0]) : per.hi[0];
  const Real top_y = per.periodic[1] ? std::nextafter(per.hi[1], per.lo[1]) : per.hi[1];
  const Real mx = 0.5 * (per.lo[0] + per.hi[0]), my = 0.5 * (per.lo[1] + per.hi[1]);
  for (const VecD& p :
       {VecD{{per.lo[0], my}}, VecD{{top_x, my}}, VecD{{mx, per.lo[1]}}, VecD{{mx, top_y}},
        VecD{{per.lo[0], per.lo[1]}}, VecD{{top_x, top_y}},
        VecD{{per.lo[0] + 0.1 * radius, my + 0.01}}, VecD{{per.hi[0] - 0.2 * radius, my + 0.02}},
        VecD{{mx + 0.01, per.lo[1] + 0.3 * radius}}, VecD{{mx + 0.02, per.hi[1] - 0.4 * radius}}})
    r.push_back(p);
  return r;
}

std::vector<std::vector<std::int32_t>> brute_force(const Periodicity& per,
                                                   const std::vector<VecD>& r, Real radius) {
  std::vector<std::vector<std::int32_t>> nb(r.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = 0; j < r.size(); ++j)
      if (i != j && norm(per.delta(r[i], r[j])) < radius)
        nb[i].push_back(static_cast<std::int32_t>(j));
  return nb;
}

struct NeighborCase {
  std::string name;
  bool px, py;
  Real cell_over_radius;  // cell size / search radius: 1 (equal) or > 1 (radius smaller)
};

class NeighborListTest : public ::testing::TestWithParam<NeighborCase> {};

TEST_P(NeighborListTest, EqualsBruteForce) {
  const NeighborCase& c = GetParam();
  const Periodicity per = box(c.px, c.py);
  const Real radius = 0.1;
  const std::vector<VecD> r = particles(per, radius, 2000);
  const CellGrid grid(per, c.cell_over_radius * radius);
  NeighborList list;
  list.build(grid, per, r, radius);
  const auto expected = brute_force(per, r, radius);

  ASSERT_EQ(list.size(), r.size());
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    std::vector<std::int32_t> got(list.of(i).begin(), list.of(i).end());
    std::sort(got.begin(), got.end());  // brute force is sorted; duplicates would differ
    EXPECT_EQ(got, expected[i]) << "particle " << i;
    pairs += expected[i].size();
  }
  EXPECT_EQ(list.total_pairs(), pairs);
  EXPECT_GT(pairs, 10 * r.size());  // the test exercises a well-filled list
}

INSTANTIATE_TEST_SUITE_P(Periodicities, NeighborListTest,
                         ::testing::Values(NeighborCase{"open_equal", false, false, 1.0},
                                           NeighborCase{"open_smaller", false, false, 1.7},
                                           NeighborCase{"periodic_x_equal", true, false, 1.0},
                                           NeighborCase{"periodic_x_smaller", true, false, 1.7},
                                           NeighborCase{"periodic_xy_equal", true, true, 1.0},
                                           NeighborCase{"periodic_xy_smaller", true, true, 1.7}),
                         [](const auto& param_info) { return param_info.param.name; });

// Each thread lists its own range of particles; the joined list must not depend on how many
// threads did the work (the pair sums of every operator run over it in this order).
TEST(NeighborList, IsTheSameListInTheSameOrderOnAnyThreadCount) {
  const Periodicity per = box(true, false);
  const Real radius = 0.1;
  const std::vector<VecD> r = particles(per, radius, 3000);
  const CellGrid grid(per, radius);
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  NeighborList one;
  one.build(grid, per, r, radius);
  for (const int nt : {2, 3, 7}) {
    omp_set_num_threads(nt);
    NeighborList many;
    many.build(grid, per, r, radius);
    many.build(grid, per, r, radius);  // the second build reuses the threads' buffers
    ASSERT_EQ(many.total_pairs(), one.total_pairs()) << nt << " threads";
    for (std::size_t i = 0; i < r.size(); ++i) {
      const auto a = one.of(i), b = many.of(i);
      ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()))
          << "particle " << i << ", " << nt << " threads";
    }
  }
  omp_set_num_threads(threads_before);
  EXPECT_GT(one.total_pairs(), 10 * r.size());
}

// The list is kept between builds in storage sized for the first one; when the particles crowd
// together (here: 2000 particles squeezed into a tenth of the box, about ten times the
// neighbours) it must grow and still hold exactly the brute-force pairs.
TEST(NeighborList, GrowsWhenTheParticlesCrowdTogether) {
  const Periodicity per = box(false, false);
  const Real radius = 0.1;
  std::vector<VecD> r = particles(per, radius, 2000);
  const CellGrid grid(per, radius);
  NeighborList list;
  list.build(grid, per, r, radius);
  const std::size_t spread_pairs = list.total_pairs();
  for (VecD& x : r) x = per.lo + 0.3 * (x - per.lo);
  for (const int nt : {1, 2}) {
    const int threads_before = omp_get_max_threads();
    omp_set_num_threads(nt);
    list.build(grid, per, r, radius);
    omp_set_num_threads(threads_before);
    const auto expected = brute_force(per, r, radius);
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      std::vector<std::int32_t> got(list.of(i).begin(), list.of(i).end());
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, expected[i]) << "particle " << i << ", " << nt << " threads";
      pairs += expected[i].size();
    }
    EXPECT_EQ(list.total_pairs(), pairs);
    EXPECT_GT(pairs, 5 * spread_pairs);
  }
}

TEST(NeighborList, FindsPairAcrossSeamAtMinimumImageDistance) {
  const Periodicity per = box(true, true);
  const Real radius = 0.1;
  // 0.03 apart across the x seam, 0.04 apart across the y seam: minimum image 0.05.
  const std::vector<VecD> r = {VecD{{per.lo[0] + 0.01, per.lo[1] + 0.015}},
                               VecD{{per.hi[0] - 0.02, per.hi[1] - 0.025}}, VecD{{0.5, 1.0}}};
  const CellGrid grid(per, radius);
  NeighborList list;
  list.build(grid, per, r, radius);
  ASSERT_EQ(list.of(0).size(), 1u);
  ASSERT_EQ(list.of(1).size(), 1u);
  EXPECT_EQ(list.of(0)[0], 1);
  EXPECT_EQ(list.of(1)[0], 0);
  EXPECT_EQ(list.of(2).size(), 0u);
  const VecD d = per.delta(r[0], r[1]);
  EXPECT_NEAR(d[0], 0.03, 1e-12);
  EXPECT_NEAR(d[1], 0.04, 1e-12);
  EXPECT_NEAR(norm(d), 0.05, 1e-12);
}

/// What for_each_neighbor hands one pair.
struct PairSeen {
  std::size_t j;
  VecD r_ij;
  Real r, s;
};

std::vector<PairSeen> pairs_seen(const PairContext& ctx, std::size_t i) {
  std::vector<PairSeen> out;
  for_each_neighbor(ctx, i, [&](std::size_t j, const VecD& r_ij, Real r, Real s) {
    out.push_back({j, r_ij, r, s});
  });
  return out;
}

/// The same bits: the pair list is a cache of the skin list's numbers, and the runs' bitwise
/// reproducibility rests on it returning them unchanged (a tolerance would hide a reordering
/// of the pair sums).
bool same_bits(const std::vector<PairSeen>& a, const std::vector<PairSeen>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].j != b[k].j || std::memcmp(&a[k].r_ij, &b[k].r_ij, sizeof(VecD)) != 0 ||
        std::memcmp(&a[k].r, &b[k].r, sizeof(Real)) != 0 ||
        std::memcmp(&a[k].s, &b[k].s, sizeof(Real)) != 0)
      return false;
  }
  return true;
}

struct PairListCase {
  std::string name;
  bool px, py;
  bool h_scaling;  // s_i in [1, 1.5] (numerics.h_scaling), else s = 1
};

class PairListTest : public ::testing::TestWithParam<PairListCase> {};

// The pairs of each particle are exactly those of the O(N^2) search within the pair's support
// s_ij * support, and for_each_neighbor hands them in the skin list's order with its numbers,
// on any thread count, also after a rebuild that had to grow the storage.
TEST_P(PairListTest, EqualsBruteForceWithinEachPairsSupport) {
  const PairListCase& c = GetParam();
  const Periodicity per = box(c.px, c.py);
  const Real support = 0.1, max_scale = c.h_scaling ? 1.5 : 1.0;
  const Real radius = support * max_scale + 0.025;  // the skin
  std::vector<VecD> r = particles(per, radius, 2000);
  std::vector<Real> scale(r.size(), 1.0);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<Real> us(1.0, max_scale);
  for (Real& s : scale) s = us(rng);
  const CellGrid grid(per, radius);
  const int threads_before = omp_get_max_threads();
  PairList list;
  for (const Real squeeze : {1.0, 0.4}) {
    for (VecD& x : r) x = per.lo + squeeze * (x - per.lo);
    NeighborList nl;
    nl.build(grid, per, r, radius);
    PairContext skin{nl, per, r, support};
    if (c.h_scaling) skin.scale = &scale;
    for (const int nt : {1, 2, 3}) {
      omp_set_num_threads(nt);
      list.build(skin);
      omp_set_num_threads(threads_before);
      ASSERT_TRUE(list.serves(r));
      PairContext cached = skin;
      cached.pairs = &list;
      std::size_t pairs = 0;
      for (std::size_t i = 0; i < r.size(); ++i) {
        const std::vector<PairSeen> got = pairs_seen(cached, i);
        ASSERT_TRUE(same_bits(got, pairs_seen(skin, i)))
            << "particle " << i << ", " << nt << " threads, squeeze " << squeeze;
        std::vector<std::size_t> expected;
        for (std::size_t j = 0; j < r.size(); ++j) {
          const Real s_ij = 0.5 * (skin.s(i) + skin.s(j));
          if (j != i && norm(per.delta(r[i], r[j])) < s_ij * support) expected.push_back(j);
        }
        std::vector<std::size_t> js;
        for (const PairSeen& p : got) {
          js.push_back(p.j);
          EXPECT_NEAR(p.r, norm(per.delta(r[i], r[p.j])), 1e-14);
          EXPECT_NEAR(p.s, 0.5 * (skin.s(i) + skin.s(p.j)), 1e-15);
        }
        std::sort(js.begin(), js.end());
        ASSERT_EQ(js, expected) << "particle " << i;
        pairs += expected.size();
      }
      EXPECT_EQ(list.total_pairs(), pairs);
      EXPECT_GT(pairs, 5 * r.size());
      list.release(skin);
      EXPECT_FALSE(list.serves(r));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Wraps, PairListTest,
    ::testing::Values(PairListCase{"open", false, false, false},
                      PairListCase{"periodic_x", true, false, false},
                      PairListCase{"periodic_xy", true, true, false},
                      PairListCase{"periodic_x_h_scaling", true, false, true},
                      PairListCase{"open_h_scaling", false, false, true}),
    [](const auto& param_info) { return param_info.param.name; });

// A stage that moves a particle (or changes an h-scale factor) while the list is live is caught
// when the list is released, not left to feed the next loop stale pairs.
TEST(PairList, ReleaseThrowsWhenPositionsOrScalesMovedWhileLive) {
  const Periodicity per = box(true, false);
  const Real support = 0.1;
  std::vector<VecD> r = particles(per, support, 500);
  std::vector<Real> scale(r.size(), 1.0);
  const CellGrid grid(per, 1.5 * support);
  NeighborList nl;
  nl.build(grid, per, r, 1.5 * support);
  PairContext skin{nl, per, r, support};
  skin.scale = &scale;
  PairList list;
  list.build(skin);
  list.release(skin);  // nothing moved
  list.build(skin);
  r[17][0] = std::nextafter(r[17][0], per.hi[0]);
  EXPECT_THROW(list.release(skin), Error);
  EXPECT_FALSE(list.serves(r));
  list.build(skin);
  scale[3] = 1.25;
  EXPECT_THROW(list.release(skin), Error);
  list.release(skin);  // a list no longer live releases without a check
}

// Between steps the list is dormant: it serves no context, and comes back only to the very
// positions and h-scale factors it was built at.
TEST(PairList, ResumesOnlyWhereNothingChangedWhileDormant) {
  const Periodicity per = box(true, false);
  const Real support = 0.1;
  std::vector<VecD> r = particles(per, support, 500);
  const CellGrid grid(per, support);
  NeighborList nl;
  nl.build(grid, per, r, support);
  const PairContext skin{nl, per, r, support};
  PairList list;
  list.build(skin);
  list.suspend(skin);
  EXPECT_FALSE(list.serves(r));
  EXPECT_TRUE(list.resume(skin));
  EXPECT_TRUE(list.serves(r));
  list.suspend(skin);
  r[0][1] += 1e-9;
  EXPECT_FALSE(list.resume(skin));
  EXPECT_FALSE(list.serves(r));
  EXPECT_FALSE(list.resume(skin));  // discarded, not dormant any more
}

TEST(Periodicity, DeltaIsMinimumImage) {
  const Periodicity per = box(true, true);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Real> u(-3.0, 3.0);
  for (int t = 0; t < 1000; ++t) {
    const VecD a{{u(rng), u(rng)}}, b{{u(rng), u(rng)}};
    const VecD d = per.delta(a, b);
    const VecD raw = a - b;
    for (int k = 0; k < 2; ++k) {
      const Real L = per.length(k);
      EXPECT_LE(std::abs(d[k]), 0.5 * L + 1e-12);
      const Real shifts = (raw[k] - d[k]) / L;  // an integer number of periods
      EXPECT_NEAR(shifts, std::round(shifts), 1e-12);
    }
  }
  const Periodicity open = box(true, false);  // y not periodic: raw difference kept
  EXPECT_NEAR(open.delta(VecD{{0, 1.7}}, VecD{{0, 0.3}})[1], 1.4, 1e-12);
  EXPECT_NEAR(open.delta(VecD{{1.4, 0}}, VecD{{-0.4, 0}})[0], -0.2, 1e-12);
}

TEST(Periodicity, WrapMapsIntoHalfOpenBox) {
  const Periodicity per = box(true, true);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<Real> u(-10.0, 10.0);
  std::vector<VecD> pts = {VecD{{per.hi[0], per.hi[1]}}, VecD{{per.lo[0], per.lo[1]}},
                           VecD{{std::nextafter(per.lo[0], -1.0), -1e-300}},
                           VecD{{per.hi[0] + 2.0 * per.length(0), per.lo[1] - per.length(1)}}};
  for (int t = 0; t < 1000; ++t) pts.push_back(VecD{{u(rng), u(rng)}});
  for (const VecD& p : pts) {
    VecD w = p;
    per.wrap(w);
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(w[k], per.lo[k]) << p[k];
      EXPECT_LT(w[k], per.hi[k]) << p[k];
      const Real shifts = (p[k] - w[k]) / per.length(k);
      EXPECT_NEAR(shifts, std::round(shifts), 1e-12) << p[k];
    }
  }
  const Periodicity open = box(true, false);  // y not periodic: left alone
  VecD w{{2.0, 5.0}};
  open.wrap(w);
  EXPECT_NEAR(w[0], 0.0, 1e-12);
  EXPECT_NEAR(w[1], 5.0, 1e-12);
}

TEST(CellGrid, ThrowsOnPeriodicAxisWithFewerThanThreeCells) {
  // x is 2.0 long, y 1.5 long.
  EXPECT_THROW(CellGrid(box(true, false), 0.8), InputError);  // 2 cells along periodic x
  EXPECT_THROW(CellGrid(box(false, true), 0.6), InputError);  // 2 cells along periodic y
  EXPECT_THROW(CellGrid(box(true, true), 2.5), InputError);   // 1 cell each
  EXPECT_NO_THROW(CellGrid(box(false, false), 0.8));          // open axes may be short
  EXPECT_NO_THROW(CellGrid(box(true, true), 0.45));           // 4 x 3 cells
  EXPECT_EQ(CellGrid(box(true, true), 0.45).dims(), (std::array<int, 2>{4, 3}));
}

TEST(CellSortedOrder, IsPermutationWithNonDecreasingCells) {
  const Periodicity per = box(true, false);
  const std::vector<VecD> r = particles(per, 0.1, 500);
  const CellGrid grid(per, 0.1);
  const std::vector<std::size_t> order = cell_sorted_order(grid, r);
  ASSERT_EQ(order.size(), r.size());
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::size_t> iota(r.size());
  std::iota(iota.begin(), iota.end(), std::size_t{0});
  EXPECT_EQ(sorted, iota);
  for (std::size_t k = 1; k < order.size(); ++k)
    EXPECT_LE(grid.cell_of(r[order[k - 1]]), grid.cell_of(r[order[k]])) << "slot " << k;
}

}  // namespace
}  // namespace porosph
