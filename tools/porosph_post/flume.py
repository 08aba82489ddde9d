"""Post-processing of a porosph flume run: a porous block on the bed of a current.

    /usr/bin/python3 -m porosph_post.flume OUT [--out DIR]              (from tools/), or
    /usr/bin/python3 tools/post_flume.py OUT [--out DIR]
    /usr/bin/python3 tools/post_flume.py --convergence OUT_A OUT_B ... --out DIR [--reference OUT]
    Both take --window T0 T1 (the means over T0-T1 s taken again from the run's snapshots and
    probe samples, porosph_post.window), --regrid XMIN YMIN XMAX YMAX SPACING (the grid means
    sampled again from the particle snapshots on another grid, porosph_post.regrid) and
    --bridge-gap G (docs/post-processing.md).

Reads OUT/case.resolved.yaml (porous zones, probe sections, grid), OUT/probes/<section>_mean.csv,
OUT/grid/mean.csv and the last snapshot of OUT/grid.pvd, and writes into OUT/post/ (or --out):
PNG figures, CSV tables, metrics.json and a one-page summary.md that embeds the figures. What
every metric means and how it is computed: docs/post-processing.md. Needs only Debian's numpy,
matplotlib and PyYAML (python3-yaml).

The block is the first porous zone of the case (its bounding box): upstream face x0, rear face
x1, bed y_b (its lowest y, or the tank's bed if the zone reaches into the bed), top y_t, height
H = y_t - y_b. Section positions are also given as
X/H = (x - x0) / H, the paper's convention.
"""

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import yaml

from . import dissipation
from . import grid as gridio
from . import inflow as inflowio
from . import regrid
from . import window
from .tables import write_csv

#: Figures written by `postprocess` for a run with probe sections and output.grid.
RUN_FIGURES = ("field_last.png", "field_mean.png", "vorticity_mean.png", "profiles_U.png",
               "profiles_V.png", "nearbed_U.png", "inflow.png")
#: CSV tables written by `postprocess`.
RUN_TABLES = ("sections.csv", "back_vortex.csv", "vortex_centres.csv", "internal_velocity.csv",
              "nearbed_U.csv", "through_flow.csv", "shear_layer.csv", "inflow.csv")
#: Figures and tables written by `convergence`.
CONVERGENCE_FILES = ("convergence_U.png", "convergence_V.png", "convergence.csv",
                     "convergence_back_vortex.csv")
#: Spreading rate of the vorticity thickness of a plane turbulent mixing layer, d delta_w / dx =
#: MIXING_LAYER_RATE * lambda, lambda = (U1 - U2) / (U1 + U2) (Brown & Roshko 1974).
MIXING_LAYER_RATE = 0.18
#: A grid node counts as always wet (not at the intermittent surface) from this wet fraction on.
ALWAYS_WET = 0.99
#: The paper's claim for the velocity inside the block (Wu et al. 2020, section 5) [m/s].
PAPER_INTERNAL_RANGE = (0.0, 0.2)


# --- the case -------------------------------------------------------------------------------------

@dataclass
class Block:
    """Bounding box of the porous block [m] and its porosity."""

    x0: float
    x1: float
    y_bed: float
    y_top: float
    porosity: float

    @property
    def height(self):
        return self.y_top - self.y_bed

    @property
    def length(self):
        return self.x1 - self.x0


@dataclass
class Section:
    name: str
    x: float
    y: np.ndarray = None
    u_mean: np.ndarray = None
    u_rms: np.ndarray = None
    v_mean: np.ndarray = None
    v_rms: np.ndarray = None
    wet: np.ndarray = None    # fraction of the samples in which each point was wet, where known


@dataclass
class Run:
    """What post-processing needs from one output folder."""

    out_dir: Path
    name: str
    dx: float
    block: Block
    sections: list
    averaging: tuple
    mean: object = None       # grid.Grid of grid/mean.csv, or None
    last: object = None       # grid.Grid of the last snapshot, or None
    status: str = "unknown"   # summary.json "status" (completed, unstable, interrupted, ...)
    declared_sections: int = 0  # sections in the case (some may lack a _mean.csv)
    has_grid: bool = False    # the case has output.grid
    end_time: float = math.nan  # summary.json "simulated_time" [s]
    h: float = math.nan       # smoothing length of the clear fluid, h_over_dx dx [m]


def read_case(out_dir):
    """The resolved case of an output folder as a dict."""
    path = Path(out_dir) / "case.resolved.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a porosph output folder (no case.resolved.yaml)")
    return yaml.safe_load(path.read_text())


def shape_bounds(item):
    """(x_min, x_max, y_min, y_max) of a box or polygon item of the case."""
    if "box" in item:
        (ax, ay), (bx, by) = item["box"]["min"], item["box"]["max"]
        return float(ax), float(bx), float(ay), float(by)
    pts = np.asarray(item["polygon"], dtype=float)
    return pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max()


def bed_level(case):
    """The channel bed: the lowest inner y of a tank with a bottom wall, None without one."""
    beds = [float(w["tank"]["min"][1]) for w in case.get("walls") or []
            if "tank" in w and "bottom" in (w["tank"].get("sides") or ["left", "right", "bottom"])]
    return min(beds) if beds else None


def block_of(case, index=0):
    """The porous zone `index` as a Block. A zone that reaches into the bed (cases lay it a few
    wall layers deep) starts at the bed: y_bed = max(zone's lowest y, bed of the tank)."""
    zones = case.get("porous") or []
    if not zones:
        raise ValueError("the case has no porous zone (no block to analyse)")
    x0, x1, y0, y1 = shape_bounds(zones[index])
    bed = bed_level(case)
    if bed is not None and y0 < bed < y1:
        y0 = bed
    return Block(x0, x1, y0, y1, float(zones[index].get("porosity", 1.0)))


def read_section_mean(path):
    data = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    return {k: np.atleast_1d(np.asarray(data[k], dtype=float)) for k in data.dtype.names}


def _averaging(out_dir, case):
    """((start, end) of the means, status, simulated time) from the case and summary.json."""
    av = (case.get("probes") or {}).get("averaging")
    averaging = (float(av["start"]), float(av["end"])) if av else (0.0, float(case["time"]["end"]))
    status, end_time = "unknown", math.nan
    try:
        summary = json.loads((out_dir / "summary.json").read_text())
        status = str(summary.get("status", "unknown"))
        end_time = float(summary.get("simulated_time", math.nan))
    except (OSError, ValueError):
        pass
    # A run that stopped (or was stopped) before the window's end averaged up to where it got;
    # a --window folder's means cover its whole window (its samples were checked to reach it).
    if math.isfinite(end_time) and end_time < averaging[1] and not (out_dir / "window.json").is_file():
        averaging = (averaging[0], max(averaging[0], end_time))
    return averaging, status, end_time


def load_run(out_dir, block_index=0):
    out_dir = Path(out_dir)
    case = read_case(out_dir)
    probes = case.get("probes") or {}
    sections = []
    for s in probes.get("sections") or []:
        sec = Section(name=str(s["name"]), x=float(s["x"]))
        path = out_dir / "probes" / f"{sec.name}_mean.csv"
        if path.is_file():
            d = read_section_mean(path)
            sec.y, sec.u_mean, sec.u_rms = d["y"], d["U_mean"], d["U_rms"]
            sec.v_mean, sec.v_rms = d["V_mean"], d["V_rms"]
            sec.wet = d.get("wet_fraction")
            sections.append(sec)
    sections.sort(key=lambda s: s.x)
    averaging, status, end_time = _averaging(out_dir, case)
    return Run(out_dir=out_dir, name=str(case.get("name", out_dir.name)),
               dx=float(case["numerics"]["dx"]), block=block_of(case, block_index),
               sections=sections, averaging=averaging, mean=gridio.read_mean(out_dir),
               last=gridio.read_last_snapshot(out_dir), status=status,
               declared_sections=len(probes.get("sections") or []), end_time=end_time,
               has_grid="grid" in (case.get("output") or {}),
               h=float((case.get("numerics") or {}).get("h_over_dx", 1.3)) * float(case["numerics"]["dx"]))


# --- metrics ----------------------------------------------------------------------------------------

@dataclass
class BackVortex:
    """The recirculation behind the block's rear face, from the time-averaged grid."""

    near_bed_y: float = math.nan       # height of the grid row used for the sign change [m]
    x_separation: float = math.nan     # where near-bed U_mean turns negative behind the block [m]
    x_reattachment: float = math.nan   # where it turns positive again [m]
    length: float = math.nan           # recirculation length x_reattachment - x1 [m]
    reattached: bool = False           # False: U < 0 up to the end of the grid (length is a bound)
    stretches: list = field(default_factory=list)  # [(x_start, x_end)] of every reversed near-bed stretch
    merged: int = 0                    # how many of them the bubble spans (bridged gaps + 1)
    area: float = math.nan             # area under the dividing streamline psi = 0 [m^2]
    height: float = math.nan           # largest height of the dividing streamline above the bed [m]
    circulation: float = math.nan      # integral of mean vorticity over that area [m^2/s]
    psi_min: float = math.nan          # stream function at the centre: recirculating discharge [m^2/s]
    centre_x: float = math.nan
    centre_y: float = math.nan
    centres: list = field(default_factory=list)   # [(x, y, psi)] local minima of psi, strongest first

    @property
    def found(self):
        return math.isfinite(self.length) and self.length > 0


def _crossing(x0, f0, x1, f1):
    """Abscissa of the zero of the line through (x0, f0), (x1, f1)."""
    return x0 if f1 == f0 else x0 - f0 * (x1 - x0) / (f1 - f0)


def near_bed_row(mean, block):
    """Index of the lowest grid row above the bed that is wet behind the block (None if none)."""
    behind = mean.x >= block.x1 - 1e-12
    for j, y in enumerate(mean.y):
        if y <= block.y_bed + 1e-12:
            continue
        if np.isfinite(mean["U_mean"][j, behind]).any():
            return j
    return None


def near_bed_profile(mean, block):
    j = near_bed_row(mean, block)
    if j is None:
        return None, np.array([]), np.array([])
    return float(mean.y[j]), mean.x.copy(), mean["U_mean"][j].copy()


def stream_function(mean, bed):
    """psi(x, y) = integral of U_mean dy from the bed, per column (NaN above the first dry node).

    Between the bed and the lowest wet node U is extrapolated linearly from the two lowest wet
    nodes (exact for a linear profile); upward the trapezoidal rule.
    """
    u = mean["U_mean"]
    y = mean.y
    psi = np.full(u.shape, np.nan)
    for i in range(u.shape[1]):
        rows = [j for j in range(len(y)) if y[j] > bed + 1e-12]
        wet = [j for j in rows if np.isfinite(u[j, i])]
        if not wet:
            continue
        j0 = wet[0]
        if j0 + 1 < len(y) and np.isfinite(u[j0 + 1, i]):
            slope = (u[j0 + 1, i] - u[j0, i]) / (y[j0 + 1] - y[j0])
        else:
            slope = 0.0
        u_bed = u[j0, i] - slope * (y[j0] - bed)
        psi[j0, i] = 0.5 * (u_bed + u[j0, i]) * (y[j0] - bed)
        for j in range(j0 + 1, len(y)):
            if not np.isfinite(u[j, i]):
                break
            psi[j, i] = psi[j - 1, i] + 0.5 * (u[j - 1, i] + u[j, i]) * (y[j] - y[j - 1])
    return psi


def _column_bubble(y, psi_col, w_col, bed):
    """Height h of the dividing streamline above the bed (first up-crossing of psi = 0) and the
    integral of vorticity from the bed to h, for one column; (0, 0) if psi does not start < 0."""
    idx = [j for j in range(len(y)) if y[j] > bed + 1e-12 and np.isfinite(psi_col[j])]
    if not idx or not psi_col[idx[0]] < 0:
        return 0.0, 0.0
    ys = [bed] + [y[j] for j in idx]
    ps = [0.0] + [psi_col[j] for j in idx]
    ws = [w_col[j] for j in idx]
    # vorticity at the bed by linear extrapolation of the two lowest nodes
    if len(ws) > 1 and np.isfinite(ws[0]) and np.isfinite(ws[1]):
        w_bed = ws[0] - (ws[1] - ws[0]) * (ys[1] - bed) / (ys[2] - ys[1])
    else:
        w_bed = ws[0]
    ws = [w_bed] + ws
    ws = [0.0 if not np.isfinite(w) else w for w in ws]
    gamma = 0.0
    for k in range(1, len(ys)):
        if ps[k] >= 0:
            h = _crossing(ys[k - 1], ps[k - 1], ys[k], ps[k])
            wh = ws[k - 1] + (ws[k] - ws[k - 1]) * (h - ys[k - 1]) / (ys[k] - ys[k - 1])
            gamma += 0.5 * (ws[k - 1] + wh) * (h - ys[k - 1])
            return h - bed, gamma
        gamma += 0.5 * (ws[k - 1] + ws[k]) * (ys[k] - ys[k - 1])
    return ys[-1] - bed, gamma  # psi < 0 up to the last wet node


def _refine(f, i, j, x, y):
    """Sub-node position of an extremum of f at node (i, j) by a parabola along each axis."""
    def one(fm, f0, fp, c, h):
        den = fm - 2 * f0 + fp
        if not (np.isfinite(fm) and np.isfinite(fp)) or den == 0:
            return c
        return c + 0.5 * h * (fm - fp) / den
    ny, nx = f.shape
    xc = one(f[j, i - 1], f[j, i], f[j, i + 1], x[i], x[1] - x[0]) if 0 < i < nx - 1 else x[i]
    yc = one(f[j - 1, i], f[j, i], f[j + 1, i], y[j], y[1] - y[0]) if 0 < j < ny - 1 else y[j]
    return float(xc), float(yc)


#: Positive gaps in the near-bed U_mean up to this many block heights long are bridged (see
#: `reversed_stretches` and docs/post-processing.md).
BRIDGE_GAP_OVER_H = 0.5


def reversed_stretches(xs, u, x1):
    """The stretches of the near-bed row behind the rear face x1 where U_mean < 0.

    Returns [(x_start, x_end, closed, flux)]: x_start is x1 if the first wet node behind the face
    is already reversed, else the linear zero crossing; x_end the crossing back to U >= 0, or the
    last wet node (closed False) if U stays negative to the end; flux the reversed near-bed
    discharge per unit height, the trapezoidal integral of -U over the stretch's nodes [m^2/s].
    """
    behind = [i for i in range(len(xs)) if xs[i] >= x1 - 1e-12 and np.isfinite(u[i])]
    out = []
    k = 0
    while k < len(behind):
        if not u[behind[k]] < 0:
            k += 1
            continue
        s = k
        while k + 1 < len(behind) and u[behind[k + 1]] < 0:
            k += 1
        i_s, i_e = behind[s], behind[k]
        x_start = x1 if s == 0 else _crossing(xs[behind[s - 1]], u[behind[s - 1]], xs[i_s], u[i_s])
        if k + 1 < len(behind):
            i_n = behind[k + 1]
            x_end, closed = _crossing(xs[i_e], u[i_e], xs[i_n], u[i_n]), True
        else:
            x_end, closed = xs[i_e], False
        nodes = behind[s:k + 1]
        flux = -float(np.trapz(u[nodes], xs[nodes])) if len(nodes) > 1 else 0.0
        flux += -0.5 * float(u[i_s]) * (xs[i_s] - x_start) - 0.5 * float(u[i_e]) * (x_end - xs[i_e])
        out.append((float(x_start), float(x_end), closed, flux))
        k += 1
    return out


def main_recirculation(stretches, max_gap):
    """The back vortex's extent along the near-bed row: neighbouring reversed stretches whose
    positive gap is at most max_gap are joined, and of the joined stretches the one with the
    largest reversed flux is the recirculation. Returns (x_start, x_end, closed, merged) or None."""
    if not stretches:
        return None
    groups = [[stretches[0]]]
    for st in stretches[1:]:
        if st[0] - groups[-1][-1][1] <= max_gap:
            groups[-1].append(st)
        else:
            groups.append([st])
    best = max(groups, key=lambda g: sum(st[3] for st in g))
    return best[0][0], best[-1][1], best[-1][2], len(best)


def back_vortex(mean, block, bridge_gap=BRIDGE_GAP_OVER_H):
    """Measure the recirculation behind the block from the time-averaged grid (see module doc).
    bridge_gap: the longest positive gap in the near-bed U_mean that is bridged, in block heights."""
    bv = BackVortex()
    if mean is None:
        return bv
    y_nb, xs, u = near_bed_profile(mean, block)
    if y_nb is None:
        return bv
    bv.near_bed_y = y_nb
    stretches = reversed_stretches(xs, u, block.x1)
    bv.stretches = [(st[0], st[1]) for st in stretches]
    extent = main_recirculation(stretches, bridge_gap * block.height)
    if extent is None:  # no reversed near-bed flow: no back vortex
        bv.length = bv.area = bv.height = bv.circulation = 0.0
        return bv
    bv.x_separation, bv.x_reattachment, bv.reattached, bv.merged = extent
    bv.length = bv.x_reattachment - block.x1
    # The bubble: columns between separation and reattachment, under the dividing streamline.
    psi = stream_function(mean, block.y_bed)
    w = mean["vorticity_mean"]
    cols = [i for i in range(len(xs)) if bv.x_separation <= xs[i] <= bv.x_reattachment]
    hx = [bv.x_separation] + [float(xs[i]) for i in cols] + [bv.x_reattachment]
    hs, gs = [0.0], [0.0]
    for i in cols:
        h, g = _column_bubble(mean.y, psi[:, i], w[:, i], block.y_bed)
        hs.append(h)
        gs.append(g)
    hs.append(0.0)
    gs.append(0.0)
    bv.area = float(np.trapz(hs, hx))
    bv.height = float(max(hs))
    bv.circulation = float(np.trapz(gs, hx))
    # Centres: local minima of psi inside the bubble (psi < 0), the strongest first.
    inside = np.zeros(psi.shape, dtype=bool)
    for i, h in zip(cols, hs[1:-1]):
        inside[:, i] = (mean.y > block.y_bed) & (mean.y <= block.y_bed + h) & np.isfinite(psi[:, i])
    cand = []
    ny, nx = psi.shape
    for j in range(ny):
        for i in range(nx):
            if not inside[j, i] or not psi[j, i] < 0:
                continue
            nb = psi[max(0, j - 1):j + 2, max(0, i - 1):i + 2]
            if np.nanmin(nb) >= psi[j, i]:
                xc, yc = _refine(psi, i, j, mean.x, mean.y)
                cand.append((xc, yc, float(psi[j, i])))
    cand.sort(key=lambda c: c[2])
    # A plateau gives several neighbouring minima: keep the strongest within 2 grid spacings.
    kept = []
    for c in cand:
        if all(math.hypot(c[0] - k[0], c[1] - k[1]) > 2 * mean.spacing for k in kept):
            kept.append(c)
    bv.centres = cand = kept
    if cand:
        bv.centre_x, bv.centre_y, bv.psi_min = cand[0]
    return bv


@dataclass
class InternalVelocity:
    """Velocity at the grid nodes strictly inside the block."""

    nodes: int = 0
    u_min: float = math.nan
    u_max: float = math.nan
    v_min: float = math.nan
    v_max: float = math.nan
    speed_max: float = math.nan
    superficial_speed_max: float = math.nan
    within_paper_range: bool = False


def internal_velocity(g, block, suffix="", porosity=None):
    """Ranges of U, V and speed of Grid g (fields U<suffix>, V<suffix>) inside the block; the
    superficial speed uses `porosity` (an array on g's nodes), else g's own porosity field, else
    the zone's porosity."""
    iv = InternalVelocity()
    if g is None:
        return iv
    X, Y = g.mesh()
    inside = (X > block.x0) & (X < block.x1) & (Y > block.y_bed) & (Y < block.y_top)
    u, v = g["U" + suffix][inside], g["V" + suffix][inside]
    ok = np.isfinite(u) & np.isfinite(v)
    iv.nodes = int(ok.sum())
    if not ok.any():
        return iv
    u, v = u[ok], v[ok]
    speed = np.hypot(u, v)
    iv.u_min, iv.u_max = float(u.min()), float(u.max())
    iv.v_min, iv.v_max = float(v.min()), float(v.max())
    iv.speed_max = float(speed.max())
    if porosity is not None and porosity.shape == g["U" + suffix].shape:
        n = porosity[inside][ok]
    elif "porosity" in g.fields:
        n = g["porosity"][inside][ok]
    else:
        n = np.full(speed.shape, block.porosity)
    iv.superficial_speed_max = float((n * speed).max())
    lo, hi = PAPER_INTERNAL_RANGE
    iv.within_paper_range = bool(speed.min() >= lo and speed.max() <= hi)
    return iv


@dataclass
class ThroughFlow:
    """The mean superficial flow through the block's core, away from its interface layer."""

    margin: float = math.nan        # inset of the core from the block's faces and top [m]
    sections: list = field(default_factory=list)  # [(x, q)]: discharge n U_mean dy at x0 + L/4, L/2, 3L/4 [m^2/s]
    core_nodes: int = 0
    core_nu: float = math.nan       # mean of n U_mean over the core's nodes [m/s]
    core_nv: float = math.nan       # mean of n V_mean [m/s]
    core_speed_max: float = math.nan  # largest n |u_mean| [m/s]


def through_flow(mean, block, margin, porosity=None):
    """Superficial (Darcy) flow through the block from the mean grid: the core is the block inset
    by `margin` from its upstream and rear faces and its top (not from the bed); q(x) is the
    midpoint sum of n U_mean dy over the grid column nearest x, bed to y_top - margin. n is
    `porosity` on the grid's nodes if given (the last snapshot's), else the zone's."""
    tf = ThroughFlow(margin=margin)
    if mean is None:
        return tf
    X, Y = mean.mesh()
    n = porosity if porosity is not None and porosity.shape == X.shape else np.full(X.shape, block.porosity)
    nu, nv = n * mean["U_mean"], n * mean["V_mean"]
    dy = float(mean.y[1] - mean.y[0]) if len(mean.y) > 1 else mean.spacing
    rows = (mean.y > block.y_bed + 1e-12) & (mean.y < block.y_top - margin)
    length = block.x1 - block.x0
    for x in (block.x0 + 0.25 * length, block.x0 + 0.5 * length, block.x0 + 0.75 * length):
        i = int(np.argmin(np.abs(mean.x - x)))
        col = nu[rows, i]
        tf.sections.append((float(mean.x[i]), float(np.nansum(col) * dy) if np.isfinite(col).any() else math.nan))
    core = ((X > block.x0 + margin) & (X < block.x1 - margin) & (Y > block.y_bed + 1e-12)
            & (Y < block.y_top - margin) & np.isfinite(nu) & np.isfinite(nv))
    tf.core_nodes = int(core.sum())
    if tf.core_nodes:
        tf.core_nu = float(nu[core].mean())
        tf.core_nv = float(nv[core].mean())
        tf.core_speed_max = float(np.hypot(nu[core], nv[core]).max())
    return tf


@dataclass
class ShearLayer:
    """The mean shear layer that leaves the block's crest: per grid column behind the block, the
    vorticity thickness delta_w = (U_max - U_min) / max dU/dy; and its spreading rate."""

    columns: list = field(default_factory=list)  # [(x, U_max, U_min, dUdy_max, y_at, delta_w, U_rms, V_rms)]
    fit_range: tuple = (math.nan, math.nan)  # x range of the fit [m]
    rate: float = math.nan          # least-squares d delta_w / dx over fit_range
    lam: float = math.nan           # mean (U_max - U_min) / (U_max + U_min) over fit_range
    rate_mixing_layer: float = math.nan  # MIXING_LAYER_RATE * lam


def shear_layer(mean, block, fit_heights=2.0):
    """The shear layer behind the block from the mean grid. In each wet column x >= x1 of the
    grid, dU/dy by central differences over the nodes above the bed that were wet in every sample
    (wet_fraction >= ALWAYS_WET; one-sided at the ends);
    its largest value marks the layer, and delta_w = (U_max - U_min) / that value, U_max and U_min
    over the column. The spreading rate is the least-squares slope of delta_w over
    x1 <= x <= x1 + fit_heights H, the near field, before the layer meets the bed and the surface."""
    sl = ShearLayer()
    if mean is None:
        return sl
    u_all = mean["U_mean"]
    wet_all = mean["wet_fraction"] if "wet_fraction" in mean.fields else np.ones(u_all.shape)
    rows = mean.y > block.y_bed + 1e-12
    for i, x in enumerate(mean.x):
        if x < block.x1 - 1e-12:
            continue
        col = u_all[rows, i]
        # Only nodes wet in every sample: the surface's intermittent nodes are noise.
        ok = np.isfinite(col) & (wet_all[rows, i] >= ALWAYS_WET)
        if ok.sum() < 3:
            continue
        y, u = mean.y[rows][ok], col[ok]
        dudy = np.gradient(u, y)
        k = int(np.argmax(dudy))
        if not dudy[k] > 0:
            continue
        du = float(u.max() - u.min())
        sl.columns.append((float(x), float(u.max()), float(u.min()), float(dudy[k]), float(y[k]),
                           du / float(dudy[k]), float(mean["U_rms"][rows, i][ok][k]) if "U_rms" in mean.fields else math.nan,
                           float(mean["V_rms"][rows, i][ok][k]) if "V_rms" in mean.fields else math.nan))
    sl.fit_range = (block.x1, block.x1 + fit_heights * block.height)
    fit = [c for c in sl.columns if sl.fit_range[0] - 1e-12 <= c[0] <= sl.fit_range[1] + 1e-12]
    if len(fit) >= 2:
        xs = np.array([c[0] for c in fit])
        ds = np.array([c[5] for c in fit])
        sl.rate = float(np.polyfit(xs, ds, 1)[0])
        lams = [(c[1] - c[2]) / (c[1] + c[2]) for c in fit if c[1] + c[2] > 0]
        if lams:
            sl.lam = float(np.mean(lams))
            sl.rate_mixing_layer = MIXING_LAYER_RATE * sl.lam
    return sl


# --- figures ----------------------------------------------------------------------------------------

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _draw_block(ax, block, **kw):
    from matplotlib.patches import Rectangle
    ax.add_patch(Rectangle((block.x0, block.y_bed), block.length, block.height, fill=False,
                           edgecolor=kw.get("color", "k"), linewidth=1.2, linestyle="-"))


def view_window(g, block, bv=None):
    """x range shown in field plots: 5 H upstream to 15 H downstream of the block, or farther to
    show the whole back vortex (2 H past its reattachment, every vortex centre; to the grid's end
    if it does not reattach on the grid), clipped to the grid."""
    H = block.height
    xb = block.x1 + 15 * H
    if bv is not None and bv.found:
        if bv.reattached and math.isfinite(bv.x_reattachment):
            xb = max(xb, bv.x_reattachment + 2 * H)
        else:
            xb = g.x[-1]
        xb = max([xb] + [c[0] + 2 * H for c in bv.centres])
    return max(g.x[0], block.x0 - 5 * H), min(g.x[-1], xb)


def _field_figure(g, ufield, vfield, block, title, path, bv=None, psi=None, label="U [m/s]",
                  cmap="jet", symmetric=False, colour=None, view=None):
    plt = _plt()
    xa, xb = view if view is not None else view_window(g, block, bv)
    cols = (g.x >= xa - 1e-12) & (g.x <= xb + 1e-12)
    x, y = g.x[cols], g.y
    c = (g[colour] if colour else g[ufield])[:, cols]
    aspect = (y[-1] - y[0]) / max(x[-1] - x[0], 1e-12)
    fig, ax = plt.subplots(figsize=(11, max(2.6, min(8.0, 11 * aspect + 1.2))))
    finite = c[np.isfinite(c)]
    if symmetric and finite.size:
        lim = float(np.percentile(np.abs(finite), 99)) or 1.0
        mesh = ax.pcolormesh(x, y, c, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
    else:
        mesh = ax.pcolormesh(x, y, c, cmap=cmap, shading="nearest")
    fig.colorbar(mesh, ax=ax, label=label, pad=0.01)
    if vfield is not None:
        u, v = g[ufield][:, cols], g[vfield][:, cols]
        si = max(1, len(x) // 45)
        sj = max(1, len(y) // 15)
        us, vs = u[::sj, ::si], v[::sj, ::si]
        speed = np.hypot(us, vs)
        # The 90th percentile speed is drawn 1.5 arrow spacings long (outliers do not rescale).
        ref = float(np.nanpercentile(speed, 90)) if np.isfinite(speed).any() else 0.0
        step = (x[1] - x[0]) * si if len(x) > 1 else 1.0
        ax.quiver(x[::si], y[::sj], us, vs, color="k", scale_units="xy", angles="xy",
                  width=0.0016, scale=(ref / (1.5 * step)) if ref > 0 else None)
    if psi is not None:
        p = psi[:, cols]
        if np.nanmin(p, initial=0.0) < 0 < np.nanmax(p, initial=0.0):
            ax.contour(x, y, p, levels=[0.0], colors="k" if symmetric else "w", linewidths=1.2)
    if bv is not None and math.isfinite(bv.centre_x):
        ax.plot([bv.centre_x], [bv.centre_y], "k+" if symmetric else "w+", markersize=12,
                markeredgewidth=2)
    _draw_block(ax, block)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _profile_figure(run, which, path):
    plt = _plt()
    secs = run.sections
    n = max(len(secs), 1)
    ncol = min(n, 5)
    nrow = int(math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.6 * ncol, 3.0 * nrow), sharey=True, squeeze=False)
    H = run.block.height
    for k, s in enumerate(secs):
        ax = axes[k // ncol][k % ncol]
        m = s.u_mean if which == "U" else s.v_mean
        r = s.u_rms if which == "U" else s.v_rms
        ax.plot(m, s.y, "b-", label=f"{which} mean")
        ax.fill_betweenx(s.y, m - r, m + r, color="b", alpha=0.15, label="± RMS")
        ax.axhline(run.block.y_top, color="0.5", linestyle="--", linewidth=0.8)
        ax.axvline(0, color="0.7", linewidth=0.6)
        ax.set_title(f"x = {s.x:g} m\nX/H = {(s.x - run.block.x0) / H:.2f}", fontsize=9)
        ax.set_xlabel(f"{which} [m/s]")
        if k % ncol == 0:
            ax.set_ylabel("y [m]")
    for k in range(len(secs), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    if secs:
        axes[0][0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{run.name}: mean {which} over t = {run.averaging[0]:g}-{run.averaging[1]:g} s "
                 f"(dashed: block top)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _nearbed_figure(run, y_nb, xs, u, bv, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.plot(xs, u, "b.-", markersize=3)
    ax.axhline(0, color="k", linewidth=0.7)
    ax.axvspan(run.block.x0, run.block.x1, color="0.85", label="block")
    for xv, lab, c in ((bv.x_separation, "separation", "g"), (bv.x_reattachment, "reattachment", "r")):
        if math.isfinite(xv):
            ax.axvline(xv, color=c, linestyle="--", label=f"{lab} x = {xv:.3f} m")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("U_mean [m/s]")
    ax.set_title(f"near-bed mean U at y = {y_nb:.4g} m; recirculation length {bv.length:.3f} m")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _inflow_figure(inf, path):
    """The depth-averaged inflow per step and its 1 s means against U0 +- 2 %, and the RMS
    deviation of the inlet profile from the target profile."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 5.2), sharex=True)
    u0 = inf.target
    ax.plot(inf.t, inf.u, color="0.7", linewidth=0.5, label="inflow_u, per step")
    starts = np.array([w.start for w in inf.windows])
    ax.plot(starts + 0.5, [w.u_mean for w in inf.windows], "b.", markersize=4, label="1 s means")
    ax.axhline(u0, color="k", linewidth=0.8)
    for f in (1 - inflowio.HOLD, 1 + inflowio.HOLD):
        ax.axhline(f * u0, color="r", linestyle="--", linewidth=0.8)
    ax.axvline(inf.spin_up, color="g", linestyle=":", label=f"spin-up {inf.spin_up:g} s")
    if math.isfinite(inf.held_from):
        ax.axvline(inf.held_from, color="m", linestyle="--", label=f"within 2 % from {inf.held_from:g} s")
    ax.set_ylim(u0 * 0.9, u0 * 1.1)
    ax.set_ylabel("depth-averaged U [m/s]")
    ax.set_title(f"inflow: largest 1 s deviation {100 * inf.max_deviation:.2f} % of U0 = {u0:g} m/s "
                 f"after {inf.t0:g} s; {inf.beyond} windows beyond 2 %")
    ax.legend(fontsize=7, ncol=2)
    bx.plot(inf.t, inf.profile_rms, color="0.6", linewidth=0.5, label="per step")
    bx.plot(starts + 0.5, [w.profile_rms for w in inf.windows], "b.", markersize=4, label="1 s means")
    bx.set_xlabel("t [s]")
    bx.set_ylabel("RMS of U - u_t(y) [m/s]")
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _placeholder(path, text):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 2))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)


# --- tables -----------------------------------------------------------------------------------------

def _fmt(v, unit="", digits=4):
    if isinstance(v, float) and not math.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}{(' ' + unit) if unit else ''}"


# --- one run ----------------------------------------------------------------------------------------

def postprocess(out_dir, dest=None, block_index=0, bridge_gap=BRIDGE_GAP_OVER_H):
    """Figures, tables, metrics.json and summary.md of one output folder; returns the metrics."""
    run = load_run(out_dir, block_index)
    dest = Path(dest) if dest else run.out_dir / "post"
    dest.mkdir(parents=True, exist_ok=True)
    b = run.block
    notes = []
    if run.status != "completed":
        end = f" at t = {run.end_time:g} s" if math.isfinite(run.end_time) else ""
        notes.append(f"The run's status is '{run.status}'{end} (summary.json), not completed: its "
                     "time averages cover only the samples of the averaging window taken before "
                     "it stopped (none if it stopped before the window).")
    no_grid = ("no output.grid in this run" if not run.has_grid else
               "no grid/mean.csv (the run stopped before it was written)")
    bv = back_vortex(run.mean, b, bridge_gap)
    # The porosity of the particles hardly moves: the last snapshot's serves the mean grid too.
    n_last = run.last["porosity"] if run.last is not None and "porosity" in run.last.fields else None
    iv_mean = internal_velocity(run.mean, b, "_mean", porosity=n_last)
    iv_last = internal_velocity(run.last, b, "")
    tf = through_flow(run.mean, b, 2 * run.h, porosity=n_last)
    sl = shear_layer(run.mean, b)
    psi = stream_function(run.mean, b.y_bed) if run.mean is not None else None
    try:
        inf, no_inflow = inflowio.read_inflow(run.out_dir), ""
    except (OSError, inflowio.InflowError) as e:
        inf, no_inflow = None, str(e)
    dp = drag_work(run, block_index, notes)

    # figures
    if run.last is not None:
        view = view_window(run.mean, b, bv) if run.mean is not None else None
        _field_figure(run.last, "U", "V", b, f"{run.name}: velocity at t = {run.last.time:g} s",
                      dest / "field_last.png", view=view)
    else:
        _placeholder(dest / "field_last.png", "no grid snapshot in this run")
    if run.mean is not None:
        _field_figure(run.mean, "U_mean", "V_mean", b,
                      f"{run.name}: mean velocity, t = {run.averaging[0]:g}-{run.averaging[1]:g} s "
                      "(white: psi = 0, +: vortex centre)", dest / "field_mean.png", bv=bv, psi=psi)
        _field_figure(run.mean, "U_mean", None, b, f"{run.name}: mean vorticity [1/s] (black: psi = 0, +: vortex centre)",
                      dest / "vorticity_mean.png", bv=bv, psi=psi, label="vorticity [1/s]",
                      symmetric=True, colour="vorticity_mean")
        y_nb, xs, u_nb = near_bed_profile(run.mean, b)
        if y_nb is not None:
            _nearbed_figure(run, y_nb, xs, u_nb, bv, dest / "nearbed_U.png")
        else:
            _placeholder(dest / "nearbed_U.png", "no wet grid row above the bed")
    else:
        for f in ("field_mean.png", "vorticity_mean.png", "nearbed_U.png"):
            _placeholder(dest / f, no_grid)
        notes.append(f"{no_grid[0].upper()}{no_grid[1:]}: no mean-field figures or back-vortex "
                     "metrics.")
        y_nb, xs, u_nb = None, np.array([]), np.array([])
    if inf is not None:
        _inflow_figure(inf, dest / "inflow.png")
    else:
        _placeholder(dest / "inflow.png", f"no inflow: {no_inflow}")
        notes.append(f"No inflow record: {no_inflow}.")
    if run.sections:
        _profile_figure(run, "U", dest / "profiles_U.png")
        _profile_figure(run, "V", dest / "profiles_V.png")
    else:
        why = ("the case has no probes.sections" if run.declared_sections == 0 else
               "no probes/<section>_mean.csv (the run stopped before it was written)")
        notes.append(f"No profiles: {why}.")
        for f in ("profiles_U.png", "profiles_V.png"):
            _placeholder(dest / f, why)

    # tables
    rows = []
    for s in run.sections:
        for k in range(len(s.y)):
            rows.append([s.name, s.x, (s.x - b.x0) / b.height, float(s.y[k]), float(s.u_mean[k]),
                         float(s.u_rms[k]), float(s.v_mean[k]), float(s.v_rms[k])])
    write_csv(dest / "sections.csv",
               ["section", "x", "X_over_H", "y", "U_mean", "U_rms", "V_mean", "V_rms"], rows)
    write_csv(dest / "back_vortex.csv", ["quantity", "value", "unit"], [
        ["near_bed_y", bv.near_bed_y, "m"], ["x_separation", bv.x_separation, "m"],
        ["x_reattachment", bv.x_reattachment, "m"], ["recirculation_length", bv.length, "m"],
        ["recirculation_length_over_H", bv.length / b.height, "-"],
        ["reattached_within_grid", int(bv.reattached), "-"],
        ["reversed_stretches", len(bv.stretches), "-"], ["stretches_in_bubble", bv.merged, "-"],
        ["bridge_gap", bridge_gap * b.height, "m"], ["area", bv.area, "m^2"],
        ["height", bv.height, "m"], ["circulation", bv.circulation, "m^2/s"],
        ["psi_min", bv.psi_min, "m^2/s"], ["centre_x", bv.centre_x, "m"],
        ["centre_y", bv.centre_y, "m"]])
    write_csv(dest / "vortex_centres.csv", ["x", "y", "psi"], [list(c) for c in bv.centres])
    write_csv(dest / "internal_velocity.csv",
               ["source", "nodes", "U_min", "U_max", "V_min", "V_max", "speed_max",
                "superficial_speed_max", "within_0_0.2"],
               [[src, iv.nodes, iv.u_min, iv.u_max, iv.v_min, iv.v_max, iv.speed_max,
                 iv.superficial_speed_max, int(iv.within_paper_range)]
                for src, iv in (("mean", iv_mean), ("last_snapshot", iv_last))])
    write_csv(dest / "through_flow.csv", ["quantity", "x", "value", "unit"],
               [["discharge", x, q, "m^2/s"] for x, q in tf.sections] +
               [["core_nU", math.nan, tf.core_nu, "m/s"], ["core_nV", math.nan, tf.core_nv, "m/s"],
                ["core_speed_max", math.nan, tf.core_speed_max, "m/s"],
                ["core_nodes", math.nan, tf.core_nodes, "-"], ["margin", math.nan, tf.margin, "m"]])
    write_csv(dest / "shear_layer.csv",
               ["x", "U_max", "U_min", "dUdy_max", "y_of_dUdy_max", "delta_w", "U_rms", "V_rms"],
               [list(c) for c in sl.columns])
    write_csv(dest / "nearbed_U.csv", ["x", "U_mean"],
               [[float(x), float(u)] for x, u in zip(xs, u_nb)])
    write_csv(dest / "inflow.csv", ["t_start", "t_end", "inflow_u_mean", "deviation", "profile_rms_mean"],
              [[w.start, w.start + 1, w.u_mean, w.deviation, w.profile_rms]
               for w in (inf.windows if inf is not None else [])])

    metrics = {
        "case": run.name, "out_dir": str(run.out_dir), "status": run.status, "dx": run.dx,
        "block": asdict(b),
        "averaging": list(run.averaging),
        "back_vortex": {k: v for k, v in asdict(bv).items()},
        "internal_velocity_mean": asdict(iv_mean), "internal_velocity_last": asdict(iv_last),
        "through_flow": asdict(tf),
        "shear_layer": {k: v for k, v in asdict(sl).items() if k != "columns"},
        "sections": [s.name for s in run.sections],
        "inflow": inf.metrics() if inf is not None else None,
        "drag_work": asdict(dp),
    }
    (dest / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float, allow_nan=True))
    _write_summary(run, bv, iv_mean, iv_last, tf, sl, inf, notes, dest, bridge_gap * b.height, dp)
    return metrics


def drag_work(run, block_index, notes):
    """dissipation.DragPower of the block from the run's particle snapshots (for a --window / --regrid
    folder, from the run it was averaged from); a note and nan where there are none."""
    src = run.out_dir
    try:
        src = Path(json.loads((run.out_dir / "window.json").read_text())["run"])
    except (OSError, ValueError, KeyError):
        pass
    try:
        case = read_case(run.out_dir)
        out = dissipation.drag_power(src, case, run.averaging[0], run.averaging[1], block_index)
    except (OSError, ValueError, KeyError, ImportError) as e:
        notes.append(f"No drag work of the block: {e}.")
        return dissipation.DragPower()
    if out.snapshots == 0:
        notes.append(f"No drag work of the block: no particle snapshot in "
                     f"{run.averaging[0]:g}-{run.averaging[1]:g} s.")
    phys = case.get("physics") or {}
    if run.mean is not None:
        X, Y = run.mean.mesh()
        try:
            n = dissipation.box_porosity(case["porous"][block_index], X, Y, run.dx)
        except ValueError as e:
            notes.append(f"No mean-flow drag work: {e}.")
            return out
        out.mean_flow = dissipation.mean_flow_power(
            run.mean, n, run.mean.spacing, float(phys.get("density", 1000.0)),
            float(phys.get("viscosity", 1e-6)), out.kp, out.cf)
    return out


def _inflow_lines(inf):
    if inf is None:
        return ["![inflow (none in this run)](inflow.png)", ""]
    held = (f"every window from t = {inf.held_from:g} s on" if math.isfinite(inf.held_from)
            else "not the last window")
    return [
        f"| inflow (damping zone target U0 = {_fmt(inf.target, 'm/s')}), 1 s means over "
        f"{_fmt(inf.t0, 's')}-{_fmt(inf.windows[-1].start + 1, 's')} | value |", "|---|---|",
        f"| largest deviation of a 1 s mean from U0 | {_fmt(100 * inf.max_deviation)} % "
        f"({_fmt(inf.max_window)}-{_fmt(inf.max_window + 1)} s) |",
        f"| 1 s windows / beyond {100 * inflowio.HOLD:g} % | {len(inf.windows)} / {inf.beyond} |",
        f"| RMS deviation of the 1 s means from U0 | {_fmt(100 * inf.rms_deviation)} % |",
        f"| within {100 * inflowio.HOLD:g} % | {held} |",
        f"| mean inflow | {_fmt(inf.u_mean, 'm/s')} |",
        f"| inlet profile: mean RMS of U - u_t(y) | {_fmt(inf.profile_rms_mean, 'm/s')} |",
        f"| fluid volume change over the run | {_fmt(100 * inf.volume_change)} % |",
        "",
        "![inflow](inflow.png)", "",
    ]


def _write_summary(run, bv, iv_mean, iv_last, tf, sl, inf, notes, dest, bv_gap, dp):
    b = run.block
    lines = [
        f"# {run.name}: porous block in a current",
        "",
        f"Output folder `{run.out_dir}`; dx = {run.dx:g} m; block x = {b.x0:g}-{b.x1:g} m, "
        f"y = {b.y_bed:g}-{b.y_top:g} m (H = {b.height:g} m), porosity {b.porosity:g}; means over "
        f"t = {run.averaging[0]:g}-{run.averaging[1]:g} s. Definitions: docs/post-processing.md.",
        "",
    ]
    for n in notes:
        lines += [f"> {n}", ""]
    reatt = "" if bv.reattached or not bv.found else " (not reattached within the grid: a lower bound)"
    lines += [
        "| back vortex | value |", "|---|---|",
        f"| recirculation length L_r (near-bed U_mean < 0, at y = {_fmt(bv.near_bed_y, 'm')}) | "
        f"{_fmt(bv.length, 'm')} = {_fmt(bv.length / b.height)} H{reatt} |",
        f"| separation / reattachment x | {_fmt(bv.x_separation, 'm')} / {_fmt(bv.x_reattachment, 'm')} |",
        f"| reversed near-bed stretches behind the block / joined in the bubble (gaps up to "
        f"{_fmt(bv_gap, 'm')} bridged) | {len(bv.stretches)} / {bv.merged} |",
        f"| area under the dividing streamline | {_fmt(bv.area, 'm^2')} |",
        f"| height of the dividing streamline | {_fmt(bv.height, 'm')} |",
        f"| circulation (integral of mean vorticity) | {_fmt(bv.circulation, 'm^2/s')} |",
        f"| centre (minimum of psi) | ({_fmt(bv.centre_x)}, {_fmt(bv.centre_y)}) m, psi = {_fmt(bv.psi_min, 'm^2/s')} |",
        f"| local minima of psi in the bubble | {len(bv.centres)} |",
        "",
        "| velocity inside the block | mean field | last snapshot |", "|---|---|---|",
        f"| grid nodes | {iv_mean.nodes} | {iv_last.nodes} |",
        f"| U range [m/s] | {_fmt(iv_mean.u_min)} to {_fmt(iv_mean.u_max)} | {_fmt(iv_last.u_min)} to {_fmt(iv_last.u_max)} |",
        f"| V range [m/s] | {_fmt(iv_mean.v_min)} to {_fmt(iv_mean.v_max)} | {_fmt(iv_last.v_min)} to {_fmt(iv_last.v_max)} |",
        f"| max speed (pore) [m/s] | {_fmt(iv_mean.speed_max)} | {_fmt(iv_last.speed_max)} |",
        f"| max superficial speed (n times speed) [m/s] | {_fmt(iv_mean.superficial_speed_max)} | {_fmt(iv_last.superficial_speed_max)} |",
        f"| within the paper's 0-0.2 m/s | {'yes' if iv_mean.within_paper_range else 'no'} | "
        f"{'yes' if iv_last.within_paper_range else 'no'} |",
        "",
        f"| superficial flow through the block (mean field; core inset {_fmt(tf.margin, 'm')}) | value |",
        "|---|---|",
        "".join(f"| discharge at x = {x:g} m, bed to {_fmt(b.y_top - tf.margin, 'm')} | {_fmt(q, 'm^2/s')} |\n"
                for x, q in tf.sections).rstrip("\n"),
        f"| mean n U / n V over the core ({tf.core_nodes} nodes) | {_fmt(tf.core_nu, 'm/s')} / {_fmt(tf.core_nv, 'm/s')} |",
        f"| largest n speed in the core | {_fmt(tf.core_speed_max, 'm/s')} |",
        "",
        f"| drag work of the block, sum of m (a v^2 + b v^3) over its particles (Kp = "
        f"{_fmt(dp.kp, 'm^2')}, Cf = {_fmt(dp.cf)}) | value |", "|---|---|",
        f"| mean over {dp.snapshots} particle snapshots ({_fmt(dp.particles)} particles) | "
        f"{_fmt(dp.total, 'W/m')} (RMS over the snapshots {_fmt(dp.rms, 'W/m')}) |",
        f"| Darcy / Forchheimer part | {_fmt(dp.darcy, 'W/m')} / {_fmt(dp.forchheimer, 'W/m')} |",
        f"| the same law on the mean velocity grid (the mean flow's share) | {_fmt(dp.mean_flow, 'W/m')} |",
        "",
        "| shear layer behind the block (mean field) | value |", "|---|---|",
        f"| spreading rate d delta_w / dx over x = {_fmt(sl.fit_range[0])}-{_fmt(sl.fit_range[1])} m | {_fmt(sl.rate)} |",
        f"| a plane turbulent mixing layer's, {MIXING_LAYER_RATE:g} lambda (lambda = {_fmt(sl.lam)}) | {_fmt(sl.rate_mixing_layer)} |",
        "",
    ] + _inflow_lines(inf) + [
        "![velocity, last snapshot](field_last.png)", "",
        "![mean velocity](field_mean.png)", "",
        "![mean vorticity](vorticity_mean.png)", "",
        "![U profiles](profiles_U.png)", "",
        "![V profiles](profiles_V.png)", "",
        "![near-bed U](nearbed_U.png)", "",
        "Tables: " + ", ".join(f"[{t}]({t})" for t in RUN_TABLES) + ", [metrics.json](metrics.json).",
        "",
    ]
    (dest / "summary.md").write_text("\n".join(lines))


# --- convergence ------------------------------------------------------------------------------------

def profile_difference(y_ref, f_ref, y, f, scale):
    """(points, L2, Linf) of f - f_ref on the reference heights (f interpolated linearly in y);
    L2 = RMS of the difference / scale. Points where either is NaN are left out."""
    ok = np.isfinite(f)
    if ok.sum() < 2:
        return 0, math.nan, math.nan
    fi = np.interp(y_ref, y[ok], f[ok], left=np.nan, right=np.nan)
    both = np.isfinite(fi) & np.isfinite(f_ref)
    if not both.any() or not scale > 0:
        return int(both.sum()), math.nan, math.nan
    d = fi[both] - f_ref[both]
    return int(both.sum()), float(np.sqrt(np.mean(d * d)) / scale), float(np.max(np.abs(d)))


def convergence(out_dirs, dest, reference=None, block_index=0, bridge_gap=BRIDGE_GAP_OVER_H):
    """Overlaid profiles and difference norms of several runs of one case (different dx)."""
    runs = [load_run(d, block_index) for d in out_dirs]
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    if reference is None:
        ref = min(runs, key=lambda r: r.dx)
    else:
        ref = next((r for r in runs if Path(r.out_dir).resolve() == Path(reference).resolve()), None)
        if ref is None:
            raise ValueError(f"--reference {reference} is not one of the compared folders")
    names = [s.name for s in ref.sections]
    rows = []
    def always_wet(sec, f):
        # A point wet in only some samples (the surface) has a mean over few of them: left out
        # where the file says how often it was wet (the means of --window do).
        return f if sec.wet is None else np.where(sec.wet >= ALWAYS_WET, f, np.nan)

    for r in runs:
        by_name = {s.name: s for s in r.sections}
        for s_ref in ref.sections:
            s = by_name.get(s_ref.name)
            if s is None:
                continue
            u_ref = always_wet(s_ref, s_ref.u_mean)
            ok = np.isfinite(u_ref)
            scale = float(np.sqrt(np.mean(u_ref[ok] ** 2))) if ok.any() else math.nan
            nu, l2u, liu = profile_difference(s_ref.y, u_ref, s.y,
                                              always_wet(s, s.u_mean), scale)
            _, l2v, liv = profile_difference(s_ref.y, always_wet(s_ref, s_ref.v_mean), s.y,
                                             always_wet(s, s.v_mean), scale)
            rows.append([str(r.out_dir), r.dx, s_ref.name, s_ref.x, nu, l2u, liu, l2v, liv])
    write_csv(dest / "convergence.csv",
               ["run", "dx", "section", "x", "points", "L2_U_rel", "Linf_U", "L2_V_rel", "Linf_V"], rows)
    bvs = [(r, back_vortex(r.mean, r.block, bridge_gap)) for r in runs]
    write_csv(dest / "convergence_back_vortex.csv",
               ["run", "dx", "recirculation_length", "reattached_within_grid", "area", "circulation", "psi_min",
                "centre_x", "centre_y"],
               [[str(r.out_dir), r.dx, bv.length, int(bv.reattached), bv.area, bv.circulation, bv.psi_min,
                 bv.centre_x, bv.centre_y]
                for r, bv in bvs])
    plt = _plt()
    for which in ("U", "V"):
        n = max(len(names), 1)
        ncol = min(n, 5)
        nrow = int(math.ceil(n / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(2.6 * ncol, 3.0 * nrow), sharey=True, squeeze=False)
        for k, name in enumerate(names):
            ax = axes[k // ncol][k % ncol]
            for r in sorted(runs, key=lambda r: r.dx):
                s = next((s for s in r.sections if s.name == name), None)
                if s is None:
                    continue
                ax.plot(s.u_mean if which == "U" else s.v_mean, s.y, label=f"dx = {r.dx:g} m")
            s_ref = ref.sections[k]
            ax.set_title(f"x = {s_ref.x:g} m\nX/H = {(s_ref.x - ref.block.x0) / ref.block.height:.2f}", fontsize=9)
            ax.axhline(ref.block.y_top, color="0.5", linestyle="--", linewidth=0.8)
            ax.set_xlabel(f"{which} [m/s]")
            if k % ncol == 0:
                ax.set_ylabel("y [m]")
        for k in range(len(names), nrow * ncol):
            axes[k // ncol][k % ncol].axis("off")
        axes[0][0].legend(fontsize=7)
        fig.suptitle(f"{ref.name}: mean {which} profiles across dx", fontsize=10)
        fig.tight_layout()
        fig.savefig(dest / f"convergence_{which}.png", dpi=120)
        plt.close(fig)
    lines = [f"# Convergence across dx: {ref.name}", "",
             f"Reference: `{ref.out_dir}` (dx = {ref.dx:g} m). L2 = RMS over the section of "
             "(profile - reference) / RMS of the reference U (V differences use the same scale); "
             "Linf = largest absolute difference [m/s]. Definitions: docs/post-processing.md.", "",
             "| dx [m] | mean L2 U | max Linf U [m/s] | mean L2 V | L_r [m] | circulation [m^2/s] |",
             "|---|---|---|---|---|---|"]
    for r, bv in sorted(bvs, key=lambda p: p[0].dx):
        mine = [row for row in rows if row[0] == str(r.out_dir)]
        l2u = np.nanmean([row[5] for row in mine]) if mine else math.nan
        liu = np.nanmax([row[6] for row in mine]) if mine else math.nan
        l2v = np.nanmean([row[7] for row in mine]) if mine else math.nan
        lines.append(f"| {r.dx:g} | {_fmt(float(l2u))} | {_fmt(float(liu))} | {_fmt(float(l2v))} | "
                     f"{'' if bv.reattached or not bv.found else '>= '}{_fmt(bv.length)} | "
                     f"{_fmt(bv.circulation)} |")
    lines += ["", "![U across dx](convergence_U.png)", "", "![V across dx](convergence_V.png)", "",
              "Tables: [convergence.csv](convergence.csv), "
              "[convergence_back_vortex.csv](convergence_back_vortex.csv).", ""]
    (dest / "summary.md").write_text("\n".join(lines))
    return rows


# --- command line -----------------------------------------------------------------------------------

def run_window(out_dir):
    """The case's probes.averaging window, cut at the time the run reached (as load_run does)."""
    return _averaging(Path(out_dir), read_case(Path(out_dir)))[0]


def main(argv=None):
    p = argparse.ArgumentParser(prog="post_flume", description=__doc__.split("\n\n")[0])
    p.add_argument("out_dirs", nargs="+", type=Path, help="porosph output folder(s)")
    p.add_argument("--out", type=Path, help="where to write (default OUT/post; required with --convergence)")
    p.add_argument("--convergence", action="store_true",
                   help="compare the folders (one case at different dx) instead")
    p.add_argument("--reference", type=Path, help="reference folder of --convergence (default: smallest dx)")
    p.add_argument("--block", type=int, default=0, help="index of the porous zone that is the block")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"),
                   help="average over T0-T1 s again from the run's grid snapshots and probe samples "
                        "instead of using its means over probes.averaging (porosph_post.window); "
                        "the averaged folder goes to DIR/averaged (default DIR: OUT/post_T0-T1)")
    p.add_argument("--regrid", type=float, nargs=5, metavar=("XMIN", "YMIN", "XMAX", "YMAX", "SPACING"),
                   help="sample the grid means again from the run's particle snapshots on this grid "
                        "instead of using its output.grid (porosph_post.regrid), over --window or "
                        "the case's probes.averaging; the averaged folder goes to DIR/averaged "
                        "(default DIR: OUT/post_regrid)")
    p.add_argument("--bridge-gap", type=float, default=BRIDGE_GAP_OVER_H, metavar="G",
                   help="join reversed near-bed stretches whose positive gap is at most G block "
                        f"heights into one back vortex (default {BRIDGE_GAP_OVER_H:g})")
    a = p.parse_args(argv)
    if not (a.bridge_gap >= 0 and math.isfinite(a.bridge_gap)):
        p.error(f"--bridge-gap must be a finite number >= 0, got {a.bridge_gap}")
    if a.window is not None and not (a.window[0] < a.window[1]):
        p.error(f"--window needs T0 < T1, got {a.window[0]:g} {a.window[1]:g}")
    try:
        spec = None
        if a.regrid is not None:
            spec = regrid.GridSpec(lo=tuple(a.regrid[0:2]), hi=tuple(a.regrid[2:4]), spacing=a.regrid[4])
        if a.convergence:
            if a.out is None:
                p.error("--convergence needs --out")
            dirs, ref = a.out_dirs, a.reference
            if a.window is not None or spec is not None:
                dirs = []
                for k, d in enumerate(a.out_dirs):
                    w = a.out / f"averaged_{k}_{Path(d).resolve().name}"
                    t0, t1 = a.window if a.window is not None else run_window(d)
                    window.rewindow(d, t0, t1, w, spec)
                    if ref is not None and Path(ref).resolve() == Path(d).resolve():
                        ref = w
                    dirs.append(w)
                if a.reference is not None and ref == a.reference:
                    p.error(f"--reference {a.reference} is not one of the compared folders")
            convergence(dirs, a.out, ref, a.block, a.bridge_gap)
            print(f"post_flume: convergence of {len(a.out_dirs)} runs -> {a.out / 'summary.md'}")
            return 0
        if len(a.out_dirs) != 1 and a.out is not None:
            p.error("--out takes one output folder")
        for d in a.out_dirs:
            dest, src = a.out, d
            if a.window is not None or spec is not None:
                t0, t1 = a.window if a.window is not None else run_window(d)
                name = f"post_{t0:g}-{t1:g}" if spec is None else "post_regrid"
                dest = a.out or Path(d) / name
                src = Path(dest) / "averaged"
                info = window.rewindow(d, t0, t1, src, spec)
                what = "grid snapshots" if spec is None else "particle snapshots sampled on the --regrid grid"
                print(f"post_flume: {d}: means over {t0:g}-{t1:g} s from "
                      f"{len(info['grid_snapshots'])} {what} and "
                      f"{max(info['section_samples'].values(), default=0)} probe samples -> {src}")
            m = postprocess(src, dest, a.block, a.bridge_gap)
            bv = m["back_vortex"]
            print(f"post_flume: {d}: L_r = {bv['length']:.4g} m, circulation = "
                  f"{bv['circulation']:.4g} m^2/s -> {Path(dest or Path(d) / 'post') / 'summary.md'}")
        return 0
    except (FileNotFoundError, ValueError, KeyError) as e:
        print(f"post_flume: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
