"""The energy the porous block takes out of the flow: the work of its Darcy-Forchheimer drag.

The paper (§4, Figs. 23-24) says that at n = 0.475 "the energy dissipation in the vicinity of
the pore structure is weak" and at n = 0.349 "relatively strong", without a measure. The one the
model defines: inside a zone every particle feels -a v - b |v| v per unit mass (METHOD.md §2),
a = nu n / Kp, b = Cf n^2 / sqrt(Kp), with the particle's own porosity n (the interface layer
included), so the drag takes out, per unit width of the flume,

    P = sum_j m_j (a_j |v_j|^2 + b_j |v_j|^3)          [W/m],  m_j = rho0 dx^2,

P_darcy and P_forchheimer its two parts. It is taken from each particle snapshot of the window
(`vtk/fluid_NNNNNN.vtp`, one per `output.interval`: velocity, porosity, zone) and averaged; the
particles of zone `block_index` count. Kp and Cf come from the zone's closure in the resolved
case (wu2020, engelund or direct; src/porosph/physics/porous.cpp), tested against
`porosph check`. Beside it, the same law on the time-averaged grid, P_mean = sum over the nodes
with n < 1 of rho0 n (a |v_mean|^2 + b |v_mean|^3) dA (the water's mass per area is rho0 n), n the
zone's porosity field itself (n_w inside, linear across the interface layer of half-width dx,
src/porosph/physics/porous.cpp; box zones), not the grid's interpolated porosity, which the
kernel spreads 2h farther: the work of the drag on the mean flow alone. P - P_mean is the work on the fluctuations (with these
particle velocities, mostly their noise).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

D0 = 0.01  # the reference stone size of the paper's eq. 12 [m]


def zone_coefficients(zone, where="case.resolved.yaml"):
    """(n_w, Kp [m^2], Cf [-]) of a porous zone of the resolved case (its closure)."""
    try:
        n = float(zone["porosity"])
        closure = str(zone.get("closure", "wu2020"))
        if n >= 1.0:
            return n, math.inf, 0.0
        if closure == "direct":
            return n, float(zone["kp"]), float(zone["cf"])
        d50 = float(zone["d50"])
        if closure == "wu2020":
            kp = 1.643e-7 * (d50 / D0) ** 1.57 * n ** 3 / (1.0 - n) ** 2
            return n, kp, 100.0 * (d50 * math.sqrt(n / kp)) ** -1.5
        if closure == "engelund":
            alpha, beta = float(zone.get("alpha", 1000.0)), float(zone.get("beta", 1.1))
            kp = n ** 3 * d50 ** 2 / (alpha * (1.0 - n) ** 2)
            return n, kp, beta * (1.0 - n) / (n ** 3 * d50) * math.sqrt(kp)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{where}: porous zone {zone!r}: cannot read its closure ({e})") from e
    raise ValueError(f"{where}: porous zone closure '{closure}' is not wu2020, engelund or direct")


@dataclass
class DragPower:
    """Mean drag work of one porous zone over a window of particle snapshots [W/m]."""

    total: float = math.nan
    darcy: float = math.nan
    forchheimer: float = math.nan
    rms: float = math.nan          # RMS over the snapshots of the total, about its mean
    snapshots: int = 0
    particles: float = math.nan    # mean number of particles of the zone per snapshot
    kp: float = math.nan
    cf: float = math.nan
    mean_flow: float = math.nan    # the same drag law on the mean velocity field [W/m]


def snapshot_power(v, n, zone_of, index, mass, nu, kp, cf):
    """(Darcy, Forchheimer) drag work [W/m] of the particles with zone == index."""
    k = zone_of == index
    speed = np.hypot(v[k, 0], v[k, 1])
    a = nu * n[k] / kp
    b = cf * n[k] ** 2 / math.sqrt(kp)
    return float(np.sum(mass * a * speed ** 2)), float(np.sum(mass * b * speed ** 3))


def drag_power(out_dir, case, t0, t1, index=0):
    """DragPower of porous zone `index` over the run's particle snapshots with t0 <= t <= t1."""
    from .io import KIND_FLUID, read_pvd_entries, read_vtp  # VTK (python3-vtk9)
    out_dir = Path(out_dir)
    zones = case.get("porous") or []
    if not 0 <= index < len(zones):
        raise ValueError(f"{out_dir}: no porous zone {index} (the case has {len(zones)})")
    _, kp, cf = zone_coefficients(zones[index], str(out_dir / "case.resolved.yaml"))
    dx = float(case["numerics"]["dx"])
    rho0 = float((case.get("physics") or {}).get("density", 1000.0))
    nu = float((case.get("physics") or {}).get("viscosity", 1e-6))
    mass = rho0 * dx * dx
    pvd = out_dir / "particles.pvd"
    if not pvd.is_file():
        raise FileNotFoundError(f"{pvd}: no particle snapshots")
    frames = [(t, p) for t, p in read_pvd_entries(pvd) if t0 - 1e-9 <= t <= t1 + 1e-9]
    out = DragPower(kp=kp, cf=cf)
    if not frames:
        return out
    parts, counts = [], []
    for _, path in frames:
        d = read_vtp(path)
        for name in ("velocity", "porosity", "zone"):
            if name not in d:
                raise ValueError(f"{path}: no point array '{name}'")
        fluid = d["kind"] == KIND_FLUID if "kind" in d else np.ones(len(d["zone"]), dtype=bool)
        zone_of = np.where(fluid, d["zone"], -1)
        parts.append(snapshot_power(d["velocity"][:, :2], d["porosity"], zone_of, index, mass, nu, kp, cf))
        counts.append(int(np.sum(zone_of == index)))
    arr = np.array(parts)
    total = arr.sum(axis=1)
    out.darcy, out.forchheimer = float(arr[:, 0].mean()), float(arr[:, 1].mean())
    out.total, out.rms = float(total.mean()), float(total.std())
    out.snapshots, out.particles = len(frames), float(np.mean(counts))
    return out


def box_porosity(zone, X, Y, half_width):
    """The solver's porosity field of one box zone at the points (X, Y): n_w inside, 1 outside,
    n = 1 + (n_w - 1) t, t = clamp((half_width - d) / (2 half_width), 0, 1) with d the signed
    distance to the box (negative inside). Zones of another shape raise ValueError."""
    box = zone.get("box") if isinstance(zone, dict) else None
    if not box:
        raise ValueError(f"porous zone {zone!r} is not a box (the mean-flow drag work needs a box)")
    (x0, y0), (x1, y1) = [float(v) for v in box["min"]], [float(v) for v in box["max"]]
    dx = np.maximum(np.maximum(x0 - X, X - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - Y, Y - y1), 0.0)
    outside = np.hypot(dx, dy)
    inside = np.minimum(np.minimum(X - x0, x1 - X), np.minimum(Y - y0, y1 - Y))
    d = np.where((dx > 0) | (dy > 0), outside, -np.maximum(inside, 0.0))
    t = np.clip((half_width - d) / (2.0 * half_width), 0.0, 1.0)
    return 1.0 + (float(zone["porosity"]) - 1.0) * t


def mean_flow_power(mean, porosity, spacing, rho0, nu, kp, cf):
    """The drag law on a mean pore-velocity grid (U_mean, V_mean) with porosity on its nodes:
    sum over wet nodes with n < 1 of rho0 n (a |v|^2 + b |v|^3) spacing^2 [W/m]."""
    u, v = mean["U_mean"], mean["V_mean"]
    n = np.asarray(porosity, dtype=float)
    k = np.isfinite(u) & np.isfinite(v) & np.isfinite(n) & (n < 1.0 - 1e-12)
    speed = np.hypot(u[k], v[k])
    a = nu * n[k] / kp
    b = cf * n[k] ** 2 / math.sqrt(kp)
    return float(np.sum(rho0 * n[k] * (a * speed ** 2 + b * speed ** 3)) * spacing ** 2)
