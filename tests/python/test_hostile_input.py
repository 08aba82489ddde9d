#!/usr/bin/python3
"""Wrong, huge and hostile input through the binary (docs/reliability.md, "Limits" and
"Hardened input"): every file of the fuzz corpus, absurd spacings, the memory and particle
limits, polygons that are not simple, a file too large to be a case, deep nesting. Each is
refused with exit 2 and a message naming the file and the key (or accepted, for the corpus's
valid cases); "unexpected error" is never printed; a refused `run` writes nothing. And the
memory estimate of `check` is above the peak resident memory of a short run, within a factor 2.

Usage (as ctest runs it): test_hostile_input.py <porosph-binary> <source-dir> <scratch-dir>
                                                  [--sanitized]
--sanitized (make test-asan): the binary's peak RSS is not compared with the estimate, which is
for the release build (AddressSanitizer's shadow memory and redzones take some 3 times more).
"""

import pathlib
import re
import resource
import shutil
import subprocess
import sys

DAMBREAK = "cases/dambreak.yaml"
# Where the memory limit comes from (app/footprint.cpp, available_memory): the least of these.
ROOM = (r"(MemAvailable in /proc/meminfo|the room under this cgroup's memory\.max|"
        r"the address-space limit \(ulimit -v\))")


class CheckFailed(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise CheckFailed(msg)


class Cli:
    def __init__(self, porosph, source, scratch):
        self.porosph = str(porosph)
        self.source = source
        self.scratch = scratch

    def call(self, *args, timeout=60):
        p = subprocess.run([self.porosph, *map(str, args)], cwd=self.scratch, capture_output=True,
                           text=True, errors="replace", timeout=timeout)
        return p.returncode, p.stdout, p.stderr

    def refused(self, what, parts, *args):
        """`porosph ARGS` exits 2 with every regex of `parts` in its message."""
        rc, _, err = self.call(*args)
        check(rc == 2, f"{what}: exit {rc}, expected 2\n{err}")
        check(err.startswith("porosph: error: "), f"{what}: message format:\n{err}")
        check("unexpected error" not in err, f"{what}: unexpected error:\n{err}")
        for part in parts:
            check(re.search(part, err), f"{what}: /{part}/ not in the message:\n{err}")
        return err

    def case(self, name, text):
        f = self.scratch / name
        f.write_text(text)
        return f

    def dambreak_with(self, name, dx):
        text = (self.source / DAMBREAK).read_text()
        text, n = re.subn(r"(?m)^  dx: .*$", f"  dx: {dx}", text)
        check(n == 1, "dambreak.yaml has no `  dx:` line")
        return self.case(name, text)


def corpus_never_unexpected(cli):
    """Every corpus file: accepted (exit 0) or refused with a message naming it (exit 2)."""
    files = sorted((cli.source / "tests/fuzz/corpus").iterdir())
    check(len(files) >= 10, f"only {len(files)} corpus files")
    counts = {0: 0, 2: 0}
    for f in files:
        rc, _, err = cli.call("check", f)
        check(rc in (0, 2), f"corpus {f.name}: exit {rc}\n{err}")
        check("unexpected error" not in err, f"corpus {f.name}: unexpected error:\n{err}")
        if rc == 2:
            check(err.startswith(f"porosph: error: {f}"), f"corpus {f.name}: message:\n{err}")
            check(err.endswith("\n") and err[:-1].isprintable(),
                  f"corpus {f.name}: the message quotes unprintable bytes:\n{err!r}")
        counts[rc] += 1
    check(counts[0] >= 4 and counts[2] >= 6, f"corpus outcomes {counts}")
    print(f"  corpus: {counts[0]} accepted, {counts[2]} refused, of {len(files)}")


def absurd_spacings(cli):
    """The issue's typos: refused at once, naming numerics.dx, its line, the estimate and the
    limit; a refused run creates no output folder."""
    # The line of numerics.dx in cases/dambreak.yaml, which dambreak_with keeps.
    dx_line = next(k for k, line in enumerate((cli.source / DAMBREAK).read_text().splitlines(), 1)
                   if line.startswith("  dx: "))
    for dx, estimate in (("1.0e-5", r"426,927,218 particles \(426,320,000 fluid, 607,218 wall\)"),
                         ("1.0e-9", r"4\.26e\+16 particles"), ("1e-300", r"particles")):
        f = cli.dambreak_with(f"dx_{dx}.yaml", dx)
        for cmd in ("check", "run"):
            out = cli.scratch / f"out_{dx}_{cmd}"
            args = (cmd, f) if cmd == "check" else (cmd, f, "--out", out, "--quiet")
            err = cli.refused(f"{cmd} dx {dx}", [rf"{f}:{dx_line}: numerics\.dx: ", estimate,
                                                 r"more than the limit of [0-9.]+ [GM]iB "
                                                 rf"\({ROOM}\)"], *args)
            check(not out.exists(), f"run dx {dx}: {out} was created")
            check(len(err) < 600, f"dx {dx}: message of {len(err)} characters")
    # the same case at its own dx passes, and the limits of the command line refuse it
    rc, out, err = cli.call("check", cli.source / DAMBREAK)
    check(rc == 0, f"check dambreak: exit {rc}\n{err}")
    m = re.search(r"estimated before filling: 800 fluid, 846 wall particles; memory of a run "
                  rf"([0-9.]+) MiB \(limit [0-9.]+ [GM]iB, {ROOM}\)", out)
    check(m, f"check dambreak: no estimate line:\n{out}")
    # 32 MiB at start and 4000 B per particle (app/footprint.hpp)
    check(abs(float(m.group(1)) - (32 + 1646 * 4000 / 2**20)) < 0.1,
          f"dambreak estimate {m.group(1)} MiB")
    cli.refused("--max-particles", [r"numerics\.dx: 0\.0073 m gives an estimated 1,646 particles "
                                    r"\(800 fluid, 846 wall\), more than --max-particles 1,000"],
                "check", cli.source / DAMBREAK, "--max-particles", "1000")
    cli.refused("--max-memory", [r"need an estimated 3[0-9.]+ MiB", r"limit of 20\.0 MiB "
                                 r"\(--max-memory\)"],
                "check", cli.source / DAMBREAK, "--max-memory", "20M")
    out = cli.scratch / "out_limit"
    cli.refused("run --max-memory", [r"\(--max-memory\)"], "run", cli.source / DAMBREAK,
                "--out", out, "--max-memory", "0.01G", "--quiet")
    check(not out.exists(), f"run --max-memory: {out} was created")
    cli.refused("bad --max-memory", [r"--max-memory: expected a size such as 4G"],
                "check", cli.source / DAMBREAK, "--max-memory", "lots")
    rc, _, err = cli.call("check", cli.source / DAMBREAK, "--max-memory", "1T")
    check(rc == 0, f"--max-memory 1T: exit {rc}\n{err}")


BOW_TIE = """\
domain: {min: [0, 0], max: [1, 1]}
numerics: {dx: 0.02}
time: {end: 0.1}
fluid:
  - polygon: [[0.1, 0.1], [0.5, 0.5], [0.5, 0.1], [0.1, 0.3]]
"""


def polygons(cli):
    f = cli.case("bow_tie.yaml", BOW_TIE)
    cli.refused("bow-tie", [rf"^porosph: error: {f}:5: fluid\[0\]\.polygon: is not a simple "
                            r"polygon: edges \[0\]-\[1\] \(\[0\.1, 0\.1\] to \[0\.5, 0\.5\]\) and "
                            r"\[2\]-\[3\] \(\[0\.5, 0\.1\] to \[0\.1, 0\.3\]\) cross at"],
                "check", f)


def huge_and_deep(cli):
    big = cli.scratch / "huge.yaml"
    with big.open("w") as out:
        out.write("name: huge\nfluid:\n")
        line = "  - {box: {min: [0, 0], max: [1, 1]}}\n"
        out.write(line * (5 * 2**20 // len(line)))
    cli.refused("huge file", [rf"{big}: the case file has [0-9]+ bytes, more than the 2097152"],
                "check", big)
    deep = cli.case("deep.yaml", "numerics: " + "[" * 100000 + "]" * 100000 + "\n")
    cli.refused("deep nesting", [rf"{deep}"], "check", deep)
    aliases = cli.case("aliases.yaml", "a: &a [1, 2]\nb: &b [*a, *a, *a, *a]\nc: [*b, *b, *b]\n"
                                       "numerics: *a\n")
    cli.refused("aliases", [rf"{aliases}:1: a: unknown key"], "check", aliases)
    binary = cli.scratch / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 8)
    err = cli.refused("binary", [rf"{binary}:1: the top level must be a map"], "check", binary)
    check(len(err) < 300 and err.isprintable() is False and err[:-1].isprintable(),
          f"binary: the message quotes the bytes raw:\n{err!r}")


def memory_estimate_bounds_the_run(cli):
    """Ten steps of the dam break at dx 0.002 (12,812 particles): its peak RSS lies below the
    estimate `check` printed, and above half of it."""
    f = cli.dambreak_with("dambreak_dx002.yaml", "0.002")
    rc, out, err = cli.call("check", f)
    check(rc == 0, f"check dx 0.002: exit {rc}\n{err}")
    m = re.search(r"memory of a run ([0-9.]+) MiB", out)
    check(m, f"no estimate:\n{out}")
    estimate = float(m.group(1)) * 2**20
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rc, _, err = cli.call("run", f, "--out", cli.scratch / "out_rss", "--end-time", "0.01",
                          "--quiet", "--threads", "1", timeout=300)
    check(rc == 0, f"run dx 0.002: exit {rc}\n{err}")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # kB on Linux
    check(peak > before * 1024, "the run's peak RSS is not above the earlier children's")
    check(0.5 * estimate < peak < estimate,
          f"peak RSS {peak / 2**20:.1f} MiB vs estimate {estimate / 2**20:.1f} MiB")
    print(f"  dx 0.002: peak RSS {peak / 2**20:.1f} MiB, estimate {estimate / 2**20:.1f} MiB")


def long_runs_and_many_outputs(cli):
    """time.end and the intervals: records held in memory and output written, estimated before
    anything runs; the refusals name the key and its line, and write nothing."""
    f = cli.case("end_typo.yaml", (cli.source / DAMBREAK).read_text().replace(
        "time: {end: 0.4}", "time: {end: 1.0e+9}"))
    check("1.0e+9" in f.read_text(), "dambreak.yaml has no `time: {end: 0.4}`")
    cli.refused("time.end 1e9", [rf"{f}:[0-9]+: time\.end: 1e\+09 s in steps of at most 0\.001 s",
                                 r"at least 1e\+12 steps", r"more than the limit of"], "check", f)
    text = (cli.source / DAMBREAK).read_text()
    check("interval: 0.01}" in text, "dambreak.yaml has no `interval: 0.01}`")
    f = cli.case("interval_typo.yaml", text.replace("interval: 0.01}", "interval: 1.0e-8}"))
    out = cli.scratch / "out_interval"
    cli.refused("output.interval 1e-8", [rf"{f}:[0-9]+: output\.interval: 1e-08 s up to "
                                         r"time\.end 0\.4 s gives 40,000,001 snapshots of 800 fluid "
                                           r"particles: an estimated [0-9.]+ GiB written to "
                                           rf"'{out}', more than the [0-9.]+ [GMT]iB free there"],
                "run", f, "--out", out, "--quiet")
    check(not out.exists(), f"{out} was created")
    cli.refused("--max-disk", [r"more than the limit of 1\.0 MiB \(--max-disk\)"],
                "run", cli.source / DAMBREAK, "--out", out, "--max-disk", "1M", "--quiet")
    check(not out.exists(), f"{out} was created")


def disk_estimate_bounds_the_output(cli):
    """A short run of the dam break at dx 0.004 with 5 snapshots: the bytes it writes lie below
    the estimate `check` printed, and above a third of it."""
    text = cli.dambreak_with("disk.yaml", "0.004").read_text()
    f = cli.case("disk.yaml", text.replace("time: {end: 0.4}", "time: {end: 0.01}")
                 .replace("interval: 0.01}", "interval: 0.0025}"))
    rc, out, err = cli.call("check", f)
    check(rc == 0, f"check disk.yaml: exit {rc}\n{err}")
    m = re.search(r"estimated output: 5 snapshots, at least 10 steps, ([0-9.]+) MiB written", out)
    check(m, f"no output estimate:\n{out}")
    estimate = float(m.group(1)) * 2**20
    folder = cli.scratch / "out_disk"
    rc, _, err = cli.call("run", f, "--out", folder, "--quiet", "--threads", "1", timeout=300)
    check(rc == 0, f"run disk.yaml: exit {rc}\n{err}")
    written = sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())
    check(estimate / 3 < written < estimate,
          f"wrote {written / 2**20:.2f} MiB, estimate {estimate / 2**20:.2f} MiB")
    print(f"  dx 0.004, 5 snapshots: wrote {written / 2**20:.2f} MiB, estimate "
          f"{estimate / 2**20:.2f} MiB")


def main():
    porosph, source, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    sanitized = "--sanitized" in sys.argv[4:]
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    cli = Cli(porosph, source, scratch)
    # the run first: the peak RSS of this script's children is then its own
    checks = [corpus_never_unexpected, absurd_spacings, polygons, huge_and_deep,
              long_runs_and_many_outputs, disk_estimate_bounds_the_output]
    if not sanitized:
        checks.insert(0, memory_estimate_bounds_the_run)
    try:
        for c in checks:
            c(cli)
            print(f"ok: {c.__name__}")
    except CheckFailed as e:
        print(f"test_hostile_input: FAILED: {e}")
        sys.exit(1)
    print("test_hostile_input: all checks passed")


if __name__ == "__main__":
    main()
