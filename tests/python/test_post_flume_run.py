#!/usr/bin/python3
"""End to end: a tiny `porosph run` with output.grid, its .vti files read back with VTK's own
reader (python3-vtk9), and the flume post-processing run on the folder.

Usage (as ctest runs it):  test_post_flume_run.py <porosph-binary> <scratch-dir>

The case: a periodic open channel 1 m long, 0.2 m deep, dx = 0.02 m, at a uniform 0.1 m/s,
over a porous block (n = 0.45) 0.4 m long and 0.12 m high, for 0.3 s. Checked:
  - grid.pvd lists the snapshots at t = 0, 0.1, 0.2, 0.3 s; VTK reads each .vti with the
    grid's dimensions, origin and spacing, TIME and the arrays velocity, U, V, vorticity,
    pressure, porosity; porosph_post.grid's numpy reader gives the same values;
  - at t = 0 (all particles at u = (0.1, 0)): U = 0.1 and V = 0 at every wet node to 1e-9
    (the linear-corrected interpolation reproduces a constant), vorticity 0 to 1e-9, porosity
    0.45 at nodes farther than the kernel support 2h plus the interface half-width dx from the
    block's sides and top, 1 at nodes that far outside it;
  - grid/mean.csv at the nodes of the section x = 0.81 m equals probes/x0.81_mean.csv (same
    sampler, same sampling times, same window) to 1e-8 m/s; grid/mean.vti reads back in VTK;
  - the run stopped at 0.2 s and resumed to 0.3 s has the same time-averaged grid (to 1e-9);
  - a run that goes unstable (gravity upward) still writes its time averages (over the samples
    before the failure) and post_flume.py flags its status;
  - tools/post_flume.py writes every figure and table;
  - `post_flume.py --window`: on the same case with snapshots at every probe sample
    (output.interval = probes.interval = 0.05 s), the means taken again from the snapshots and
    probe samples over the case's own window equal the solver's running means (grid/mean.csv
    and the sections' _mean.csv; the vorticity of the mean velocity by the solver's rule) to
    1e-9 m/s; over 0.2-0.3 s a node's mean and RMS equal numpy's over the three snapshots read
    directly; `--convergence --window` averages each run into its own folder and maps
    `--reference` onto it (one outside the set is refused); a window past the run's end is
    refused with a message and writes nothing.
"""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "tools"))

import numpy as np  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader  # noqa: E402

from porosph_post import flume, grid as gridio  # noqa: E402

DX = 0.02
H_SUPPORT = 2 * 1.3 * DX  # cubic spline support 2h, h = 1.3 dx
BLOCK = (0.3, 0.7, -0.06, 0.12)  # reaches 3 layers into the bed, as the flume cases
CASE = f"""\
name: post_flume_run
domain: {{min: [0, -0.08], max: [1.0, 0.3], periodic: [true, false]}}
physics: {{gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}}
numerics: {{dx: {DX}}}
fluid:
  - box: {{min: [0, 0], max: [1.0, 0.2]}}
    initial_velocity: {{type: uniform, value: [0.1, 0]}}
walls:
  - tank: {{min: [0, 0], max: [1.0, 0.25], sides: [bottom]}}
porous:
  - box: {{min: [{BLOCK[0]}, {BLOCK[2]}], max: [{BLOCK[1]}, {BLOCK[3]}]}}
    porosity: 0.45
    d50: 0.01
output:
  interval: 0.1
  grid: {{min: [0.01, 0.01], max: [0.99, 0.21], spacing: 0.02}}
probes:
  interval: 0.05
  sections:
    - {{name: x0.81, x: 0.81, y_min: 0.01, y_max: 0.19, count: 10}}
    - {{name: x0.41, x: 0.41, y_min: 0.01, y_max: 0.19, count: 10}}
  averaging: {{start: 0.1, end: 0.3}}
time: {{end: 0.3}}
"""
NX, NY = 50, 11  # nodes 0.01 ... 0.99 and 0.01 ... 0.21
ARRAYS = ("velocity", "U", "V", "vorticity", "pressure", "porosity")


class CheckFailed(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise CheckFailed(msg)


def vtk_read(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(str(path))
    r.Update()
    img = r.GetOutput()
    check(img is not None and img.GetNumberOfPoints() > 0, f"{path}: VTK read no points")
    pd = img.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    t = vtk_to_numpy(img.GetFieldData().GetArray("TIME"))[0]
    return img, arrays, float(t)


def check_window(porosph, scratch):
    """post_flume.py --window against the solver's own means (see the module doc)."""
    (scratch / "every_sample.yaml").write_text(CASE.replace("  interval: 0.1\n", "  interval: 0.05\n", 1))
    out = scratch / "out_every_sample"
    r = subprocess.run([str(porosph), "run", str(scratch / "every_sample.yaml"), "--out", str(out),
                        "--overwrite", "--quiet", "--threads", "1"], capture_output=True, text=True)
    check(r.returncode == 0, f"porosph run (every sample) failed ({r.returncode}):\n{r.stderr}")
    check(len(gridio.read_pvd(out / "grid.pvd")) == 7, "output.interval 0.05 s: expected 7 snapshots")
    post = [sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(out)]
    dest = scratch / "window_same"
    r = subprocess.run(post + ["--window", "0.1", "0.3", "--out", str(dest)], capture_output=True, text=True)
    check(r.returncode == 0, f"post_flume --window failed:\n{r.stdout}{r.stderr}")
    mine, solver = gridio.read_mean(dest / "averaged"), gridio.read_mean(out)
    # mean.csv holds 10 significant digits: 1e-9 m/s for U, V; 1e-9 of the largest |value| for
    # the vorticity (up to 20 1/s here) and the pressure.
    for col in ("U_mean", "V_mean", "U_rms", "V_rms", "vorticity_mean", "wet_fraction"):
        a, b = mine[col], solver[col]
        tol = 1e-9 * (np.nanmax(np.abs(b)) if col == "vorticity_mean" else 1.0)
        check(np.array_equal(np.isnan(a), np.isnan(b)), f"--window: {col} wet nodes differ")
        check(np.nanmax(np.abs(a - b)) < tol, f"--window: {col} differs from the solver's by "
              f"{np.nanmax(np.abs(a - b))}")
    p_scale = np.nanmax(np.abs(solver["p_mean"]))
    check(np.nanmax(np.abs(mine["p_mean"] - solver["p_mean"])) < 1e-9 * p_scale, "--window: p_mean differs")
    for name in ("x0.81", "x0.41"):
        a = flume.read_section_mean(dest / "averaged" / "probes" / f"{name}_mean.csv")
        b = flume.read_section_mean(out / "probes" / f"{name}_mean.csv")
        for col in ("y", "U_mean", "U_rms", "V_mean", "V_rms"):
            check(np.allclose(a[col], b[col], rtol=0, atol=1e-9, equal_nan=True),
                  f"--window: section {name} {col} differs from the solver's")
        # How often each point was wet: in this channel a section point is wet in every sample
        # (the solver's mean is a number) or in none (nan; the surface stays between two points).
        w = a["wet_fraction"]
        check(np.all((w == 1.0) == np.isfinite(b["U_mean"])) and np.all(w[~np.isfinite(b["U_mean"])] < 1),
              f"--window: section {name} wet_fraction {w}")
    for name in flume.RUN_FIGURES + flume.RUN_TABLES + ("summary.md", "metrics.json"):
        check((dest / name).is_file(), f"--window: no {name}")
    # Over 0.2-0.3 s: numpy over the snapshots at 0.2, 0.25 and 0.3 s read directly.
    dest2 = scratch / "window_late"
    r = subprocess.run(post + ["--window", "0.2", "0.3", "--out", str(dest2)], capture_output=True, text=True)
    check(r.returncode == 0, f"post_flume --window 0.2 0.3 failed:\n{r.stdout}{r.stderr}")
    late = gridio.read_mean(dest2 / "averaged")
    snaps = [gridio.read_vti(p) for t, p in gridio.read_pvd(out / "grid.pvd") if t > 0.19]
    check(len(snaps) == 3, f"expected 3 snapshots in 0.2-0.3 s, got {len(snaps)}")
    j, i = 5, 40
    us = np.array([g["U"][j, i] for g in snaps])
    check(np.isfinite(us).all(), "node (40, 5) is not wet")
    check(abs(late["U_mean"][j, i] - us.mean()) < 1e-11 and abs(late["U_rms"][j, i] - us.std()) < 1e-11,
          f"--window 0.2-0.3: U at a node {late['U_mean'][j, i]}, numpy {us.mean()}")
    check(abs(late["U_mean"][j, i] - solver["U_mean"][j, i]) > 1e-6,
          "--window 0.2-0.3 gives the case window's mean: the window was not applied")
    # --convergence with --window: each run averaged into its own folder, the reference mapped.
    conv = scratch / "window_convergence"
    base_out = scratch / "out"
    r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), "--convergence",
                        str(base_out), str(out), "--window", "0.2", "0.3", "--reference", str(out),
                        "--out", str(conv)], capture_output=True, text=True)
    check(r.returncode == 0, f"--convergence --window failed:\n{r.stdout}{r.stderr}")
    check((conv / "averaged_0_out" / "grid" / "mean.csv").is_file() and
          (conv / "averaged_1_out_every_sample" / "grid" / "mean.csv").is_file(),
          "--convergence --window: the averaged folders are missing")
    with open(conv / "convergence.csv") as f:
        rows = list(csv.DictReader(f))
    ref_rows = [q for q in rows if q["run"].endswith("averaged_1_out_every_sample")]
    check(len(ref_rows) == 2 and all(float(q["L2_U_rel"]) == 0.0 for q in ref_rows),
          f"--convergence --window: the reference's rows {ref_rows}")
    # The two runs differ only in how often they wrote snapshots, which cuts a few steps short to
    # land on the output times: over 0.2-0.3 s their section means (the same 0.05 s probe
    # samples) differ by 7e-8 m/s; 1e-6 m/s is a hundredth of a per cent of the 0.1 m/s flow.
    other = [q for q in rows if q["run"].endswith("averaged_0_out")]
    check(len(other) == 2 and all(0 < float(q["Linf_U"]) < 1e-6 for q in other),
          f"--convergence --window: the sections differ between the runs: {other}")
    r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), "--convergence",
                        str(base_out), str(out), "--window", "0.2", "0.3", "--reference", str(scratch),
                        "--out", str(scratch / "window_badref")], capture_output=True, text=True)
    check(r.returncode == 2 and "is not one of the compared folders" in r.stderr,
          f"--reference outside the set: rc {r.returncode}, {r.stderr!r}")
    # A window past the run's end is refused.
    dest3 = scratch / "window_past"
    r = subprocess.run(post + ["--window", "0.1", "5", "--out", str(dest3)], capture_output=True, text=True)
    check(r.returncode == 2 and "before the window's end 5 s" in r.stderr and not dest3.exists(),
          f"--window past the end: rc {r.returncode}, {r.stderr!r}")


def compare_sampled(sampled, solver, where):
    """A grid sampled again from the particles against the solver's snapshot: the same dry
    nodes, the values to round-off (1e-9 of the field's largest |value|, at least 1e-12)."""
    for name in ("U", "V", "vorticity", "pressure", "porosity"):
        a, b = sampled[name], solver[name]
        check(np.array_equal(np.isnan(a), np.isnan(b)), f"{where}: {name} is dry at other nodes")
        if not np.isfinite(b).any():
            continue
        err, scale = np.nanmax(np.abs(a - b)), max(np.nanmax(np.abs(b)), 1e-3)
        check(err <= 1e-9 * scale, f"{where}: {name} differs from the solver's by {err} (of {scale})")


def check_regrid(porosph, scratch):
    """post_flume.py --regrid (porosph_post.regrid) against the solver's own grid sampling."""
    from porosph_post import regrid, window
    import yaml

    out = scratch / "out"
    case = yaml.safe_load((out / "case.resolved.yaml").read_text())
    own = regrid.GridSpec(lo=(0.01, 0.01), hi=(0.99, 0.21), spacing=0.02)
    snaps = dict(regrid.snapshot_entries(out))
    solver_frames = gridio.read_pvd(out / "grid.pvd")
    check(len(snaps) == len(solver_frames) == 4, f"{len(snaps)} particle and {len(solver_frames)} grid snapshots")
    # 1. Every snapshot on the case's own grid (periodic x: nodes within 2h of x = 0 and 1 m see
    #    particles across the seam; a porous block; dry nodes above the surface).
    sampler = regrid.Sampler.from_case(case)
    for (t, grid_path), (tp, part_path) in zip(solver_frames, sorted(snaps.items())):
        check(abs(t - tp) < 1e-9, f"snapshot times {t} and {tp}")
        compare_sampled(regrid.sample_snapshot(part_path, sampler, own), gridio.read_vti(grid_path),
                        f"regrid t = {t:g} s")
    # 2. With numerics.h_scaling: porosity (the support of particle j is 2h / sqrt(n_j)); n = 0.8
    #    keeps that support (0.058 m) within the three wall layers under the block.
    (scratch / "h_scaled.yaml").write_text(
        CASE.replace("numerics: {dx: ", "numerics: {h_scaling: porosity, dx: ")
        .replace("porosity: 0.45", "porosity: 0.8").replace("time: {end: 0.3}", "time: {end: 0.1}"))
    out_h = scratch / "out_h_scaled"
    r = subprocess.run([str(porosph), "run", str(scratch / "h_scaled.yaml"), "--out", str(out_h),
                        "--overwrite", "--quiet", "--threads", "1"], capture_output=True, text=True)
    check(r.returncode == 0, f"porosph run (h_scaling porosity) failed ({r.returncode}):\n{r.stderr}")
    case_h = yaml.safe_load((out_h / "case.resolved.yaml").read_text())
    sampler_h = regrid.Sampler.from_case(case_h)
    check(sampler_h.h_scaled, "h_scaling: porosity not read")
    t, grid_path = gridio.read_pvd(out_h / "grid.pvd")[-1]
    compare_sampled(regrid.sample_snapshot(dict(regrid.snapshot_entries(out_h))[t], sampler_h, own),
                    gridio.read_vti(grid_path), f"regrid, h_scaling porosity, t = {t:g} s")
    # 3. post_flume --regrid on the case's own grid over the case's window: the solver's means
    #    (on the run with a snapshot at every probe sample, as the solver's running mean samples).
    post = [sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(scratch / "out_every_sample")]
    dest = scratch / "regrid_own"
    r = subprocess.run(post + ["--regrid", "0.01", "0.01", "0.99", "0.21", "0.02", "--out", str(dest)],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"post_flume --regrid failed:\n{r.stdout}{r.stderr}")
    mine, solver = gridio.read_mean(dest / "averaged"), gridio.read_mean(scratch / "out_every_sample")
    for col in ("U_mean", "V_mean", "U_rms", "V_rms", "vorticity_mean", "wet_fraction"):
        a, b = mine[col], solver[col]
        tol = 1e-9 * (np.nanmax(np.abs(b)) if col == "vorticity_mean" else 1.0)
        check(np.array_equal(np.isnan(a), np.isnan(b)) and np.nanmax(np.abs(a - b)) < tol,
              f"--regrid on the case's grid: {col} differs from the solver's mean by "
              f"{np.nanmax(np.abs(a - b))}")
    post = [sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(out)]
    for name in flume.RUN_FIGURES + flume.RUN_TABLES + ("summary.md", "metrics.json"):
        check((dest / name).is_file(), f"--regrid: no {name}")
    # 4. A finer grid over another region: the nodes it shares with the case's grid (every other
    #    one) carry the solver's values; the last snapshot is written as a .vti VTK reads.
    dest = scratch / "regrid_fine"
    r = subprocess.run(post + ["--regrid", "0.21", "0.01", "0.79", "0.21", "0.01", "--window", "0.2", "0.3",
                               "--out", str(dest)], capture_output=True, text=True)
    check(r.returncode == 0, f"post_flume --regrid (fine) failed:\n{r.stdout}{r.stderr}")
    _, arrays, t_last = vtk_read(dest / "averaged" / "grid" / "regrid_last.vti")
    fine = gridio.read_vti(dest / "averaged" / "grid" / "regrid_last.vti")
    check(fine["U"].shape == (21, 59) and abs(t_last - 0.3) < 1e-9,
          f"regrid_last.vti: shape {fine['U'].shape}, TIME {t_last}")
    check(np.array_equal(arrays["U"].reshape(fine["U"].shape), fine["U"], equal_nan=True),
          "regrid_last.vti: VTK and porosph_post.grid read different values")
    coarse = gridio.read_vti(solver_frames[-1][1])
    i0 = int(round((0.21 - 0.01) / 0.02))
    for name in ("U", "V", "pressure", "porosity"):
        a, b = fine[name][::2, ::2], coarse[name][:, i0:i0 + 30]
        check(np.array_equal(np.isnan(a), np.isnan(b)) and
              np.nanmax(np.abs(a - b)) <= 1e-9 * max(np.nanmax(np.abs(b)), 1e-3),
              f"--regrid fine grid: {name} at the shared nodes differs from the solver's")
    info = json.loads((dest / "averaged" / "window.json").read_text())
    check(np.allclose(info["grid_snapshots"], [0.2, 0.3], atol=1e-9) and "particle" in info["grid_from"],
          f"window.json: {info}")
    # 5. Bad input: an empty box, and a run without particle snapshots.
    r = subprocess.run(post + ["--regrid", "0.5", "0.01", "0.4", "0.21", "0.02", "--out", str(scratch / "regrid_bad")],
                       capture_output=True, text=True)
    check(r.returncode == 2 and "max must be > min" in r.stderr and not (scratch / "regrid_bad").exists(),
          f"--regrid with max < min: rc {r.returncode}, {r.stderr!r}")
    try:
        window.rewindow(dest / "averaged", 0.2, 0.3, scratch / "regrid_none", own)
        check(False, "--regrid on a folder without particles.pvd was not refused")
    except FileNotFoundError as e:
        check("particles.pvd" in str(e), f"no particles.pvd: {e}")


def check_drag_work(porosph, scratch, out):
    """The block's drag work in post_flume's metrics: Kp and Cf as `porosph check` prints them,
    the mean over the window's particle snapshots, per particle by the drag law."""
    import re
    import yaml
    from porosph_post import dissipation
    from porosph_post.io import read_pvd_entries, read_vtp

    r = subprocess.run([str(porosph), "check", str(scratch / "case.yaml")], capture_output=True, text=True)
    m = re.search(r"Kp = ([0-9.e+-]+) m\^2, Cf = ([0-9.e+-]+);", r.stdout + r.stderr)
    check(r.returncode == 0 and m is not None, f"porosph check: no Kp, Cf in {r.stdout!r}")
    dw = json.loads((out / "post" / "metrics.json").read_text())["drag_work"]
    for key, printed in (("kp", float(m.group(1))), ("cf", float(m.group(2)))):
        check(abs(dw[key] / printed - 1) < 5e-4, f"drag work: {key} {dw[key]}, porosph check {printed}")
    # The window 0.1-0.3 s holds the snapshots at 0.1, 0.2 and 0.3 s; each particle of zone 0
    # by its own porosity and speed, in a plain loop.
    case = yaml.safe_load((out / "case.resolved.yaml").read_text())
    _, kp, cf = dissipation.zone_coefficients(case["porous"][0])
    mass, nu = 1000.0 * DX * DX, 1e-6
    totals = []
    for t, path in [(t, p) for t, p in read_pvd_entries(out / "particles.pvd") if t > 0.05]:
        d = read_vtp(path)
        w = 0.0
        for k in range(len(d["zone"])):
            if d["zone"][k] != 0 or d["kind"][k] != 0:
                continue
            nk, sp = d["porosity"][k], math.hypot(d["velocity"][k][0], d["velocity"][k][1])
            w += mass * (nu * nk / kp * sp ** 2 + cf * nk ** 2 / math.sqrt(kp) * sp ** 3)
        totals.append(w)
    check(dw["snapshots"] == 3 and len(totals) == 3, f"drag work over {dw['snapshots']} snapshots, expected 3")
    check(abs(dw["total"] / (sum(totals) / 3) - 1) < 1e-12 and dw["total"] > 0,
          f"drag work {dw['total']} W/m, the loop gives {sum(totals) / 3}")
    check(0 < dw["mean_flow"] and math.isfinite(dw["mean_flow"]), f"mean-flow drag work {dw['mean_flow']}")


def main():
    porosph, scratch = Path(sys.argv[1]), Path(sys.argv[2])
    scratch.mkdir(parents=True, exist_ok=True)
    (scratch / "case.yaml").write_text(CASE)
    out = scratch / "out"
    r = subprocess.run([str(porosph), "run", str(scratch / "case.yaml"), "--out", str(out), "--overwrite",
                        "--quiet", "--threads", "1"], capture_output=True, text=True)
    check(r.returncode == 0, f"porosph run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")

    entries = gridio.read_pvd(out / "grid.pvd")
    times = [t for t, _ in entries]
    check(np.allclose(times, [0.0, 0.1, 0.2, 0.3], atol=1e-9), f"grid.pvd times {times}")
    for t_expected, path in entries:
        img, arrays, t = vtk_read(path)
        check(img.GetDimensions() == (NX, NY, 1), f"{path}: dimensions {img.GetDimensions()}")
        check(np.allclose(img.GetOrigin(), (0.01, 0.01, 0)), f"{path}: origin {img.GetOrigin()}")
        check(np.allclose(img.GetSpacing(), (0.02, 0.02, 1)), f"{path}: spacing {img.GetSpacing()}")
        check(abs(t - t_expected) < 1e-9, f"{path}: TIME {t}, pvd says {t_expected}")
        for name in ARRAYS:
            check(name in arrays, f"{path}: no array {name} (has {sorted(arrays)})")
        mine = gridio.read_vti(path)
        for name in ARRAYS:
            a = arrays[name].reshape(mine[name].shape)
            check(np.array_equal(a, mine[name], equal_nan=True), f"{path}: {name} differs between readers")

    g0 = gridio.read_vti(entries[0][1])
    wet = np.isfinite(g0["U"])
    check(wet.sum() > 0.8 * NX * (NY - 1), f"t = 0: only {wet.sum()} wet nodes")
    check(np.max(np.abs(g0["U"][wet] - 0.1)) < 1e-9, f"t = 0: U - 0.1 up to {np.max(np.abs(g0['U'][wet] - 0.1))}")
    check(np.max(np.abs(g0["V"][wet])) < 1e-9, "t = 0: V not 0")
    w = g0["vorticity"][np.isfinite(g0["vorticity"])]
    check(w.size > 0 and np.max(np.abs(w)) < 1e-9, "t = 0: vorticity not 0")
    X, Y = g0.mesh()
    x0, x1, _, y1 = BLOCK
    m = H_SUPPORT + DX  # the kernel support plus the porosity's interface half-width dx
    deep_in = (X > x0 + m) & (X < x1 - m) & (Y < y1 - m) & wet
    far_out = ((X < x0 - m) | (X > x1 + m) | (Y > y1 + m)) & wet
    check(deep_in.sum() >= 10 and np.allclose(g0["porosity"][deep_in], 0.45, atol=1e-9),
          f"porosity inside the block: {np.unique(g0['porosity'][deep_in])}")
    check(far_out.sum() >= 100 and np.allclose(g0["porosity"][far_out], 1.0, atol=1e-9),
          "porosity outside the block is not 1")

    mean = gridio.read_mean(out)
    check(mean["U_mean"].shape == (NY, NX), f"mean.csv shape {mean['U_mean'].shape}")
    sec = flume.read_section_mean(out / "probes" / "x0.81_mean.csv")
    i = int(np.argmin(np.abs(mean.x - 0.81)))
    for k, y in enumerate(sec["y"]):
        j = int(np.argmin(np.abs(mean.y - y)))
        for col, scol in (("U_mean", "U_mean"), ("V_mean", "V_mean"), ("U_rms", "U_rms")):
            a, b = mean[col][j, i], sec[scol][k]
            check((np.isnan(a) and np.isnan(b)) or abs(a - b) < 1e-8,
                  f"grid {col} at (0.81, {y}) = {a}, section {b}")
    _, marrays, _ = vtk_read(out / "grid" / "mean.vti")
    for name in ("velocity_mean", "U_mean", "V_mean", "vorticity_mean", "U_rms", "V_rms",
                 "pressure_mean", "wet_fraction"):
        check(name in marrays, f"mean.vti: no array {name}")
    check(np.array_equal(marrays["U_mean"], mean["U_mean"].ravel(), equal_nan=False) or
          np.allclose(marrays["U_mean"], mean["U_mean"].ravel(), atol=1e-9, equal_nan=True),
          "mean.vti and mean.csv differ")

    # The same run stopped at t = 0.2 s and resumed to 0.3 s: the time-averaged grid continues
    # from the checkpoint's running sums (grid/mean_state.bin), so it equals the uninterrupted one.
    out_b = scratch / "out_resumed"
    base = [str(porosph), "run", str(scratch / "case.yaml"), "--quiet", "--threads", "1"]
    for args in (["--out", str(out_b), "--overwrite", "--end-time", "0.2"],
                 ["--resume", str(out_b), "--end-time", "0.3"]):
        r = subprocess.run(base + args, capture_output=True, text=True)
        check(r.returncode == 0, f"porosph {' '.join(args)} failed:\n{r.stdout}\n{r.stderr}")
    check(len(gridio.read_pvd(out_b / "grid.pvd")) == 4, "resumed grid.pvd does not list 4 snapshots")
    mean_b = gridio.read_mean(out_b)
    for col in ("U_mean", "V_mean", "U_rms", "V_rms", "wet_fraction"):
        check(np.allclose(mean_b[col], mean[col], rtol=0, atol=1e-9, equal_nan=True),
              f"resumed run: grid {col} differs from the uninterrupted run by "
              f"{np.nanmax(np.abs(mean_b[col] - mean[col]))}")

    # A run that goes unstable (gravity upward: the water leaves the domain at t ~ 0.33 s)
    # still writes its time averages, over the samples taken before the failure.
    (scratch / "unstable.yaml").write_text(
        CASE.replace("gravity: [0, -9.81]", "gravity: [0, 9.81]").replace("time: {end: 0.3}", "time: {end: 3}"))
    out_u = scratch / "out_unstable"
    r = subprocess.run([str(porosph), "run", str(scratch / "unstable.yaml"), "--out", str(out_u),
                        "--overwrite", "--quiet", "--threads", "1"], capture_output=True, text=True)
    check(r.returncode == 4, f"the upward-gravity run should stop as unstable (4), got {r.returncode}")
    mean_u = gridio.read_mean(out_u)
    sec_u = flume.read_section_mean(out_u / "probes" / "x0.81_mean.csv")
    check(mean_u is not None and np.isfinite(mean_u["U_mean"]).any(), "unstable run: no grid mean")
    j = int(np.argmin(np.abs(mean_u.y - sec_u["y"][3])))
    i = int(np.argmin(np.abs(mean_u.x - 0.81)))
    check(abs(mean_u["U_mean"][j, i] - sec_u["U_mean"][3]) < 1e-8, "unstable run: grid mean != section mean")
    r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(out_u)],
                       capture_output=True, text=True)
    check(r.returncode == 0 and "status is 'unstable'" in (out_u / "post" / "summary.md").read_text(),
          f"post_flume on the unstable run:\n{r.stdout}{r.stderr}")

    r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(out)],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"post_flume.py failed:\n{r.stdout}\n{r.stderr}")
    for name in flume.RUN_FIGURES + flume.RUN_TABLES + ("summary.md", "metrics.json"):
        p = out / "post" / name
        check(p.is_file() and p.stat().st_size > 0, f"post-processing did not write {p}")
    check_drag_work(porosph, scratch, out)
    check_window(porosph, scratch)
    check_regrid(porosph, scratch)
    print(f"post_flume_run: {len(entries)} .vti snapshots read back by VTK; t = 0 field exact; "
          f"grid mean = section mean; {len(flume.RUN_FIGURES)} figures written; --window = solver means; "
          f"--regrid = solver sampling")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except CheckFailed as e:
        print(f"post_flume_run: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
