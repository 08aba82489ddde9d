// Checkpoint format (round trip, every kind of corruption rejected with its reason) and restart:
// N steps straight equal N/2 + checkpoint + resume + N/2 bitwise at one thread, for the
// Simulation alone and for a whole run (run_case --resume), whose series must then continue
// without a gap or a duplicate.

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "../test_support_sim.hpp"
#include "checkpoint_support.hpp"
#include "porosph/app/runner.hpp"
#include "porosph/app/simulation.hpp"
#include "porosph/core/error.hpp"
#include "porosph/io/checkpoint.hpp"

namespace porosph {
namespace {

namespace fs = std::filesystem;
using test::expect_same_output;
using test::expect_same_state;
using test::expect_split_run_repeats_straight;
using test::kTank;
using test::resume_run;
using test::same_bits;
using test::scratch;

void spit(const fs::path& f, const std::string& bytes) {
  std::ofstream(f, std::ios::binary) << bytes;
}

/// kTank with free-slip tank walls.
std::string free_slip_tank() {
  std::string text = kTank;
  const std::string sides = "sides: [left, right, bottom]}\n";
  const auto at = text.find(sides);
  EXPECT_NE(at, std::string::npos);
  return text.insert(at + sides.size(), "    slip: free_slip\n");
}

Checkpoint sample_checkpoint(const std::string& yaml = kTank) {
  Simulation sim(test::case_from_yaml(yaml));
  sim.step(1.0);
  Checkpoint c;
  c.time = sim.time();
  c.steps = sim.steps();
  c.max_accel = sim.solver().max_accel();
  c.case_fingerprint = case_fingerprint(sim.spec());
  c.next_output = 0.005;
  c.snapshot_count = 1;
  c.ppe_iterations_total = 17;
  c.drive_force = 0.0123;
  c.drive_integral = -4.5e-3;
  c.particles = sim.particles();
  return c;
}

class Checkpoints : public test::OneThreadTest {};

TEST_F(Checkpoints, RoundTripIsExact) {
  const Checkpoint c = sample_checkpoint();
  const std::string bytes = encode_checkpoint(c);
  const Checkpoint d = decode_checkpoint(bytes, "mem");
  EXPECT_TRUE(same_bits(d.time, c.time));
  EXPECT_EQ(d.steps, c.steps);
  EXPECT_TRUE(same_bits(d.max_accel, c.max_accel));
  EXPECT_EQ(d.case_fingerprint, c.case_fingerprint);
  EXPECT_TRUE(same_bits(d.next_output, c.next_output));
  EXPECT_EQ(d.snapshot_count, c.snapshot_count);
  EXPECT_TRUE(same_bits(d.ppe_iterations_total, c.ppe_iterations_total));
  EXPECT_TRUE(same_bits(d.drive_force, c.drive_force));
  EXPECT_TRUE(same_bits(d.drive_integral, c.drive_integral));
  expect_same_state(c.particles, d.particles);
  EXPECT_EQ(encode_checkpoint(d), bytes);  // every field, work fields included
}

/// The bytes of an earlier format version of `c`'s current file: version 2 lacks the particles'
/// slip array (N bytes after the N normals), version 1 also the drive's two doubles after the
/// runner bookkeeping. Layout: header 24 bytes; 9 x 8 bytes of run state, bookkeeping and
/// drive; u64 N; the fields r, u (16 bytes each), m, p (8), kind (1), id, n (8), zone (4),
/// normal (16), slip (1), ...
std::string earlier_version(const Checkpoint& c, std::uint32_t version) {
  const std::string now = encode_checkpoint(c);
  constexpr std::size_t kDrive = 24 + 7 * 8;
  const std::size_t n = c.particles.size();
  const std::size_t slip_at = kDrive + 16 + 8 + n * (16 + 16 + 8 + 8 + 1 + 8 + 8 + 4 + 16);
  std::string old = now.substr(0, slip_at) + now.substr(slip_at + n, now.size() - slip_at - n - 8);
  std::uint64_t removed = n;
  if (version == 1) {
    old.erase(kDrive, 16);
    removed += 16;
  }
  std::memcpy(old.data() + 8, &version, 4);
  std::uint64_t payload = 0;
  std::memcpy(&payload, old.data() + 16, 8);
  payload -= removed;
  std::memcpy(old.data() + 16, &payload, 8);
  const std::uint64_t h = fnv1a64(old);
  old.append(reinterpret_cast<const char*>(&h), 8);
  return old;
}

TEST_F(Checkpoints, VersionOneIsReadWithTheDriveAtRest) {
  const Checkpoint c = sample_checkpoint();
  const Checkpoint d = decode_checkpoint(earlier_version(c, 1), "v1.bin");
  EXPECT_EQ(d.drive_force, 0.0);
  EXPECT_EQ(d.drive_integral, 0.0);
  EXPECT_EQ(d.steps, c.steps);
  expect_same_state(c.particles, d.particles);
}

TEST_F(Checkpoints, VersionTwoIsReadWithEveryWallNoSlip) {
  const Checkpoint c = sample_checkpoint(free_slip_tank());
  ASSERT_GT(std::count(c.particles.slip.begin(), c.particles.slip.end(), WallSlip::free_slip), 0);
  const Checkpoint d = decode_checkpoint(earlier_version(c, 2), "v2.bin");
  EXPECT_TRUE(same_bits(d.drive_force, c.drive_force));
  EXPECT_EQ(std::count(d.particles.slip.begin(), d.particles.slip.end(), WallSlip::no_slip),
            static_cast<std::ptrdiff_t>(d.particles.size()));
  Checkpoint e = c;
  e.particles.slip.assign(e.particles.size(), WallSlip::no_slip);
  expect_same_state(e.particles, d.particles);
}

TEST_F(Checkpoints, RoundTripKeepsTheSlipOfEveryWallParticle) {
  const Checkpoint c = sample_checkpoint(free_slip_tank());
  const auto& ps = c.particles;
  for (std::size_t i = 0; i < ps.size(); ++i)
    EXPECT_EQ(ps.slip[i],
              ps.kind[i] == ParticleKind::wall ? WallSlip::free_slip : WallSlip::no_slip);
  const Checkpoint d = decode_checkpoint(encode_checkpoint(c), "mem");
  expect_same_state(c.particles, d.particles);
}

void expect_rejected(const std::string& bytes, const std::string& why) {
  try {
    (void)decode_checkpoint(bytes, "ck.bin");
    ADD_FAILURE() << "accepted; expected: " << why;
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint 'ck.bin' is not valid"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST_F(Checkpoints, CorruptionIsRejectedWithItsReason) {
  const std::string good = encode_checkpoint(sample_checkpoint());
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  expect_rejected(flipped, "checksum mismatch");
  expect_rejected(good.substr(0, good.size() - 100), "does not match the file size");
  expect_rejected(good.substr(0, 10), "too short");
  expect_rejected("not a checkpoint at all, just some text", "bad magic");
  expect_rejected(std::string(), "too short");
  // A future version, checksum recomputed: refused by version, not by checksum.
  std::string v4 = good.substr(0, good.size() - 8);
  v4[8] = 4;
  const std::uint64_t h = fnv1a64(v4);
  v4.append(reinterpret_cast<const char*>(&h), 8);
  expect_rejected(v4, "format version 4 is not supported");
}

TEST_F(Checkpoints, FieldsAreCheckedAfterTheChecksum) {
  Checkpoint c = sample_checkpoint();
  c.particles.id[3] = c.particles.id[4];
  expect_rejected(encode_checkpoint(c), "ids are not unique");
  c = sample_checkpoint();
  c.particles.kind[0] = static_cast<ParticleKind>(7);
  expect_rejected(encode_checkpoint(c), "unknown kind 7");
  c = sample_checkpoint();
  c.particles.slip[2] = static_cast<WallSlip>(5);
  expect_rejected(encode_checkpoint(c), "unknown slip condition 5");
}

TEST_F(Checkpoints, FingerprintIgnoresOnlyWhatAResumeMayChange) {
  const CaseSpec a = test::case_from_yaml(kTank);
  CaseSpec b = a;
  b.time.end = 5;
  b.output.directory = "elsewhere";
  b.output.checkpoint_interval = 1;
  EXPECT_EQ(case_fingerprint(a), case_fingerprint(b));
  // Named by another path (relative, absolute, the run's case.resolved.yaml): the same case.
  b.source_file = "/elsewhere/out/case.resolved.yaml";
  EXPECT_EQ(case_fingerprint(a), case_fingerprint(b));
  b.physics.viscosity *= 2;
  EXPECT_NE(case_fingerprint(a), case_fingerprint(b));
}

TEST_F(Checkpoints, FingerprintTellsTheSlipOfEachWall) {
  const CaseSpec a = test::case_from_yaml(kTank);
  const CaseSpec b = test::case_from_yaml(free_slip_tank());
  EXPECT_NE(case_fingerprint(a), case_fingerprint(b));
  CaseSpec c = b;
  c.walls[0].slip = WallSlip::no_slip;
  EXPECT_EQ(case_fingerprint(a), case_fingerprint(c));
}

/// N steps straight equal N/2 + checkpoint file + restore + N/2, bit for bit. N/2 is the step
/// where the straight run renews the state it keeps for speed by itself (the AMG hierarchy, the
/// store's order; ProjectionSolver::kStepsPerRenewal), where the runner lets an interrupted run
/// stop (its other checkpoints, at output and checkpoint times, renew it in both runs).
void expect_restart_bitwise(const CaseSpec& spec, const std::string& name) {
  constexpr int kSteps = 2 * ProjectionSolver::kStepsPerRenewal;
  Simulation straight(spec);
  for (int s = 0; s < kSteps; ++s) straight.step(1.0);

  Simulation first(spec);
  for (int s = 0; s < kSteps / 2; ++s) {
    EXPECT_EQ(first.solver().starts_afresh(), s == 0) << "step " << s;
    first.step(1.0);
  }
  ASSERT_TRUE(first.solver().starts_afresh());
  Checkpoint c;
  c.time = first.time();
  c.steps = first.steps();
  c.max_accel = first.solver().max_accel();
  c.particles = first.particles();
  const fs::path file = scratch(name) / "ck.bin";
  write_checkpoint(file, c);

  Checkpoint back = read_checkpoint(file);
  Simulation resumed(spec);
  resumed.restore(std::move(back.particles), back.time, back.steps, back.max_accel);
  for (int s = 0; s < kSteps / 2; ++s) resumed.step(1.0);

  EXPECT_EQ(resumed.steps(), straight.steps());
  EXPECT_TRUE(same_bits(resumed.time(), straight.time()));
  expect_same_state(straight.particles(), resumed.particles());
}

TEST_F(Checkpoints, SimulationRestartIsBitwise) {
  expect_restart_bitwise(test::case_from_yaml(kTank), "simulation");
}

TEST_F(Checkpoints, SimulationRestartIsBitwiseWithFreeSlipWalls) {
  expect_restart_bitwise(test::case_from_yaml(free_slip_tank()), "simulation_free_slip");
}

TEST_F(Checkpoints, RestoreRefusesAnotherCasesParticles) {
  Simulation sim(test::case_from_yaml(kTank));
  ParticleStore more = sim.particles();
  more.push_back(VecD{}, VecD{}, 1.0, ParticleKind::fluid, 99999);
  EXPECT_THROW(sim.restore(more, 0.0, 0, 0.0), InputError);
}

TEST_F(Checkpoints, RunResumeContinuesTheSeriesWithoutGapOrDuplicate) {
  const fs::path root = scratch("run");
  const RunResult straight = expect_split_run_repeats_straight(test::case_from_yaml(kTank), root);
  const auto rows = test::read_csv((root / "split" / "timeseries.csv").string());
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(straight.steps));
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(rows[k][2], static_cast<double>(k + 1));
}

/// Probes at an interval that is not a binary fraction: the step lands on each sample time, and
/// a resumed run, which starts counting the samples at the checkpoint, must reach the same
/// times to the last bit as the straight run (30 x 0.0004 summed is not 30 * 0.0004; before
/// 2026-12-15 the runner summed, and the resumed run's step cap differed in the last bit).
TEST_F(Checkpoints, RunResumeWithProbesAtANonBinaryIntervalIsBitwise) {
  std::string yaml = kTank +
                     "probes:\n"
                     "  interval: 0.0004\n"
                     "  points: [{name: c, at: [0.05, 0.02]}]\n";
  // Steps of dt_max that the sample times cap (a step lands on t = k * 0.0004 exactly or not).
  const std::string plain = "numerics: {dx: 0.01}";
  ASSERT_NE(yaml.find(plain), std::string::npos);
  yaml.replace(yaml.find(plain), plain.size(), "numerics: {dx: 0.01, dt_max: 0.0001}");
  const CaseSpec spec = test::case_from_yaml(yaml);
  ASSERT_TRUE(spec.probes.any());
  Real sum = 0;
  for (int k = 0; k < 30; ++k) sum += 0.0004;
  ASSERT_NE(sum, 30 * 0.0004);  // the round-off that the schedule must not depend on
  const fs::path root = scratch("run_probes");
  expect_split_run_repeats_straight(spec, root);
  EXPECT_EQ(test::read_file(root / "straight" / "probes" / "points.csv"),
            test::read_file(root / "split" / "probes" / "points.csv"));
}

TEST_F(Checkpoints, ResumeFallsBackToThePreviousCheckpointWhenTheNewestIsCorrupt) {
  const CaseSpec spec = test::case_from_yaml(kTank);
  const fs::path root = scratch("fallback");
  run_case(spec, test::quiet_run(root / "straight"));
  // Stop at t = 0.015: checkpoints at 0.0075 (previous) and 0.015 (newest), output to 0.015.
  RunOptions part = test::quiet_run(root / "split");
  part.end_time = 0.015;
  run_case(spec, part);
  const fs::path newest = root / "split" / kCheckpointFile;
  std::string bytes = test::read_file(newest);
  bytes[bytes.size() / 3] ^= 0x01;
  spit(newest, bytes);
  // Resuming from 0.0075 drops the snapshots and rows written after it, then redoes them.
  run_case(spec, resume_run(root / "split", spec.time.end));
  expect_same_output(root / "straight", root / "split");
}

TEST_F(Checkpoints, ResumeRefusesAnotherCaseAndCorruptCheckpoints) {
  const CaseSpec spec = test::case_from_yaml(kTank);
  const fs::path root = scratch("refuse");
  RunOptions part = test::quiet_run(root / "run");
  part.end_time = 0.01;
  run_case(spec, part);
  CaseSpec other = spec;
  other.physics.viscosity = 1e-3;
  try {
    run_case(other, resume_run(root / "run", 0.02));
    ADD_FAILURE() << "resumed with another case";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("was written by a different case"), std::string::npos)
        << e.what();
  }
  for (const char* f : {kCheckpointFile, kPreviousCheckpointFile}) {
    std::string bytes = test::read_file(root / "run" / f);
    bytes.resize(bytes.size() - 1);
    spit(root / "run" / f, bytes);
  }
  try {
    run_case(spec, resume_run(root / "run", 0.02));
    ADD_FAILURE() << "resumed from truncated checkpoints";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no valid checkpoint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not match the file size"), std::string::npos)
        << e.what();
  }
  fs::remove(root / "run" / kCheckpointFile);
  fs::remove(root / "run" / kPreviousCheckpointFile);
  EXPECT_THROW(run_case(spec, resume_run(root / "run", 0.02)), InputError);
  EXPECT_THROW(run_case(spec, resume_run(root / "nothing_here", 0.02)), InputError);
}

/// Options of a new run into `out`, started from the run in `source`, to `end`.
RunOptions start_run(const fs::path& out, const fs::path& source, Real end) {
  RunOptions o = test::quiet_run(out);
  o.start_from = source;
  o.end_time = end;
  return o;
}

/// kTank's text with `from` replaced by `to` (which must occur).
std::string tank_with(const std::string& from, const std::string& to) {
  std::string text = kTank;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// A run started from another run's checkpoint with the same case is that run continued: its
// state at the end is the straight run's, bit for bit (one thread), and its own folder starts at
// the checkpoint's time and step.
TEST_F(Checkpoints, StartFromAnotherRunContinuesItsState) {
  const CaseSpec spec = test::case_from_yaml(kTank);
  const fs::path root = scratch("start_from");
  const RunResult straight = run_case(spec, test::quiet_run(root / "straight"));
  RunOptions half = test::quiet_run(root / "first");
  half.end_time = 0.01;
  const RunResult first = run_case(spec, half);
  const RunResult second = run_case(spec, start_run(root / "second", root / "first", 0.02));
  EXPECT_EQ(second.steps, straight.steps);
  const Checkpoint a = read_checkpoint(root / "straight" / kCheckpointFile);
  const Checkpoint b = read_checkpoint(root / "second" / kCheckpointFile);
  EXPECT_TRUE(same_bits(a.time, b.time));
  expect_same_state(a.particles, b.particles);
  // The new folder's series begins after the source's last step, its snapshots at its time.
  const auto rows = test::read_csv((root / "second" / "timeseries.csv").string());
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(straight.steps - first.steps));
  EXPECT_EQ(rows.front()[2], static_cast<double>(first.steps + 1));
  const std::string pvd = test::read_file(root / "second" / "particles.pvd");
  EXPECT_NE(pvd.find("timestep=\"0.01\""), std::string::npos) << pvd;
  EXPECT_EQ(pvd.find("timestep=\"0\""), std::string::npos) << pvd;
  const std::string summary = test::read_file(root / "second" / "summary.json");
  EXPECT_NE(summary.find("\"started_from\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"time\": 0.01}"), std::string::npos) << summary;
  // The source is not touched.
  EXPECT_EQ(read_checkpoint(root / "first" / kCheckpointFile).steps, first.steps);
  // The new run can itself be resumed (its checkpoints carry its own case).
  const RunResult extended = run_case(spec, resume_run(root / "second", 0.025));
  EXPECT_EQ(test::read_csv((root / "second" / "timeseries.csv").string()).size(),
            static_cast<std::size_t>(extended.steps - first.steps));
  EXPECT_NE(test::read_file(root / "second" / "summary.json").find("\"time\": 0.01}"),
            std::string::npos);
}

// The new case's physics is the one that runs: with another viscosity the state is not the
// straight run's, and it is what a Simulation of the new case restored from the saved state
// and stepped as often gives.
TEST_F(Checkpoints, StartFromRunsTheNewCasesPhysics) {
  const CaseSpec spec = test::case_from_yaml(kTank);
  const CaseSpec viscous = test::case_from_yaml(tank_with("viscosity: 1.0e-6", "viscosity: 0.05"));
  const fs::path root = scratch("start_from_physics");
  RunOptions half = test::quiet_run(root / "first");
  half.end_time = 0.01;
  run_case(spec, half);
  const RunResult same = run_case(spec, start_run(root / "same", root / "first", 0.02));
  const RunResult other = run_case(viscous, start_run(root / "other", root / "first", 0.02));
  const Checkpoint c_same = read_checkpoint(root / "same" / kCheckpointFile);
  const Checkpoint c_other = read_checkpoint(root / "other" / kCheckpointFile);
  Real largest = 0;
  std::map<std::int64_t, std::size_t> slot;
  for (std::size_t j = 0; j < c_same.particles.size(); ++j) slot[c_same.particles.id[j]] = j;
  for (std::size_t i = 0; i < c_other.particles.size(); ++i)
    largest = std::max(largest, norm(c_other.particles.u[i] -
                                     c_same.particles.u[slot[c_other.particles.id[i]]]));
  EXPECT_GT(largest, 1e-4) << "the viscosity of the new case had no effect";

  // The oracle steps as the runner does: each step cut at the next output time (every 0.005 s),
  // the solver's kept state renewed there (the checkpoint at 0.015 s is at one of them).
  Checkpoint saved = read_checkpoint(root / "first" / kCheckpointFile);
  Simulation oracle(viscous);
  oracle.restore(std::move(saved.particles), saved.time, saved.steps, saved.max_accel);
  Real next_out = 0.015;
  while (oracle.time() < 0.02 - 1e-12) {
    oracle.step(next_out - oracle.time());
    if (oracle.time() >= next_out - 1e-12) {
      oracle.solver().reset_solver_state();
      next_out += 0.005;
    }
  }
  EXPECT_EQ(oracle.steps(), other.steps);
  EXPECT_GT(other.steps, same.steps);  // the viscous time step limit is in force
  expect_same_state(oracle.particles(), c_other.particles);
}

// A run started from a no-slip run's state with the tank's walls made free-slip takes the slip
// condition of its own case for every wall particle (a boundary condition, like the physics).
TEST_F(Checkpoints, StartFromTakesTheNewCasesSlip) {
  const fs::path root = scratch("start_from_slip");
  RunOptions half = test::quiet_run(root / "first");
  half.end_time = 0.01;
  run_case(test::case_from_yaml(kTank), half);
  run_case(test::case_from_yaml(free_slip_tank()), start_run(root / "slip", root / "first", 0.02));
  const Checkpoint c = read_checkpoint(root / "slip" / kCheckpointFile);
  const auto& ps = c.particles;
  std::size_t walls = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::wall) continue;
    ++walls;
    EXPECT_EQ(ps.slip[i], WallSlip::free_slip) << "wall particle id " << ps.id[i];
  }
  EXPECT_GT(walls, 0u);
}

// A case that builds other particles, the output folder itself, a state at or past the end, and
// a folder with no checkpoint are refused with what is wrong, before anything is written.
TEST_F(Checkpoints, StartFromRefusesOtherParticlesAndWritesNothing) {
  const CaseSpec spec = test::case_from_yaml(kTank);
  const fs::path root = scratch("start_from_refuse");
  RunOptions half = test::quiet_run(root / "first");
  half.end_time = 0.01;
  run_case(spec, half);
  auto refused = [&](const CaseSpec& c, const RunOptions& o, const std::string& why) {
    try {
      run_case(c, o);
      ADD_FAILURE() << "started, expected: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  // Another dx: other particle counts.
  refused(test::case_from_yaml(tank_with("dx: 0.01", "dx: 0.0125")),
          start_run(root / "dx", root / "first", 0.02), "the state has");
  // The same counts, tank and water moved 1 cm along x: other walls.
  std::string moved = tank_with("box: {min: [0, 0], max: [0.1, 0.05]}",
                                "box: {min: [0.01, 0], max: [0.11, 0.05]}");
  moved.replace(moved.find("tank: {min: [0, 0], max: [0.1, 0.1]"), 35,
                "tank: {min: [0.01, 0], max: [0.11, 0.1]");
  refused(test::case_from_yaml(moved), start_run(root / "walls", root / "first", 0.02),
          "wall particle id");
  // Another density: other masses.
  refused(test::case_from_yaml(tank_with("density: 1000", "density: 1025")),
          start_run(root / "mass", root / "first", 0.02), "has mass");
  refused(spec, start_run(root / "late", root / "first", 0.01), "not before the end time");
  refused(spec, start_run(root / "none", root / "nowhere", 0.02), "not a porosph output folder");
  RunOptions self = start_run(root / "first", root / "first", 0.02);
  self.overwrite = true;
  refused(spec, self, "is the output folder");
  for (const char* d : {"dx", "walls", "mass", "late", "none"})
    EXPECT_FALSE(fs::exists(root / d)) << d;
  EXPECT_EQ(read_checkpoint(root / "first" / kCheckpointFile).time, 0.01);
  fs::remove(root / "first" / kCheckpointFile);
  fs::remove(root / "first" / kPreviousCheckpointFile);
  refused(spec, start_run(root / "gone", root / "first", 0.02), "holds no checkpoint");
  RunOptions both = start_run(root / "both", root / "first", 0.02);
  both.resume_dir = root / "first";
  both.out_dir.clear();
  refused(spec, both, "exclude each other");
}

// A run started from another's state with another drive_time T keeps the integral term of the
// discharge drive, int(e dt) / T^2: the integral is scaled by (T_new / T_old)^2, then takes the
// first step's error e dt.
TEST_F(Checkpoints, StartFromKeepsTheDrivesIntegralForceAcrossAnotherDriveTime) {
  const std::string flume = R"(
name: drive_restart
domain: {min: [0, -0.03], max: [0.3, 0.1], periodic: [true, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01, dt_max: 0.005}
fluid:
  - box: {min: [0, 0], max: [0.3, 0.05]}
    initial_velocity: {type: uniform, value: [0.05, 0]}
walls:
  - tank: {min: [0, 0], max: [0.3, 0.1], sides: [bottom]}
flow:
  damping_zone: {x_min: 0.2, x_max: 0.3, velocity: 0.1, tau: 0.1, drive_time: DRIVE}
output: {directory: out, interval: 0.01}
time: {end: 0.02}
)";
  auto with_drive = [&](const std::string& t) {
    std::string text = flume;
    return test::case_from_yaml(text.replace(text.find("DRIVE"), 5, t));
  };
  const fs::path root = scratch("start_from_drive");
  run_case(with_drive("1.0"), test::quiet_run(root / "first"));
  const Checkpoint before = read_checkpoint(root / "first" / kCheckpointFile);
  ASSERT_GT(std::abs(before.drive_integral), 1e-6);
  const RunResult r =
      run_case(with_drive("2.0"), start_run(root / "second", root / "first", 0.0201));
  ASSERT_EQ(r.steps, before.steps + 1);
  const Checkpoint after = read_checkpoint(root / "second" / kCheckpointFile);
  const auto rows = test::read_csv((root / "second" / "timeseries.csv").string());
  ASSERT_EQ(rows.size(), 1u);
  const Real dt = rows[0][1];
  const Real inflow_u = rows[0][11];
  EXPECT_NEAR(after.drive_integral, 4.0 * before.drive_integral + (0.1 - inflow_u) * dt, 1e-12);
}

// A run resumed at t = 40 of 100 that took 60 s of wall time to reach t = 50 has 50 s of
// simulated time left at 6 s per simulated second: 300 s, not the 60 (1 - 0.5) / 0.5 = 60 s a
// rate over the whole 0-50 s would give.
TEST(Progress, RemainingTimeCountsOnlyThisInvocationsSteps) {
  EXPECT_NEAR(remaining_wall_seconds(60.0, 40.0, 50.0, 100.0), 300.0, 1e-9);
  EXPECT_NEAR(remaining_wall_seconds(60.0, 0.0, 50.0, 100.0), 60.0, 1e-9);  // from t = 0
  EXPECT_EQ(remaining_wall_seconds(5.0, 40.0, 40.0, 100.0), 0.0);   // no step yet
  EXPECT_EQ(remaining_wall_seconds(5.0, 40.0, 100.0, 100.0), 0.0);  // at the end
}

}  // namespace
}  // namespace porosph
