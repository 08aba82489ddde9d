#!/usr/bin/python3
"""The inflow of a flume run over time: 1 s means of the depth-averaged inflow velocity.

    /usr/bin/python3 tools/inflow.py OUT [--from T0] [--to T1] [--target U0] [--csv FILE]

Reads OUT/timeseries.csv (columns t, dt, inflow_u, inflow_rms_deviation, fluid_volume, step,
ppe_iterations) and OUT/case.resolved.yaml (the damping zone's target `velocity` and `spin_up`).
The 1 s windows are (s, s + 1] for whole seconds s from T0 (default: the zone's spin_up) to T1
(default: the run's end); each window's mean is weighted by the steps' dt, so it is the time
average of the inflow over the window however the step size varies. Prints the largest deviation
of a window's mean from the target (issue 4 asks 2 %), the RMS of the windows' deviations
from it (the margin to 2 %), the time from which every window holds
2 %, the mean over T0-T1, the volume change and the steps; --csv writes every window's mean.
Exit 2 on a folder without a damping zone's inflow column. The solver's summary.json has the
same figure over its own windows from spin_up (`inflow.max_abs_deviation_1s_mean`); this tool
gives it from any T0, e.g. after a seiche. tools/post_flume.py puts the same in its summary
(porosph_post/inflow.py).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from porosph_post import inflow  # noqa: E402
from porosph_post.tables import write_csv  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(prog="inflow", description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=Path, help="porosph output folder")
    p.add_argument("--from", dest="t0", type=float, help="start of the first window [s] (default spin_up)")
    p.add_argument("--to", dest="t1", type=float, help="end of the last window [s] (default the run's end)")
    p.add_argument("--target", type=float, help="target velocity [m/s] (default the zone's velocity)")
    p.add_argument("--csv", type=Path, help="write every window's mean here")
    a = p.parse_args(argv)
    try:
        rec = inflow.read_inflow(a.out, a.t0, a.t1, a.target)
    except (OSError, inflow.InflowError) as e:
        print(f"inflow: error: {e}", file=sys.stderr)
        return 2
    w = rec.windows
    k = next(i for i, x in enumerate(w) if x.start == rec.max_window)
    print(f"inflow: {a.out}: {len(w)} windows of 1 s from {w[0].start:g} to {w[-1].start + 1:g} s; "
          f"largest deviation of a 1 s mean from U0 = {rec.target:g} m/s: {100 * rec.max_deviation:.2f} % "
          f"({w[k].start:g}-{w[k].start + 1:g} s, {w[k].u_mean:.4f} m/s); mean {rec.u_mean:.4f} m/s")
    print(f"inflow: RMS deviation of the 1 s means from U0: {100 * rec.rms_deviation:.2f} %")
    over = [x for x in w if abs(x.deviation) > inflow.HOLD]
    print(f"inflow: windows beyond 2 %: {len(over)}" +
          ("" if not over else " (" + ", ".join(f"{x.start:g}-{x.start + 1:g} s: {x.u_mean:.4f}"
                                               for x in over[:10]) +
           (", ..." if len(over) > 10 else "") + ")"))
    held = (f"every window from {rec.held_from:g} s on" if np.isfinite(rec.held_from)
            else "not the last window")
    print(f"inflow: within 2 %: {held}; inlet profile RMS deviation {rec.profile_rms_mean:.4g} m/s (mean)")
    if np.isfinite(rec.volume_change):
        print(f"inflow: run to {rec.end_time:g} s in {rec.steps} steps; volume change "
              f"{100 * rec.volume_change:+.2f} %")
    if a.csv:
        write_csv(a.csv, ["t_start", "t_end", "inflow_u_mean", "deviation", "profile_rms_mean"],
                  [[x.start, x.start + 1, x.u_mean, x.deviation, x.profile_rms] for x in w])
    return 0


if __name__ == "__main__":
    sys.exit(main())
