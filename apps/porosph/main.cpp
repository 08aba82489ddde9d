// porosph command line: run, check.
//
// Exit codes (docs/reliability.md): 0 success, 1 unexpected error, 2 bad input, 3 I/O error,
// 4 the simulation went unstable, 130 interrupted by a signal (state written).

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <string>

#include "porosph/app/footprint.hpp"
#include "porosph/app/runner.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/core/version.hpp"
#include "porosph/io/case_loader.hpp"

namespace {

/// The limits of the command line: --max-memory as text (parsed here, so that a bad size is an
/// InputError naming the option), --max-particles as given.
struct LimitArgs {
  std::string max_memory;
  std::string max_disk;
  double max_particles = 0;

  [[nodiscard]] porosph::ResourceLimits resolve() const {
    porosph::ResourceLimits l;
    if (!max_memory.empty()) l.max_bytes = porosph::parse_byte_size(max_memory, "--max-memory");
    if (max_particles > 0) l.max_particles = max_particles;
    if (!max_disk.empty()) l.max_disk = porosph::parse_byte_size(max_disk, "--max-disk");
    return l;
  }
};

void add_limit_options(CLI::App* cmd, LimitArgs& args) {
  cmd->add_option("--max-memory", args.max_memory,
                  "refuse a case whose estimated memory exceeds this (4G, 512M; default: the "
                  "memory available, docs/reliability.md)");
  cmd->add_option("--max-particles", args.max_particles,
                  "refuse a case whose estimated particle count exceeds this")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-disk", args.max_disk,
                  "refuse a run whose output is estimated to exceed this (default: the free space "
                  "of the output folder's file system)");
}

int check_case(const std::string& file, const porosph::ResourceLimits& limits) {
  const porosph::CaseSpec spec = porosph::load_case(file);
  // Before any particle is placed: a case that would not fit is refused here.
  const porosph::Footprint f = porosph::estimate_footprint(spec);
  porosph::check_footprint(spec, f, limits);
  porosph::check_disk(spec, f, limits, spec.output.directory);
  const std::optional<porosph::MemoryRoom> room = porosph::memory_limit(limits);
  fmt::print("{}: estimated before filling: {} fluid, {} wall particles; memory of a run {} "
             "(limit {})\n",
             file,
             porosph::count_text(std::round(f.particles.fluid)),
             porosph::count_text(std::round(f.particles.wall)), porosph::bytes_text(f.bytes),
             room ? fmt::format("{}, {}", porosph::bytes_text(room->bytes), room->source)
                  : std::string("unknown: no /proc/meminfo"));
  const std::optional<double> free = limits.max_disk ? limits.max_disk
                                                    : porosph::free_disk_space(spec.output.directory);
  fmt::print("{}: estimated output: {} snapshots, at least {} steps, {} written to '{}' ({} {})\n",
             file, porosph::count_text(f.snapshots), porosph::count_text(f.steps),
             porosph::bytes_text(f.disk_bytes), spec.output.directory,
             free ? porosph::bytes_text(*free) : std::string("unknown"),
             limits.max_disk ? "limit, --max-disk" : "free");
  std::fflush(stdout);
  const porosph::ParticleStore ps = porosph::particles_from_case(spec);
  fmt::print("{}: valid case '{}'\n  fluid particles: {}\n  wall particles:  {}\n  dx = {:.6g} m, "
             "h = {:.6g} m, end time {:.6g} s\n",
             file, spec.name, ps.count(porosph::ParticleKind::fluid),
             ps.count(porosph::ParticleKind::wall), spec.numerics.dx,
             spec.numerics.dx * spec.numerics.h_over_dx, spec.time.end);
  // The resistance each zone's closure gives, per unit superficial velocity q (METHOD.md §2):
  // -(1/rho) grad p = (nu / Kp) q + (Cf / sqrt(Kp)) |q| q in the steady state.
  for (std::size_t k = 0; k < spec.porous.size(); ++k) {
    const porosph::PorousZone z = porosph::zone_parameters(spec.porous[k]);
    if (z.porosity >= 1.0) continue;
    fmt::print("  porous zone {}: n = {}, Kp = {:.4g} m^2, Cf = {:.4g}; nu/Kp = {:.4g} 1/s, "
               "Cf/sqrt(Kp) = {:.4g} 1/m\n",
               k, z.porosity, z.kp, z.cf, spec.physics.viscosity / z.kp, z.cf / std::sqrt(z.kp));
  }
  return 0;
}

int run(const std::string& file, const porosph::RunOptions& opt) {
  const porosph::CaseSpec spec = porosph::load_case(file);
  const porosph::RunResult r = porosph::run_case(spec, opt);
  fmt::print(stderr, "{}: {} steps to t = {:.6g} s in {:.1f} s; output in {}\n", spec.name,
             r.steps, r.end_time, r.wall_seconds, r.out_dir.string());
  return r.interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"porosph: incompressible SPH for flow around and through porous structures"};
  app.set_version_flag("--version", std::string("porosph ") + porosph::kVersion);
  app.require_subcommand(1);

  std::string case_file;
  porosph::RunOptions opt;
  double end_time = -1;
  auto* run_cmd = app.add_subcommand("run", "run a case");
  run_cmd->add_option("case", case_file, "case file (YAML)")->required();
  auto* out_opt = run_cmd->add_option("--out", opt.out_dir,
                                      "output directory (default: the case's output.directory)");
  run_cmd->add_option("--threads", opt.threads, "OpenMP threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  run_cmd->add_option("--end-time", end_time, "simulated end time [s], overrides time.end")
      ->check(CLI::PositiveNumber);
  auto* overwrite_flag =
      run_cmd->add_flag("--overwrite", opt.overwrite, "replace an existing porosph output directory");
  auto* resume_opt =
      run_cmd
          ->add_option("--resume", opt.resume_dir,
                       "continue the run in this output directory from its last valid "
                       "checkpoint, appending to its series (with --end-time: extend it)")
          ->excludes(out_opt)
          ->excludes(overwrite_flag);
  run_cmd
      ->add_option("--start-from", opt.start_from,
                   "start a new run (in --out or the case's output directory) from the last "
                   "valid checkpoint of the run in this output directory, at its time: the case "
                   "may change its physics, numerics, probes and output, not its particles")
      ->excludes(resume_opt);
  run_cmd->add_flag("--quiet", opt.quiet, "no progress display");
  LimitArgs limit_args;
  add_limit_options(run_cmd, limit_args);

  auto* check_cmd = app.add_subcommand("check", "validate a case and print its particle counts");
  check_cmd->add_option("case", case_file, "case file (YAML)")->required();
  add_limit_options(check_cmd, limit_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (end_time > 0) opt.end_time = end_time;

  try {
    opt.limits = limit_args.resolve();
    if (*check_cmd) return check_case(case_file, opt.limits);
    return run(case_file, opt);
  } catch (const porosph::Error& e) {
    fmt::print(stderr, "porosph: error: {}\n", e.what());
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    // Not an input error: the case's estimate was within the limit (docs/reliability.md, Limits).
    fmt::print(stderr, "porosph: error: out of memory while running, although the case's "
                       "estimate was within the limit; please report the case\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "porosph: unexpected error: {}\n", e.what());
    return 1;
  }
}
