// porosph_bench: wall-clock cost of the ISPH step and its phases on 2D problems of growing size
// (issue 5). Run by `make bench`; docs/performance.md shows and discusses the figures.
//
// Problems, both built in code through load_case_from_string (dx = 0.01 m):
//   tank     a still tank: a fluid box 4:1 (width:depth) in a tank with walls left, right and
//            bottom, free surface on top;
//   channel  a periodic channel (periodic along x, length:depth 4:1) on a bottom wall, gravity
//            tilted by a slope of 0.01 (a body force along x), free surface on top, flowing
//            through a porous block over the full depth in the middle fifth of the period
//            (n = 0.5, d50 = 0.05 m, wu2020 closure); with --porosph_closed also a closed
//            variant with a top wall (channel_closed, 15k only).
// Sizes: about 15k, 60k and 240k fluid particles; 1M with --porosph_1m (long on 2 cores).
// Schemes: numerics.scheme production (the default) and wu2020 (the paper's: Shao & Lo
// Laplacian, density-invariant source); PPE solvers numerics.ppe.solver amg_pcg (hypre
// BoomerAMG + PCG, the default) and cg_jacobi. Benchmark names are
// problem/scheme/solver/N:n/threads:t; select with --benchmark_filter.
//
// Each benchmark builds the case (untimed), takes `warmup` steps (untimed: the first steps from
// the lattice at rest start the PPE from p = 0), then times `steps` steps, one per Google
// Benchmark iteration with manual time. Both counts shrink with N so that the default set ends
// in about 20 minutes on 2 cores. Counters (per step, averaged over the timed steps):
//   ns_pp_step            whole step, ns per particle (fluid + wall) per step
//   ns_pp_<phase>         the solver's PhaseTimers: neighbors (cell sort + list rebuild),
//                         predictor, density (density summation + free surface), ppe_assembly,
//                         ppe_solve (production: assembly, solve and velocity update),
//                         corrector (wu2020 only)
//   ns_pp_rebuild         one neighbour-list build on its own (the second of two after the
//                         timed steps), ns per
//                         particle: the list serves until a particle has moved half the skin,
//                         so ns_pp_neighbors is the rebuild cost spread over the steps it served
//   ppe_iters             PPE iterations per step
//   particles, fluid, unknowns, threads
//   rss_pp                peak resident memory (VmHWM, reset before the case is built) per
//                         particle, bytes; includes the process's fixed baseline
//   rss_delta_pp          (VmHWM - VmRSS before the case was built) per particle, bytes
//   steps_s               wall seconds of the timed steps
//   cpu_pp_step           process CPU time (all threads, getrusage) per particle per step, ns;
//                         on a shared machine wall time is inflated, this much less so (but it
//                         counts OpenMP threads spinning at barriers)
//
// And one end-to-end run (issue 5 item 3): dambreak_4x3/end_to_end/threads:t runs the
// shipped cases/dambreak_4x3.yaml (a 1 m x 2 m column in a 4 m x 3 m tank, dx = 0.01 m,
// 0.5 s) through the runner, output included, into a temporary folder. Counters as above, the
// phases from the run's summary.json; steps_s is the run's wall time, steps its step count.

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <malloc.h>
#include <sys/resource.h>
#include <omp.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "porosph/app/runner.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/log.hpp"
#include "porosph/io/case_loader.hpp"

namespace {

using namespace porosph;

constexpr double kDx = 0.01;

enum class Problem { tank, channel, channel_closed };

const char* problem_name(Problem p) {
  switch (p) {
    case Problem::tank: return "tank";
    case Problem::channel: return "channel";
    case Problem::channel_closed: return "channel_closed";
  }
  return "?";
}

struct Config {
  Problem problem;
  std::string scheme;  // numerics.scheme
  std::string solver;  // numerics.ppe.solver
  long n;          // target number of fluid particles
  int threads;
  int steps;       // timed steps
  int warmup;      // untimed steps before them
};

/// YAML of a problem with about c.n fluid particles in a 4:1 box.
std::string case_yaml(const Config& c) {
  const long nx = std::lround(std::sqrt(4.0 * static_cast<double>(c.n)));
  const long ny = std::lround(static_cast<double>(c.n) / static_cast<double>(nx));
  const double W = static_cast<double>(nx) * kDx, H = static_cast<double>(ny) * kDx;
  const double t = 3 * kDx;         // wall thickness (numerics.wall_layers = 3)
  const double m = t + 2 * kDx;     // margin of the domain around the walls
  const std::string numerics =
      fmt::format("numerics: {{dx: {}, scheme: {}, ppe: {{solver: {}}}}}\n", kDx, c.scheme, c.solver);
  if (c.problem == Problem::tank) {
    const double Ht = 1.25 * H;
    return fmt::format(
        "name: bench_tank\n"
        "domain: {{min: [{}, {}], max: [{}, {}]}}\n"
        "physics: {{gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}}\n"
        "{}"
        "fluid:\n  - box: {{min: [0, 0], max: [{}, {}]}}\n"
        "walls:\n  - tank: {{min: [0, 0], max: [{}, {}], sides: [left, right, bottom]}}\n"
        "output: {{vtk: false}}\n"
        "time: {{end: 100}}\n",
        -m, -m, W + m, Ht + m, numerics, W, H, W, Ht);
  }
  const bool closed = c.problem == Problem::channel_closed;
  // A tank with only bottom (and top) sides gives wall normals (0, +-1) across the whole period.
  const double top = closed ? H + m : 1.5 * H + m;
  return fmt::format(
      "name: bench_{}\n"
      "domain: {{min: [0, {}], max: [{}, {}], periodic: [true, false]}}\n"
      "physics: {{gravity: [0, -9.81], slope: 0.01, density: 1000, viscosity: 1.0e-6}}\n"
      "{}"
      "fluid:\n  - box: {{min: [0, 0], max: [{}, {}]}}\n"
      "walls:\n  - tank: {{min: [0, 0], max: [{}, {}], sides: [{}]}}\n"
      "porous:\n  - box: {{min: [{}, {}], max: [{}, {}]}}\n"
      "    porosity: 0.5\n    d50: 0.05\n"
      "output: {{vtk: false}}\n"
      "time: {{end: 100}}\n",
      problem_name(c.problem), -m, W, top, numerics, W, H, W, H,
      closed ? "bottom, top" : "bottom", 0.4 * W, -t, 0.6 * W, top);
}

/// A field of /proc/self/status in bytes (VmHWM, VmRSS), or -1.
double proc_status_bytes(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(in, line)) {
    if (line.compare(0, len, key) == 0 && line.size() > len && line[len] == ':')
      return 1024.0 * std::stod(line.substr(len + 1));  // "VmHWM:   123456 kB"
  }
  return -1;
}

/// User + system CPU seconds of the whole process (all threads).
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Resets VmHWM to the current RSS (Linux >= 4.0: "5" to clear_refs), after returning freed
/// heap to the system, so that each benchmark sees its own peak.
void reset_peak_rss() {
  malloc_trim(0);
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

void run_case(benchmark::State& state, Config c) {
  omp_set_num_threads(c.threads);
  reset_peak_rss();
  const double rss_before = proc_status_bytes("VmRSS");

  Simulation sim(load_case_from_string(case_yaml(c), "bench.yaml"));
  const auto particles = static_cast<double>(sim.particles().size());
  const auto fluid = static_cast<double>(sim.particles().count(ParticleKind::fluid));
  for (int s = 0; s < c.warmup; ++s) sim.step(1.0);

  const PhaseTimers before = sim.solver().timers();
  double iters = 0, unknowns = 0, wall = 0;
  long steps = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepStats st = sim.step(1.0);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(dt);
    wall += dt;
    iters += st.ppe_iterations;
    unknowns = static_cast<double>(st.unknowns);
    ++steps;
  }
  const double cpu = process_cpu_seconds() - cpu0;
  // The list serves several steps (until a particle moved half the skin; a still tank may not
  // rebuild in the timed steps at all), so the rebuild is also timed once on its own: the
  // second of two, as in a run (the first may still grow the list's segments, sized when the
  // list was first built on the store before its cell sort).
  sim.solver().refresh_neighbors(sim.particles());
  const auto tr = std::chrono::steady_clock::now();
  sim.solver().refresh_neighbors(sim.particles());
  const double rebuild = std::chrono::duration<double>(std::chrono::steady_clock::now() - tr).count();
  const PhaseTimers& after = sim.solver().timers();
  const double per = 1e9 / (particles * static_cast<double>(steps));
  state.counters["ns_pp_step"] = wall * per;
  for (int p = 0; p < static_cast<int>(Phase::output); ++p) {
    const auto ph = static_cast<Phase>(p);
    state.counters[fmt::format("ns_pp_{}", kPhaseNames[static_cast<std::size_t>(p)])] =
        (after.seconds(ph) - before.seconds(ph)) * per;
  }
  state.counters["ns_pp_rebuild"] = rebuild * 1e9 / particles;
  state.counters["ppe_iters"] = iters / static_cast<double>(steps);
  state.counters["particles"] = particles;
  state.counters["fluid"] = fluid;
  state.counters["unknowns"] = unknowns;
  state.counters["threads"] = c.threads;
  const double hwm = proc_status_bytes("VmHWM");
  state.counters["rss_pp"] = hwm / particles;
  state.counters["rss_delta_pp"] = (hwm - rss_before) / particles;
  state.counters["steps_s"] = wall;
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["cpu_pp_step"] = cpu * per;
  state.SetLabel(fmt::format("{} fluid + {} wall, dx {} m", static_cast<long>(fluid),
                             static_cast<long>(particles - fluid), kDx));
}

void add(const Config& c) {
  const std::string name = fmt::format("{}/{}/{}/N:{}/threads:{}", problem_name(c.problem), c.scheme,
                                       c.solver, c.n, c.threads);
  benchmark::RegisterBenchmark(name.c_str(), run_case, c)
      ->UseManualTime()
      ->Iterations(c.steps)
      ->Unit(benchmark::kMillisecond);
}

/// The number after "key": in a summary.json (the runner writes one key per line).
double json_number(const std::filesystem::path& file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  const std::string tag = "\"" + key + "\":";
  while (std::getline(in, line)) {
    const auto at = line.find(tag);
    if (at != std::string::npos) return std::atof(line.c_str() + at + tag.size());
  }
  return std::nan("");
}

void run_dambreak_4x3(benchmark::State& state, int threads) {
  const CaseSpec spec = load_case(std::filesystem::path(POROSPH_SOURCE_DIR) / "cases" /
                                  "dambreak_4x3.yaml");
  RunOptions opt;
  opt.out_dir = std::filesystem::temp_directory_path() / "porosph_bench_dambreak_4x3";
  opt.overwrite = true;
  opt.quiet = true;
  opt.threads = threads;
  reset_peak_rss();
  const double rss_before = proc_status_bytes("VmRSS");
  RunResult res;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    res = run_case(spec, opt);
    state.SetIterationTime(res.wall_seconds);
  }
  const double cpu = process_cpu_seconds() - cpu0;
  const std::filesystem::path summary = res.out_dir / "summary.json";
  const double particles =
      json_number(summary, "fluid_particles") + json_number(summary, "wall_particles");
  const double per = 1e9 / (particles * static_cast<double>(res.steps));
  // The same counters as the step benchmarks (the CSV needs them in every row): the phases
  // from the run's summary.json; one list rebuild and the unknowns are not measured here.
  state.counters["ns_pp_step"] = res.wall_seconds * per;
  for (int p = 0; p < static_cast<int>(Phase::output); ++p) {
    const std::string name(kPhaseNames[static_cast<std::size_t>(p)]);
    state.counters[fmt::format("ns_pp_{}", name)] = json_number(summary, name) * per;
  }
  state.counters["ns_pp_rebuild"] = std::nan("");
  state.counters["ppe_iters"] = json_number(summary, "mean_ppe_iterations");
  state.counters["particles"] = particles;
  state.counters["fluid"] = json_number(summary, "fluid_particles");
  state.counters["unknowns"] = std::nan("");
  state.counters["threads"] = threads;
  const double hwm = proc_status_bytes("VmHWM");
  state.counters["rss_pp"] = hwm / particles;
  state.counters["rss_delta_pp"] = (hwm - rss_before) / particles;
  state.counters["steps_s"] = res.wall_seconds;
  state.counters["steps"] = static_cast<double>(res.steps);
  state.counters["cpu_pp_step"] = cpu * per;
  state.SetLabel("cases/dambreak_4x3.yaml, 0.5 s, output included");
  std::error_code ec;
  std::filesystem::remove_all(res.out_dir, ec);
}

/// Removes a flag of our own from argv; true if it was there.
bool take_flag(int& argc, char** argv, const char* flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], flag) == 0) {
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      return true;
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const bool with_1m = take_flag(argc, argv, "--porosph_1m");
  const bool closed = take_flag(argc, argv, "--porosph_closed");
  porosph::set_log_level(porosph::LogLevel::quiet);
  // All cores, or POROSPH_BENCH_THREADS (e.g. 1 for a clean single-thread profile).
  int nthreads = omp_get_num_procs();
  if (const char* t = std::getenv("POROSPH_BENCH_THREADS")) nthreads = std::max(1, std::atoi(t));

  std::vector<long> sizes{15000, 60000, 240000};
  if (with_1m) sizes.push_back(1000000);
  // {timed steps, warm-up steps} by size.
  auto plan = [](long n) -> std::pair<int, int> {
    if (n <= 15000) return {5, 2};
    if (n <= 60000) return {3, 2};
    if (n <= 240000) return {2, 1};
    return {1, 1};
  };
  for (const char* scheme : {"production", "wu2020"})
    for (const char* solver : {"amg_pcg", "cg_jacobi"})
      for (Problem p : {Problem::tank, Problem::channel})
        for (long n : sizes) {
          const auto [steps, warm] = plan(n);
          add({p, scheme, solver, n, nthreads, steps, warm});
        }
  if (closed) add({Problem::channel_closed, "production", "amg_pcg", 15000, nthreads, 5, 2});
  // Thread scaling of the whole step at 240k: 1 thread against the runs above, both problems
  // and both schemes.
  if (nthreads > 1) {
    for (const char* scheme : {"production", "wu2020"}) {
      add({Problem::tank, scheme, "amg_pcg", 240000, 1, 2, 1});
      add({Problem::channel, scheme, "amg_pcg", 240000, 1, 2, 1});
    }
  }

  benchmark::RegisterBenchmark(fmt::format("dambreak_4x3/end_to_end/threads:{}", nthreads).c_str(),
                               run_dambreak_4x3, nthreads)
      ->UseManualTime()
      ->Iterations(1)
      ->Unit(benchmark::kSecond);

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
