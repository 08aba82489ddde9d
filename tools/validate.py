#!/usr/bin/python3
"""`make validate`: run the validation cases with porosph, post-process them, judge the targets.

Usage:
  /usr/bin/python3 tools/validate.py [--porosph build/bin/porosph] [--results validation-results]
                                     [--case NAME ...] [--threads N] [--post-only] [--list]

For each case in CASES: `porosph run CASE.yaml --out RESULTS/<name>/run --overwrite --quiet`
(log in RESULTS/<name>/porosph.log), then the case's post-processing, which writes
RESULTS/<name>/<name>.png and RESULTS/<name>/<name>_errors.csv and returns its metrics. At the end
RESULTS/summary.md holds a table (case, metric, value, target, pass/fail) and the figures.
Exit status: 0 if every target is met, 1 if one is missed (or a run failed), 2 on usage errors.

Adding a case: write a post-processing function `post_xxx(case, run_dir, case_dir) -> PostResult`
and append a `ValidationCase(name, case file, post_xxx, description)` to CASES.
"""

import argparse
import json
import math
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, List, Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))

from porosph_post import channel  # noqa: E402
from porosph_post import dambreak  # noqa: E402
from porosph_post import porous_dambreak  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parents[1]


# --- the framework --------------------------------------------------------------------------------


@dataclass
class Metric:
    """One number a case is judged by. passed is None for metrics reported without a target."""

    name: str
    value: str  # formatted for the table
    target: str = "-"
    passed: Optional[bool] = None


@dataclass
class PostResult:
    """What a case's post-processing returns: its metrics and the figures it wrote."""

    metrics: List[Metric] = field(default_factory=list)
    figures: List[Path] = field(default_factory=list)
    tables: List[Path] = field(default_factory=list)


@dataclass
class ValidationCase:
    """A validation case: a case file run by porosph and a post-processing function.

    post(case, run_dir, case_dir) reads the output folder run_dir, writes its figure and table into
    case_dir (RESULTS/<name>/<name>.png, <name>_errors.csv) and returns a PostResult.
    """

    name: str
    case_file: str  # relative to the repository root
    post: Callable[["ValidationCase", Path, Path], PostResult]
    description: str = ""
    options: dict = field(default_factory=dict)  # parameters for post (targets, limits)
    # A variant of case_file: derive(case dict) -> case dict, written to RESULTS/<name>/case.yaml
    # and run instead of case_file (e.g. a flume case with its current switched off).
    derive: Optional[Callable[[dict], dict]] = None

    def load(self):
        """The case dict that is run: case_file, through derive if the case has one."""
        import yaml  # Debian's python3-yaml

        case = yaml.safe_load((REPO_ROOT / self.case_file).read_text())
        return self.derive(case) if self.derive else case


# --- post-processing functions --------------------------------------------------------------------


def post_dambreak(case, run_dir, case_dir):
    """Surge front against Koshizuka & Oka (target) and Martin & Moyce (reported)."""
    opts = case.options
    tmax, target = opts.get("tmax", 3.0), opts.get("max_rel_error", 0.10)
    result = dambreak.analyse(run_dir, a=opts.get("a", dambreak.DEFAULT_COLUMN_WIDTH), tmax=tmax)
    print(dambreak.format_table(result))
    png, csv_path = case_dir / f"{case.name}.png", case_dir / f"{case.name}_errors.csv"
    dambreak.plot(result, png, title=f"Dam break: surge front ({case.name})")
    dambreak.write_error_csv(result, csv_path)

    ko = result.comparisons["koshizuka_oka_1996"]
    total = len(ko.rel_error) + ko.uncovered
    metrics = [
        Metric(f"K&O reference points covered (T* <= {tmax:g})", f"{len(ko.rel_error)}/{total}",
               "all", ko.uncovered == 0 and total > 0),
        Metric(f"max rel. front error vs K&O (T* <= {tmax:g})", _pct(ko.max_error),
               f"< {100 * target:g} %, all points",
               ko.uncovered == 0 and not math.isnan(ko.max_error) and ko.max_error < target),
        Metric(f"RMS rel. front error vs K&O (T* <= {tmax:g})", _pct(ko.rms_error)),
    ]
    for name, c in result.comparisons.items():
        if name != "koshizuka_oka_1996":
            metrics.append(Metric(f"max rel. front error vs {c.label} (T* <= {tmax:g})",
                                  f"{_pct(c.max_error)} ({len(c.rel_error)} pts)"))
    return PostResult(metrics, [png], [csv_path])


def post_porous_dambreak(case, run_dir, case_dir):
    """Free surface vs Liu et al. (1999): RMS of eta per measurement time, target 10 % of h0
    (reported against the target without judging it when the case's option "judged" is False)."""
    target = case.options.get("max_rms_over_h0", 0.10)
    judged = case.options.get("judged", True)
    result = porous_dambreak.analyse(run_dir)
    print(porous_dambreak.format_table(result))
    png = case_dir / f"{case.name}.png"
    csv_path = case_dir / f"{case.name}_errors.csv"
    porous_dambreak.plot(result, png, title=f"{case.name}: free surface vs Liu et al. (1999)")
    porous_dambreak.write_error_csv(result, csv_path)
    metrics = []
    for c in result.comparisons:
        rel = c.rms / porous_dambreak.RESERVOIR_DEPTH
        metrics.append(Metric(f"RMS eta error / h0 at t = {c.t:.2f} s ({len(c.x)} pts)",
                              f"{_pct(rel)} (outside the dam "
                              f"{_pct(c.rms_outside_dam / porous_dambreak.RESERVOIR_DEPTH)})",
                              f"< {_pct(target)}" if judged else f"(< {_pct(target)}, not judged)",
                              (rel < target) if judged else None))
        metrics.append(Metric(f"surface at the left wall - measured, t = {c.t:.2f} s",
                              f"{100 * c.wall_error:+.2f} cm",
                              "within 1 cm" if judged else "(within 1 cm, not judged)",
                              (abs(c.wall_error) < 0.01) if judged else None))
    for t in result.missing:
        metrics.append(Metric(f"RMS eta error / h0 at t = {t:.2f} s", "not covered by the run",
                              f"< {_pct(target)}", False if judged else None))
    return PostResult(metrics, [png], [csv_path])


def post_dambreak_dualsphysics(case, run_dir, case_dir):
    """Surge front of the 4 m x 3 m dam break against DualSPHysics 5.4 at the same dx
    (shared/validation/dambreak, code to code): the relative difference at each of its times."""
    import numpy as np  # Debian's python3-numpy

    target = case.options.get("max_rel_difference", 0.02)
    ref_path = dambreak.DEFAULT_REFERENCE_DIR / "dualsphysics54_dambreak_4x3_dp001_front.csv"
    ref = np.genfromtxt(ref_path, delimiter=",", names=True)
    series = dambreak.front_series(run_dir, dx=case.options.get("dx", 0.01), x_wall=0.0)
    rows, worst = [], 0.0
    for t_ref, x_ref in zip(ref["t_s"], ref["front_x_m"]):
        if t_ref <= 0:
            continue
        k = np.flatnonzero(np.isclose(series.t, t_ref, atol=1e-6))
        if k.size == 0:
            rows.append((t_ref, x_ref, float("nan"), float("nan")))
            worst = float("inf")
            continue
        x = float(series.z[k[0]])
        rel = abs(x - x_ref) / x_ref
        worst = max(worst, rel)
        rows.append((t_ref, x_ref, x, rel))
    csv_path = case_dir / f"{case.name}_errors.csv"
    with open(csv_path, "w") as f:
        f.write("t_s,front_dualsphysics_m,front_porosph_m,rel_difference\n")
        for r in rows:
            f.write(f"{r[0]:.4f},{r[1]:.4f},{r[2]:.4f},{r[3]:.5f}\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    png = case_dir / f"{case.name}.png"
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ref["t_s"], ref["front_x_m"], "ks", label="DualSPHysics 5.4, dp = 0.01 m")
    ax.plot(series.t, series.z, "r-", label="porosph")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("front x [m]")
    ax.legend()
    ax.set_title(f"{case.name}: surge front, code to code")
    _save_figure(fig, png)
    for r in rows:
        print(f"  t = {r[0]:.2f} s: DualSPHysics {r[1]:.4f} m, porosph {r[2]:.4f} m ({100 * r[3]:.2f} %)")
    metrics = [Metric(f"max rel. front difference vs DualSPHysics ({len(rows)} times)",
                      _pct(worst), f"< {_pct(target)}", worst < target)]
    return PostResult(metrics, [png], [csv_path])


def post_still_water(case, run_dir, case_dir):
    """A flume case with its current off: max speed, bed pressure (inside the block too) and
    volume against the limits of issue 28 item 5."""
    spec = case.load()
    r = channel.still_water(run_dir, spec)
    csv_path = case_dir / f"{case.name}_errors.csv"
    csv_path.write_text("max_speed_m_s,speed_over_sqrt_gH,bed_error,bed_error_porous,volume_error,"
                        "flags_initial,flags_min,flags_max\n"
                        f"{r['max_speed']:.4e},{r['speed_ratio']:.4e},{r['bed_error']:.5f},"
                        f"{r['bed_error_porous']:.5f},{r['volume_error']:.6f},"
                        f"{r['flags'][0]},{r['flags'][1]},{r['flags'][2]}\n")
    print(f"  max speed {r['max_speed']:.3e} m/s ({r['speed_ratio']:.2e} sqrt(gH)); bed within "
          f"{100 * r['bed_error']:.3f} % (in the block {100 * r['bed_error_porous']:.3f} %); "
          f"volume {100 * r['volume_error']:.4f} %; surface flags {r['flags']}")
    metrics = [
        Metric("max speed / sqrt(g H)", f"{r['speed_ratio']:.2e}", "< 1e-3", r["speed_ratio"] < 1e-3),
        Metric("bed pressure / (rho0 g H) - 1, worst frame", _pct(r["bed_error"]), "< 1.00 %",
               r["bed_error"] < 0.01),
        Metric("volume |V / V0 - 1|, worst step", _pct(r["volume_error"]), "< 0.10 %",
               r["volume_error"] < 0.001),
    ]
    if not math.isnan(r["bed_error_porous"]):
        metrics.append(Metric("bed pressure inside the block / (rho0 g H) - 1",
                              _pct(r["bed_error_porous"]), "< 1.00 %",
                              r["bed_error_porous"] < 0.01))
    return PostResult(metrics, [], [csv_path])


def post_inviscid_current(case, run_dir, case_dir):
    """A uniform current with no viscosity: the mean velocity's loss over the run and the largest
    |u - U| (issue 28 item 5: under 1 % and 5 % of U)."""
    u0 = case.options["u0"]
    r = channel.current(run_dir, u0)
    csv_path = case_dir / f"{case.name}_errors.csv"
    csv_path.write_text("t_end_s,mean_velocity_loss,max_deviation_over_U\n"
                        f"{r['t_end']:.3f},{r['loss']:.6f},{r['max_deviation']:.5f}\n")
    print(f"  mean velocity lost {100 * r['loss']:.4f} % in {r['t_end']:g} s; max |u - U| "
          f"{100 * r['max_deviation']:.3f} % of U")
    return PostResult([
        Metric(f"mean velocity loss over {r['t_end']:g} s", _pct(r["loss"]), "< 1.00 %",
               r["loss"] < 0.01),
        Metric("max |u - U| / U", _pct(r["max_deviation"]), "< 5.00 %", r["max_deviation"] < 0.05),
    ], [], [csv_path])


def post_open_channel(case, run_dir, case_dir):
    """The verification flume without its block: the approach profile against the zone's target
    and the drive against the bed friction of a smooth channel (both judged)."""
    spec = case.load()
    section = case.options.get("section", "xh-1.40")
    r = channel.open_channel(run_dir, spec, section)
    csv_path = case_dir / f"{case.name}_profile.csv"
    with open(csv_path, "w") as f:
        f.write("y_m,U_mean_m_s,U_target_m_s\n")
        for y, u in zip(r["y"], r["u"]):
            f.write(f"{y:.4f},{u:.5f},{r['u0']:.5f}\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    png = case_dir / f"{case.name}.png"
    fig, ax = plt.subplots(figsize=(4, 5))
    ax.plot(r["u"], r["y"], "r.-", label=f"porosph, mean at {section}")
    ax.axvline(r["u0"], color="k", ls="--", label="zone target")
    ax.set_xlabel("U [m/s]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8)
    ax.set_title(case.name, fontsize=9)
    _save_figure(fig, png)
    print(f"  profile at {section}: RMS {100 * r['rms']:.2f} % of U0; drive "
          f"{r['drive_mean']:.3e} m/s^2 against the smooth bed's {r['bed_friction']:.3e} "
          f"({r['ratio']:.2f}x)")
    return PostResult([
        Metric(f"RMS of the mean profile at {section} - target, over U0", _pct(r["rms"]),
               "< 10.00 %", r["rms"] < 0.10),
        Metric("drive mean acceleration / smooth-bed friction (Blasius)",
               f"{r['ratio']:.2f} ({r['drive_mean']:.3e} / {r['bed_friction']:.3e} m/s^2)",
               "0.5 ... 2", 0.5 <= r["ratio"] <= 2.0),
    ], [png], [csv_path])


def post_impact_pressure(case, run_dir, case_dir):
    """Dam-break impact on the opposite wall against Lobovsky et al. (2014), H = 300 mm,
    sensor 2: the first peak of the probe's pressure, a moving mean over `window` seconds,
    judged inside the experiment's 2.5-97.5 % band at its time (both percentile curves
    interpolated there), within t/T in [2, 3] (T = sqrt(H / g)); the unfiltered peak reported."""
    import numpy as np  # Debian's python3-numpy

    H, g = case.options["H"], 9.81
    rho = case.options["rho"]
    window = case.options.get("window", 1.0e-3)
    T = math.sqrt(H / g)
    ref = np.genfromtxt(dambreak.DEFAULT_REFERENCE_DIR / "lobovsky2014_H300_sensor2_percentiles.csv",
                        delimiter=",", skip_header=1)
    d = np.genfromtxt(run_dir / "probes" / "points.csv", delimiter=",", names=True)
    t = d["t"] / T
    p = np.nan_to_num(d[f"{case.options['probe']}_p"]) / (rho * g * H)
    dt = float(np.median(np.diff(d["t"])))
    w = max(1, int(round(window / dt)))
    smooth = np.convolve(p, np.ones(w) / w, mode="same")
    first = (t >= 2.0) & (t <= 3.0)
    k = np.flatnonzero(first)[np.argmax(smooth[first])]
    k_raw = np.flatnonzero(first)[np.argmax(p[first])]
    t_pk, p_pk = float(t[k]), float(smooth[k])
    lo = float(np.interp(t_pk, ref[:, 0], ref[:, 1]))
    hi = float(np.interp(t_pk, ref[:, 0], ref[:, 3]))
    ref_first = (ref[:, 0] >= 2.0) & (ref[:, 0] <= 3.0)
    band_peak = (float(ref[ref_first, 1].max()), float(ref[ref_first, 3].max()))
    inside = lo <= p_pk <= hi
    csv_path = case_dir / f"{case.name}_peak.csv"
    csv_path.write_text(
        "t_over_T_peak,p_peak_over_rhogH,band_low_at_t,band_high_at_t,p_raw_peak,t_raw_peak,"
        "window_s\n"
        f"{t_pk:.4f},{p_pk:.4f},{lo:.4f},{hi:.4f},{float(p[k_raw]):.4f},{float(t[k_raw]):.4f},"
        f"{window:g}\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    png = case_dir / f"{case.name}.png"
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(ref[:, 0], ref[:, 1], ref[:, 3], color="0.8", label="Lobovsky et al. 2.5-97.5 %")
    ax.plot(ref[:, 0], ref[:, 2], "k-", lw=0.8, label="median")
    ax.plot(t, p, color="tab:red", lw=0.3, alpha=0.5, label="porosph, probe")
    ax.plot(t, smooth, color="tab:red", lw=1.2, label=f"porosph, {1e3 * window:g} ms mean")
    ax.plot([t_pk], [p_pk], "bo")
    ax.set_xlim(1.5, 6.0)
    ax.set_ylim(-0.5, 4.0)
    ax.set_xlabel("t / sqrt(H/g)")
    ax.set_ylabel("p / (rho g H)")
    ax.legend(fontsize=7)
    ax.set_title(f"{case.name}: sensor 2 (y = 15 mm)", fontsize=9)
    _save_figure(fig, png)
    print(f"  first peak {p_pk:.3f} rho g H at t/T = {t_pk:.3f} ({1e3 * window:g} ms mean; band there "
          f"{lo:.3f} ... {hi:.3f}; the band's peaks {band_peak[0]:.3f} ... {band_peak[1]:.3f}); "
          f"unfiltered peak {float(p[k_raw]):.3f} at {float(t[k_raw]):.3f}")
    return PostResult([
        Metric(f"first peak ({1e3 * window:g} ms mean) inside the 2.5-97.5 % band at its time",
               f"{p_pk:.3f} at t/T = {t_pk:.3f}", f"{lo:.3f} ... {hi:.3f}", inside),
        Metric("unfiltered probe peak (reported)", f"{float(p[k_raw]):.3f} at t/T = "
               f"{float(t[k_raw]):.3f}"),
    ], [png], [csv_path])


# --- the list of cases ----------------------------------------------------------------------------

# The shipped flume cases, each run with its current switched off (still water, 20 s).
FLUME_CASES = [
    "chan2007_n0349", "chan2007_n0349_dx0104", "chan2007_n0475",
    "flume60_b06_n050", "flume60_b09_n050", "flume60_b12_n0125", "flume60_b12_n025",
    "flume60_b12_n050", "flume60_b12_n050_dx0096", "flume60_b12_n050_dx0104", "flume60_b15_n050",
]

CASES = [
    ValidationCase(
        "dambreak_4x3", "cases/dambreak_4x3.yaml", post_dambreak_dualsphysics,
        "Dam break 1 m x 2 m in a 4 m x 3 m tank, dx = 0.01 m (20,000 fluid particles): surge "
        "front vs DualSPHysics 5.4 at t = 0.05 ... 0.5 s (code to code)",
        {"max_rel_difference": 0.02, "dx": 0.01},
    ),
    ValidationCase(
        "dambreak_fine", "cases/dambreak_fine.yaml", post_dambreak,
        "Dam break a = 0.146 m, dx = a/40: surge front vs Koshizuka & Oka (1996), Martin & Moyce (1952)",
        {"tmax": 3.0, "max_rel_error": 0.10, "a": 0.146},
    ),
    ValidationCase(
        "porous_dambreak_liu1999", "cases/porous_dambreak_liu1999.yaml", post_porous_dambreak,
        "Porous dam break (Liu et al. 1999, crushed rock n = 0.49, d50 = 15.9 mm): free surface "
        "at t = 0.35 ... 1.95 s, RMS per time vs the measurements",
        {"max_rms_over_h0": 0.10},
    ),
    ValidationCase(
        "porous_dambreak_liu1999_fine", "cases/porous_dambreak_liu1999_fine.yaml",
        post_porous_dambreak,
        "The same at dx = 2.5 mm (18,000 fluid particles): the finest resolution run",
        {"max_rms_over_h0": 0.10},
    ),
    ValidationCase(
        "porous_dambreak_liu1999_wu2020", "cases/porous_dambreak_liu1999_wu2020.yaml",
        post_porous_dambreak,
        "The same rock with the paper's closure (Wu et al. 2020 eq. 12): reported, not judged "
        "(docs/decisions/0009-liu-dam-break-closure.md)",
        {"max_rms_over_h0": 0.10, "judged": False},
    ),
    ValidationCase(
        "dambreak_lobovsky2014", "cases/dambreak_lobovsky2014.yaml", post_impact_pressure,
        "Dam break H = 300 mm, dx = 2.5 mm: the impact pressure on the opposite wall 15 mm above "
        "the bed against Lobovsky et al. (2014), sensor 2 (first peak, experiment's 2.5-97.5 % band)",
        {"H": 0.3, "rho": 997.0, "probe": "sensor2", "window": 1.0e-3},
    ),
    ValidationCase(
        "chan2007_without_block", "cases/chan2007_n0349.yaml", post_open_channel,
        "The verification flume without its block, with its zone and drive, 100 s: the mean "
        "profile at X/H = -1.4 against the zone's target, the drive against the bed friction",
        {"section": "xh-1.40"}, derive=channel.derive_without_block,
    ),
    ValidationCase(
        "flume60_inviscid_current", "cases/flume60_b12_n050.yaml", post_inviscid_current,
        "A 1 m/s current over the no-slip bed of the 60 m periodic flume, dx = 0.1 m, no "
        "viscosity, turbulence model, zone or drive, 100 s: it must keep its velocity",
        {"u0": 1.0}, derive=channel.derive_inviscid_current,
    ),
] + [
    ValidationCase(
        f"{name}_still", f"cases/{name}.yaml", post_still_water,
        f"cases/{name}.yaml with its current off (water at rest, no zone, no drive), 20 s",
        derive=channel.derive_still,
    )
    for name in FLUME_CASES
]


# --- running --------------------------------------------------------------------------------------


@dataclass
class CaseOutcome:
    case: ValidationCase
    run_ok: bool
    run_note: str
    seconds: float
    post: Optional[PostResult] = None
    post_error: Optional[str] = None

    @property
    def passed(self):
        if not self.run_ok or self.post is None:
            return False
        return all(m.passed is not False for m in self.post.metrics)


def _last_time(timeseries):
    """Last simulated time in a timeseries.csv being written, or None."""
    try:
        with open(timeseries, "rb") as f:
            f.seek(0, 2)
            f.seek(max(0, f.tell() - 4096))
            lines = f.read().decode(errors="replace").strip().splitlines()
        return float(lines[-1].split(",")[0]) if len(lines) > 1 else None
    except (OSError, ValueError, IndexError):
        return None


def _end_time(case_file):
    try:
        text = Path(case_file).read_text()
        for line in text.splitlines():
            if line.strip().startswith("time:") and "end:" in line:
                return float(line.split("end:")[1].strip(" }\n"))
            if line.strip().startswith("end:"):
                return float(line.split(":")[1].split("#")[0])
    except (OSError, ValueError):
        pass
    return None


def run_porosph(case, porosph, case_dir, threads, progress_every):
    """Run porosph on the case into case_dir/run, showing progress. Returns (ok, note, seconds)."""
    run_dir = case_dir / "run"
    case_file = REPO_ROOT / case.case_file
    if case.derive is not None:
        import yaml  # Debian's python3-yaml

        case_file = case_dir / "case.yaml"
        case_file.write_text(f"# {case.description}\n# derived from {case.case_file} by "
                             f"tools/validate.py\n" + yaml.safe_dump(case.load(), sort_keys=False))
    cmd = [str(porosph), "run", str(case_file), "--out", str(run_dir), "--overwrite", "--quiet"]
    if threads:
        cmd += ["--threads", str(threads)]
    log_path = case_dir / "porosph.log"
    t_end = _end_time(case_file)
    start = time.monotonic()
    with open(log_path, "w") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=REPO_ROOT)
        while True:
            try:
                rc = proc.wait(timeout=progress_every)
                break
            except subprocess.TimeoutExpired:
                t_sim = _last_time(run_dir / "timeseries.csv")
                sim = "" if t_sim is None else f", t = {t_sim:.4g}" + (
                    f" / {t_end:g} s" if t_end else " s")
                print(f"  [{case.name}] running, {time.monotonic() - start:.0f} s elapsed{sim}",
                      flush=True)
    seconds = time.monotonic() - start
    status = None
    try:
        status = json.loads((run_dir / "summary.json").read_text()).get("status")
    except (OSError, ValueError):
        pass
    note = f"exit {rc}" + (f", status {status}" if status else "") + f", {seconds:.0f} s"
    if rc != 0:
        tail = log_path.read_text().strip().splitlines()[-3:]
        note += "; " + " | ".join(line.strip() for line in tail if not line.startswith("$ "))
    return rc == 0, note, seconds


def run_case(case, args, index, count):
    case_dir = args.results / case.name
    case_dir.mkdir(parents=True, exist_ok=True)
    print(f"[{index}/{count}] {case.name}: {case.description}", flush=True)
    if args.post_only:
        ok, note, seconds = (True, "post-processing only (existing run)", 0.0)
    else:
        ok, note, seconds = run_porosph(case, args.porosph, case_dir, args.threads,
                                        args.progress_every)
    print(f"  [{case.name}] porosph: {note}", flush=True)
    outcome = CaseOutcome(case, ok, note, seconds)
    run_dir = case_dir / "run"
    if (run_dir / "particles.pvd").is_file():
        try:  # post-process even a failed run: its plot shows how far it got
            outcome.post = case.post(case, run_dir, case_dir)
        except Exception as exc:  # noqa: BLE001 -- reported in the summary, the run continues
            outcome.post_error = f"{type(exc).__name__}: {exc}"
            print(f"  [{case.name}] post-processing failed: {outcome.post_error}", flush=True)
    else:
        outcome.post_error = f"{run_dir}/particles.pvd missing"
    verdict = "PASS" if outcome.passed else "FAIL"
    if outcome.passed and not any(m.passed is not None for m in outcome.post.metrics):
        verdict = "RAN (reported, nothing judged)"
    print(f"  [{case.name}] {verdict} ({time.monotonic() - args.start:.0f} s total elapsed)",
          flush=True)
    return outcome


def write_summary(outcomes, path):
    """RESULTS/summary.md: table of metrics and the figures."""
    lines = ["# porosph validation", "",
             f"{sum(o.passed for o in outcomes)}/{len(outcomes)} cases pass.", "",
             "| case | metric | value | target | result |", "|---|---|---|---|---|"]
    for o in outcomes:
        name = o.case.name
        lines.append(f"| {name} | porosph run | {o.run_note.replace('|', '/')} | exit 0 | "
                     f"{'pass' if o.run_ok else 'FAIL'} |")
        if o.post_error:
            lines.append(f"| {name} | post-processing | {o.post_error.replace('|', '/')} | - | FAIL |")
        for m in (o.post.metrics if o.post else []):
            result = "-" if m.passed is None else ("pass" if m.passed else "FAIL")
            lines.append(f"| {name} | {m.name} | {m.value} | {m.target} | {result} |")
    lines.append("")
    for o in outcomes:
        lines += [f"## {o.case.name}", "", o.case.description, "",
                  f"Case file: `{o.case.case_file}`; output: `{o.case.name}/run/`.", ""]
        for fig in (o.post.figures if o.post else []):
            rel = fig.relative_to(path.parent)
            lines += [f"![{o.case.name}]({rel.as_posix()})", ""]
        for table in (o.post.tables if o.post else []):
            rel = table.relative_to(path.parent)
            lines += [f"Table: [{rel.as_posix()}]({rel.as_posix()})", ""]
    path.write_text("\n".join(lines))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--porosph", type=Path, default=REPO_ROOT / "build" / "bin" / "porosph",
                        help="the porosph binary (default: <repo>/build/bin/porosph)")
    parser.add_argument("--results", type=Path, default=REPO_ROOT / "validation-results",
                        help="results folder (default: <repo>/validation-results)")
    parser.add_argument("--case", action="append", default=None, metavar="NAME",
                        help="run only this case (repeatable)")
    parser.add_argument("--threads", type=int, default=None, help="porosph --threads")
    parser.add_argument("--post-only", action="store_true",
                        help="skip the runs, post-process the existing RESULTS/<name>/run folders")
    parser.add_argument("--progress-every", type=float, default=15.0, metavar="S",
                        help="seconds between progress lines (default: %(default)s)")
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    args = parser.parse_args(argv)

    if args.list:
        for c in CASES:
            print(f"{c.name:<20} {c.case_file:<32} {c.description}")
        return 0
    cases = CASES
    if args.case:
        unknown = sorted(set(args.case) - {c.name for c in CASES})
        if unknown:
            parser.error(f"unknown case(s) {', '.join(unknown)}; known: "
                         f"{', '.join(c.name for c in CASES)}")
        cases = [c for c in CASES if c.name in args.case]
    args.porosph = args.porosph.resolve()
    if not args.post_only and not args.porosph.is_file():
        parser.error(f"{args.porosph}: porosph binary not found (build it, or pass --porosph)")
    args.results = args.results.resolve()
    args.results.mkdir(parents=True, exist_ok=True)
    args.start = time.monotonic()

    outcomes = [run_case(c, args, i + 1, len(cases)) for i, c in enumerate(cases)]
    summary = args.results / "summary.md"
    write_summary(outcomes, summary)
    failed = [o.case.name for o in outcomes if not o.passed]
    print(f"\nsummary: {summary}")
    print(f"{len(outcomes) - len(failed)}/{len(outcomes)} cases pass"
          + (f"; FAILED: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


def _save_figure(fig, png):
    """Write a post function's figure and release it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def _pct(value):
    return "n/a" if math.isnan(value) else f"{100.0 * value:.2f} %"


if __name__ == "__main__":
    sys.exit(main())
