"""Time averages of a finished run over another window than its case's `probes.averaging`.

    /usr/bin/python3 tools/post_flume.py OUT --window T0 T1 [--out DIR]

The solver writes its means over `probes.averaging` only. To compare two runs over the same
window (a 100 s run against a 40 s one, or the last 20 s of a run against its first), the means
are taken again here from what the run wrote at every sample:

- the probe sections from `probes/<section>.csv` (every sample at `probes.interval`): the mean
  and RMS at each height over the samples with T0 <= t <= T1 where U and V are finite, as the
  solver does, so over the case's own window they equal `probes/<section>_mean.csv`; one more
  column, `wet_fraction`, says in how many of the samples the point was wet (the convergence
  comparison leaves out points at the intermittently wet surface by it);
- the grid from the snapshots `grid/grid_NNNNNN.vti` listed in `grid.pvd` (at `output.interval`)
  with T0 <= t <= T1, per node over the snapshots in which it is wet, and the vorticity of the
  mean velocity by the solver's finite-difference rule (docs/post-processing.md). Where
  `output.interval` is coarser than `probes.interval` these are means over fewer samples than the
  solver's running mean; `window.json` records how many. With a `regrid.GridSpec` the grid
  snapshots are replaced by the particle snapshots sampled on that grid (porosph_post.regrid).

The result is a folder that `postprocess` reads like a run's: `case.resolved.yaml` with
`probes.averaging` set to the window, `probes/<section>_mean.csv`, `grid/mean.csv`, a `grid.pvd`
that lists the window's last snapshot, and copies of `summary.json`, `timeseries.csv` and
`porous_zones.vtp`. It never writes into the run's own folder.
"""

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import yaml

from . import grid as gridio
from . import regrid
from .tables import write_csv

#: Slack on the window's ends, for sample times written with 10 significant digits [s].
TIME_SLACK = 1e-9
GRID_COLUMNS = ("x", "y", "U_mean", "V_mean", "vorticity_mean", "U_rms", "V_rms", "p_mean",
                "wet_fraction")


def grid_vorticity(u, v, spacing):
    """dV/dx - dU/dy on a regular grid (rows y, columns x): central differences where both
    neighbours along an axis have a value, one-sided where one has, nan otherwise (the rule of
    the solver's grid output)."""
    def derivative(f, axis):
        g = np.moveaxis(f, axis, 0)
        pad = np.full((1,) + g.shape[1:], np.nan)
        fm = np.concatenate([pad, g[:-1]])
        fp = np.concatenate([g[1:], pad])
        has_m, has_p = np.isfinite(fm), np.isfinite(fp)
        with np.errstate(invalid="ignore"):
            d = np.where(has_m & has_p, (fp - fm) / (2 * spacing),
                         np.where(has_p, (fp - g) / spacing,
                                  np.where(has_m, (g - fm) / spacing, np.nan)))
        d = np.where(np.isfinite(g), d, np.nan)
        return np.moveaxis(d, 0, axis)
    return derivative(v, 1) - derivative(u, 0)


def _in_window(t, t0, t1):
    return (t >= t0 - TIME_SLACK) & (t <= t1 + TIME_SLACK)


def _frames_in(entries, t0, t1, what):
    """The (time, path) entries of [t0, t1]; refuses a window the entries do not reach."""
    frames = [(t, p) for t, p in entries if _in_window(np.float64(t), t0, t1)]
    span = f"{entries[0][0]:g}-{entries[-1][0]:g} s" if entries else "none"
    if not frames:
        raise ValueError(f"{what}: no snapshot in the window {t0:g}-{t1:g} s (snapshots: {span})")
    if entries[-1][0] < t1 - TIME_SLACK:
        raise ValueError(f"{what}: the snapshots end at {entries[-1][0]:g} s, before the window's end "
                         f"{t1:g} s (snapshots: {span})")
    return frames


def mean_of(grids):
    """(Grid of the means, the last Grid) over an iterable of snapshot Grids (U, V, pressure):
    per node over the snapshots in which it is wet."""
    s_u = s_v = s_uu = s_vv = s_p = n_wet = None
    g, count = None, 0
    for g in grids:
        count += 1
        u, v, p = g["U"], g["V"], g["pressure"]
        wet = np.isfinite(u) & np.isfinite(v)
        if s_u is None:
            s_u, s_v, s_uu, s_vv, s_p = (np.zeros(u.shape) for _ in range(5))
            n_wet = np.zeros(u.shape)
        n_wet += wet
        s_u += np.where(wet, u, 0.0)
        s_v += np.where(wet, v, 0.0)
        s_uu += np.where(wet, u * u, 0.0)
        s_vv += np.where(wet, v * v, 0.0)
        s_p += np.where(wet & np.isfinite(p), p, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        some = n_wet > 0
        u_m = np.where(some, s_u / n_wet, np.nan)
        v_m = np.where(some, s_v / n_wet, np.nan)
        u_rms = np.where(some, np.sqrt(np.maximum(s_uu / n_wet - u_m * u_m, 0.0)), np.nan)
        v_rms = np.where(some, np.sqrt(np.maximum(s_vv / n_wet - v_m * v_m, 0.0)), np.nan)
        p_m = np.where(some, s_p / n_wet, np.nan)
    fields = {"U_mean": u_m, "V_mean": v_m, "vorticity_mean": grid_vorticity(u_m, v_m, g.spacing),
              "U_rms": u_rms, "V_rms": v_rms, "p_mean": p_m, "wet_fraction": n_wet / count}
    return gridio.Grid(x=g.x, y=g.y, fields=fields, time=g.time), g


def average_grid(out_dir, t0, t1):
    """(Grid of the means, [snapshot times used]) over the grid snapshots of [t0, t1]."""
    pvd = Path(out_dir) / "grid.pvd"
    if not pvd.is_file():
        raise FileNotFoundError(f"{pvd}: no grid snapshots (the case has no output.grid)")
    frames = _frames_in(gridio.read_pvd(pvd), t0, t1, str(pvd))
    mean, _ = mean_of(gridio.read_vti(p) for _, p in frames)
    mean.time = frames[-1][0]
    return mean, frames


def average_regrid(out_dir, t0, t1, spec, sampler):
    """(Grid of the means, the last snapshot's Grid, [snapshot times used]) over the particle
    snapshots of [t0, t1], each sampled on the grid `spec` (porosph_post.regrid)."""
    frames = _frames_in(regrid.snapshot_entries(out_dir), t0, t1, str(Path(out_dir) / "particles.pvd"))

    def grids():
        for t, path in frames:
            g = regrid.sample_snapshot(path, sampler, spec)
            g.time = t
            yield g
    mean, last = mean_of(grids())
    return mean, last, frames


def average_section(path, t0, t1):
    """(rows (y, U_mean, U_rms, V_mean, V_rms, wet_fraction), number of sample times) of one
    section's samples over [t0, t1]; wet_fraction is the share of the samples in which the point
    was wet."""
    d = np.genfromtxt(path, delimiter=",", names=True)
    for col in ("t", "y", "U", "V"):
        if d.dtype.names is None or col not in d.dtype.names:
            raise ValueError(f"{path}: no column '{col}' (expected t,y,U,V,...)")
    d = np.atleast_1d(d)
    m = _in_window(d["t"], t0, t1)
    if d["t"].max() < t1 - TIME_SLACK:
        raise ValueError(f"{path}: the samples end at {d['t'].max():g} s, before the window's end {t1:g} s")
    if not m.any():
        raise ValueError(f"{path}: no sample in the window {t0:g}-{t1:g} s "
                         f"(samples: {d['t'].min():g}-{d['t'].max():g} s)")
    rows = []
    samples = int(np.unique(d["t"][m]).size)
    for y in np.unique(d["y"][m]):
        at = m & (d["y"] == y)
        k = at & np.isfinite(d["U"]) & np.isfinite(d["V"])
        wet = k.sum() / max(at.sum(), 1)
        if not k.any():
            rows.append((y, math.nan, math.nan, math.nan, math.nan, wet))
            continue
        u, v = d["U"][k], d["V"][k]
        rows.append((y, u.mean(), u.std(), v.mean(), v.std(), wet))
    return rows, samples


def rewindow(out_dir, t0, t1, dest, regrid_spec=None):
    """Write into dest a folder with the run's means over [t0, t1] (see the module doc); returns
    a dict of what was averaged (also written as dest/window.json). With regrid_spec (a
    porosph_post.regrid.GridSpec) the grid means are taken from the particle snapshots sampled on
    that grid instead of the run's own grid snapshots, and the last one is written as
    dest/grid/regrid_last.vti."""
    out_dir, dest = Path(out_dir).resolve(), Path(dest).resolve()
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
        raise ValueError(f"the window must be two times T0 < T1, got {t0:g} {t1:g}")
    if dest == out_dir or dest in (out_dir / "grid", out_dir / "probes"):
        raise ValueError(f"{dest}: the windowed means must go to a folder of their own, not the run's")
    case_path = out_dir / "case.resolved.yaml"
    if not case_path.is_file():
        raise FileNotFoundError(f"{case_path}: not a porosph output folder (no case.resolved.yaml)")
    case = yaml.safe_load(case_path.read_text())
    last = None
    if regrid_spec is not None:
        sampler = regrid.Sampler.from_case(case, str(case_path))
        mean, last, frames = average_regrid(out_dir, t0, t1, regrid_spec, sampler)
    elif (out_dir / "grid.pvd").is_file():
        mean, frames = average_grid(out_dir, t0, t1)
    else:
        mean, frames = None, []
    sections = {}
    for sec in (case.get("probes") or {}).get("sections") or []:
        p = out_dir / "probes" / f"{sec['name']}.csv"
        if not p.is_file():
            raise FileNotFoundError(f"{p}: the samples of section '{sec['name']}' are missing")
        sections[sec["name"]] = average_section(p, t0, t1)
    if mean is None and not sections:
        raise ValueError(f"{out_dir}: neither grid snapshots nor probe sections to average")

    (dest / "grid").mkdir(parents=True, exist_ok=True)
    (dest / "probes").mkdir(exist_ok=True)
    case.setdefault("probes", {})["averaging"] = {"start": float(t0), "end": float(t1)}
    if regrid_spec is not None:
        case.setdefault("output", {})["grid"] = {
            "min": [float(regrid_spec.lo[0]), float(regrid_spec.lo[1])],
            "max": [float(regrid_spec.hi[0]), float(regrid_spec.hi[1])],
            "spacing": float(regrid_spec.spacing)}
    (dest / "case.resolved.yaml").write_text(
        f"# {case_path} with probes.averaging set to {t0:g}-{t1:g} s by porosph_post.window\n"
        + yaml.safe_dump(case, sort_keys=False))
    for name in ("summary.json", "timeseries.csv", "porous_zones.vtp"):
        if (out_dir / name).is_file():
            shutil.copy(out_dir / name, dest / name)
    for name, (rows, _) in sections.items():
        write_csv(dest / "probes" / f"{name}_mean.csv",
                  ("y", "U_mean", "U_rms", "V_mean", "V_rms", "wet_fraction"), rows, digits=12)
    if mean is not None:
        X, Y = mean.mesh()
        cols = [X, Y] + [mean[c] for c in GRID_COLUMNS[2:]]
        write_csv(dest / "grid" / "mean.csv", GRID_COLUMNS,
                  np.column_stack([c.ravel() for c in cols]), digits=12)
        t_last, last_path = frames[-1]
        if last is not None:
            last_path = dest / "grid" / "regrid_last.vti"
            gridio.write_vti(last_path, last)
        rel = os.path.relpath(Path(last_path).resolve(), dest)
        (dest / "grid.pvd").write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
            f'<Collection>\n<DataSet timestep="{t_last:.10g}" group="" part="0" file="{rel}"/>\n'
            "</Collection>\n</VTKFile>\n")
    info = {"run": str(out_dir), "window": [t0, t1],
            "grid_snapshots": [t for t, _ in frames],
            "grid_from": "particle snapshots (--regrid)" if regrid_spec is not None else "grid snapshots",
            "section_samples": {n: k for n, (_, k) in sections.items()}}
    (dest / "window.json").write_text(json.dumps(info, indent=2))
    return info
