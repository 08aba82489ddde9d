#!/usr/bin/python3
"""Dam-break surge front of a porosph output folder against Koshizuka & Oka and Martin & Moyce.

Usage:
  /usr/bin/python3 tools/plot_dambreak.py OUTDIR [--dx DX] [--a 0.146] [--tmax 3.0]
                                          [--png FILE] [--csv FILE]

Prints a table of the relative front errors (max and RMS over the reference points with
T* <= tmax), writes the plot Z* vs T* (default OUTDIR/dambreak_front.png) and the error table
(default OUTDIR/dambreak_errors.csv). dx defaults to numerics.dx of OUTDIR/case.resolved.yaml.
The front definition is documented in tools/porosph_post/dambreak.py.
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from porosph_post import dambreak  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outdir", type=Path, help="porosph output folder (with particles.pvd)")
    parser.add_argument("--dx", type=float, default=None,
                        help="particle spacing [m] (default: numerics.dx of case.resolved.yaml)")
    parser.add_argument("--a", type=float, default=dambreak.DEFAULT_COLUMN_WIDTH,
                        help="initial column width [m] (default: %(default)s)")
    parser.add_argument("--tmax", type=float, default=3.0,
                        help="compare up to this T* = t sqrt(2g/a) (default: %(default)s)")
    parser.add_argument("--png", type=Path, default=None,
                        help="plot file (default: OUTDIR/dambreak_front.png)")
    parser.add_argument("--csv", type=Path, default=None,
                        help="error table (default: OUTDIR/dambreak_errors.csv)")
    args = parser.parse_args(argv)

    if not (args.outdir / "particles.pvd").is_file():
        parser.error(f"{args.outdir}: no particles.pvd (not a porosph output folder?)")
    if args.dx is None and not (args.outdir / "case.resolved.yaml").is_file():
        parser.error(f"{args.outdir}: no case.resolved.yaml to read dx from; pass --dx")
    png = args.png or args.outdir / "dambreak_front.png"
    csv_path = args.csv or args.outdir / "dambreak_errors.csv"

    result = dambreak.analyse(args.outdir, dx=args.dx, a=args.a, tmax=args.tmax)
    print(dambreak.format_table(result))
    dambreak.write_error_csv(result, csv_path)
    dambreak.plot(result, png, title=f"Dam break: surge front ({args.outdir.resolve().name})")
    print(f"wrote {png}\nwrote {csv_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
