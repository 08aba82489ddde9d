"""The solver's grid sampling done again on the particle snapshots, on any grid.

    /usr/bin/python3 tools/post_flume.py OUT --regrid XMIN YMIN XMAX YMAX SPACING [--window T0 T1]

A case's `output.grid` is fixed before the run: if the back vortex turns out longer than the grid
(its L_r is then only a bound), or a figure needs another region, the run would have to be
repeated. The particle snapshots `vtk/fluid_NNNNNN.vtp` (listed in `particles.pvd`, one per
`output.interval`) hold everything the solver's sampler reads, so the grid can be sampled again
from them, on a grid of the user's choice:

- at each node x the solver's `linear_corrected` interpolation (src/porosph/app/probes.cpp,
  docs/post-processing.md): weights w_j = m_j / rho_j W(|x - r_j|, s_j) over the fluid particles
  within the kernel's support (s_j = n_j^-1/2 with `numerics.h_scaling: porosity`, else 1),
  m_j = rho0 dx^2; the moments M = sum w P P^T, b_f = sum w P f with P = (1, (r_j - x) / h); the
  value is the first unknown of M a = b_f, or the Shepard value b_f0 / sum w where det M
  <= 1e-4 (sum w)^3 (a one-sided neighbourhood); the node is dry (nan) where sum w < 0.2;
  periodic axes by the nearest image;
- the vorticity by the solver's finite-difference rule (porosph_post.window.grid_vorticity).

On the case's own grid this gives the solver's snapshots to round-off
(tests/python/test_post_flume_run.py). The means are over the particle snapshots of the window,
at `output.interval`, as `--window` takes them from the grid snapshots; the solver's own running
mean samples at `probes.interval`, so the two are the same means where the intervals are equal
(tested) and means over fewer samples otherwise (`window.json` records which).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import grid as gridio

#: Shepard sum below which a node is dry (porosph kDryFraction).
DRY_FRACTION = 0.2
#: det M relative to (sum w)^3 below which the node falls back to the Shepard value.
DET_FLOOR = 1e-4
#: Nodes at most (the solver's kMaxGridNodes is larger; this bounds the memory of one frame).
MAX_NODES = 2_000_000


@dataclass
class GridSpec:
    """Nodes lo + (i, j) spacing, i < nx, j < ny (the solver's output.grid rule)."""

    lo: tuple
    hi: tuple
    spacing: float

    def __post_init__(self):
        vals = list(self.lo) + list(self.hi) + [self.spacing]
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"--regrid: every value must be a finite number, got {vals}")
        if not self.spacing > 0:
            raise ValueError(f"--regrid: the spacing must be > 0, got {self.spacing:g}")
        for k in range(2):
            if not self.hi[k] > self.lo[k]:
                raise ValueError(f"--regrid: max must be > min on each axis, got min "
                                 f"({self.lo[0]:g}, {self.lo[1]:g}) max ({self.hi[0]:g}, {self.hi[1]:g})")
        if self.nx < 2 or self.ny < 2:
            raise ValueError(f"--regrid: {self.nx} x {self.ny} nodes; the grid needs at least 2 "
                             "along each axis")
        if self.nx * self.ny > MAX_NODES:
            raise ValueError(f"--regrid: {self.nx} x {self.ny} nodes, more than {MAX_NODES}; use a "
                             "larger spacing or a smaller box")

    def _count(self, k):
        return int(math.floor((self.hi[k] - self.lo[k]) / self.spacing + 1e-9)) + 1

    @property
    def nx(self):
        return self._count(0)

    @property
    def ny(self):
        return self._count(1)

    @property
    def x(self):
        return self.lo[0] + np.arange(self.nx) * self.spacing

    @property
    def y(self):
        return self.lo[1] + np.arange(self.ny) * self.spacing


def _cubic_spline(q):
    return np.where(q < 1.0, 1.0 - 1.5 * q * q + 0.75 * q ** 3,
                    np.where(q < 2.0, 0.25 * (2.0 - q) ** 3, 0.0))


def _wendland_c2(q):
    t = np.maximum(1.0 - 0.5 * q, 0.0)
    return np.where(q < 2.0, t ** 4 * (2.0 * q + 1.0), 0.0)


#: kernel name -> (W(q) / sigma, sigma h^2); support 2h for both.
KERNELS = {"cubic_spline": (_cubic_spline, 10.0 / (7.0 * math.pi)),
           "wendland_c2": (_wendland_c2, 7.0 / (4.0 * math.pi))}


@dataclass
class Sampler:
    """What the solver's ProbeSampler takes from the case."""

    h: float
    kernel: str
    mass: float
    rho0: float
    h_scaled: bool
    lo: tuple
    hi: tuple
    periodic: tuple

    @classmethod
    def from_case(cls, case, where="case.resolved.yaml"):
        try:
            num, phys, dom = case["numerics"], case["physics"], case["domain"]
            dx = float(num["dx"])
            kernel = str(num.get("kernel", "cubic_spline"))
            h_scaling = str(num.get("h_scaling", "none"))
            rho0 = float(phys.get("density", 1000.0))
            lo, hi = [float(v) for v in dom["min"]], [float(v) for v in dom["max"]]
            periodic = [bool(v) for v in dom.get("periodic", [False, False])]
            h = float(num.get("h_over_dx", 1.3)) * dx
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"{where}: cannot read the kernel and domain ({e})") from e
        if kernel not in KERNELS:
            raise ValueError(f"{where}: numerics.kernel '{kernel}' is not one of {sorted(KERNELS)}")
        if h_scaling not in ("none", "porosity"):
            raise ValueError(f"{where}: numerics.h_scaling '{h_scaling}' is not none or porosity")
        return cls(h=h, kernel=kernel, mass=rho0 * dx * dx, rho0=rho0,
                   h_scaled=h_scaling == "porosity", lo=tuple(lo), hi=tuple(hi), periodic=tuple(periodic))

    def sample(self, nodes, r, u, p, n, rho):
        """U, V, p, n at the nodes (N x 2) from the fluid particles at r (M x 2) with velocity u
        (M x 2), pressure p, porosity n and density rho; nan at dry nodes."""
        nodes = np.asarray(nodes, dtype=float)
        r = np.asarray(r, dtype=float)
        s = 1.0 / np.sqrt(n) if self.h_scaled else np.ones(len(r))
        support = 2.0 * self.h
        cell = support * (float(s.max()) if len(s) and self.h_scaled else 1.0)
        lo, hi = np.array(self.lo), np.array(self.hi)
        # The solver's cells: `cell` wide, the last one on an axis taking the remainder.
        ncell = np.maximum(np.floor((hi - lo) / cell).astype(int), 1)

        def cell_of(x):
            c = np.floor((x - lo) / cell).astype(int)
            for k in range(2):
                c[:, k] = np.clip(c[:, k], 0, ncell[k] - 1)
            return c

        pc = cell_of(r)
        pid = pc[:, 1] * ncell[0] + pc[:, 0]
        order = np.argsort(pid, kind="stable")
        counts = np.bincount(pid, minlength=ncell[0] * ncell[1])
        starts = np.concatenate([[0], np.cumsum(counts)])
        nc = cell_of(nodes)
        nn = len(nodes)
        sums = np.zeros((nn, 6))        # M00 M01 M02 M11 M12 M22
        rhs = np.zeros((nn, 4, 3))      # b_f for f = U, V, p, n
        f = np.column_stack([u[:, 0], u[:, 1], p, n])
        w_of, sigma = KERNELS[self.kernel]
        length = hi - lo
        seen = []
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                c = nc + np.array([dx, dy])
                ok = np.ones(nn, dtype=bool)
                for k in range(2):
                    if self.periodic[k]:
                        c[:, k] = np.mod(c[:, k], ncell[k])
                    else:
                        ok &= (c[:, k] >= 0) & (c[:, k] < ncell[k])
                cid = np.where(ok, c[:, 1] * ncell[0] + c[:, 0], -1)
                # A cell that a node already visited (a narrow periodic axis) is not summed twice.
                for prev in seen:
                    cid = np.where(cid == prev, -1, cid)
                seen.append(cid)
                valid = cid >= 0
                cnt = np.where(valid, counts[np.maximum(cid, 0)], 0)
                if cnt.sum() == 0:
                    continue
                node_i = np.repeat(np.arange(nn), cnt)
                first = np.repeat(np.where(valid, starts[np.maximum(cid, 0)], 0) - np.cumsum(cnt) + cnt, cnt)
                j = order[first + np.arange(cnt.sum())]
                d = nodes[node_i] - r[j]                      # x - r_j
                for k in range(2):
                    if self.periodic[k]:
                        d[:, k] -= length[k] * np.round(d[:, k] / length[k])
                dist = np.hypot(d[:, 0], d[:, 1])
                sj = s[j]
                near = dist * dist < (support * sj) ** 2
                node_i, j, d, dist, sj = node_i[near], j[near], d[near], dist[near], sj[near]
                hj = self.h * sj
                rho_j = np.where(rho[j] > 0, rho[j], n[j] * self.rho0)
                w = self.mass / rho_j * sigma / (hj * hj) * w_of(dist / hj)
                P1, P2 = -d[:, 0] / self.h, -d[:, 1] / self.h
                for col, val in enumerate((w, w * P1, w * P2, w * P1 * P1, w * P1 * P2, w * P2 * P2)):
                    sums[:, col] += np.bincount(node_i, weights=val, minlength=nn)
                for q in range(4):
                    fq = f[j, q]
                    for a, Pa in enumerate((np.ones_like(P1), P1, P2)):
                        rhs[:, q, a] += np.bincount(node_i, weights=w * Pa * fq, minlength=nn)
        M = np.empty((nn, 3, 3))
        idx = {(0, 0): 0, (0, 1): 1, (0, 2): 2, (1, 1): 3, (1, 2): 4, (2, 2): 5}
        for (a, b), col in idx.items():
            M[:, a, b] = M[:, b, a] = sums[:, col]
        total = sums[:, 0]
        out = np.full((nn, 4), np.nan)
        wet = total >= DRY_FRACTION
        with np.errstate(invalid="ignore", divide="ignore"):
            out[wet] = rhs[wet, :, 0] / total[wet, None]
        det = np.linalg.det(M)
        lin = wet & (np.abs(det) > DET_FLOOR * total ** 3)
        if lin.any():
            sol = np.linalg.solve(M[lin][:, None, :, :], rhs[lin][..., None])[..., 0]
            out[lin] = sol[:, :, 0]
        return out[:, 0], out[:, 1], out[:, 2], out[:, 3]


def sample_snapshot(path, sampler, spec):
    """The Grid (U, V, vorticity, pressure, porosity, velocity) of one particle snapshot."""
    from .io import KIND_FLUID, read_vtp  # VTK (python3-vtk9) only where particles are read
    from .window import grid_vorticity
    d = read_vtp(path)
    keep = d["kind"] == KIND_FLUID if "kind" in d else np.ones(len(d["points"]), dtype=bool)
    for name in ("velocity", "pressure", "porosity", "density"):
        if name not in d:
            raise ValueError(f"{path}: no point array '{name}'")
    X, Y = np.meshgrid(spec.x, spec.y)
    nodes = np.column_stack([X.ravel(), Y.ravel()])
    u, v, p, n = sampler.sample(nodes, d["points"][keep, :2], d["velocity"][keep, :2],
                                d["pressure"][keep], d["porosity"][keep], d["density"][keep])
    shape = (spec.ny, spec.nx)
    U, V = u.reshape(shape), v.reshape(shape)
    vel = np.stack([U, V, np.zeros(shape)], axis=-1)
    return gridio.Grid(x=spec.x, y=spec.y, fields={
        "velocity": vel, "U": U, "V": V, "vorticity": grid_vorticity(U, V, spec.spacing),
        "pressure": p.reshape(shape), "porosity": n.reshape(shape)})


def snapshot_entries(out_dir):
    """[(time, path)] of the run's particle snapshots (particles.pvd)."""
    from .io import read_pvd_entries
    pvd = Path(out_dir) / "particles.pvd"
    if not pvd.is_file():
        raise FileNotFoundError(f"{pvd}: no particle snapshots to sample")
    return read_pvd_entries(pvd)
