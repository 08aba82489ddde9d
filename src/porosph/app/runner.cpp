#include "porosph/app/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "porosph/app/geometry.hpp"
#include "porosph/app/grid_output.hpp"
#include "porosph/app/probes.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/core/log.hpp"
#include "porosph/core/version.hpp"
#include "porosph/io/atomic_file.hpp"
#include "porosph/io/case_loader.hpp"
#include "porosph/io/checkpoint.hpp"
#include "porosph/io/csv_writer.hpp"
#include "porosph/io/vtk_writer.hpp"

namespace porosph {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};

/// The first SIGINT/SIGTERM asks the run to stop at the end of the step (checkpoint written);
/// a second one of the same kind terminates at once (the default action).
extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal.exchange(sig) == sig) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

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

}  // namespace

double remaining_wall_seconds(double elapsed, Real t_start, Real t, Real t_end) {
  const double done = t - t_start;
  if (done <= 0 || t >= t_end) return 0.0;
  return elapsed * (t_end - t) / done;
}

namespace {

std::string hms(double s) {
  const auto t = static_cast<long>(s + 0.5);
  return fmt::format("{:02d}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

/// A live progress line on a terminal, plain periodic log lines otherwise.
class Progress {
 public:
  Progress(Real t_start, Real t_end, bool quiet)
      : t_start_(t_start), t_end_(t_end), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0),
        start_(std::chrono::steady_clock::now()) {}

  void update(Real t, std::int64_t step, Real dt, int ppe_it, bool force = false) {
    if (quiet_) return;
    const double el = elapsed();
    const double interval = tty_ ? 0.2 : 10.0;
    if (!force && el - last_ < interval) return;
    last_ = el;
    const double frac = t_end_ > 0 ? t / t_end_ : 1.0;
    const double eta = remaining_wall_seconds(el, t_start_, t, t_end_);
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
  Real t_start_;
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
    for (const char* name :
         {"vtk", "particles.pvd", "walls.vtp", "porous_zones.vtp", "timeseries.csv",
          "summary.json", "probes", "grid", "grid.pvd", kCheckpointFile, kPreviousCheckpointFile, kDiagnosticCheckpointFile,
          "case.resolved.yaml"})
      fs::remove_all(dir / name, ec);
  }
  ensure_directory(dir);
  ensure_directory(dir / "vtk");
}

struct Snapshots {
  fs::path dir;
  PvdSeries series;
  std::int64_t count = 0;

  void write(const ParticleStore& ps, Real t) {
    const std::string rel = fmt::format("vtk/fluid_{:06d}.vtp", count++);
    write_vtp(dir / rel, ps, ParticleKind::fluid, t);
    series.add(t, rel);
  }
};

/// Keeps the newest two checkpoints: the newest is renamed to the previous one, then the new one
/// is written atomically, so at every instant at least one complete checkpoint exists.
void save_checkpoint(const fs::path& dir, const Checkpoint& c) {
  const fs::path cur = dir / kCheckpointFile;
  std::error_code ec;
  if (fs::exists(cur, ec)) {
    fs::rename(cur, dir / kPreviousCheckpointFile, ec);
    if (ec)
      throw IoError(fmt::format("cannot rename checkpoint '{}': {}", cur.string(), ec.message()));
  }
  write_checkpoint(cur, c);
}

/// The newest valid checkpoint of this case in `dir` (the previous one if the newest is corrupt).
/// Throws InputError naming every file tried and why it was rejected.
/// With no fingerprint (a new run started from another run's state, RunOptions::start_from), a
/// checkpoint of any case is taken; Simulation::start_from checks that its particles fit.
Checkpoint load_last_checkpoint(const fs::path& dir, std::optional<std::uint64_t> fingerprint,
                                const std::string& case_name) {
  const char* what = fingerprint ? "resume" : "start from the run in";
  std::vector<std::string> problems;
  for (const char* name : {kCheckpointFile, kPreviousCheckpointFile}) {
    const fs::path f = dir / name;
    std::error_code ec;
    if (!fs::exists(f, ec)) continue;
    try {
      Checkpoint c = read_checkpoint(f);
      if (fingerprint && c.case_fingerprint != *fingerprint) {
        problems.push_back(fmt::format(
            "'{}' was written by a different case than '{}' (only time.end, output.directory "
            "and output.checkpoint_interval may change; the run's own case is '{}')",
            f.string(), case_name, (dir / "case.resolved.yaml").string()));
        continue;
      }
      if (!problems.empty()) {
        std::fprintf(stderr, "porosph: warning: %s; resuming from the older '%s'\n",
                     problems.front().c_str(), f.string().c_str());
        fs::remove(dir / kCheckpointFile, ec);  // keep the good one as the fallback from now on
      }
      log_info("{} '{}' at t = {:.9g} s, step {}", fingerprint ? "resuming from" : "starting from",
               f.string(), c.time, c.steps);
      return c;
    } catch (const IoError& e) {
      problems.emplace_back(e.what());
    }
  }
  if (problems.empty())
    throw InputError(fmt::format("cannot {} '{}': it holds no checkpoint ({})", what,
                                 dir.string(), kCheckpointFile));
  std::string all;
  for (const auto& p : problems) all += "\n  " + p;
  throw InputError(
      fmt::format("cannot {} '{}': no valid checkpoint:{}", what, dir.string(), all));
}

/// The step of the first row of a run's timeseries.csv (column "step"): 1, unless the run was
/// started from another run's state; nothing when the file has no row yet.
std::optional<std::int64_t> first_series_step(const fs::path& file) {
  std::ifstream in(file);
  std::string header, row;
  if (!std::getline(in, header) || !std::getline(in, row) || row.empty()) return std::nullopt;
  std::size_t at = 0;
  for (int comma = 0; comma < 2; ++comma) {
    at = row.find(',', at);
    if (at == std::string::npos) return 1;
    ++at;
  }
  try {
    return std::max<std::int64_t>(1, std::stoll(row.substr(at)));
  } catch (const std::exception&) {
    throw IoError(fmt::format("cannot resume: the first row of '{}' has no step number in its "
                              "third column",
                              file.string()));
  }
}

/// The "started_from" line of a run's summary.json (with its newline), or "" (a run not started
/// from another's state, or no summary): a resume keeps it.
std::string started_from_line(const fs::path& summary) {
  std::ifstream in(summary);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("  \"started_from\": ", 0) == 0) return line + "\n";
  return {};
}

/// `text` as the inside of a JSON string.
std::string json_escape(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(ch));
    } else {
      out += ch;
    }
  }
  return out;
}

/// The discharge drive's state for a run started from another run's checkpoint: the integral
/// term's force int(e dt) / T^2 is kept across a change of drive_time T (the integral is scaled
/// by (T_new / T_old)^2), so the current does not feel a jump of the mean force. Without a
/// drive in either case the state is carried as saved (it is not read without one).
DischargeDrive carried_drive(const fs::path& source_dir, const CaseSpec& spec, DischargeDrive d) {
  if (!spec.flow.damping_zone || !(spec.flow.damping_zone->drive_time > 0)) return d;
  CaseSpec source;
  try {
    source = load_case(source_dir / "case.resolved.yaml");
  } catch (const Error& e) {
    throw InputError(fmt::format("cannot start from '{}': its case.resolved.yaml cannot be read "
                                 "by this build (needed for its drive_time): {}",
                                 source_dir.string(), e.what()));
  }
  if (!source.flow.damping_zone || !(source.flow.damping_zone->drive_time > 0)) {
    return {};  // the source had no drive: the new one starts from rest
  }
  const Real ratio = spec.flow.damping_zone->drive_time / source.flow.damping_zone->drive_time;
  d.integral *= ratio * ratio;
  return d;
}

const std::vector<std::string> kSeriesColumns{
    "t", "dt", "step", "ppe_iterations", "ppe_residual", "kinetic_energy", "fluid_volume",
    "max_div_u", "max_speed", "surface_particles", "ppe_unknowns"};

/// The columns of timeseries.csv: a flume with a damping zone adds the inflow leaving the zone
/// (depth-averaged U and the RMS deviation of U from the target profile, docs/flumes.md).
std::vector<std::string> series_columns(const CaseSpec& spec) {
  std::vector<std::string> c = kSeriesColumns;
  if (spec.flow.damping_zone) {
    c.emplace_back("inflow_u");
    c.emplace_back("inflow_rms_deviation");
    if (spec.flow.damping_zone->drive_time > 0) c.emplace_back("drive_acceleration");
  }
  return c;
}

std::vector<Real> series_row(const Simulation& sim, const StepStats& st) {
  const FluidTotals tot = sim.totals();
  std::vector<Real> row{sim.time(),        st.dt,           static_cast<Real>(sim.steps()),
          static_cast<Real>(st.ppe_iterations), st.ppe_residual, tot.kinetic_energy,
          tot.volume,        st.max_div_u,    tot.max_speed,
          static_cast<Real>(st.surface_particles), static_cast<Real>(st.unknowns)};
  if (sim.spec().flow.damping_zone) {
    row.push_back(st.inflow.u_mean);
    row.push_back(st.inflow.u_rms_deviation);
    if (sim.spec().flow.damping_zone->drive_time > 0) row.push_back(st.drive);
  }
  return row;
}

/// Statistics of the inflow over t >= flow.damping_zone.spin_up, per step, for summary.json:
/// the time mean and standard deviation of the depth-averaged inflow velocity, its largest
/// departure from U0 per step and as 1 s means (consecutive windows of kInflowWindow; the 2-dx
/// strip holds a few dozen particles, whose step-to-step scatter is a few per cent of U0), the
/// time mean of the profile's RMS deviation from the target, and the mean discharge drive.
constexpr double kInflowWindow = 1.0;  // [s]

struct InflowStats {
  std::int64_t steps = 0;
  double sum = 0, sum2 = 0, max_dev = 0, sum_rms = 0, sum_drive = 0;
  double win_t = 0, win_u = 0, max_dev_window = 0;
  std::int64_t windows = 0;

  void add(const StepStats& st, Real u0) {
    ++steps;
    sum_drive += st.drive;
    win_t += st.dt;
    win_u += st.dt * st.inflow.u_mean;
    if (win_t >= kInflowWindow - 1e-9) {
      max_dev_window = std::max(max_dev_window, std::abs(win_u / win_t - u0));
      ++windows;
      win_t = win_u = 0;
    }
    sum += st.inflow.u_mean;
    sum2 += st.inflow.u_mean * st.inflow.u_mean;
    max_dev = std::max(max_dev, std::abs(st.inflow.u_mean - u0));
    sum_rms += st.inflow.u_rms_deviation;
  }
  [[nodiscard]] std::string json(const DampingZoneSpec& z) const {
    const double n = static_cast<double>(std::max<std::int64_t>(steps, 1));
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    return fmt::format(
        "  \"inflow\": {{\"target_velocity\": {:.9g}, \"spin_up\": {:.9g}, \"steps\": {}, "
        "\"u_mean\": {:.6g}, \"u_std\": {:.6g}, \"max_abs_deviation\": {:.6g}, "
        "\"max_abs_deviation_1s_mean\": {:.6g}, \"windows_1s\": {}, "
        "\"mean_rms_profile_deviation\": {:.6g}, \"drive_mean\": {:.6g}}},\n",
        z.velocity, z.spin_up, steps, mean, sd, max_dev, max_dev_window, windows, sum_rms / n,
        sum_drive / n);
  }
};

void write_summary(const fs::path& file, const Simulation& sim, const RunResult& r,
                   double ppe_iterations_total, const std::string& status,
                   const std::string& extra_json = "") {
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
      "  \"mean_ppe_iterations\": {:.2f},\n{}  \"phase_seconds\": {{\n{}\n  }}\n}}\n",
      kVersion, sim.spec().name, status, r.end_time, r.steps, r.wall_seconds,
      omp_get_max_threads(), ps.count(ParticleKind::fluid), ps.count(ParticleKind::wall), mean_it,
      extra_json, phases);
  write_file_atomic(file, json);
}

}  // namespace

RunResult run_case(const CaseSpec& spec_in, const RunOptions& opt) {
  CaseSpec spec = spec_in;
  const bool resuming = !opt.resume_dir.empty();
  const bool starting = !opt.start_from.empty();
  if (resuming && opt.overwrite) throw InputError("--resume and --overwrite exclude each other");
  if (resuming && starting) throw InputError("--resume and --start-from exclude each other");
  if (opt.end_time) spec.time.end = *opt.end_time;
  if (resuming) {
    spec.output.directory = opt.resume_dir.string();
  } else if (!opt.out_dir.empty()) {
    spec.output.directory = opt.out_dir.string();
  }
  if (opt.threads > 0) omp_set_num_threads(opt.threads);

  // A case that would not fit is refused before a particle is placed.
  const Footprint footprint = estimate_footprint(spec);
  check_footprint(spec, footprint, opt.limits);
  check_disk(spec, footprint, opt.limits, spec.output.directory);
  Simulation sim(spec);  // all input errors surface here, before anything is written
  RunResult result;
  result.out_dir = spec.output.directory;
  const fs::path& dir = result.out_dir;
  const std::uint64_t fingerprint = case_fingerprint(spec);
  const Real t_end = spec.time.end;
  const Real interval = spec.output.interval;
  const Real ck_interval = spec.output.checkpoint_interval;
  const Real eps = 1e-9 * std::min(interval, t_end);

  Snapshots snaps{dir, PvdSeries(dir / "particles.pvd")};
  std::optional<CsvWriter> series;
  Real next_out = interval;
  double ppe_total = 0;
  InflowStats inflow_stats;  // from this process's steps only (a resumed run restarts it)
  Real last_dt = 0;
  int last_iterations = 0;
  std::string started_json;  // summary.json's "started_from" of a run started from another's state
  if (resuming) {
    if (!fs::exists(dir / "case.resolved.yaml"))
      throw InputError(fmt::format("cannot resume: '{}' is not a porosph output folder (no "
                                   "case.resolved.yaml)",
                                   dir.string()));
    Checkpoint c = load_last_checkpoint(dir, fingerprint, spec.source_file);
    started_json = started_from_line(dir / "summary.json");
    sim.restore(std::move(c.particles), c.time, c.steps, c.max_accel,
                DischargeDrive{c.drive_force, c.drive_integral});
    next_out = c.next_output;
    ppe_total = c.ppe_iterations_total;
    snaps.count = c.snapshot_count;
    if (spec.output.vtk) {
      // Drop what was written after the checkpoint; what is left must be exactly the
      // checkpoint's snapshots, so that the series continues without a gap or a duplicate.
      snaps.series = PvdSeries::resume(dir / "particles.pvd");
      snaps.series.truncate_after(sim.time());
      if (static_cast<std::int64_t>(snaps.series.entries().size()) != snaps.count)
        throw IoError(fmt::format(
            "cannot resume: '{}' lists {} snapshots up to t = {:.9g} s, the checkpoint {}",
            snaps.series.file().string(), snaps.series.entries().size(), sim.time(), snaps.count));
    }
    // A run started from another's state (--start-from) has no rows of the steps before it (and
    // one stopped before its first step has none at all); any other run's series starts at step
    // 1, and one shorter than the checkpoint says is refused below.
    const std::optional<std::int64_t> first = first_series_step(dir / "timeseries.csv");
    const std::int64_t before =
        started_json.empty() ? 0 : first.value_or(sim.steps() + 1) - 1;
    series.emplace(dir / "timeseries.csv", series_columns(spec), 1000,
                   CsvWriter::Continue{static_cast<std::size_t>(sim.steps() - before)});
    write_file_atomic(dir / "case.resolved.yaml", case_to_yaml(spec));
  } else {
    if (starting) {
      // Everything is checked before the output folder is touched (the source may not be it).
      std::error_code ec;
      if (fs::exists(dir, ec) && fs::equivalent(dir, opt.start_from, ec))
        throw InputError(fmt::format("--start-from '{}' is the output folder; --resume continues "
                                     "a run in its own folder",
                                     opt.start_from.string()));
      if (!fs::exists(opt.start_from / "case.resolved.yaml"))
        throw InputError(fmt::format("cannot start from '{}': not a porosph output folder (no "
                                     "case.resolved.yaml)",
                                     opt.start_from.string()));
      Checkpoint c = load_last_checkpoint(opt.start_from, std::nullopt, spec.source_file);
      if (c.time >= t_end - eps)
        throw InputError(fmt::format("cannot start from '{}': its state is at t = {:.9g} s, not "
                                     "before the end time {:.9g} s (give a later --end-time)",
                                     opt.start_from.string(), c.time, t_end));
      sim.start_from(std::move(c.particles), c.time, c.steps, c.max_accel,
                     carried_drive(opt.start_from, spec, {c.drive_force, c.drive_integral}),
                     opt.start_from.string());
      ppe_total = c.ppe_iterations_total;
      next_out = interval * (std::floor((sim.time() + eps) / interval) + 1);
      started_json = fmt::format("  \"started_from\": {{\"folder\": \"{}\", \"time\": {:.9g}}},\n",
                                 json_escape(fs::absolute(opt.start_from).lexically_normal().string()),
                                 sim.time());
    }
    prepare_output_dir(dir, opt.overwrite);
    write_file_atomic(dir / "case.resolved.yaml", case_to_yaml(spec));
    write_vtp(dir / "walls.vtp", sim.particles(), ParticleKind::wall, 0.0);
    write_porous_zones_vtp(dir / "porous_zones.vtp", spec);
    series.emplace(dir / "timeseries.csv", series_columns(spec), 1000);
    if (spec.output.vtk) snaps.write(sim.particles(), sim.time());
  }
  // Probes sample at t = 0 and at every multiple of probes.interval (steps are shortened to land
  // on them), so the samples before a checkpoint at time t are the multiples <= t.
  const Real pr_interval = spec.probes.interval;
  std::unique_ptr<ProbeRecorder> probes;
  Real next_probe = std::numeric_limits<Real>::infinity();
  // Sample times are exact multiples k * interval (not a running sum, whose round-off a resumed
  // run, which starts from k, would not share: the step cap there would differ in the last bit).
  std::size_t probe_index = 0;
  // Gridded fields (output.grid): a snapshot at every output time, the running mean at the
  // probe sampling times.
  std::unique_ptr<GridRecorder> grid;
  auto make_sampler = [&]() {
    const SolverParams& sp = sim.solver().params();
    return ProbeSampler(sim.particles(), sim.solver().kernel(), sp.periodicity,
                        spec.physics.density, sp.h_scaling == HScalingKind::porosity,
                        sp.max_h_scale());
  };
  auto sample_probes = [&]() {
    const ProbeSampler sampler = make_sampler();
    if (probes) probes->sample(sim.time(), sampler);
    if (grid) grid->accumulate(sim.time(), sampler);
  };
  auto grid_snapshot = [&]() { grid->snapshot(sim.time(), make_sampler()); };
  if (spec.output.grid) {
    grid = std::make_unique<GridRecorder>(dir, *spec.output.grid, spec.probes.averaging,
                                          resuming, sim.time());
    if (!resuming) grid_snapshot();
  }
  if (spec.probes.any() || grid) {
    const Real pe = 1e-9 * pr_interval;
    const auto done = static_cast<std::size_t>(std::floor((sim.time() + pe) / pr_interval)) + 1;
    if (spec.probes.any())
      probes = std::make_unique<ProbeRecorder>(dir, spec.probes, resuming ? done : 0, resuming);
    if (!resuming) sample_probes();
    probe_index = done;
    next_probe = pr_interval * static_cast<Real>(probe_index);
  }
  // Periodic checkpoints at multiples of the interval (the schedule does not touch dt, so a run
  // with checkpoints takes exactly the steps of one without).
  auto next_multiple = [&](Real t) { return ck_interval * (std::floor((t + eps) / ck_interval) + 1); };
  Real next_ckpt = ck_interval > 0 ? next_multiple(sim.time()) : 0.0;

  auto make_checkpoint = [&]() {
    Checkpoint c;
    c.time = sim.time();
    c.steps = sim.steps();
    c.max_accel = sim.solver().max_accel();
    c.drive_force = sim.solver().drive().force;
    c.drive_integral = sim.solver().drive().integral;
    c.case_fingerprint = fingerprint;
    c.next_output = next_out;
    c.snapshot_count = snaps.count;
    c.ppe_iterations_total = ppe_total;
    c.particles = sim.particles();
    return c;
  };
  // The series is flushed first: a checkpoint never refers to rows that are not on disk.
  std::int64_t checkpoint_step = -1;
  auto checkpoint_now = [&]() {
    series->flush();
    if (probes) probes->flush();
    if (grid) grid->save_state(sim.time());
    save_checkpoint(dir, make_checkpoint());
    sim.solver().reset_solver_state();  // as a resume from this checkpoint will
    checkpoint_step = sim.steps();
  };

  StopSignals signals;
  Progress progress(sim.time(), t_end, opt.quiet);
  std::string status = "completed";
  auto finish = [&](const std::string& st) {
    result.steps = sim.steps();
    result.end_time = sim.time();
    result.wall_seconds = progress.elapsed();
    series->flush();
    write_summary(dir / "summary.json", sim, result, ppe_total, st,
                  started_json +
                      (spec.flow.damping_zone ? inflow_stats.json(*spec.flow.damping_zone) : ""));
  };
  try {
    while (sim.time() < t_end - eps) {
      // A signal stops the run where the next step starts afresh (within
      // ProjectionSolver::kStepsPerRenewal steps), so that the run resumed from the checkpoint
      // written there repeats the straight one bit for bit.
      if (g_stop_signal != 0 && sim.solver().starts_afresh()) {
        result.interrupted = true;
        status = "interrupted";
        break;
      }
      const Real cap = std::min({next_out, next_probe, t_end}) - sim.time();
      const StepStats st = sim.step(cap);
      ppe_total += st.ppe_iterations;
      series->row(series_row(sim, st));
      if (spec.flow.damping_zone && sim.time() >= spec.flow.damping_zone->spin_up)
        inflow_stats.add(st, spec.flow.damping_zone->velocity);
      if (sim.time() >= next_out - eps) {
        ScopedPhase timer(sim.solver().timers(), Phase::output);
        if (spec.output.vtk) snaps.write(sim.particles(), sim.time());
        if (grid) grid_snapshot();
        series->flush();
        next_out += interval;
        // The solver's state kept over steps (neighbour list, AMG hierarchy) is renewed at each
        // output time, as at a checkpoint: a run resumed from a checkpoint written at an output
        // or checkpoint time (the end of a run cut there) repeats the uninterrupted run bit for
        // bit.
        sim.solver().reset_solver_state();
      }
      if ((probes || grid) && sim.time() >= next_probe - 1e-9 * pr_interval) {
        ScopedPhase timer(sim.solver().timers(), Phase::output);
        sample_probes();
        next_probe = pr_interval * static_cast<Real>(++probe_index);
      }
      if (ck_interval > 0 && sim.time() >= next_ckpt - eps) {
        ScopedPhase timer(sim.solver().timers(), Phase::output);
        checkpoint_now();
        next_ckpt = next_multiple(sim.time());
      }
      last_dt = st.dt;
      last_iterations = st.ppe_iterations;
      progress.update(sim.time(), sim.steps(), st.dt, st.ppe_iterations);
    }
  } catch (const InstabilityError& e) {
    progress.finish();
    // Keep the state that went wrong for diagnosis (never over the last good checkpoint).
    std::string kept;
    try {
      write_vtp(dir / "vtk/diagnostic_last.vtp", sim.particles(), ParticleKind::fluid,
                sim.time());
      write_checkpoint(dir / kDiagnosticCheckpointFile, make_checkpoint());
      kept = fmt::format("state at failure in '{}' and '{}'",
                         (dir / "vtk/diagnostic_last.vtp").string(),
                         (dir / kDiagnosticCheckpointFile).string());
    } catch (const IoError& io) {
      kept = fmt::format("the state at failure could not be saved: {}", io.what());
    }
    const fs::path last = dir / kCheckpointFile;
    const std::string resume =
        fs::exists(last) ? fmt::format("last good checkpoint '{}'", last.string())
                         : std::string("no checkpoint yet (output.checkpoint_interval)");
    // The time averages over the samples taken before the failure (summary.json says
    // "unstable", so they are not mistaken for those of the whole window).
    try {
      if (probes) probes->finish(sim.time());
      if (grid) grid->finish(sim.time());
    } catch (const IoError& io) {
      kept += fmt::format("; the time averages could not be written: {}", io.what());
    }
    finish("unstable");
    throw InstabilityError(fmt::format("{}\n  {}; {}", e.what(), kept, resume));
  }
  progress.update(sim.time(), sim.steps(), last_dt, last_iterations, true);
  progress.finish();
  // The state at the interrupt, unless the snapshot just written is of it (no duplicate).
  const auto& written = snaps.series.entries();
  if (result.interrupted && spec.output.vtk && (written.empty() || written.back().first != sim.time()))
    snaps.write(sim.particles(), sim.time());
  // The end (a run may be extended with --resume --end-time) or the signal.
  if (checkpoint_step != sim.steps()) checkpoint_now();
  if (probes) probes->finish(sim.time());
  if (grid) grid->finish(sim.time());
  finish(status);
  return result;
}

}  // namespace porosph
