"""The inflow of a flume run over time, from OUT/timeseries.csv and OUT/case.resolved.yaml.

A run with flow.damping_zone writes per step `inflow_u`, the depth-averaged U leaving the zone,
and `inflow_rms_deviation`, the RMS of U - u_t(y) over the same strip (docs/case-format.md). Issue
4 asks that after spin-up the inflow stay within 2 % of the zone's velocity U0; the measure is the
1 s mean: the dt-weighted mean over each whole second (s, s + 1], so that it is the time average
however the step varies. `held_from` is the start of the earliest window from which every later
window is within the 2 %: the time the current settled, after a seiche for instance.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

#: The band the 1 s means must stay in, relative to U0 (issue 4, item 1).
HOLD = 0.02


class InflowError(ValueError):
    """The folder has no inflow to measure (no damping zone, no timeseries, no whole window)."""


@dataclass
class Window:
    start: float          # s: the window is (start, start + 1]
    u_mean: float         # dt-weighted mean of inflow_u [m/s]
    deviation: float      # u_mean / U0 - 1 [-]
    profile_rms: float    # dt-weighted mean of inflow_rms_deviation [m/s] (NaN without it)


@dataclass
class Inflow:
    target: float                 # U0 [m/s]
    spin_up: float                # flow.damping_zone.spin_up [s]
    t0: float                     # the windows span (t0, t1]
    t1: float
    windows: list = field(default_factory=list)
    max_deviation: float = math.nan   # largest |deviation| of a window
    max_window: float = math.nan      # its start [s]
    beyond: int = 0                   # windows with |deviation| > HOLD
    rms_deviation: float = math.nan   # RMS of the windows' deviations from U0 [-] (the margin: a
                                      # window beyond HOLD is a HOLD / rms_deviation sigma event)
    held_from: float = math.nan       # earliest start after which all windows hold HOLD (NaN: the last does not)
    u_mean: float = math.nan          # dt-weighted mean over all windows [m/s]
    profile_rms_mean: float = math.nan
    volume_change: float = math.nan   # fluid_volume last / first - 1 over the whole run [-]
    steps: int = 0
    end_time: float = math.nan        # the run's last t [s]
    # the per-step series, for the figure
    t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    u: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    profile_rms: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def metrics(self):
        """A JSON-friendly dict (the series left out)."""
        keys = ("target", "spin_up", "t0", "t1", "max_deviation", "max_window", "beyond",
                "rms_deviation",
                "held_from", "u_mean", "profile_rms_mean", "volume_change", "steps", "end_time")
        d = {k: getattr(self, k) for k in keys}
        d["windows"] = len(self.windows)
        d["hold"] = HOLD
        return d


def one_second_means(t, dt, u, t0, t1):
    """[(s, mean)] of the dt-weighted means of u over the steps ending in (s, s + 1], for whole
    seconds s with t0 <= s and s + 1 <= t1."""
    rows = []
    for s in range(int(math.ceil(t0 - 1e-9)), int(math.floor(t1 + 1e-9))):
        m = (t > s + 1e-9) & (t <= s + 1 + 1e-9)
        if m.any():
            rows.append((s, float((u[m] * dt[m]).sum() / dt[m].sum())))
    return rows


def read_inflow(out_dir, t0=None, t1=None, target=None):
    """The Inflow of a run folder over (t0, t1] (defaults: the zone's spin_up and the run's end;
    target defaults to the zone's velocity). Raises InflowError with the reason when there is no
    inflow to measure, OSError when a file cannot be read."""
    out_dir = Path(out_dir)
    ts, case_path = out_dir / "timeseries.csv", out_dir / "case.resolved.yaml"
    try:
        zone = ((yaml.safe_load(case_path.read_text()) or {}).get("flow") or {}).get("damping_zone") or {}
    except yaml.YAMLError as e:
        raise InflowError(f"{case_path}: not readable as YAML ({e})") from e
    try:
        d = np.genfromtxt(ts, delimiter=",", names=True)
    except ValueError as e:
        raise InflowError(f"{ts}: not a readable table ({e})") from e
    names = d.dtype.names or ()
    for col in ("t", "dt", "inflow_u"):
        if col not in names:
            raise InflowError(f"{ts}: no column '{col}' (a run without flow.damping_zone has no inflow)")
    d = np.atleast_1d(d)
    target = target if target is not None else zone.get("velocity")
    if target is None or not float(target) > 0:
        raise InflowError(f"{case_path}: no flow.damping_zone.velocity; give the target")
    target = float(target)
    t, dt, u = d["t"], d["dt"], d["inflow_u"]
    spin_up = float(zone.get("spin_up", 0.0))
    t0 = float(t0) if t0 is not None else spin_up
    t1 = float(t1) if t1 is not None else float(t.max())
    means = one_second_means(t, dt, u, t0, t1)
    if not means:
        raise InflowError(f"{ts}: no whole 1 s window between {t0:g} and {t1:g} s "
                          f"(the run reaches {t.max():g} s)")
    rms = d["inflow_rms_deviation"] if "inflow_rms_deviation" in names else np.full_like(u, np.nan)
    rms_means = dict(one_second_means(t, dt, rms, t0, t1))
    rec = Inflow(target=target, spin_up=spin_up, t0=t0, t1=t1, t=t, u=u, profile_rms=rms,
                 steps=int(d["step"][-1]) if "step" in names else len(t), end_time=float(t.max()))
    rec.windows = [Window(float(s), m, m / target - 1, rms_means.get(s, math.nan)) for s, m in means]
    dev = np.array([abs(w.deviation) for w in rec.windows])
    k = int(np.argmax(dev))
    rec.max_deviation, rec.max_window = float(dev[k]), rec.windows[k].start
    rec.beyond = int((dev > HOLD).sum())
    rec.rms_deviation = float(np.sqrt((dev ** 2).mean()))
    if dev[-1] <= HOLD:
        first = len(dev)
        while first > 0 and dev[first - 1] <= HOLD:
            first -= 1
        rec.held_from = rec.windows[first].start
    inside = (t > rec.windows[0].start + 1e-9) & (t <= rec.windows[-1].start + 1 + 1e-9)
    rec.u_mean = float((u[inside] * dt[inside]).sum() / dt[inside].sum())
    rec.profile_rms_mean = float((rms[inside] * dt[inside]).sum() / dt[inside].sum())
    if "fluid_volume" in names and d["fluid_volume"][0] > 0:
        rec.volume_change = float(d["fluid_volume"][-1] / d["fluid_volume"][0] - 1)
    return rec
