#!/usr/bin/python3
"""Reads the output of a tiny `porosph run` back with VTK's own XML readers (python3-vtk9).

Usage (as ctest runs it, with Debian's /usr/bin/python3 which has python3-vtk9 and numpy):
    check_vtk_readback.py <porosph-binary> <scratch-dir>
        writes <scratch>/case.yaml, runs `porosph run case.yaml --out <scratch>/out` and checks
        particles.pvd, every fluid .vtp it lists, and walls.vtp.
    check_vtk_readback.py --vtp <file.vtp> --points N
        checks one .vtp only (e.g. tests/unit/sample.vtp written by test_output).

Exits 0 and prints a summary on success; exits 1 with a message naming the failed check.
"""

import math
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

# The tiny case and what it must produce (see the contract in the header of this file).
CASE_YAML = """\
name: readback
domain: {min: [-0.05, -0.05], max: [0.15, 0.15]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01}
fluid:
  - box: {min: [0, 0], max: [0.1, 0.05]}
walls:
  - tank: {min: [0, 0], max: [0.1, 0.1], sides: [left, right, bottom]}
output: {directory: out, interval: 0.01}
time: {end: 0.02}
"""
RHO, G, DX = 1000.0, 9.81, 0.01
FLUID_TOP = 0.05
EXPECTED_TIMES = [0.0, 0.01, 0.02]
# Lattice points at lo + (i + 0.5) dx in [0, 0.1] x [0, 0.05].
EXPECTED_FLUID = round(0.1 / DX) * round(0.05 / DX)  # 10 x 5 = 50
# Three layers outside [0, 0.1]^2 on the left, right (3 x 10 each) and bottom ((10 + 6) x 3).
LAYERS = 3
EXPECTED_WALLS = 2 * LAYERS * 10 + (10 + 2 * LAYERS) * LAYERS  # 108
REQUIRED_ARRAYS = ("pressure", "velocity", "density", "id")
HYDROSTATIC_TOL = 0.30


class CheckFailed(Exception):
    """A failed check; the message says which and why."""


def check(cond, msg):
    if not cond:
        raise CheckFailed(msg)


def read_vtp(path):
    """Reads a .vtp with vtkXMLPolyDataReader; returns (polydata, {name: numpy array})."""
    path = pathlib.Path(path)
    check(path.is_file(), f"{path}: file missing")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    check(reader.GetErrorCode() == 0, f"{path}: VTK reader error code {reader.GetErrorCode()}")
    poly = reader.GetOutput()
    pd = poly.GetPointData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k))
              for k in range(pd.GetNumberOfArrays())}
    return poly, arrays


def check_vtp(path, expected_points):
    """Generic checks of one particle file; returns its arrays (and 'points')."""
    poly, arrays = read_vtp(path)
    n = poly.GetNumberOfPoints()
    check(n == expected_points, f"{path}: {n} points, expected {expected_points}")
    check(poly.GetNumberOfVerts() == n, f"{path}: {poly.GetNumberOfVerts()} verts for {n} points")
    for name in REQUIRED_ARRAYS:
        check(name in arrays, f"{path}: point array '{name}' missing (have {sorted(arrays)})")
    for name, a in arrays.items():
        check(a.shape[0] == n, f"{path}: array '{name}' has {a.shape[0]} tuples, expected {n}")
        check(np.all(np.isfinite(a)), f"{path}: array '{name}' has non-finite values")
    check(arrays["velocity"].ndim == 2 and arrays["velocity"].shape[1] == 3,
          f"{path}: velocity is not a 3-component array")
    ids = arrays["id"]
    check(len(np.unique(ids)) == n, f"{path}: ids are not unique")
    pts = vtk_to_numpy(poly.GetPoints().GetData()) if n > 0 else np.zeros((0, 3))
    check(np.all(np.isfinite(pts)), f"{path}: non-finite point coordinates")
    arrays["points"] = pts
    arrays["TIME"] = field_time(poly)
    return arrays


def field_time(poly):
    """The TIME field-data value, or None if absent."""
    fd = poly.GetFieldData()
    arr = fd.GetArray("TIME") if fd is not None else None
    return None if arr is None else arr.GetValue(0)


def read_pvd(pvd):
    """[(time, absolute path)] of the DataSet entries of a .pvd, via ElementTree."""
    check(pvd.is_file(), f"{pvd}: file missing")
    try:
        root = ET.parse(pvd).getroot()
    except ET.ParseError as e:
        raise CheckFailed(f"{pvd}: not valid XML: {e}") from e
    check(root.tag == "VTKFile" and root.get("type") == "Collection",
          f"{pvd}: root is not <VTKFile type=\"Collection\">")
    entries = []
    for ds in root.iter("DataSet"):
        rel = ds.get("file")
        check(rel is not None and not pathlib.Path(rel).is_absolute(),
              f"{pvd}: DataSet file '{rel}' is not a relative path")
        entries.append((float(ds.get("timestep")), pvd.parent / rel))
    return entries


def check_hydrostatic(arrays, path):
    """Pressures >= 0 (to round-off: 1e-9 of the hydrostatic scale) and the deepest particle
    within 30% of rho g (top - y)."""
    p = arrays["pressure"]
    check(np.all(p >= -1e-9 * RHO * G * FLUID_TOP), f"{path}: negative pressure (min {p.min():.6g} Pa)")
    deepest = int(np.argmin(arrays["points"][:, 1]))
    y = arrays["points"][deepest, 1]
    expected = RHO * G * (FLUID_TOP - y)
    got = p[deepest]
    check(abs(got - expected) <= HYDROSTATIC_TOL * expected,
          f"{path}: deepest particle (y = {y:.4g}) has p = {got:.6g} Pa, "
          f"expected {expected:.6g} Pa within {HYDROSTATIC_TOL:.0%}")
    return got, expected


def check_fluid_series(out):
    """Checks particles.pvd and the fluid files; returns summary lines."""
    entries = read_pvd(out / "particles.pvd")
    times = [t for t, _ in entries]
    check(len(entries) == len(EXPECTED_TIMES),
          f"particles.pvd: {len(entries)} time steps {times}, expected {EXPECTED_TIMES}")
    lines = []
    for (t, path), t_exp in zip(entries, EXPECTED_TIMES):
        check(math.isclose(t, t_exp, abs_tol=1e-9), f"{path}: time {t}, expected {t_exp}")
        a = check_vtp(path, EXPECTED_FLUID)
        if a["TIME"] is not None:
            check(math.isclose(a["TIME"], t, abs_tol=1e-12),
                  f"{path}: TIME field {a['TIME']} differs from the .pvd timestep {t}")
        if "kind" in a:
            check(np.all(a["kind"] == 0), f"{path}: non-fluid particles in a fluid file")
        lines.append(f"  t = {t:<6g} {path.name}: {EXPECTED_FLUID} fluid particles, "
                     f"p_max = {a['pressure'].max():.4g} Pa")
    first = check_vtp(entries[0][1], EXPECTED_FLUID)
    check(np.all(first["velocity"] == 0.0), f"{entries[0][1]}: initial velocity is not zero")
    last_path = entries[-1][1]
    got, expected = check_hydrostatic(check_vtp(last_path, EXPECTED_FLUID), last_path)
    lines.append(f"  deepest fluid particle at t = {times[-1]:g}: p = {got:.4g} Pa "
                 f"(rho g h = {expected:.4g} Pa)")
    return lines


def check_walls(out):
    a = check_vtp(out / "walls.vtp", EXPECTED_WALLS)
    if "kind" in a:
        check(np.all(a["kind"] == 1), "walls.vtp: non-wall particles in the wall file")
    return [f"  walls.vtp: {EXPECTED_WALLS} wall particles"]


def run_case(porosph, scratch):
    """Writes the case and runs porosph on it; returns the output folder."""
    scratch.mkdir(parents=True, exist_ok=True)
    case = scratch / "case.yaml"
    case.write_text(CASE_YAML)
    out = scratch / "out"
    cmd = [str(porosph), "run", str(case), "--out", str(out), "--overwrite"]
    try:
        proc = subprocess.run(cmd, cwd=scratch, capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise CheckFailed(f"`{' '.join(cmd)}` could not run: {e}") from e
    check(proc.returncode == 0,
          f"`{' '.join(cmd)}` exited with {proc.returncode}\n"
          f"--- stdout ---\n{proc.stdout[-4000:]}\n--- stderr ---\n{proc.stderr[-4000:]}")
    for name in ("timeseries.csv", "case.resolved.yaml", "summary.json"):
        check((out / name).is_file(), f"{out / name}: missing from the run's output")
    return out


def main(argv):
    if len(argv) == 5 and argv[1] == "--vtp" and argv[3] == "--points":
        a = check_vtp(argv[2], int(argv[4]))
        print(f"vtk_readback: OK: {argv[2]}: {int(argv[4])} points, arrays "
              f"{sorted(k for k in a if k not in ('points', 'TIME'))}, TIME = {a['TIME']}")
        return 0
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    out = run_case(pathlib.Path(argv[1]).resolve(), pathlib.Path(argv[2]).resolve())
    lines = check_fluid_series(out) + check_walls(out)
    print("vtk_readback: OK\n" + "\n".join(lines))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except CheckFailed as e:
        print(f"vtk_readback: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
