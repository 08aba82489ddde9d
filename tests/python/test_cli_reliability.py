#!/usr/bin/python3
"""The reliability guarantees of docs/reliability.md through the command line: exit codes,
messages, the files a failed or interrupted run leaves, and resume after SIGINT; and the
resistance of each porous zone that `porosph check` reports.

Usage (as ctest runs it): test_cli_reliability.py <porosph-binary> <scratch-dir>
Exits 0 on success, 1 with the failed check's message.
"""

import csv
import json
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

TANK = """\
name: tank
domain: {min: [-0.05, -0.05], max: [0.15, 0.15]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01}
fluid:
  - box: {min: [0, 0], max: [0.1, 0.05]}
walls:
  - tank: {min: [0, 0], max: [0.1, 0.1], sides: [left, right, bottom]}
output: {directory: out, interval: 0.01, checkpoint_interval: 0.0005}
time: {end: 0.004}
"""

# Two blocks thrown at each other: under the paper's scheme, whose projection works at the
# predicted positions, the density at the contact exceeds 1.5 rho0 in the first step (cfl 1:
# each block moves 1.3 dx into the other). The production scheme stops them at the contact
# and throws them apart instead.
COLLIDE = """\
name: collide
domain: {min: [-0.1, -0.1], max: [0.3, 0.2]}
physics: {gravity: [0, 0], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01, cfl: 1.0, scheme: wu2020}
fluid:
  - box: {min: [0, 0], max: [0.05, 0.05]}
    initial_velocity: {type: uniform, value: [100, 0]}
  - box: {min: [0.05, 0], max: [0.1, 0.05]}
    initial_velocity: {type: uniform, value: [-100, 0]}
output: {directory: out, interval: 0.01}
time: {end: 0.01}
"""


class CheckFailed(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise CheckFailed(msg)


class Cli:
    def __init__(self, porosph, scratch):
        self.porosph = str(porosph)
        self.scratch = scratch

    def case(self, name, text):
        f = self.scratch / f"{name}.yaml"
        f.write_text(text)
        return f

    def run(self, *args, timeout=300):
        cmd = [self.porosph, "run", *map(str, args), "--quiet", "--threads", "1"]
        p = subprocess.run(cmd, cwd=self.scratch, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stderr

    def expect(self, rc_want, parts, *args):
        rc, err = self.run(*args)
        check(rc == rc_want, f"`porosph run {' '.join(map(str, args))}`: exit {rc}, expected "
                             f"{rc_want}\n{err}")
        for part in parts:
            check(re.search(part, err), f"`porosph run {' '.join(map(str, args))}`: "
                                        f"/{part}/ not in the message:\n{err}")
        return err


def test_existing_output_is_not_overwritten(cli):
    case = cli.case("tank", TANK)
    out = cli.scratch / "existing"
    cli.expect(0, [], case, "--out", out)
    before = (out / "timeseries.csv").read_bytes()
    cli.expect(2, [r"already exists and is not empty; pass --overwrite"], case, "--out", out)
    check((out / "timeseries.csv").read_bytes() == before, "a refused run changed the output")
    cli.expect(0, [], case, "--out", out, "--overwrite")
    foreign = cli.scratch / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    cli.expect(2, [r"holds no porosph run"], case, "--out", foreign, "--overwrite")
    check((foreign / "thesis.tex").read_text() == "precious", "a foreign folder was touched")
    return "existing output refused (2), --overwrite replaces a porosph folder only"


def test_unwritable_output(cli):
    case = cli.case("tank", TANK)
    blocker = cli.scratch / "blocker"
    blocker.write_text("a regular file")
    cli.expect(3, [r"cannot create output directory '.*blocker/out'"], case, "--out",
               blocker / "out")
    check(blocker.read_text() == "a regular file", "the blocking file was changed")
    return "output below a regular file: exit 3 with the path"


def test_instabilities(cli):
    tank = TANK.replace("end: 0.004", "end: 0.02")
    cases = {
        "nan": (tank.replace("[0, -9.81]", "[0, -1.0e160]").replace(
            "{dx: 0.01}", "{dx: 0.01, dt_min: 1.0e-300}"),
            [r"step 1 from t = 0 s", r"fell below numerics\.dt_min", r"\|g\| = inf",
             r"particle id \d+ at \("]),
        "escape": (tank.replace("[0, -9.81]", "[0, 1.0e5]"),
                   [r"step \d+ from t = [0-9.e-]+ s", r"particle id \d+ left the domain at \(",
                    r"speed [0-9.e+]+ m/s", r"last good checkpoint"]),
        "density": (COLLIDE,
                    [r"step 1 from t = 0 s", r"density out of the sane band: particle id \d+ "
                     r"at \(", r"rho\* = [0-9.]+ kg/m\^3"]),
        "ppe": (tank.replace("{dx: 0.01}", "{dx: 0.01, ppe: {max_iterations: 1}}"),
                [r"step 1 from t = 0 s", r"did not converge", r"max_iterations 1\)",
                 r"at particle id \d+ at \("]),
    }
    lines = []
    for name, (text, parts) in cases.items():
        out = cli.scratch / f"unstable_{name}"
        err = cli.expect(4, parts, cli.case(name, text), "--out", out)
        for f in ("vtk/diagnostic_last.vtp", "checkpoint_diagnostic.bin", "summary.json"):
            check((out / f).is_file(), f"{name}: {f} missing after the instability")
        status = json.loads((out / "summary.json").read_text())["status"]
        check(status == "unstable", f"{name}: summary status '{status}'")
        lines.append(f"  {name}: exit 4: {err.splitlines()[0][len('porosph: error: '):][:110]}")
    # The escape case checkpointed before failing: the last good state resumes (and fails the
    # same way again, at the same step).
    err = cli.expect(4, [r"left the domain"], cli.case("escape", cases["escape"][0]), "--resume",
                     cli.scratch / "unstable_escape")
    return "instabilities:\n" + "\n".join(lines)


def pvd_entries(pvd):
    return re.findall(r'timestep="([^"]+)" group="" part="0" file="([^"]+)"', pvd.read_text())


def test_sigint_then_resume(cli):
    long_case = cli.case("long", TANK.replace("end: 0.004", "end: 1.0").replace(
        "checkpoint_interval: 0.0005", "checkpoint_interval: 0"))
    out = cli.scratch / "interrupted"
    cmd = [cli.porosph, "run", str(long_case), "--out", str(out), "--quiet", "--threads", "1"]
    proc = subprocess.Popen(cmd, cwd=cli.scratch, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    # The second snapshot is written after the signal handlers are installed.
    while not (out / "vtk" / "fluid_000001.vtp").exists():
        check(proc.poll() is None and time.time() < deadline, "the run ended before the signal")
        time.sleep(0.005)
    time.sleep(0.05)  # usually lands between two snapshots; either case is checked below
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    check(proc.returncode == 130, f"SIGINT: exit {proc.returncode}, expected 130\n{err}")
    check((out / "checkpoint.bin").is_file(), "SIGINT: no checkpoint written")
    summary = json.loads((out / "summary.json").read_text())
    check(summary["status"] == "interrupted", f"SIGINT: summary status {summary['status']}")
    t_stop = summary["simulated_time"]
    # Continue to an output time past the stop (the step count there does not depend on when
    # the signal came), and compare with a straight run to the same time.
    end = round((int(t_stop / 0.01 + 1e-9) + 2) * 0.01, 10)
    check(end < 1.0, f"SIGINT: the run went on to t = {t_stop}")

    cli.expect(0, [r"resuming from .*checkpoint.bin"], long_case, "--resume", out,
               "--end-time", end)
    straight = cli.scratch / "straight"
    cli.expect(0, [], long_case, "--out", straight, "--end-time", end)
    check((out / "timeseries.csv").read_bytes() == (straight / "timeseries.csv").read_bytes(),
          "interrupted + resumed timeseries.csv differs from the straight run's")
    a, b = pvd_entries(straight / "particles.pvd"), pvd_entries(out / "particles.pvd")
    extra = [t for t, _ in b if t not in {t for t, _ in a}]
    # The interrupt adds one snapshot of the state it stopped at, unless one was just written.
    on_output = any(abs(float(t) - t_stop) < 1e-12 for t, _ in a)
    want_extra = 0 if on_output else 1
    check(len(b) == len(a) + want_extra and len(extra) == want_extra and
          all(abs(float(t) - t_stop) < 1e-12 for t in extra),
          f"resumed series {[t for t, _ in b]} is not the straight {[t for t, _ in a]} plus "
          f"{want_extra} snapshot at the interrupt (t = {t_stop})")
    by_time = dict(b)
    for t, f in a:
        check((straight / f).read_bytes() == (out / by_time[t]).read_bytes(),
              f"snapshot at t = {t} differs between the straight and the resumed run")
    return (f"SIGINT at t = {t_stop:.4g} s: exit 130, checkpoint; resume to {end:g} s equals the "
            f"straight run (csv and {len(a)} snapshots byte-identical)")


def test_resume_refusals(cli):
    case = cli.case("tank", TANK)
    out = cli.scratch / "refusals"
    cli.expect(0, [], case, "--out", out)
    other = cli.case("other", TANK.replace("viscosity: 1.0e-6", "viscosity: 1.0e-3"))
    cli.expect(2, [r"was written by a different case"], other, "--resume", out)
    cli.expect(2, [r"excludes|--overwrite"], case, "--resume", out, "--overwrite")
    for f in ("checkpoint.bin", "checkpoint.prev.bin"):
        data = bytearray((out / f).read_bytes())
        data[len(data) // 2] ^= 0xFF
        (out / f).write_bytes(bytes(data))
    cli.expect(2, [r"no valid checkpoint", r"checksum mismatch"], case, "--resume", out)
    cli.expect(2, [r"holds no checkpoint|not a porosph output folder"], case, "--resume",
               cli.scratch / "blocker_dir_absent")
    return "resume refuses another case, --overwrite, corrupt checkpoints (exit 2)"


def test_start_from_another_run(cli):
    """`--start-from DIR` starts a new folder from another run's last checkpoint: with another
    viscosity it runs (exit 0) and its series starts after the source's last step; a case with
    other particles is refused (exit 2) and writes nothing."""
    case = cli.case("tank", TANK)
    source = cli.scratch / "start_source"
    cli.expect(0, [], case, "--out", source, "--end-time", "0.002")
    steps = json.loads((source / "summary.json").read_text())["steps"]
    viscous = cli.case("viscous", TANK.replace("viscosity: 1.0e-6", "viscosity: 1.0e-3"))
    branch = cli.scratch / "start_branch"
    cli.expect(0, [], viscous, "--start-from", source, "--out", branch)
    summary = json.loads((branch / "summary.json").read_text())
    check(summary["started_from"]["time"] == 0.002 and summary["simulated_time"] == 0.004,
          f"started run's summary: {summary}")
    with open(branch / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    check(int(rows[0]["step"]) == steps + 1 and int(rows[-1]["step"]) == summary["steps"],
          f"started run's series holds steps {rows[0]['step']}-{rows[-1]['step']}, the source "
          f"ended at step {steps}")
    coarse = cli.case("coarse", TANK.replace("dx: 0.01", "dx: 0.0125"))
    cli.expect(2, [r"the state has \d+ particles"], coarse, "--start-from", source, "--out",
               cli.scratch / "start_refused")
    check(not (cli.scratch / "start_refused").exists(), "a refused start wrote its folder")
    cli.expect(2, [r"excludes"], case, "--start-from", source, "--resume", branch)
    return (f"--start-from: a viscous branch from t = 0.002 s starts its series at step "
            f"{steps + 1}; other particles are refused (exit 2)")


def test_check_prints_zone_resistance(cli):
    """`porosph check` prints each zone's resistance per unit superficial velocity: for the
    engelund closure nu/Kp = alpha (1-n)^2 nu / (n^3 d50^2), Cf/sqrt(Kp) = beta (1-n) / (n^3 d50)
    (van Gent 1995), computed here by hand; zones of porosity 1 print nothing."""
    n, d50, alpha, beta, nu = 0.49, 0.0159, 50.0, 2.0, 1.0e-6
    text = TANK.replace("time: {end: 0.004}", f"""time: {{end: 0.004}}
porous:
  - box: {{min: [0.02, 0], max: [0.06, 0.05]}}
    porosity: {n}
    d50: {d50}
    closure: engelund
    alpha: {alpha}
    beta: {beta}
  - box: {{min: [0.07, 0], max: [0.09, 0.05]}}
    porosity: 1.0
    d50: {d50}
""")
    f = cli.case("check_zone", text)
    p = subprocess.run([cli.porosph, "check", str(f)], cwd=cli.scratch, capture_output=True,
                       text=True, timeout=60)
    check(p.returncode == 0, f"porosph check: exit {p.returncode}\n{p.stderr}")
    lines = re.findall(r"porous zone (\d+): n = ([0-9.]+), .*nu/Kp = ([0-9.e+-]+) 1/s, "
                       r"Cf/sqrt\(Kp\) = ([0-9.e+-]+) 1/m", p.stdout)
    check(len(lines) == 1 and lines[0][0] == "0", f"porosph check: zone lines {lines}\n{p.stdout}")
    linear = alpha * (1 - n) ** 2 * nu / (n ** 3 * d50 ** 2)
    quadratic = beta * (1 - n) / (n ** 3 * d50)
    got_linear, got_quadratic = float(lines[0][2]), float(lines[0][3])
    check(abs(got_linear / linear - 1) < 1e-3 and abs(got_quadratic / quadratic - 1) < 1e-3,
          f"porosph check: nu/Kp {got_linear} (want {linear:.4g}), Cf/sqrt(Kp) {got_quadratic} "
          f"(want {quadratic:.4g})")
    return (f"check prints the zone resistance: nu/Kp {got_linear} 1/s, Cf/sqrt(Kp) "
            f"{got_quadratic} 1/m (by hand {linear:.4g}, {quadratic:.4g})")


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    scratch = pathlib.Path(argv[2]).resolve()
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    cli = Cli(pathlib.Path(argv[1]).resolve(), scratch)
    lines = [t(cli) for t in (test_existing_output_is_not_overwritten, test_unwritable_output,
                              test_instabilities, test_sigint_then_resume, test_resume_refusals,
                              test_start_from_another_run, test_check_prints_zone_resistance)]
    print("cli_reliability: OK\n" + "\n".join(lines))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except CheckFailed as e:
        print(f"cli_reliability: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
