#include "porosph/neighbors/cell_list.hpp"

#include <algorithm>
#include <fmt/format.h>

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
  auto visit = [&](std::size_t i, auto&& emit) {
    std::array<int, 9> adj{};
    const int na = grid.adjacent(cell[i], adj);
    for (int a = 0; a < na; ++a) {
      const auto c = static_cast<std::size_t>(adj[static_cast<std::size_t>(a)]);
      for (std::int32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
        const std::int32_t j = cell_particles_[static_cast<std::size_t>(s)];
        if (static_cast<std::size_t>(j) == i) continue;
        if (norm2(per.delta(r[i], r[static_cast<std::size_t>(j)])) < r2max) emit(j);
      }
    }
  };

  // Two passes: count, then fill, both parallel over particles.
  offsets_.assign(n + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t cnt = 0;
    visit(i, [&](std::int32_t) { ++cnt; });
    offsets_[i + 1] = cnt;
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  indices_.resize(static_cast<std::size_t>(offsets_[n]));
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    auto k = static_cast<std::size_t>(offsets_[i]);
    visit(i, [&](std::int32_t j) { indices_[k++] = j; });
  }
}

}  // namespace porosph
