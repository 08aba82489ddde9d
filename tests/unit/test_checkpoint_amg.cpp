// A run with hypre AMG whose hierarchy is kept over steps resumes bit for bit (its own
// executable: hypre starts MPI, whose process-lifetime allocations LeakSanitizer cannot be told
// about; tests/CMakeLists.txt, NO_LEAK_CHECK).

#include <gtest/gtest.h>

#include "checkpoint_support.hpp"

namespace porosph {
namespace {

class CheckpointsAmg : public test::OneThreadTest {};

/// A run with the Shao & Lo operator and hypre AMG, whose hierarchy is kept over steps
/// (AmgHierarchy): the run renews it at each checkpoint, as a resume does, so the resumed run
/// repeats the uninterrupted one bit for bit, as the run of test_checkpoint.cpp does.
TEST_F(CheckpointsAmg, RunResumeWithAKeptAmgHierarchyIsBitwise) {
  std::string yaml = test::kTank;
  const std::string plain = "numerics: {dx: 0.01}";
  ASSERT_NE(yaml.find(plain), std::string::npos);
  yaml.replace(yaml.find(plain), plain.size(),
               "numerics: {dx: 0.01, ppe: {operator: shao_lo, solver: amg_pcg}}");
  const CaseSpec spec = test::case_from_yaml(yaml);
  ASSERT_EQ(spec.numerics.ppe.solver, PpeSolverKind::amg_pcg);
  test::expect_split_run_repeats_straight(spec, test::scratch("run_amg"));
}

}  // namespace
}  // namespace porosph
