"""Free surface of the porous dam break (Liu et al. 1999 / Lin 1998) against the measurements.

Set-up (cases/porous_dambreak_liu1999.yaml, ../shared/validation/porous_dambreak_liu1999/README.md):
reservoir x < 0.29 m, 0.35 m deep, a crushed-rock dam 0.30 <= x <= 0.59 m (n = 0.49, d50 =
15.9 mm), 0.025 m of water downstream. Measured (digitised) free surfaces eta(x) at t = 0.35,
0.75, 1.15, 1.55, 1.95 s in liu1999_crushed_rock_free_surface_t*.csv (t_s, x_m, eta_m).

Simulated surface (`surface_elevation`): at a point x, the highest fluid particle within one
spacing dx in x, plus half its own vertical spacing (dx / sqrt(n) / 2, n the particle's
porosity; dx / 2 in clear water), so that the initial reservoir, whose top row sits at
0.35 - dx/2, has its surface at 0.35 m. Particles without a fluid neighbour within 2 dx (thrown
droplets) are ignored; where no particle is within dx the surface is the bed, 0.

Error (`compare`): at every measured point of a time, eta_sim(x_i) - eta_exp_i, taken at the
snapshot nearest to the measurement time (output every 0.05 s, so the measurement times are
snapshot times); the RMS over the points of that time, also as a fraction of the initial
reservoir depth (the issue's target: under 10 %). The README warns that the points inside the
rock (0.30-0.59 m) may be side-wall observations: the RMS outside the dam is reported beside it.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import io

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_REFERENCE_DIR = REPO_ROOT.parent / "shared" / "validation" / "porous_dambreak_liu1999"
TIMES = (0.35, 0.75, 1.15, 1.55, 1.95)
RESERVOIR_DEPTH = 0.35
DAM = (0.30, 0.59)


@dataclass
class TimeComparison:
    t: float
    t_snapshot: float
    x: np.ndarray
    eta_exp: np.ndarray
    eta_sim: np.ndarray

    @property
    def rms(self):
        return float(np.sqrt(np.mean((self.eta_sim - self.eta_exp) ** 2)))

    @property
    def wall_error(self):
        """eta_sim - eta_exp at the measured point nearest the left wall (x = 0)."""
        k = int(np.argmin(self.x))
        return float(self.eta_sim[k] - self.eta_exp[k])

    @property
    def rms_outside_dam(self):
        out = (self.x < DAM[0]) | (self.x > DAM[1])
        if not np.any(out):
            return math.nan
        return float(np.sqrt(np.mean((self.eta_sim[out] - self.eta_exp[out]) ** 2)))


@dataclass
class Result:
    dx: float
    comparisons: list = field(default_factory=list)
    snapshots: dict = field(default_factory=dict)  # t_snapshot -> (points, porosity)
    missing: list = field(default_factory=list)  # measurement times beyond the run


def read_reference(t, reference_dir=DEFAULT_REFERENCE_DIR):
    path = Path(reference_dir) / f"liu1999_crushed_rock_free_surface_t{t:.2f}s.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: porous dam-break reference data not found")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 1], data[:, 2]


def _connected(points, dx):
    """Mask of the particles with another particle within 2 dx."""
    from scipy.spatial import cKDTree

    tree = cKDTree(points[:, :2])
    counts = np.array([len(c) for c in tree.query_ball_point(points[:, :2], 2.0 * dx)])
    return counts > 1


def surface_elevation(points, porosity, x_query, dx):
    """eta at each x of x_query from the fluid particle positions (see the module notes)."""
    keep = _connected(points, dx)
    xp, yp = points[keep, 0], points[keep, 1]
    top = yp + 0.5 * dx / np.sqrt(porosity[keep])
    order = np.argsort(xp)
    xp, top = xp[order], top[order]
    eta = np.zeros(len(x_query))
    for k, xq in enumerate(x_query):
        lo, hi = np.searchsorted(xp, [xq - dx, xq + dx])
        if hi > lo:
            eta[k] = float(np.max(top[lo:hi]))
    return eta


def analyse(outdir, dx=None, reference_dir=DEFAULT_REFERENCE_DIR, times=TIMES):
    outdir = Path(outdir)
    if dx is None:
        dx = io.case_real(outdir / "case.resolved.yaml", "numerics.dx")
    entries = io.read_pvd_entries(outdir / "particles.pvd")
    result = Result(dx=dx)
    t_last = entries[-1][0] if entries else -1.0
    for t in times:
        if t > t_last + 1e-6:
            result.missing.append(t)
            continue
        t_snap, path = min(entries, key=lambda e: abs(e[0] - t))
        fields = io.fluid_only(io.read_vtp(path))
        points = fields["points"]
        n = fields.get("porosity", np.ones(len(points)))
        x, eta_exp = read_reference(t, reference_dir)
        eta_sim = surface_elevation(points, n, x, dx)
        result.comparisons.append(TimeComparison(t, t_snap, x, eta_exp, eta_sim))
        result.snapshots[t_snap] = (points, n)
    return result


def format_table(result):
    lines = ["  t [s]  snapshot [s]  points  RMS [m]   RMS / h0   RMS outside dam / h0"
             "   at the left wall [m]"]
    for c in result.comparisons:
        lines.append(f"  {c.t:5.2f}  {c.t_snapshot:12.3f}  {len(c.x):6d}  {c.rms:7.4f}  "
                     f"{c.rms / RESERVOIR_DEPTH:8.1%}   {c.rms_outside_dam / RESERVOIR_DEPTH:8.1%}"
                     f"               {c.wall_error:+.4f}")
    for t in result.missing:
        lines.append(f"  {t:5.2f}  (beyond the run)")
    return "\n".join(lines)


def write_error_csv(result, path):
    with open(path, "w") as f:
        f.write("t_s,t_snapshot_s,points,rms_m,rms_over_h0,rms_outside_dam_over_h0,"
                "left_wall_error_m\n")
        for c in result.comparisons:
            f.write(f"{c.t:.2f},{c.t_snapshot:.4f},{len(c.x)},{c.rms:.6f},"
                    f"{c.rms / RESERVOIR_DEPTH:.6f},{c.rms_outside_dam / RESERVOIR_DEPTH:.6f},"
                    f"{c.wall_error:.6f}\n")


def plot(result, path, title=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = max(1, len(result.comparisons))
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.2 * n), sharex=True, squeeze=False)
    xs = np.linspace(0.0, 0.89, 357)
    for ax, c in zip(axes[:, 0], result.comparisons):
        points, por = result.snapshots[c.t_snapshot]
        ax.axvspan(*DAM, color="0.85", zorder=0, label="porous dam")
        ax.scatter(points[:, 0], points[:, 1], s=0.3, c="tab:blue", alpha=0.25, zorder=1)
        ax.plot(xs, surface_elevation(points, por, xs, result.dx), "b-", lw=1.2,
                label="porosph", zorder=2)
        ax.plot(c.x, c.eta_exp, "ko", ms=3.5, mfc="none", label="Liu et al. 1999 (exp.)",
                zorder=3)
        ax.set_ylim(0, 0.4)
        ax.set_ylabel("eta [m]")
        ax.text(0.99, 0.93, f"t = {c.t:.2f} s   RMS {c.rms / RESERVOIR_DEPTH:.1%} of h0",
                transform=ax.transAxes, ha="right", va="top", fontsize=8)
    axes[0, 0].legend(loc="upper right", bbox_to_anchor=(1.0, 0.8), fontsize=7)
    axes[-1, 0].set_xlabel("x [m]")
    if title:
        axes[0, 0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
