#pragma once
// Running a case end to end: output folder, snapshots, time series, progress, summary.

#include <filesystem>
#include <optional>

#include "porosph/app/footprint.hpp"
#include "porosph/io/case_spec.hpp"

namespace porosph {

struct RunOptions {
  std::filesystem::path out_dir;     ///< empty: the case's output.directory
  std::optional<Real> end_time;      ///< overrides time.end
  bool overwrite = false;            ///< replace an existing porosph output folder
  int threads = 0;                   ///< OpenMP threads; 0: the runtime's default
  bool quiet = false;                ///< no progress display
  /// Non-empty: continue the run in this output folder from its last valid checkpoint
  /// (docs/reliability.md, "Restart"); replaces out_dir; overwrite must be false.
  std::filesystem::path resume_dir;
  /// Non-empty: a new run (in out_dir, or the case's output.directory) that starts from the last
  /// valid checkpoint of the run in this other output folder, at its time and step, whatever
  /// case wrote it, provided this case builds the same particles (Simulation::start_from;
  /// docs/reliability.md, "Start from another run"). Excludes resume_dir.
  std::filesystem::path start_from;
  /// Memory and particle limits the case's estimate is checked against before anything is
  /// built (app/footprint.hpp); by default the memory available.
  ResourceLimits limits;
};

struct RunResult {
  std::int64_t steps = 0;
  Real end_time = 0;
  double wall_seconds = 0;
  bool interrupted = false;          ///< stopped by SIGINT/SIGTERM
  std::filesystem::path out_dir;
};

/// Runs the case, or continues it (options.resume_dir). Throws InputError before writing
/// anything if the case cannot be built, the output folder may not be used, or no valid
/// checkpoint of this case is there to resume; IoError or InstabilityError while running (what
/// was written stays valid: every file is replaced atomically). A checkpoint is written every
/// output.checkpoint_interval, on SIGINT/SIGTERM and at the end; on instability the failed
/// state goes to checkpoint_diagnostic.bin and vtk/diagnostic_last.vtp, and checkpoint.bin stays
/// the last good state.
RunResult run_case(const CaseSpec& spec, const RunOptions& options);

/// Seconds of wall time left when this invocation started at simulated time t_start, has run
/// `elapsed` seconds and reached t of t_end: the rate of this invocation's own steps, so that a
/// resumed run does not count the time before its checkpoint as done in no time. 0 before any
/// progress or at the end.
double remaining_wall_seconds(double elapsed, Real t_start, Real t, Real t_end);

/// File names inside an output folder.
inline constexpr const char* kCheckpointFile = "checkpoint.bin";           ///< newest
inline constexpr const char* kPreviousCheckpointFile = "checkpoint.prev.bin";  ///< the one before
inline constexpr const char* kDiagnosticCheckpointFile = "checkpoint_diagnostic.bin";

}  // namespace porosph
