#include "porosph/neighbors/cell_list.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <omp.h>

#include "porosph/core/error.hpp"

namespace porosph {

CellGrid::CellGrid(const Periodicity& per, Real cell_size) : per_(per) {
  for (int k = 0; k < 2; ++k) {
    const Real L = per.length(k);
    const int n = std::max(1, static_cast<int>(std::floor(L / cell_size)));
    const auto ku = static_cast<std::size_t>(k);
    if (per.periodic[ku] && n < 3) {
      throw InputError(fmt::format(
          "periodic axis {} is {:.6g} m long, shorter than three kernel supports ({:.6g} m)", k, L,
          3 * cell_size));
    }
    nc_[ku] = n;
    inv_size_[ku] = n / L;
  }
  cache_adjacency();
}

void CellGrid::cache_adjacency() {
  const auto ncell = static_cast<std::size_t>(num_cells());
  adj_start_.assign(ncell + 1, 0);
  adj_.clear();
  adj_.reserve(9 * ncell);
  std::array<int, 9> out{};
  for (std::size_t c = 0; c < ncell; ++c) {
    const int na = adjacent(static_cast<int>(c), out);
    adj_.insert(adj_.end(), out.begin(), out.begin() + na);
    adj_start_[c + 1] = static_cast<std::int32_t>(adj_.size());
  }
}

int CellGrid::cell_of(const VecD& r) const {
  int idx[2];
  for (int k = 0; k < 2; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    int c = static_cast<int>(std::floor((r[k] - per_.lo[k]) * inv_size_[ku]));
    idx[k] = std::clamp(c, 0, nc_[ku] - 1);
  }
  return idx[1] * nc_[0] + idx[0];
}

int CellGrid::adjacent(int c, std::array<int, 9>& out) const {
  const int cx = c % nc_[0];
  const int cy = c / nc_[0];
  int count = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    int y = cy + dy;
    if (y < 0 || y >= nc_[1]) {
      if (!per_.periodic[1]) continue;
      y = (y + nc_[1]) % nc_[1];
    }
    for (int dx = -1; dx <= 1; ++dx) {
      int x = cx + dx;
      if (x < 0 || x >= nc_[0]) {
        if (!per_.periodic[0]) continue;
        x = (x + nc_[0]) % nc_[0];
      }
      out[static_cast<std::size_t>(count++)] = y * nc_[0] + x;
    }
  }
  // Axes with one or two cells would list a cell twice; keep each once.
  std::sort(out.begin(), out.begin() + count);
  return static_cast<int>(std::unique(out.begin(), out.begin() + count) - out.begin());
}

std::vector<std::size_t> cell_sorted_order(const CellGrid& grid, const std::vector<VecD>& r) {
  const std::size_t n = r.size();
  std::vector<int> cell(n);
  std::vector<std::size_t> start(static_cast<std::size_t>(grid.num_cells()) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = grid.cell_of(r[i]);
    ++start[static_cast<std::size_t>(cell[i]) + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[start[static_cast<std::size_t>(cell[i])]++] = i;
  return order;
}

void NeighborList::build(const CellGrid& grid, const Periodicity& per, const std::vector<VecD>& r,
                         Real radius) {
  radius_ = radius;
  const std::size_t n = r.size();
  const auto ncell = static_cast<std::size_t>(grid.num_cells());

  // Bin particles by cell (counting sort; stable, so the order within a cell is by slot).
  std::vector<std::int32_t> cell(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = grid.cell_of(r[i]);
    ++cell_start_[static_cast<std::size_t>(cell[i]) + 1];
  }
  for (std::size_t c = 1; c <= ncell; ++c) cell_start_[c] += cell_start_[c - 1];
  cell_particles_.resize(n);
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      cell_particles_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] =
          static_cast<std::int32_t>(i);
  }

  const Real r2max = radius * radius;
  auto candidates_of = [&](std::size_t i) {
    std::size_t c = 0;
    for (const std::int32_t a : grid.adjacent_cells(cell[i]))
      c += static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(a) + 1] -
                                    cell_start_[static_cast<std::size_t>(a)]);
    return c;
  };
  // Candidates are written unconditionally and kept by advancing the end: the test passes for
  // about a third of them, a branch the processor cannot predict. Returns the neighbour count.
  auto visit = [&](std::size_t i, std::int32_t* dst) {
    const VecD ri = r[i];
    const auto self = static_cast<std::int32_t>(i);
    std::size_t k = 0;
    for (const std::int32_t c : grid.adjacent_cells(cell[i])) {
      const auto cu = static_cast<std::size_t>(c);
      for (std::int32_t s = cell_start_[cu]; s < cell_start_[cu + 1]; ++s) {
        const std::int32_t j = cell_particles_[static_cast<std::size_t>(s)];
        dst[k] = j;
        const bool in = norm2(per.delta(ri, r[static_cast<std::size_t>(j)])) < r2max;
        k += static_cast<std::size_t>(in & (j != self));
      }
    }
    return k;
  };

  // One pass over the pairs: each thread lists a contiguous range of particles into its own
  // segment (kept from build to build). The list and its order are the same whatever the
  // thread count.
  offsets_.assign(n + 1, 0);
  first_.resize(n);
  segments_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
#pragma omp parallel
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    Segment& mine = segments_[t];
    // A new segment starts at 0.4 of its candidate bound (a disc of radius r over the 3 x 3
    // cells of side >= r holds at most pi / 9 = 0.35 of them); it grows by half when full.
    if (mine.capacity == 0) {
      std::size_t bound = 0;
      for (std::size_t i = lo; i < hi; ++i) bound += candidates_of(i);
      mine.capacity = std::max<std::size_t>(1024, bound * 2 / 5);
      mine.data.reset(new std::int32_t[mine.capacity]);
    }
    std::size_t used = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t need = used + candidates_of(i);
      if (need > mine.capacity) {
        const std::size_t cap = std::max(need, mine.capacity + mine.capacity / 2);
        std::unique_ptr<std::int32_t[]> grown(new std::int32_t[cap]);
        std::copy(mine.data.get(), mine.data.get() + used, grown.get());
        mine.data = std::move(grown);
        mine.capacity = cap;
      }
      const std::size_t k = visit(i, mine.data.get() + used);
      offsets_[i + 1] = static_cast<std::int64_t>(k);
      used += k;
    }
    std::size_t at = 0;  // pointers once the segment has stopped moving
    for (std::size_t i = lo; i < hi; ++i) {
      first_[i] = mine.data.get() + at;
      at += static_cast<std::size_t>(offsets_[i + 1]);
    }
    if (t == 0)
      for (std::size_t s = nt; s < segments_.size(); ++s) segments_[s] = Segment{};
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
}

}  // namespace porosph
