#include "porosph/app/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>

#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/core/log.hpp"
#include "porosph/core/version.hpp"
#include "porosph/io/atomic_file.hpp"
#include "porosph/io/case_loader.hpp"
#include "porosph/io/csv_writer.hpp"
#include "porosph/io/vtk_writer.hpp"

namespace porosph {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

/// Installs SIGINT/SIGTERM handlers for the lifetime of a run, restoring the old ones after.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    old_int_ = std::signal(SIGINT, on_stop_signal);
    old_term_ = std::signal(SIGTERM, on_stop_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

std::string hms(double s) {
  const auto t = static_cast<long>(s + 0.5);
  return fmt::format("{:02d}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

/// A live progress line on a terminal, plain periodic log lines otherwise.
class Progress {
 public:
  Progress(Real t_end, bool quiet)
      : t_end_(t_end), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0),
        start_(std::chrono::steady_clock::now()) {}

  void update(Real t, std::int64_t step, Real dt, int ppe_it, bool force = false) {
    if (quiet_) return;
    const double el = elapsed();
    const double interval = tty_ ? 0.2 : 10.0;
    if (!force && el - last_ < interval) return;
    last_ = el;
    const double frac = t_end_ > 0 ? t / t_end_ : 1.0;
    const double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    const std::string line = fmt::format(
        "t = {:.4f} s ({:5.1f}%)  step {}  dt {:.2e} s  PPE {} it  elapsed {}  ETA {}", t,
        100.0 * frac, step, dt, ppe_it, hms(el), hms(eta));
    if (tty_) {
      std::fprintf(stderr, "\r%s\033[K", line.c_str());
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }
  void finish() {
    if (!quiet_ && tty_) std::fputc('\n', stderr);
  }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  Real t_end_;
  bool quiet_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  double last_ = -1e9;
};

/// Refuses a non-empty folder unless it is a porosph output folder and overwrite is set.
void prepare_output_dir(const fs::path& dir, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    if (!overwrite)
      throw InputError(fmt::format(
          "output directory '{}' already exists and is not empty; pass --overwrite to replace it",
          dir.string()));
    if (!fs::exists(dir / "case.resolved.yaml"))
      throw InputError(fmt::format(
          "output directory '{}' is not empty and holds no porosph run (no case.resolved.yaml); "
          "refusing to delete it",
          dir.string()));
    for (const char* name : {"vtk", "particles.pvd", "walls.vtp", "timeseries.csv",
                             "summary.json", "case.resolved.yaml"})
      fs::remove_all(dir / name, ec);
  }
  ensure_directory(dir);
  ensure_directory(dir / "vtk");
}

struct Snapshots {
  fs::path dir;
  PvdSeries series;
  int count = 0;

  void write(const ParticleStore& ps, Real t) {
    const std::string rel = fmt::format("vtk/fluid_{:06d}.vtp", count++);
    write_vtp(dir / rel, ps, ParticleKind::fluid, t);
    series.add(t, rel);
  }
};

const std::vector<std::string> kSeriesColumns{
    "t", "dt", "step", "ppe_iterations", "ppe_residual", "kinetic_energy", "fluid_volume",
    "max_div_u", "max_speed", "surface_particles", "ppe_unknowns"};

std::vector<Real> series_row(const Simulation& sim, const StepStats& st) {
  const FluidTotals tot = sim.totals();
  return {sim.time(),        st.dt,           static_cast<Real>(sim.steps()),
          static_cast<Real>(st.ppe_iterations), st.ppe_residual, tot.kinetic_energy,
          tot.volume,        st.max_div_u,    tot.max_speed,
          static_cast<Real>(st.surface_particles), static_cast<Real>(st.unknowns)};
}

void write_summary(const fs::path& file, const Simulation& sim, const RunResult& r,
                   double ppe_iterations_total, const std::string& status) {
  const auto& ps = sim.particles();
  const auto& tm = sim.solver().timers();
  std::string phases;
  for (int p = 0; p < static_cast<int>(Phase::count); ++p) {
    phases += fmt::format("{}    \"{}\": {:.6f}", p ? ",\n" : "", kPhaseNames[static_cast<std::size_t>(p)],
                          tm.seconds(static_cast<Phase>(p)));
  }
  const double mean_it = r.steps > 0 ? ppe_iterations_total / static_cast<double>(r.steps) : 0.0;
  const std::string json = fmt::format(
      "{{\n  \"porosph_version\": \"{}\",\n  \"case\": \"{}\",\n  \"status\": \"{}\",\n"
      "  \"simulated_time\": {:.9g},\n  \"steps\": {},\n  \"wall_seconds\": {:.3f},\n"
      "  \"threads\": {},\n  \"fluid_particles\": {},\n  \"wall_particles\": {},\n"
      "  \"mean_ppe_iterations\": {:.2f},\n  \"phase_seconds\": {{\n{}\n  }}\n}}\n",
      kVersion, sim.spec().name, status, r.end_time, r.steps, r.wall_seconds,
      omp_get_max_threads(), ps.count(ParticleKind::fluid), ps.count(ParticleKind::wall), mean_it,
      phases);
  write_file_atomic(file, json);
}

}  // namespace

RunResult run_case(const CaseSpec& spec_in, const RunOptions& opt) {
  CaseSpec spec = spec_in;
  if (opt.end_time) spec.time.end = *opt.end_time;
  if (!opt.out_dir.empty()) spec.output.directory = opt.out_dir.string();
  if (opt.threads > 0) omp_set_num_threads(opt.threads);

  Simulation sim(spec);  // all input errors surface here, before anything is written
  RunResult result;
  result.out_dir = spec.output.directory;
  prepare_output_dir(result.out_dir, opt.overwrite);
  write_file_atomic(result.out_dir / "case.resolved.yaml", case_to_yaml(spec));
  write_vtp(result.out_dir / "walls.vtp", sim.particles(), ParticleKind::wall, 0.0);

  Snapshots snaps{result.out_dir, PvdSeries(result.out_dir / "particles.pvd")};
  CsvWriter series(result.out_dir / "timeseries.csv", kSeriesColumns, 1000);
  const Real t_end = spec.time.end;
  const Real interval = spec.output.interval;
  const Real eps = 1e-9 * std::min(interval, t_end);
  if (spec.output.vtk) snaps.write(sim.particles(), 0.0);
  Real next_out = interval;

  StopSignals signals;
  Progress progress(t_end, opt.quiet);
  double ppe_total = 0;
  std::string status = "completed";
  auto finish = [&](const std::string& st) {
    result.steps = sim.steps();
    result.end_time = sim.time();
    result.wall_seconds = progress.elapsed();
    series.flush();
    write_summary(result.out_dir / "summary.json", sim, result, ppe_total, st);
  };
  try {
    while (sim.time() < t_end - eps) {
      if (g_stop_signal != 0) {
        result.interrupted = true;
        status = "interrupted";
        break;
      }
      const Real cap = std::min(next_out, t_end) - sim.time();
      const StepStats st = sim.step(cap);
      ppe_total += st.ppe_iterations;
      series.row(series_row(sim, st));
      if (sim.time() >= next_out - eps) {
        ScopedPhase timer(sim.solver().timers(), Phase::output);
        if (spec.output.vtk) snaps.write(sim.particles(), sim.time());
        series.flush();
        next_out += interval;
      }
      progress.update(sim.time(), sim.steps(), st.dt, st.ppe_iterations);
    }
  } catch (const InstabilityError&) {
    progress.finish();
    // Keep the state that went wrong for diagnosis, then report.
    write_vtp(result.out_dir / "vtk/diagnostic_last.vtp", sim.particles(), ParticleKind::fluid,
              sim.time());
    finish("unstable");
    throw;
  }
  progress.update(sim.time(), sim.steps(), 0.0, 0, true);
  progress.finish();
  if (result.interrupted && spec.output.vtk) snaps.write(sim.particles(), sim.time());
  finish(status);
  return result;
}

}  // namespace porosph
