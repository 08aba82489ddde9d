#pragma once
// Running a case end to end: output folder, snapshots, time series, progress, summary.

#include <filesystem>
#include <optional>

#include "porosph/io/case_spec.hpp"

namespace porosph {

struct RunOptions {
  std::filesystem::path out_dir;     ///< empty: the case's output.directory
  std::optional<Real> end_time;      ///< overrides time.end
  bool overwrite = false;            ///< replace an existing porosph output folder
  int threads = 0;                   ///< OpenMP threads; 0: the runtime's default
  bool quiet = false;                ///< no progress display
};

struct RunResult {
  std::int64_t steps = 0;
  Real end_time = 0;
  double wall_seconds = 0;
  bool interrupted = false;          ///< stopped by SIGINT/SIGTERM
  std::filesystem::path out_dir;
};

/// Runs the case. Throws InputError before writing anything if the case cannot be built or the
/// output folder may not be used; IoError or InstabilityError while running (what was written
/// stays valid: every file is replaced atomically).
RunResult run_case(const CaseSpec& spec, const RunOptions& options);

}  // namespace porosph
