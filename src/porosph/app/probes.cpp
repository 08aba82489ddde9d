#include "porosph/app/probes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "porosph/core/error.hpp"
#include "porosph/io/atomic_file.hpp"
#include "porosph/io/csv_writer.hpp"

namespace porosph {

namespace fs = std::filesystem;

namespace {

constexpr Real kNaN = std::numeric_limits<Real>::quiet_NaN();

int wrap_index(int i, int n) { return ((i % n) + n) % n; }

}  // namespace

ProbeSampler::ProbeSampler(const ParticleStore& ps, const Kernel& kernel, const Periodicity& per,
                           Real rho0, bool h_scaled, Real max_scale)
    : ps_(ps),
      kernel_(kernel),
      per_(per),
      rho0_(rho0),
      h_scaled_(h_scaled),
      cell_(kernel_support(kernel) * (h_scaled ? max_scale : 1.0)) {
  for (int k = 0; k < 2; ++k) {
    ncell_[static_cast<std::size_t>(k)] =
        std::max(1, static_cast<int>(std::floor(per_.length(k) / cell_)));
  }
  auto cell_of = [&](const VecD& r) {
    std::array<int, 2> c{};
    for (int k = 0; k < 2; ++k) {
      const int n = ncell_[static_cast<std::size_t>(k)];
      const int i = static_cast<int>(std::floor((r[k] - per_.lo[k]) / cell_));
      c[static_cast<std::size_t>(k)] = std::clamp(i, 0, n - 1);
    }
    return static_cast<std::size_t>(c[1]) * static_cast<std::size_t>(ncell_[0]) +
           static_cast<std::size_t>(c[0]);
  };
  const std::size_t cells = static_cast<std::size_t>(ncell_[0]) * static_cast<std::size_t>(ncell_[1]);
  start_.assign(cells + 1, 0);
  std::vector<std::size_t> cell_ids(ps.size());
  for (std::size_t j = 0; j < ps.size(); ++j) {
    if (ps.kind[j] != ParticleKind::fluid) continue;
    cell_ids[j] = cell_of(ps.r[j]);
    ++start_[cell_ids[j] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  items_.resize(start_[cells]);
  std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t j = 0; j < ps.size(); ++j) {
    if (ps.kind[j] == ParticleKind::fluid) items_[fill[cell_ids[j]]++] = j;
  }
}

/// Calls fn(j, x - r_j, |x - r_j|, s_j) for each fluid particle within its support of x
/// (s_j = 1 without h scaling). Cells are
/// clamped at the domain edge, so the edge cells also hold particles a little outside it.
template <class Fn>
void ProbeSampler::for_each_near(const Vec2& x, Fn&& fn) const {
  std::array<std::vector<int>, 2> ranges;
  for (int k = 0; k < 2; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const int n = ncell_[ku];
    const int c = static_cast<int>(std::floor((x[k] - per_.lo[k]) / cell_));
    for (int d = -1; d <= 1; ++d) {
      int i = c + d;
      if (per_.periodic[ku]) {
        i = wrap_index(i, n);
      } else {
        i = std::clamp(i, 0, n - 1);
      }
      if (std::find(ranges[ku].begin(), ranges[ku].end(), i) == ranges[ku].end()) {
        ranges[ku].push_back(i);
      }
    }
  }
  const Real support = kernel_support(kernel_);
  for (const int cy : ranges[1]) {
    for (const int cx : ranges[0]) {
      const auto c = static_cast<std::size_t>(cy) * static_cast<std::size_t>(ncell_[0]) +
                     static_cast<std::size_t>(cx);
      for (std::size_t a = start_[c]; a < start_[c + 1]; ++a) {
        const std::size_t j = items_[a];
        const VecD d = per_.delta(x, ps_.r[j]);
        const Real r2 = norm2(d);
        const Real s = h_scaled_ ? 1.0 / std::sqrt(ps_.n[j]) : 1.0;
        if (r2 < support * support * s * s) fn(j, d, std::sqrt(r2), s);
      }
    }
  }
}

ProbeSample ProbeSampler::at(const Vec2& x, ProbeInterpolation how) const {
  const Real h = kernel_h(kernel_);
  // Moments M = sum w P P^T and right-hand sides b_f = sum w P f, P = (1, (r_j - x) / h).
  std::array<std::array<Real, 3>, 3> M{};
  std::array<std::array<Real, 3>, 4> b{};
  visit_kernel(kernel_, [&](const auto& k) {
    for_each_near(x, [&](std::size_t j, const VecD& x_minus_r, Real dist, Real s) {
      const Real rho = ps_.rho[j] > 0 ? ps_.rho[j] : ps_.n[j] * rho0_;
      const Real w = ps_.m[j] / rho * k.W(dist, s);
      const std::array<Real, 3> P{1.0, -x_minus_r[0] / h, -x_minus_r[1] / h};
      const std::array<Real, 4> f{ps_.u[j][0], ps_.u[j][1], ps_.p[j], ps_.n[j]};
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t c = 0; c < 3; ++c) M[a][c] += w * P[a] * P[c];
        for (std::size_t q = 0; q < 4; ++q) b[q][a] += w * P[a] * f[q];
      }
    });
  });
  const Real sum = M[0][0];
  if (!(sum >= kDryFraction)) return {kNaN, kNaN, kNaN, kNaN};
  std::array<Real, 4> out{};
  for (std::size_t q = 0; q < 4; ++q) out[q] = b[q][0] / sum;
  if (how == ProbeInterpolation::linear_corrected) {
    // Cramer's rule for the first unknown a_0 of M a = b; det relative to sum^3 measures how
    // two-sided the neighbourhood is (a full lattice support gives about 0.1).
    auto det3 = [](const std::array<std::array<Real, 3>, 3>& A) {
      return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
             A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
             A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    };
    const Real det = det3(M);
    if (std::abs(det) > 1e-4 * sum * sum * sum) {
      for (std::size_t q = 0; q < 4; ++q) {
        auto A = M;
        for (std::size_t a = 0; a < 3; ++a) A[a][0] = b[q][a];
        out[q] = det3(A) / det;
      }
    }
  }
  return {out[0], out[1], out[2], out[3]};
}

std::vector<Vec2> section_points(const ProbeSectionSpec& s) {
  std::vector<Vec2> pts;
  const int n = std::max(s.count, 2);
  for (int i = 0; i < n; ++i) {
    const Real a = static_cast<Real>(i) / static_cast<Real>(n - 1);
    pts.push_back(Vec2{{s.x, s.y_min + a * (s.y_max - s.y_min)}});
  }
  return pts;
}

SectionMean section_mean(const std::vector<std::vector<Real>>& rows, const std::vector<Real>& ys,
                         Real start, Real end) {
  const std::size_t n = ys.size();
  std::vector<Real> cnt(n, 0), su(n, 0), sv(n, 0), suu(n, 0), svv(n, 0);
  const Real eps = 1e-9 * std::max(std::abs(end), Real(1e-300));
  // Rows come in blocks of n (one block per sample time, bottom to top).
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::size_t i = r % n;
    if (row.size() < 4 || row[0] < start - eps || row[0] > end + eps) continue;
    if (std::isnan(row[2]) || std::isnan(row[3])) continue;
    cnt[i] += 1;
    su[i] += row[2];
    sv[i] += row[3];
  }
  SectionMean m;
  m.y = ys;
  for (std::size_t i = 0; i < n; ++i) {
    m.u_mean.push_back(cnt[i] > 0 ? su[i] / cnt[i] : kNaN);
    m.v_mean.push_back(cnt[i] > 0 ? sv[i] / cnt[i] : kNaN);
  }
  // Second pass about the mean (no cancellation of large squares).
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::size_t i = r % n;
    if (row.size() < 4 || row[0] < start - eps || row[0] > end + eps) continue;
    if (std::isnan(row[2]) || std::isnan(row[3])) continue;
    suu[i] += (row[2] - m.u_mean[i]) * (row[2] - m.u_mean[i]);
    svv[i] += (row[3] - m.v_mean[i]) * (row[3] - m.v_mean[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    m.u_rms.push_back(cnt[i] > 0 ? std::sqrt(suu[i] / cnt[i]) : kNaN);
    m.v_rms.push_back(cnt[i] > 0 ? std::sqrt(svv[i] / cnt[i]) : kNaN);
  }
  return m;
}

namespace {

/// The data rows of a CSV file written by CsvWriter ("nan" reads as NaN).
std::vector<std::vector<Real>> read_csv_rows(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError(fmt::format("cannot read '{}'", file.string()));
  std::vector<std::vector<Real>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<Real> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      row.push_back(cell.find("nan") != std::string::npos ? kNaN : std::stod(cell));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

struct ProbeRecorder::Impl {
  fs::path dir;
  ProbesSpec spec;
  std::optional<CsvWriter> points;
  std::vector<std::unique_ptr<CsvWriter>> sections;
  std::vector<std::vector<Vec2>> section_xy;
};

ProbeRecorder::ProbeRecorder(const fs::path& out_dir, const ProbesSpec& spec,
                             std::size_t samples_kept, bool resuming)
    : impl_(std::make_unique<Impl>()) {
  impl_->dir = out_dir / "probes";
  impl_->spec = spec;
  ensure_directory(impl_->dir);
  constexpr std::size_t kFlushEvery = 50;
  if (!spec.points.empty()) {
    std::vector<std::string> cols{"t"};
    for (const auto& p : spec.points) {
      for (const char* f : {"_U", "_V", "_p", "_n"}) cols.push_back(p.name + f);
    }
    const fs::path file = impl_->dir / "points.csv";
    if (resuming) {
      impl_->points.emplace(file, cols, kFlushEvery, CsvWriter::Continue{samples_kept});
    } else {
      impl_->points.emplace(file, cols, kFlushEvery);
    }
  }
  const std::vector<std::string> cols{"t", "y", "U", "V", "p", "n"};
  for (const auto& s : spec.sections) {
    impl_->section_xy.push_back(section_points(s));
    const fs::path file = impl_->dir / (s.name + ".csv");
    const std::size_t n = impl_->section_xy.back().size();
    impl_->sections.push_back(
        resuming ? std::make_unique<CsvWriter>(file, cols, kFlushEvery * n,
                                               CsvWriter::Continue{samples_kept * n})
                 : std::make_unique<CsvWriter>(file, cols, kFlushEvery * n));
  }
}

ProbeRecorder::~ProbeRecorder() = default;

void ProbeRecorder::sample(Real t, const ProbeSampler& sampler) {
  constexpr auto how = ProbeInterpolation::linear_corrected;
  if (impl_->points) {
    std::vector<Real> row{t};
    for (const auto& p : impl_->spec.points) {
      const ProbeSample s = sampler.at(p.at, how);
      row.insert(row.end(), {s.u, s.v, s.p, s.n});
    }
    impl_->points->row(row);
  }
  for (std::size_t k = 0; k < impl_->sections.size(); ++k) {
    for (const Vec2& x : impl_->section_xy[k]) {
      const ProbeSample s = sampler.at(x, how);
      impl_->sections[k]->row({t, x[1], s.u, s.v, s.p, s.n});
    }
  }
}

void ProbeRecorder::flush() {
  if (impl_->points) impl_->points->flush();
  for (auto& s : impl_->sections) s->flush();
}

void ProbeRecorder::finish(Real t_end) {
  flush();
  const Real start = impl_->spec.averaging ? impl_->spec.averaging->start : 0.0;
  const Real end = impl_->spec.averaging ? impl_->spec.averaging->end : t_end;
  for (std::size_t k = 0; k < impl_->sections.size(); ++k) {
    std::vector<Real> ys;
    for (const Vec2& x : impl_->section_xy[k]) ys.push_back(x[1]);
    const SectionMean m = section_mean(read_csv_rows(impl_->sections[k]->file()), ys, start, end);
    CsvWriter out(impl_->dir / (impl_->spec.sections[k].name + "_mean.csv"),
                  {"y", "U_mean", "U_rms", "V_mean", "V_rms"}, ys.size() + 1);
    for (std::size_t i = 0; i < ys.size(); ++i) {
      out.row({m.y[i], m.u_mean[i], m.u_rms[i], m.v_mean[i], m.v_rms[i]});
    }
    out.close();
  }
}

}  // namespace porosph
