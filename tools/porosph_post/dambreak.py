"""Surge-front position of a 2D dam break and its comparison with experiments.

Set-up (cases/dambreak*.yaml): a water column a wide and 2a high at the left ("back") wall of a
tank 4a long collapses under gravity. The front z(t) is the distance of the leading edge of the
water from the back wall. Experiments, read from <repo>/../shared/validation/dambreak/:

  Koshizuka & Oka (1996)    koshizuka_oka_1996_surge_front.csv       T* = t sqrt(2g/L), Z* = z/L
  Martin & Moyce (1952)     martin_moyce_1952_surge_front_a*.csv     T* = t sqrt(2g/a), Z* = z/a
                            (a = 1.125 in and a = 2.25 in columns, both n^2 = height/width = 2)

with L = a = the initial column width, so both use the same scaling.

Front definition (`front_position`): the largest x over the fluid particles that have at least one
other fluid particle within 2 dx (isolated droplets thrown ahead of the front are ignored), plus
dx/2 for the half-width of the particle's volume, minus the x of the back wall. With this half-width
the initial column, whose particles sit at dx/2 ... a - dx/2, has its front at exactly z = a.

Comparison (`compare_front`): at each reference T* <= T_max that the simulation covers, the
simulated Z* is interpolated linearly in time between snapshots, and the relative error is
|Z*_sim - Z*_ref| / Z*_ref; the maximum and the RMS over those points summarise it. Reference
points with T* <= T_max beyond the last snapshot are counted as `uncovered`.
"""

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import io

#: Repository root (tools/porosph_post/dambreak.py -> repo).
REPO_ROOT = Path(__file__).resolve().parents[2]
#: The shared dam-break reference data, beside the repository (never copied into it).
DEFAULT_REFERENCE_DIR = REPO_ROOT.parent / "shared" / "validation" / "dambreak"

#: Reference data sets: key -> (file name, legend label). All use T* = t sqrt(2g/a), Z* = z/a.
REFERENCES = {
    "koshizuka_oka_1996": ("koshizuka_oka_1996_surge_front.csv", "Koshizuka & Oka (1996)"),
    "martin_moyce_1952_a1.125in": (
        "martin_moyce_1952_surge_front_a1.125in.csv",
        "Martin & Moyce (1952), a = 1.125 in",
    ),
    "martin_moyce_1952_a2.25in": (
        "martin_moyce_1952_surge_front_a2.25in.csv",
        "Martin & Moyce (1952), a = 2.25 in",
    ),
}

#: Column width of cases/dambreak*.yaml [m].
DEFAULT_COLUMN_WIDTH = 0.146
#: Gravity used when the case gives none [m/s^2].
DEFAULT_GRAVITY = 9.81


@dataclass
class FrontSeries:
    """Simulated surge front: time t [s] and front distance z [m] from the back wall."""

    t: np.ndarray
    z: np.ndarray
    dx: float
    x_wall: float


@dataclass
class Comparison:
    """Simulated front against one reference series, at the reference points with T* <= T_max."""

    name: str
    label: str
    T_ref: np.ndarray  # reference T* at the compared points
    Z_ref: np.ndarray  # reference Z*
    Z_sim: np.ndarray  # simulated Z*, interpolated at T_ref
    uncovered: int  # reference points with T* <= T_max that lie beyond the simulated times
    rel_error: np.ndarray = field(init=False)

    def __post_init__(self):
        self.rel_error = np.abs(self.Z_sim - self.Z_ref) / np.abs(self.Z_ref)

    @property
    def max_error(self):
        return float(np.max(self.rel_error)) if self.rel_error.size else math.nan

    @property
    def rms_error(self):
        return float(np.sqrt(np.mean(self.rel_error**2))) if self.rel_error.size else math.nan


# --- front extraction -----------------------------------------------------------------------------


def front_position(points, dx, x_wall=0.0):
    """Surge-front distance z [m] from the back wall at x_wall for one snapshot (see module doc).

    points: fluid particle positions (N x 2 or N x 3; only x and y are used). Returns NaN if no
    fluid particle has a fluid neighbour within 2 dx.
    """
    xy = np.asarray(points, dtype=float)[:, :2]
    radius2 = (2.0 * dx) ** 2 * (1.0 + 1e-12)  # "within 2 dx", robust to round-off on a lattice
    # Walk from the right-most particle leftwards; the first one with a neighbour is the front.
    # Isolated droplets are few, so this costs a few O(N) distance sweeps.
    for i in np.argsort(-xy[:, 0], kind="stable"):
        d2 = np.sum((xy - xy[i]) ** 2, axis=1)
        if np.count_nonzero(d2 <= radius2) > 1:  # itself plus at least one other
            return float(xy[i, 0] + 0.5 * dx - x_wall)
    return math.nan


def case_dx(outdir):
    """numerics.dx from OUTDIR/case.resolved.yaml."""
    return io.case_real(Path(outdir) / "case.resolved.yaml", "numerics.dx")


def case_gravity(outdir):
    """|physics.gravity| from OUTDIR/case.resolved.yaml, DEFAULT_GRAVITY if it is not there."""
    path = Path(outdir) / "case.resolved.yaml"
    if not path.is_file():
        return DEFAULT_GRAVITY
    g = io.case_real_list(path, "physics.gravity", default=[0.0, -DEFAULT_GRAVITY])
    return float(np.linalg.norm(g))


def case_back_wall(outdir):
    """x of the inner face of the tank's left wall (walls[].tank.min[0]); 0 if there is none."""
    path = Path(outdir) / "case.resolved.yaml"
    if not path.is_file():
        return 0.0
    match = re.search(r"tank:\s*\{\s*min:\s*\[\s*([-+0-9.eE]+)\s*,", path.read_text())
    return float(match.group(1)) if match else 0.0


def front_series(outdir, dx=None, x_wall=None):
    """FrontSeries of OUTDIR/particles.pvd. dx and x_wall default to the resolved case."""
    outdir = Path(outdir)
    dx = case_dx(outdir) if dx is None else float(dx)
    x_wall = case_back_wall(outdir) if x_wall is None else float(x_wall)
    times, fronts = [], []
    for time, path in io.read_pvd_entries(outdir / "particles.pvd"):
        fluid = io.fluid_only(io.read_vtp(path))
        z = front_position(fluid["points"], dx, x_wall) if len(fluid["points"]) else math.nan
        if not math.isnan(z):
            times.append(time)
            fronts.append(z)
    return FrontSeries(np.array(times), np.array(fronts), dx, x_wall)


# --- comparison -----------------------------------------------------------------------------------


def read_references(reference_dir=DEFAULT_REFERENCE_DIR):
    """dict name -> (label, T*, Z*) of the REFERENCES found in reference_dir (all required)."""
    reference_dir = Path(reference_dir)
    refs = {}
    for name, (file, label) in REFERENCES.items():
        path = reference_dir / file
        if not path.is_file():
            raise FileNotFoundError(f"{path}: dam-break reference data not found")
        T, Z = io.read_reference_csv(path)
        refs[name] = (label, T, Z)
    return refs


def nondimensional(front, a=DEFAULT_COLUMN_WIDTH, g=DEFAULT_GRAVITY):
    """(T*, Z*) = (t sqrt(2g/a), z/a) of a FrontSeries."""
    return front.t * math.sqrt(2.0 * g / a), front.z / a


def compare_front(T_sim, Z_sim, name, label, T_ref, Z_ref, tmax=3.0):
    """Comparison of a simulated (T*, Z*) series with one reference, for reference T* <= tmax."""
    T_ref, Z_ref = np.asarray(T_ref, float), np.asarray(Z_ref, float)
    wanted = T_ref <= tmax
    if len(T_sim):
        covered = wanted & (T_ref >= T_sim[0] - 1e-12) & (T_ref <= T_sim[-1] + 1e-12)
        Z_interp = np.interp(T_ref[covered], T_sim, Z_sim)
    else:
        covered = np.zeros_like(wanted)
        Z_interp = np.zeros(0)
    return Comparison(
        name, label, T_ref[covered], Z_ref[covered], Z_interp,
        uncovered=int(np.count_nonzero(wanted & ~covered)),
    )


@dataclass
class DambreakResult:
    """Everything the dam-break post-processing produces for one output folder."""

    front: FrontSeries
    T_sim: np.ndarray
    Z_sim: np.ndarray
    a: float
    g: float
    tmax: float
    comparisons: dict  # reference name -> Comparison
    references: dict  # reference name -> (label, T*, Z*), every point (the plot shows them all)


def analyse(outdir, dx=None, a=DEFAULT_COLUMN_WIDTH, tmax=3.0, g=None,
            reference_dir=DEFAULT_REFERENCE_DIR):
    """Front series of OUTDIR and its comparison with every reference in REFERENCES."""
    front = front_series(outdir, dx=dx)
    g = case_gravity(outdir) if g is None else float(g)
    T_sim, Z_sim = nondimensional(front, a, g)
    references = read_references(reference_dir)
    comparisons = {
        name: compare_front(T_sim, Z_sim, name, label, T, Z, tmax)
        for name, (label, T, Z) in references.items()
    }
    return DambreakResult(front, T_sim, Z_sim, a, g, tmax, comparisons, references)


# --- outputs --------------------------------------------------------------------------------------


def write_error_csv(result, path):
    """CSV of the errors: one `point` row per compared reference point, then `max` and `rms`
    rows per reference (T_star, Z_star_ref, Z_star_sim empty there)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["reference", "kind", "T_star", "Z_star_ref", "Z_star_sim", "rel_error"])
        for c in result.comparisons.values():
            for T, Zr, Zs, e in zip(c.T_ref, c.Z_ref, c.Z_sim, c.rel_error):
                w.writerow([c.name, "point", f"{T:.6g}", f"{Zr:.6g}", f"{Zs:.6g}", f"{e:.6g}"])
        for c in result.comparisons.values():
            w.writerow([c.name, "max", "", "", "", f"{c.max_error:.6g}"])
            w.writerow([c.name, "rms", "", "", "", f"{c.rms_error:.6g}"])


def format_table(result):
    """Plain-text summary table of the comparisons."""
    lines = [
        f"front: {len(result.T_sim)} snapshots, T* = {_fmt_range(result.T_sim)}, "
        f"dx = {result.front.dx:g} m, a = {result.a:g} m, g = {result.g:g} m/s^2",
        f"{'reference':<38} {'points':>6} {'uncovered':>9} {'max rel err':>11} {'RMS rel err':>11}",
    ]
    for c in result.comparisons.values():
        lines.append(f"{c.label:<38} {len(c.rel_error):>6d} {c.uncovered:>9d} "
                     f"{_pct(c.max_error):>11} {_pct(c.rms_error):>11}")
    return "\n".join(lines)


def plot(result, path, title=None):
    """PNG of Z* against T*: the experiments as markers, the simulation as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    markers = ["o", "s", "^", "D", "v"]
    for (label, T_all, Z_all), marker in zip(result.references.values(), markers):
        ax.plot(T_all, Z_all, marker, mfc="none", ls="none", label=label)
    ax.plot(result.T_sim, result.Z_sim, "k-", lw=1.5,
            label=f"porosph, dx = {result.front.dx:g} m")
    ax.axvline(result.tmax, color="0.6", ls=":", lw=1, label=f"T* = {result.tmax:g} (comparison limit)")
    ax.set_xlabel(r"$T^* = t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"$Z^* = z/a$")
    t_hi = max([result.tmax] + ([float(result.T_sim[-1])] if len(result.T_sim) else []))
    ax.set_xlim(0.0, 1.05 * t_hi)
    shown = [Z[T <= 1.05 * t_hi] for _, T, Z in result.references.values()] + [result.Z_sim]
    z_hi = max([1.0] + [float(np.max(z)) for z in shown if len(z)])
    ax.set_ylim(0.9, 1.05 * z_hi)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(title or "Dam break: surge front")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt_range(values):
    return f"{values[0]:.3g} .. {values[-1]:.3g}" if len(values) else "(none)"


def _pct(value):
    return "n/a" if math.isnan(value) else f"{100.0 * value:.2f} %"
