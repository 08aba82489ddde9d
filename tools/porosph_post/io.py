"""Readers for the porosph output folder contract.

OUT/particles.pvd      ParaView collection: <DataSet timestep="t" file="vtk/fluid_000003.vtp"/>
OUT/vtk/*.vtp          binary VTK XML PolyData; point arrays id, velocity (3), pressure, density,
                       porosity, zone, surface, superficial_velocity, div_u, kind (0 fluid, 1 wall)
OUT/walls.vtp          the wall particles
OUT/timeseries.csv     one row per step (t, dt, step, ppe_iterations, ...)
OUT/case.resolved.yaml the fully resolved case; read here with a tiny line-based reader so that
                       PyYAML is not needed.
"""

import csv
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import vtk
from vtk.util import numpy_support

#: Value of the `kind` point array for fluid particles (porosph ParticleKind::fluid).
KIND_FLUID = 0
#: Value of the `kind` point array for wall particles (porosph ParticleKind::wall).
KIND_WALL = 1


def read_vtp(path):
    """Read one VTK XML PolyData file into a dict of numpy arrays.

    The dict holds 'points' (N x 3, m) and one entry per point array, named as in the file
    (vectors are N x 3, scalars N). Arrays are copies, independent of the VTK reader.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such VTK file")
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    if reader.GetErrorCode() != 0 or poly is None:
        raise RuntimeError(f"{path}: vtkXMLPolyDataReader failed")
    fields = {}
    points = poly.GetPoints()
    if points is None or poly.GetNumberOfPoints() == 0:
        fields["points"] = np.zeros((0, 3))
    else:
        fields["points"] = np.array(numpy_support.vtk_to_numpy(points.GetData()), dtype=float)
    point_data = poly.GetPointData()
    for i in range(point_data.GetNumberOfArrays()):
        array = point_data.GetArray(i)
        if array is None:  # a non-numeric array
            continue
        fields[array.GetName()] = np.array(numpy_support.vtk_to_numpy(array))
    return fields


def read_pvd_entries(pvd_path):
    """List of (time, absolute path of the .vtp) from a .pvd collection, sorted by time."""
    pvd_path = Path(pvd_path)
    if not pvd_path.is_file():
        raise FileNotFoundError(f"{pvd_path}: no such .pvd file")
    root = ET.parse(pvd_path).getroot()
    entries = []
    for dataset in root.iter("DataSet"):
        time = dataset.get("timestep")
        file = dataset.get("file")
        if time is None or file is None:
            raise ValueError(f"{pvd_path}: DataSet without timestep= or file=")
        entries.append((float(time), (pvd_path.parent / file).resolve()))
    entries.sort(key=lambda entry: entry[0])
    return entries


def read_series(pvd_path):
    """Read a .pvd series into a list of (time, dict of numpy arrays incl. 'points'), by time."""
    return [(time, read_vtp(path)) for time, path in read_pvd_entries(pvd_path)]


def fluid_only(fields):
    """The fields restricted to fluid particles (kind == 0); unchanged if there is no `kind`."""
    kind = fields.get("kind")
    if kind is None:
        return fields
    mask = np.asarray(kind).reshape(-1) == KIND_FLUID
    return {name: np.asarray(values)[mask] for name, values in fields.items()}


def read_timeseries(csv_path):
    """OUT/timeseries.csv as a dict column name -> numpy float array."""
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{csv_path}: empty file")
    header, body = rows[0], [r for r in rows[1:] if r]
    data = np.array(body, dtype=float).reshape(len(body), len(header))
    return {name: data[:, j] for j, name in enumerate(header)}


def read_reference_csv(path):
    """A two-column reference file with one header line (e.g. T_star,Z_star) as (x, y) arrays."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] < 2:
        raise ValueError(f"{path}: expected at least two columns")
    return data[:, 0].copy(), data[:, 1].copy()


# --- case.resolved.yaml ---------------------------------------------------------------------------

_KEY_LINE = re.compile(r"^(?P<indent> *)(?P<key>[A-Za-z_][A-Za-z0-9_]*):(?:\s+(?P<value>.*?))?\s*$")


def _strip_comment(line):
    """Drop a trailing `# comment` that is not inside double quotes."""
    in_quotes = False
    for i, ch in enumerate(line):
        if ch == '"':
            in_quotes = not in_quotes
        elif ch == "#" and not in_quotes and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def read_case_scalars(yaml_path):
    """Scalar and flow values of the block-style maps of a resolved case, by dotted path.

    A tiny line-based reader for the format porosph writes (2-space block maps, flow lists and
    flow maps on one line): {'numerics.dx': '0.0073', 'physics.gravity': '[0, -9.81]', ...}.
    Values are the raw text (quotes removed); entries under YAML lists (`- box: ...`) are skipped.
    """
    values = {}
    stack = []  # (indent, key) of the enclosing block maps
    for raw in Path(yaml_path).read_text().splitlines():
        line = _strip_comment(raw).rstrip()
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip(" "))
        while stack and stack[-1][0] >= indent:
            stack.pop()
        if line.lstrip().startswith("-"):
            # A list item: it and everything indented below it are skipped (not needed so far).
            stack.append((indent, None))
            continue
        match = _KEY_LINE.match(line)
        if not match or any(k is None for _, k in stack):
            continue
        key = match.group("key")
        value = match.group("value")
        if value:
            path = ".".join([k for _, k in stack] + [key])
            values[path] = value.strip().strip('"')
        else:
            stack.append((indent, key))
    return values


def case_real(yaml_path, dotted_key, default=None):
    """A real-valued key of case.resolved.yaml (e.g. 'numerics.dx'), or `default` if absent."""
    value = read_case_scalars(yaml_path).get(dotted_key)
    if value is None:
        if default is None:
            raise KeyError(f"{yaml_path}: key {dotted_key} not found")
        return default
    return float(value)


def case_real_list(yaml_path, dotted_key, default=None):
    """A flow list of reals (e.g. 'physics.gravity' -> [0.0, -9.81]), or `default` if absent."""
    value = read_case_scalars(yaml_path).get(dotted_key)
    if value is None:
        if default is None:
            raise KeyError(f"{yaml_path}: key {dotted_key} not found")
        return default
    text = value.strip()
    if not (text.startswith("[") and text.endswith("]")):
        raise ValueError(f"{yaml_path}: {dotted_key} = {value!r} is not a flow list")
    return [float(x) for x in text[1:-1].split(",") if x.strip()]
