"""Every shipped case (cases/*.yaml) passes `porosph check`: it parses, its values are in range
and its particles can be built. A case file broken by a renamed key fails here, not in a
user's hands. And the particle counts that `check` estimates before filling (app/footprint.hpp)
are within 2 % of the counts it then builds, fluid and wall each (docs/reliability.md, Limits).

Usage: test_shipped_cases.py POROSPH_BINARY CASES_DIR
"""
import pathlib
import re
import subprocess
import sys

TOLERANCE = 0.02


def counts(text):
    """(estimated fluid, wall), (built fluid, wall) from the output of `porosph check`."""
    est = re.search(r"estimated before filling: ([0-9,]+) fluid, ([0-9,]+) wall particles", text)
    fluid = re.search(r"^  fluid particles: ([0-9]+)$", text, re.M)
    wall = re.search(r"^  wall particles: +([0-9]+)$", text, re.M)
    if not (est and fluid and wall):
        return None
    return ((int(est.group(1).replace(",", "")), int(est.group(2).replace(",", ""))),
            (int(fluid.group(1)), int(wall.group(1))))


def main():
    binary, cases_dir = sys.argv[1], pathlib.Path(sys.argv[2])
    cases = sorted(cases_dir.glob("*.yaml"))
    if len(cases) < 10:
        sys.exit(f"test_shipped_cases: FAILED: only {len(cases)} cases in {cases_dir}")
    failed = []
    for case in cases:
        r = subprocess.run([binary, "check", str(case)], capture_output=True, text=True)
        if r.returncode != 0:
            failed.append(f"{case.name}: exit {r.returncode}: {r.stderr.strip()[:300]}")
            continue
        c = counts(r.stdout)
        if c is None:
            failed.append(f"{case.name}: no estimate or counts in:\n{r.stdout}")
            continue
        (ef, ew), (bf, bw) = c
        worst = max(abs(ef - bf) / bf, abs(ew - bw) / max(bw, 1))
        print(f"  {case.name}: estimated {ef} fluid, {ew} wall; built {bf}, {bw} "
              f"(off by {100 * worst:.2f} %)")
        if worst > TOLERANCE:
            failed.append(f"{case.name}: estimate {ef} fluid, {ew} wall vs built {bf}, {bw}")
    if failed:
        sys.exit("test_shipped_cases: FAILED:\n  " + "\n  ".join(failed))
    print(f"test_shipped_cases: {len(cases)} cases pass `porosph check`, their estimates within "
          f"{100 * TOLERANCE:.0f} % of their counts")


if __name__ == "__main__":
    main()
