"""Every shipped case (cases/*.yaml) passes `porosph check`: it parses, its values are in range
and its particles can be built. A case file broken by a renamed key fails here, not in a
user's hands.

Usage: test_shipped_cases.py POROSPH_BINARY CASES_DIR
"""
import pathlib
import subprocess
import sys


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
    if failed:
        sys.exit("test_shipped_cases: FAILED:\n  " + "\n  ".join(failed))
    print(f"test_shipped_cases: {len(cases)} cases pass `porosph check`")


if __name__ == "__main__":
    main()
