#!/usr/bin/python3
"""The `make paper` driver (tools/paper.py) on a folder of two tiny stand-in cases.

Usage (as ctest runs it):  test_post_flume_paper.py <porosph-binary> <scratch-dir>

Writes chan2007_n0349.yaml (dx = 0.02 m) and chan2007_n0349_dx0104.yaml (dx = 0.025 m): a
1 m periodic open channel at 0.1 m/s over a porous block, without output.grid, time.end 5 s
and probes.averaging [2, 5] s; runs `paper.py --cases-dir ... --end-time 0.4` and checks that
  - the 9 other cases of the study are skipped with a message naming their file;
  - each run copy has time.end 0.4, probes.averaging [0.2, 0.4] and an added output.grid;
  - each run was post-processed (every figure), the convergence set chan2007_n0349 was compared
    (convergence.csv holds a row per run and section, the reference's differences are 0) and
    summary.md lists both runs;
  - the two runs ran at once (--jobs 2), with progress lines naming each;
  - a second call does not rerun completed runs;
  - SIGINT to paper.py stops its run with a checkpoint (exit 130), and the same command again
    resumes it: its timeseries.csv has the uninterrupted run's steps, and its kinetic energy,
    volume and max speed within the PPE's tolerance of it (1e-5);
  - a run that "completed" short of the run copy's end (`porosph run --end-time`) is not taken
    as done: paper.py carries it to the end, again byte-identical.
"""

import csv
import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "tools"))

from porosph_post import flume  # noqa: E402


def case(dx):
    return f"""\
name: tiny_chan_dx{dx}
domain: {{min: [0, -0.1], max: [1.0, 0.3], periodic: [true, false]}}
physics: {{gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}}
numerics: {{dx: {dx}}}
fluid:
  - box: {{min: [0, 0], max: [1.0, 0.2]}}
    initial_velocity: {{type: uniform, value: [0.1, 0]}}
walls:
  - tank: {{min: [0, 0], max: [1.0, 0.25], sides: [bottom]}}
porous:
  - box: {{min: [0.4, -0.1], max: [0.5, 0.1]}}
    porosity: 0.45
    d50: 0.01
output: {{interval: 1.0}}
probes:
  interval: 0.1
  sections:
    - {{name: x0.30, x: 0.30, y_min: 0.01, y_max: 0.19, count: 10}}
    - {{name: x0.70, x: 0.70, y_min: 0.01, y_max: 0.19, count: 10}}
  averaging: {{start: 2, end: 5}}
time: {{end: 5}}
"""


def compare_series(a_path, b_path):
    """(same t and step columns, largest relative difference of the kinetic energy, the fluid
    volume and the max speed) between two timeseries.csv files."""
    def read(path):
        with open(path) as f:
            return list(csv.DictReader(f))
    a, b = read(a_path), read(b_path)
    same = len(a) == len(b) and all(x["t"] == y["t"] and x["step"] == y["step"] for x, y in zip(a, b))
    worst = 0.0
    for x, y in zip(a, b):
        for col in ("kinetic_energy", "fluid_volume", "max_speed"):
            u, v = float(x[col]), float(y[col])
            worst = max(worst, abs(u - v) / max(abs(v), 1e-300))
    return same, worst


def check(cond, msg):
    if not cond:
        print(f"post_flume_paper: FAILED: {msg}", file=sys.stderr)
        sys.exit(1)


def main():
    porosph, scratch = Path(sys.argv[1]), Path(sys.argv[2])
    cases = scratch / "cases"
    cases.mkdir(parents=True, exist_ok=True)
    (cases / "chan2007_n0349.yaml").write_text(case(0.02))
    (cases / "chan2007_n0349_dx0104.yaml").write_text(case(0.025))
    out = scratch / "paper"
    cmd = [sys.executable, str(REPO_ROOT / "tools" / "paper.py"), "--porosph", str(porosph),
           "--cases-dir", str(cases), "--out", str(out), "--end-time", "0.4", "--threads", "1"]
    r = subprocess.run(cmd + ["--rerun", "--jobs", "2", "--progress-interval", "0.5"],
                       capture_output=True, text=True)
    log = r.stdout + r.stderr
    check(r.returncode == 0, f"paper.py failed ({r.returncode}):\n{log}")
    skipped = [line for line in log.splitlines() if line.startswith("paper: skip ")]
    check(len(skipped) == 9, f"{len(skipped)} cases skipped, expected 9:\n{log}")
    check("flume60_b12_n050.yaml does not exist yet" in log, "no skip message for flume60_b12_n050")
    for name in ("chan2007_n0349", "chan2007_n0349_dx0104"):
        spec = yaml.safe_load((out / f"{name}.run.yaml").read_text())
        check(spec["time"]["end"] == 0.4, f"{name}: time.end {spec['time']['end']}")
        check(spec["probes"]["averaging"] == {"start": 0.2, "end": 0.4}, f"{name}: averaging")
        check("grid" in spec["output"], f"{name}: no output.grid added")
        for f in flume.RUN_FIGURES + ("summary.md", "metrics.json"):
            check((out / name / "post" / f).is_file(), f"{name}: no post/{f}")
    conv = out / "convergence_chan2007_n0349"
    for f in flume.CONVERGENCE_FILES + ("summary.md",):
        check((conv / f).is_file(), f"no {conv / f}")
    with open(conv / "convergence.csv") as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 4, f"convergence.csv has {len(rows)} rows, expected 2 runs x 2 sections")
    for row in rows:
        if float(row["dx"]) == 0.02:  # the reference (smallest dx) against itself
            check(float(row["L2_U_rel"]) == 0.0 and float(row["Linf_U"]) == 0.0, f"reference row {row}")
    summary = (out / "summary.md").read_text()
    for name in ("chan2007_n0349", "chan2007_n0349_dx0104", "SMOKE CHECK", "convergence_chan2007_n0349"):
        check(name in summary, f"summary.md does not mention {name}")
    # Every run's row has the header's 14 columns, the core's superficial U and the shear layer's
    # spreading among them, with the run's own numbers.
    table = [ln for ln in summary.splitlines() if ln.startswith("| ")]
    check("superficial n U in the core" in table[0] and "shear-layer spreading" in table[0],
          f"summary.md header: {table[0]}")
    for ln in table[1:]:
        check(ln.count("|") == table[0].count("|"), f"summary.md row with a wrong column count: {ln}")
    m = json.loads((out / "chan2007_n0349" / "post" / "metrics.json").read_text())
    rate = m["shear_layer"]["rate"]
    check(f"{rate:.3g} / " in summary, f"summary.md lacks chan2007_n0349's shear-layer rate {rate:.3g}")
    lines = log.splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("paper: start [")]
    ends = [i for i, ln in enumerate(lines) if " completed in " in ln]
    check(len(starts) == 2 and len(ends) == 2 and max(starts) < min(ends),
          f"--jobs 2 did not start both runs before the first ended:\n{log}")
    progress = [ln for ln in lines if " running " in ln and "ETA" in ln]
    check(progress and all("chan2007_n0349" in ln for ln in progress),
          f"no progress line with the solver's time and ETA:\n{log}")
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0 and r.stdout.count("completed earlier; not rerun") == 2,
          f"second call reran:\n{r.stdout}{r.stderr}")
    reference = (out / "chan2007_n0349" / "timeseries.csv").read_bytes()

    # Interrupted, then resumed by the same command.
    out_r = scratch / "paper_resume"
    shutil.rmtree(out_r, ignore_errors=True)  # a snapshot left by an earlier test run would
    # let the signal below go out before this run has started
    cmd_r = cmd[:cmd.index("--out")] + ["--out", str(out_r)] + cmd[cmd.index("--out") + 2:]
    cmd_r += ["--only", "chan2007_n0349", "--jobs", "1", "--rerun"]
    proc = subprocess.Popen(cmd_r, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    run_dir = out_r / "chan2007_n0349"
    deadline = time.time() + 300
    # The second snapshot (t = 0.1 s of 0.4) is written after the solver's handlers are installed.
    while not (run_dir / "vtk" / "fluid_000001.vtp").exists():
        check(proc.poll() is None and time.time() < deadline, "the run ended before the signal")
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    log_r, _ = proc.communicate(timeout=300)
    check(proc.returncode == 130 and "Run the same command again to resume" in log_r,
          f"SIGINT: exit {proc.returncode}, expected 130 and a resume hint:\n{log_r}")
    summary_r = json.loads((run_dir / "summary.json").read_text())
    check(summary_r["status"] == "interrupted" and (run_dir / "checkpoint.bin").is_file(),
          f"SIGINT: status {summary_r['status']}, checkpoint {(run_dir / 'checkpoint.bin').is_file()}")
    t_stop = summary_r["simulated_time"]
    check(t_stop < 0.4, f"SIGINT: the run went on to its end ({t_stop} s)")
    cmd_again = [c for c in cmd_r if c != "--rerun"]
    r = subprocess.run(cmd_again, capture_output=True, text=True)
    check(r.returncode == 0 and "(resuming from its checkpoint)" in r.stdout,
          f"the second call did not resume ({r.returncode}):\n{r.stdout}{r.stderr}")
    # The stop renewed the solver's state (neighbour list, PPE hierarchy) at a step where the
    # straight run did not (docs/reliability.md "Exactness"): the same steps, and the same
    # solution to the PPE's tolerance (1e-5, relative).
    same_steps, worst = compare_series(run_dir / "timeseries.csv", out / "chan2007_n0349" / "timeseries.csv")
    check(same_steps and worst < 1e-5,
          f"interrupted at {t_stop} s and resumed: steps equal {same_steps}, largest relative "
          f"difference of kinetic energy, volume and max speed {worst:.3g} (at most 1e-5)")

    # A run completed short of the run copy's end is carried on to it.
    short = subprocess.run([str(porosph), "run", str(out_r / "chan2007_n0349.run.yaml"), "--out",
                            str(run_dir), "--overwrite", "--end-time", "0.2", "--quiet",
                            "--threads", "1"], capture_output=True, text=True)
    check(short.returncode == 0, f"short run failed:\n{short.stderr}")
    r = subprocess.run(cmd_again, capture_output=True, text=True)
    check(r.returncode == 0 and "completed earlier" not in r.stdout,
          f"a run completed at 0.2 of 0.4 s was taken as done ({r.returncode}):\n{r.stdout}{r.stderr}")
    check(json.loads((run_dir / "summary.json").read_text())["simulated_time"] >= 0.4 - 1e-12 and
          (run_dir / "timeseries.csv").read_bytes() == reference,
          "the short run carried on to 0.4 s differs from the straight run")
    print("post_flume_paper: 2 runs at once, post-processing, convergence and summary.md written; "
          "9 missing cases skipped; completed runs not repeated; SIGINT at "
          f"{t_stop:.3g} s and resume within {worst:.2g}; a short run carried to its end byte-identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
