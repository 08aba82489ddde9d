#pragma once
// The pairs of one set of positions within their kernel support, with what for_each_neighbor
// hands each pair (j, r_ij, |r_ij|, s_ij) computed once. The skin list of NeighborList holds
// about 1.6 times as many candidates in clear water (more with numerics.h_scaling) and every
// pair loop over it re-measures each candidate (minimum image, r^2, s_ij); within one stage of
// fixed positions a dozen loops repeat the same work. Built by the same arithmetic as
// for_each_neighbor's walk of the skin list (a branch-free copy of it), so the pairs, their
// order and their numbers are bit for bit the ones the skin list gives (test_neighbors checks
// the bits).
//
// Validity is the owner's to keep: the list is right only while the positions, the neighbour
// list and the h-scale factors it was built from stay as they were. release() checks the
// positions against a fingerprint taken at build and throws if they moved while the list was
// live (or the h-scale factors changed), so a stage that moved particles without releasing the
// list first is caught. Between steps the list is dormant and serves no context; the next step
// takes it back (resume) only if the fingerprint still matches.

#include <cstdint>
#include <memory>
#include <vector>

#include "porosph/core/types.hpp"

namespace porosph {

struct PairContext;

class PairList {
 public:
  /// The pairs of particle i: count entries from these pointers (s null: s_ij = 1).
  struct Row {
    const std::int32_t* j;
    const VecD* r_ij;
    const Real* r;
    const Real* s;
    std::size_t count;
  };

  /// Lists the pairs of ctx (which must itself visit the skin list: ctx.pairs null) at
  /// ctx.r. The list is live from here until release(), suspend() or drop().
  void build(const PairContext& ctx);
  /// Ends the list's life; throws Error if the positions or the h-scale factors of `current`
  /// (a context at the state now, on the skin list) differ in any bit from those the list was
  /// built at: a stage changed them while the list was live. A dormant list is discarded.
  void release(const PairContext& current);
  /// Keeps a live list dormant (serving no context) after the same check as release(), for
  /// resume() to bring back if nothing it was built from has changed by then.
  void suspend(const PairContext& current);
  /// Makes a dormant list live again if `current` has the positions and h-scale factors it was
  /// built at (bit for bit), and returns true; otherwise discards it and returns false. The
  /// neighbour list must not have changed meanwhile (its rebuild releases the pair list).
  bool resume(const PairContext& current);
  /// Ends the list's life without a check (a step that threw midway, a restored state).
  void drop() { state_ = State::empty; }

  /// True while the list is live and serves the positions r (it was built from this vector).
  [[nodiscard]] bool serves(const std::vector<VecD>& r) const {
    return state_ == State::live && &r == positions_ && r.size() == rows_.size();
  }
  [[nodiscard]] Row row(std::size_t i) const {
    const RowSpan& p = rows_[i];
    const Segment& g = segments_[p.segment];
    return {g.j.get() + p.start, g.r_ij.get() + p.start, g.r.get() + p.start,
            g.s ? g.s.get() + p.start : nullptr, p.count};
  }
  [[nodiscard]] std::size_t total_pairs() const;
  /// Bytes held by the pair storage (capacity, kept from build to build).
  [[nodiscard]] std::size_t capacity_bytes() const;

 private:
  /// The pairs of the particles one thread listed, in slot order, structure of arrays (s only
  /// with h scaling). Capacities are kept over builds.
  struct Segment {
    std::unique_ptr<std::int32_t[]> j;
    std::unique_ptr<VecD[]> r_ij;
    std::unique_ptr<Real[]> r;
    std::unique_ptr<Real[]> s;
    std::size_t capacity = 0;
    std::size_t used = 0;
    /// Room for at least `need` pairs, keeping the first `used`.
    void reserve(std::size_t need, bool scaled);
  };
  struct RowSpan {
    std::uint32_t segment;
    std::uint32_t count;
    std::size_t start;
  };
  enum class State { empty, live, dormant };
  /// The context has the positions and h-scale factors the list was built at.
  [[nodiscard]] bool matches(const PairContext& current) const;
  std::vector<Segment> segments_;
  std::vector<RowSpan> rows_;
  const std::vector<VecD>* positions_ = nullptr;
  std::uint64_t fingerprint_ = 0;  ///< of the positions and the h-scale factors at build
  bool scaled_ = false;
  State state_ = State::empty;
};

}  // namespace porosph
