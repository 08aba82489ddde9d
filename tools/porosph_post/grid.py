"""Readers of the gridded output of porosph (case key output.grid), numpy only (no vtk).

OUT/grid.pvd                   ParaView collection of the snapshots, one per output time
OUT/grid/grid_NNNNNN.vti       VTK XML ImageData, raw appended binary (UInt64 headers, Float64):
                               point arrays velocity (3), U, V, vorticity, pressure, porosity;
                               field data TIME
OUT/grid/mean.vti, mean.csv    the time-averaged grid: x, y, U_mean, V_mean, vorticity_mean,
                               U_rms, V_rms, p_mean, wet_fraction (x fastest)

A field is returned as a `Grid`: node coordinates x (nx), y (ny) and 2D arrays indexed [j, i]
(row j = height y[j], column i = abscissa x[i]); NaN where the node was dry.
"""

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Grid:
    """Values on the nodes x[i], y[j]; fields[name] has shape (ny, nx) or (ny, nx, comps)."""

    x: np.ndarray
    y: np.ndarray
    fields: dict = field(default_factory=dict)
    time: float = float("nan")

    @property
    def spacing(self):
        return float(self.x[1] - self.x[0]) if len(self.x) > 1 else float(self.y[1] - self.y[0])

    def __getitem__(self, name):
        return self.fields[name]

    def mesh(self):
        """(X, Y) node coordinates, shape (ny, nx)."""
        return np.meshgrid(self.x, self.y)


_ATTR = re.compile(r'(\w+)="([^"]*)"')


def _attrs(tag):
    return dict(_ATTR.findall(tag))


def read_vti(path):
    """Read a .vti written by porosph (raw appended, UInt64 headers, Float64 arrays)."""
    path = Path(path)
    data = path.read_bytes()
    marker = data.find(b"<AppendedData")
    if marker < 0:
        raise ValueError(f"{path}: no <AppendedData> (only porosph's raw appended .vti is read)")
    header = data[:marker].decode("ascii")
    start = data.index(b"_", data.index(b">", marker)) + 1
    vtk_file = _attrs(re.search(r"<VTKFile[^>]*>", header).group(0))
    if vtk_file.get("header_type", "UInt32") != "UInt64" or vtk_file.get("byte_order") != "LittleEndian":
        raise ValueError(f"{path}: expected header_type UInt64, LittleEndian")
    image = _attrs(re.search(r"<ImageData[^>]*>", header).group(0))
    ext = [int(v) for v in image["WholeExtent"].split()]
    origin = [float(v) for v in image["Origin"].split()]
    spacing = [float(v) for v in image["Spacing"].split()]
    nx, ny = ext[1] - ext[0] + 1, ext[3] - ext[2] + 1
    x = origin[0] + spacing[0] * np.arange(ext[0], ext[1] + 1)
    y = origin[1] + spacing[1] * np.arange(ext[2], ext[3] + 1)

    def block(offset):
        at = start + offset
        nbytes = int(np.frombuffer(data, dtype="<u8", count=1, offset=at)[0])
        return np.frombuffer(data, dtype="<f8", count=nbytes // 8, offset=at + 8).copy()

    grid = Grid(x=x, y=y)
    for tag in re.findall(r"<DataArray[^>]*/>", header):
        a = _attrs(tag)
        if a.get("type") != "Float64" or a.get("format") != "appended":
            raise ValueError(f"{path}: array {a.get('Name')} is not appended Float64")
        values = block(int(a["offset"]))
        if a["Name"] == "TIME":
            grid.time = float(values[0])
            continue
        comps = int(a.get("NumberOfComponents", "1"))
        shape = (ny, nx) if comps == 1 else (ny, nx, comps)
        grid.fields[a["Name"]] = values.reshape(shape)
    return grid


def write_vti(path, grid):
    """Write a Grid as porosph writes its snapshots (raw appended, UInt64 headers, Float64; the
    field data TIME), so that read_vti and ParaView read it back."""
    nx, ny = len(grid.x), len(grid.y)
    blob = bytearray()

    def append(values):
        offset = len(blob)
        a = np.ascontiguousarray(values, dtype="<f8").ravel()
        blob.extend(np.uint64(a.nbytes).astype("<u8").tobytes())
        blob.extend(a.tobytes())
        return offset

    xml = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
           'header_type="UInt64">\n'
           f'<ImageData WholeExtent="0 {nx - 1} 0 {ny - 1} 0 0" Origin="{float(grid.x[0])!r} {float(grid.y[0])!r} 0" '
           f'Spacing="{grid.spacing!r} {grid.spacing!r} 1">\n<FieldData>\n'
           f'<DataArray type="Float64" Name="TIME" NumberOfTuples="1" format="appended" '
           f'offset="{append([float(grid.time)])}"/>\n</FieldData>\n'
           f'<Piece Extent="0 {nx - 1} 0 {ny - 1} 0 0">\n<PointData>\n')
    for name, values in grid.fields.items():
        comps = 1 if values.ndim == 2 else values.shape[2]
        xml += (f'<DataArray type="Float64" Name="{name}" NumberOfComponents="{comps}" '
                f'format="appended" offset="{append(values)}"/>\n')
    xml += '</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n<AppendedData encoding="raw">\n_'
    data = xml.encode("ascii") + bytes(blob) + b"\n</AppendedData>\n</VTKFile>\n"
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(path)


def read_pvd(pvd_path):
    """[(time, path)] of a .pvd collection, by time."""
    pvd_path = Path(pvd_path)
    root = ET.parse(pvd_path).getroot()
    entries = [(float(d.get("timestep")), pvd_path.parent / d.get("file")) for d in root.iter("DataSet")]
    return sorted(entries, key=lambda e: e[0])


def read_grid_csv(path):
    """A node table (columns x, y, ... with x fastest, e.g. grid/mean.csv) as a Grid."""
    path = Path(path)
    with open(path) as f:
        names = f.readline().strip().split(",")
    table = np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)
    if table.shape[1] != len(names):
        raise ValueError(f"{path}: {table.shape[1]} columns, header has {len(names)}")
    xs = table[:, names.index("x")]
    ys = table[:, names.index("y")]
    nx = int(np.argmax(ys != ys[0])) if np.any(ys != ys[0]) else len(xs)
    ny = len(xs) // nx
    if nx * ny != len(xs):
        raise ValueError(f"{path}: {len(xs)} rows are not an nx x ny grid")
    grid = Grid(x=xs[:nx].copy(), y=ys[::nx].copy())
    for k, name in enumerate(names):
        if name in ("x", "y"):
            continue
        grid.fields[name] = table[:, k].reshape(ny, nx)
    return grid


def read_mean(out_dir):
    """OUT/grid/mean.csv as a Grid, or None if the run had no output.grid."""
    path = Path(out_dir) / "grid" / "mean.csv"
    return read_grid_csv(path) if path.is_file() else None


def read_last_snapshot(out_dir):
    """The last snapshot of OUT/grid.pvd as a Grid, or None if there is none."""
    pvd = Path(out_dir) / "grid.pvd"
    if not pvd.is_file():
        return None
    entries = read_pvd(pvd)
    return read_vti(entries[-1][1]) if entries else None
