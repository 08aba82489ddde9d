#include "porosph/operators/pair_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "porosph/core/error.hpp"
#include "porosph/operators/sph_operators.hpp"

namespace porosph {

namespace {

/// FNV-1a over the bits of the positions and the h-scale factors: a change of any bit of any
/// of them changes it but for a collision of 2^-64.
std::uint64_t fingerprint_of(const PairContext& ctx) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&](Real x) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  };
  for (const VecD& v : ctx.r)
    for (int k = 0; k < kDim; ++k) mix(v[static_cast<std::size_t>(k)]);
  if (ctx.scale != nullptr)
    for (const Real s : *ctx.scale) mix(s);
  return h;
}

}  // namespace

void PairList::Segment::reserve(std::size_t need, bool scaled) {
  if (need <= capacity && (!scaled || s)) return;
  const std::size_t cap = std::max(need, capacity + capacity / 4);
  auto grow = [&](auto& a) {
    using T = std::remove_reference_t<decltype(a[0])>;
    std::unique_ptr<T[]> b(new T[cap]);
    if (a) std::copy(a.get(), a.get() + used, b.get());
    a = std::move(b);
  };
  grow(j);
  grow(r_ij);
  grow(r);
  if (scaled) grow(s);
  capacity = cap;
}

void PairList::build(const PairContext& ctx) {
  if (ctx.pairs != nullptr) throw Error("PairList::build: the context must visit the skin list");
  const std::size_t n = ctx.r.size();
  const bool scaled = ctx.scale != nullptr;
  rows_.resize(n);
  segments_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
#pragma omp parallel
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    Segment& g = segments_[t];
    g.used = 0;
    if (!scaled) g.s.reset();
    // Room for half the skin list's candidates at first (the pairs within support are 1 / 1.56
    // of them in clear water, fewer at a surface or wall and with h scaling), grown by a
    // quarter when short, so that the storage kept from build to build ends within a quarter
    // of the pairs; a block sized to every candidate would hold half as much again for good.
    if (g.capacity == 0) {
      std::size_t candidates = 0;
      for (std::size_t i = lo; i < hi; ++i) candidates += ctx.nl.of(i).size();
      g.reserve(candidates / 2 + 1024, scaled);
    }
    const Real s2 = ctx.support * ctx.support;
    for (std::size_t i = lo; i < hi; ++i) {
      const auto candidates = ctx.nl.of(i);
      g.reserve(g.used + candidates.size(), scaled);
      std::int32_t* j_out = g.j.get();
      VecD* r_ij_out = g.r_ij.get();
      Real* r_out = g.r.get();
      Real* s_out = g.s.get();
      const std::size_t start = g.used;
      std::size_t k = start;
      // for_each_neighbor's test on the skin list, written without a branch (about a third of
      // the candidates fail it, unpredictably): every candidate is written and kept by
      // advancing the end. r holds r^2 until the square roots of the kept pairs below.
      const VecD r_i = ctx.r[i];
      if (!scaled) {
        for (const std::int32_t js : candidates) {
          const VecD r_ij = ctx.per.delta(r_i, ctx.r[static_cast<std::size_t>(js)]);
          const Real r2 = norm2(r_ij);
          j_out[k] = js;
          r_ij_out[k] = r_ij;
          r_out[k] = r2;
          k += static_cast<std::size_t>(!(r2 >= s2));
        }
      } else {
        const std::vector<Real>& sc = *ctx.scale;
        const Real s_i = sc[i];
        for (const std::int32_t js : candidates) {
          const auto j = static_cast<std::size_t>(js);
          const VecD r_ij = ctx.per.delta(r_i, ctx.r[j]);
          const Real r2 = norm2(r_ij);
          const Real s_ij = 0.5 * (s_i + sc[j]);
          j_out[k] = js;
          r_ij_out[k] = r_ij;
          r_out[k] = r2;
          s_out[k] = s_ij;
          k += static_cast<std::size_t>(!(r2 >= s2 * s_ij * s_ij));
        }
      }
      for (std::size_t m = start; m < k; ++m) r_out[m] = std::sqrt(r_out[m]);
      g.used = k;
      rows_[i] = RowSpan{static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(k - start),
                         start};
    }
    if (t == 0)
      for (std::size_t u = nt; u < segments_.size(); ++u) segments_[u] = Segment{};
  }
  positions_ = &ctx.r;
  scaled_ = scaled;
  fingerprint_ = fingerprint_of(ctx);
  state_ = State::live;
}

bool PairList::matches(const PairContext& current) const {
  return &current.r == positions_ && current.r.size() == rows_.size() &&
         (current.scale != nullptr) == scaled_ && fingerprint_of(current) == fingerprint_;
}

void PairList::release(const PairContext& current) {
  const State was = state_;
  state_ = State::empty;
  if (was == State::live && !matches(current))
    throw Error(
        "internal error: particles moved while the step's pair list was in use (a stage "
        "changed positions or h-scale factors without releasing the list first)");
}

void PairList::suspend(const PairContext& current) {
  if (state_ != State::live) return;
  release(current);
  state_ = State::dormant;
}

bool PairList::resume(const PairContext& current) {
  const bool ok = state_ == State::dormant && matches(current);
  state_ = ok ? State::live : State::empty;
  return ok;
}

std::size_t PairList::total_pairs() const {
  std::size_t c = 0;
  for (const Segment& g : segments_) c += g.used;
  return c;
}

std::size_t PairList::capacity_bytes() const {
  std::size_t b = rows_.capacity() * sizeof(RowSpan);
  for (const Segment& g : segments_)
    b += g.capacity * (sizeof(std::int32_t) + sizeof(VecD) + (g.s ? 2 : 1) * sizeof(Real));
  return b;
}

}  // namespace porosph
