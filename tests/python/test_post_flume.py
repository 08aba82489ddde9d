#!/usr/bin/python3
"""Post-processing of a flume run (tools/porosph_post/flume.py) on a synthetic output folder
whose back vortex is known analytically. Run: /usr/bin/python3 tests/python/test_post_flume.py
(registered in ctest as `post_flume`).

The synthetic mean flow: a block on the bed y = 0 at x0 = 1 ... x1 = 1.5 (H = 0.5), and behind it
the stream function psi = c y (y - h(x)), h = b sin(k (x - x1)) on x1 <= x <= x1 + L (k = pi/L),
h = 0 elsewhere, so U = dpsi/dy = c (2y - h), V = -dpsi/dx = c y h'(x) and the vorticity
dV/dx - dU/dy = c y h'' - 2c. Known exactly:
  - bubble under the dividing streamline psi = 0, y = h(x): area 2 b L / pi;
  - circulation (integral of the vorticity over it, = the line integral around it)
    -(2/3) c k b^3 - 4 c b / k;
  - centre at the minimum of psi, (x1 + L/2, b/2), psi_min = -c b^2 / 4;
  - near-bed U at height y_nb changes sign where h(x) = 2 y_nb: reattachment at
    x1 + L - (L/pi) asin(2 y_nb / b), so the recirculation length is L - (L/pi) asin(2 y_nb / b);
  - inside the block h = 0: U = 2 c y, V = 0.
A second part checks the convergence comparison on three copies with profiles scaled by
(1 + eps): the relative L2 difference to the reference is |eps - eps_ref| / (1 + eps_ref).
"""

import csv
import json
import math
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "tools"))

import numpy as np  # noqa: E402

from porosph_post import dissipation, flume, grid as gridio, tables  # noqa: E402

X0, X1, H = 1.0, 1.5, 0.5
C, B, L = 0.5, 0.4, 1.0
K = math.pi / L
SPACING = 0.01
XS = np.round(np.arange(0.0, 4.0 + 1e-9, SPACING), 10)
YS = np.round(0.005 + SPACING * np.arange(100), 10)  # 0.005 ... 0.995
DRY_ABOVE = 0.9
SECTIONS = [("up_x0.5", 0.5), ("in_x1.25", 1.25), ("wake_x2.0", 2.0), ("far_x3.0", 3.0)]
RMS = 0.01
# The inflow record of the synthetic run: u = 1.05 U_IN up to t = 10 s, then U_IN (1 + 0.01
# sin(2 pi t)), sampled every 10 ms to 20 s; inflow_rms_deviation 0.03 m/s, then 0.04 m/s.
U_IN, INFLOW_DT, SETTLE = 0.5, 0.01, 10.0

def case_text(dx):
    return f"""\
# porosph case, fully resolved (synthetic, for test_post_flume.py)
name: "synthetic_flume"
domain:
  min: [0, -0.06]
  max: [4, 1.2]
  periodic: [true, false]
numerics:
  dx: {dx}
porous:
  - box: {{min: [{X0}, 0], max: [{X1}, {H}]}}
    porosity: 0.5
    closure: wu2020
    d50: 0.01
flow:
  damping_zone: {{x_min: 3.5, x_max: 4.0, velocity: {U_IN}, spin_up: 5}}
output:
  directory: "out"
  interval: 1
  grid: {{min: [0, 0.005], max: [4, 0.995], spacing: {SPACING}}}
time:
  end: 20
probes:
  interval: 0.1
  points: []
  sections:
""" + "".join(f'    - {{name: "{n}", x: {x}, y_min: 0.005, y_max: 0.895, count: 90}}\n'
              for n, x in SECTIONS) + "  averaging: {start: 5, end: 20}\n"


def h(x):
    xi = np.asarray(x, dtype=float) - X1
    return np.where((xi >= 0) & (xi <= L), B * np.sin(K * np.clip(xi, 0, L)), 0.0)


def dh(x):
    xi = np.asarray(x, dtype=float) - X1
    return np.where((xi >= 0) & (xi <= L), B * K * np.cos(K * np.clip(xi, 0, L)), 0.0)


def d2h(x):
    return -K * K * h(x)


def field(x, y):
    u = C * (2 * y - h(x))
    v = C * y * dh(x)
    w = C * y * d2h(x) - 2 * C
    return u, v, w


def write_folder(root, dx=0.01, scale=1.0):
    """A synthetic output folder: case, section means, grid/mean.csv and one .vti snapshot."""
    root.mkdir(parents=True)
    (root / "case.resolved.yaml").write_text(case_text(dx))
    (root / "probes").mkdir()
    for name, x in SECTIONS:
        ys = np.linspace(0.005, 0.895, 90)
        u, v, _ = field(np.full_like(ys, x), ys)
        with open(root / "probes" / f"{name}_mean.csv", "w") as f:
            f.write("y,U_mean,U_rms,V_mean,V_rms\n")
            for k in range(len(ys)):
                f.write(f"{ys[k]:.10g},{scale * u[k]:.12g},{RMS},{scale * v[k]:.12g},{RMS}\n")
    X, Y = np.meshgrid(XS, YS)
    u, v, w = field(X, Y)
    dry = Y > DRY_ABOVE
    for a in (u, v, w):
        a[dry] = np.nan
    (root / "grid").mkdir()
    with open(root / "grid" / "mean.csv", "w") as f:
        f.write("x,y,U_mean,V_mean,vorticity_mean,U_rms,V_rms,p_mean,wet_fraction\n")
        for j in range(len(YS)):
            for i in range(len(XS)):
                vals = [XS[i], YS[j], u[j, i], v[j, i], w[j, i], RMS, RMS, 0.0, 0.0 if dry[j, i] else 1.0]
                f.write(",".join("nan" if not math.isfinite(q) else f"{q:.12g}" for q in vals) + "\n")
    write_vti_with_vtk(root / "grid" / "grid_000000.vti", u, v, w, time=20.0)
    t = INFLOW_DT * np.arange(1, 2001)
    u_in = np.where(t <= SETTLE + 1e-9, 1.05 * U_IN, U_IN * (1 + 0.01 * np.sin(2 * math.pi * t)))
    rms_in = np.where(t <= SETTLE + 1e-9, 0.03, 0.04)
    vol = 1.0 - 0.01 * t / t[-1]
    with open(root / "timeseries.csv", "w") as f:
        f.write("t,dt,step,ppe_iterations,fluid_volume,inflow_u,inflow_rms_deviation\n")
        for k in range(len(t)):
            f.write(f"{t[k]:.10g},{INFLOW_DT},{k + 1},20,{vol[k]:.12g},{u_in[k]:.12g},{rms_in[k]:.12g}\n")
    (root / "grid.pvd").write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        '<Collection>\n<DataSet timestep="20" group="" part="0" file="grid/grid_000000.vti"/>\n'
        "</Collection>\n</VTKFile>\n")
    return root


def write_vti_with_vtk(path, u, v, w, time):
    """The snapshot written by VTK itself (raw appended, UInt64 headers), read back by the
    numpy reader of porosph_post.grid: a cross-check of that reader."""
    import vtk
    from vtk.util import numpy_support
    img = vtk.vtkImageData()
    img.SetDimensions(len(XS), len(YS), 1)
    img.SetOrigin(XS[0], YS[0], 0)
    img.SetSpacing(SPACING, SPACING, 1)
    X, _ = np.meshgrid(XS, YS)
    porosity = np.where((X > X0) & (X < X1), 0.5, 1.0)
    for name, a in (("U", u), ("V", v), ("vorticity", w), ("pressure", 0 * u), ("porosity", porosity)):
        arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(a, dtype=np.float64).ravel(), deep=True)
        arr.SetName(name)
        img.GetPointData().AddArray(arr)
    t = vtk.vtkDoubleArray()
    t.SetName("TIME")
    t.InsertNextValue(time)
    img.GetFieldData().AddArray(t)
    wr = vtk.vtkXMLImageDataWriter()
    wr.SetFileName(str(path))
    wr.SetInputData(img)
    wr.SetDataModeToAppended()
    wr.EncodeAppendedDataOff()
    wr.SetCompressorTypeToNone()
    wr.SetHeaderTypeToUInt64()
    if wr.Write() != 1:
        raise RuntimeError(f"vtk could not write {path}")


class PostFlumeSynthetic(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = Path(tempfile.mkdtemp(prefix="post_flume_"))
        cls.out = write_folder(cls.tmp / "run")
        # Through the command line, as a user runs it.
        r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(cls.out)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise AssertionError(f"post_flume.py failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
        cls.post = cls.out / "post"
        cls.metrics = json.loads((cls.post / "metrics.json").read_text())
        bv = cls.metrics["back_vortex"]
        ang = (L / math.pi) * math.asin(2 * YS[0] / B)
        area = 2 * B * L / math.pi
        gamma = -(2.0 / 3.0) * C * K * B ** 3 - 4 * C * B / K
        print(f"\nmeasured - analytic: L_r {bv['length'] - (L - ang):.2g} m, area "
              f"{bv['area'] / area - 1:+.3%}, circulation {bv['circulation'] / gamma - 1:+.3%}, centre "
              f"({bv['centre_x'] - (X1 + L / 2):.2g}, {bv['centre_y'] - B / 2:.2g}) m, psi_min "
              f"{bv['psi_min'] / (-C * B * B / 4) - 1:+.3%}", file=sys.stderr)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_every_figure_and_table(self):
        for name in flume.RUN_FIGURES + flume.RUN_TABLES + ("summary.md", "metrics.json"):
            p = self.post / name
            self.assertTrue(p.is_file() and p.stat().st_size > 0, f"missing or empty {p}")
        for name in flume.RUN_FIGURES:
            self.assertEqual((self.post / name).read_bytes()[:8], b"\x89PNG\r\n\x1a\n", name)
            self.assertIn(f"]({name})", (self.post / "summary.md").read_text())

    def test_inflow_one_second_means(self):
        # Windows (s, s + 1] from spin_up = 5 s to 20 s: 5 at 1.05 U_IN (5 % off), then 10 over
        # whole periods of the sine, whose 100 equally spaced samples sum to 0: U_IN exactly.
        inf = self.metrics["inflow"]
        self.assertEqual(inf["windows"], 15)
        self.assertEqual(inf["beyond"], 5)
        self.assertAlmostEqual(inf["max_deviation"], 0.05, delta=1e-9)
        self.assertEqual(inf["held_from"], SETTLE)
        self.assertAlmostEqual(inf["u_mean"], U_IN * (5 * 1.05 + 10) / 15, delta=1e-9)
        self.assertAlmostEqual(inf["profile_rms_mean"], (5 * 0.03 + 10 * 0.04) / 15, delta=1e-9)
        v_first, v_last = 1 - 0.01 * INFLOW_DT / 20, 0.99  # the volume falls linearly by 1 % to 20 s
        self.assertAlmostEqual(inf["volume_change"], v_last / v_first - 1, delta=1e-12)
        with open(self.post / "inflow.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([int(r["t_start"]) for r in rows], list(range(5, 20)))
        for r in rows:
            expect = 0.05 if int(r["t_start"]) < SETTLE else 0.0
            self.assertAlmostEqual(float(r["deviation"]), expect, delta=1e-9)
        summary = (self.post / "summary.md").read_text()
        self.assertIn("| 1 s windows / beyond 2 % | 15 / 5 |", summary)
        self.assertIn("every window from t = 10 s on", summary)

    def test_a_negative_bridge_gap_is_refused(self):
        r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), str(self.out),
                            "--out", str(self.tmp / "neg"), "--bridge-gap", "-1"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--bridge-gap must be a finite number >= 0, got -1", r.stderr)
        self.assertFalse((self.tmp / "neg").exists())

    def test_vti_reader_reads_a_vtk_written_file(self):
        g = gridio.read_last_snapshot(self.out)
        self.assertEqual(g["U"].shape, (len(YS), len(XS)))
        self.assertAlmostEqual(g.time, 20.0)
        np.testing.assert_allclose(g.x, XS, atol=1e-12)
        np.testing.assert_allclose(g.y, YS, atol=1e-12)
        X, Y = np.meshgrid(XS, YS)
        u, _, _ = field(X, Y)
        wet = Y <= DRY_ABOVE
        np.testing.assert_allclose(g["U"][wet], u[wet], atol=1e-14)
        self.assertTrue(np.isnan(g["U"][~wet]).all())

    def test_recirculation_length(self):
        bv = self.metrics["back_vortex"]
        y_nb = YS[0]
        self.assertAlmostEqual(bv["near_bed_y"], y_nb, places=12)
        ang = (L / math.pi) * math.asin(2 * y_nb / B)
        self.assertAlmostEqual(bv["x_separation"], X1 + ang, delta=1e-3)
        self.assertAlmostEqual(bv["x_reattachment"], X1 + L - ang, delta=1e-3)
        self.assertAlmostEqual(bv["length"], L - ang, delta=1e-3)
        self.assertTrue(bv["reattached"])

    def test_area_height_circulation(self):
        bv = self.metrics["back_vortex"]
        area = 2 * B * L / math.pi
        gamma = -(2.0 / 3.0) * C * K * B ** 3 - 4 * C * B / K
        self.assertAlmostEqual(bv["area"], area, delta=0.005 * area)
        self.assertAlmostEqual(bv["height"], B, delta=2e-3)
        self.assertAlmostEqual(bv["circulation"], gamma, delta=0.005 * abs(gamma))

    def test_vortex_centre(self):
        bv = self.metrics["back_vortex"]
        self.assertAlmostEqual(bv["centre_x"], X1 + L / 2, delta=SPACING / 2)
        self.assertAlmostEqual(bv["centre_y"], B / 2, delta=1e-6)
        self.assertAlmostEqual(bv["psi_min"], -C * B * B / 4, delta=0.002 * C * B * B / 4)
        self.assertEqual(len(bv["centres"]), 1)

    def test_internal_velocity(self):
        iv = self.metrics["internal_velocity_mean"]
        ys_in = YS[YS < H]
        nodes_x = np.sum((XS > X0) & (XS < X1))
        self.assertEqual(iv["nodes"], nodes_x * len(ys_in))
        self.assertAlmostEqual(iv["u_min"], 2 * C * ys_in[0], places=9)
        self.assertAlmostEqual(iv["u_max"], 2 * C * ys_in[-1], places=9)
        self.assertAlmostEqual(iv["v_max"], 0.0, places=12)
        self.assertAlmostEqual(iv["superficial_speed_max"], 0.5 * 2 * C * ys_in[-1], places=9)
        self.assertFalse(iv["within_paper_range"])  # up to 0.495 m/s > 0.2 m/s

    def test_through_flow(self):
        # Inside the block U = 2 c y, V = 0; the core is inset 2h = 2.6 dx = 0.026 m, so its rows
        # are y = 0.005 ... 0.465 (cell centres of 0 ... Y = 0.47) and the midpoint sum of
        # n U dy is exactly n c Y^2; the core's mean n U is n c (y_first + y_last).
        tf = self.metrics["through_flow"]
        n, Y = 0.5, 0.47
        self.assertAlmostEqual(tf["margin"], 2 * 1.3 * SPACING, places=12)
        self.assertEqual([round(x, 10) for x, _ in tf["sections"]], [1.12, 1.25, 1.37])
        for _, q in tf["sections"]:
            self.assertAlmostEqual(q, n * C * Y * Y, delta=1e-12)
        self.assertAlmostEqual(tf["core_nu"], n * C * (0.005 + 0.465), delta=1e-12)
        self.assertAlmostEqual(tf["core_nv"], 0.0, delta=1e-12)
        self.assertEqual(tf["core_nodes"], 45 * 47)  # x = 1.03 ... 1.47, y = 0.005 ... 0.465
        rows = list(csv.reader(open(self.post / "through_flow.csv")))
        self.assertEqual(rows[0], ["quantity", "x", "value", "unit"])
        self.assertAlmostEqual(float(rows[1][2]), n * C * Y * Y, delta=1e-10)

    def test_sections_table(self):
        with open(self.post / "sections.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 90 * len(SECTIONS))
        wake = [r for r in rows if r["section"] == "wake_x2.0"]
        self.assertAlmostEqual(float(wake[0]["X_over_H"]), (2.0 - X0) / H)
        y = float(wake[10]["y"])
        self.assertAlmostEqual(float(wake[10]["U_mean"]), C * (2 * y - B), places=9)


class ReversedStretches(unittest.TestCase):
    """The near-bed row's reversed stretches and which of them is the back vortex, on rows whose
    zero crossings and fluxes are known exactly (piecewise linear between nodes)."""

    # x = 0 ... 10, rear face at x1 = 2; U at x = 2 ... 10:
    XS = np.arange(11.0)
    U = np.array([9, 9, 1, -1, 1, 1, -2, -2, 1, -1, -1], dtype=float)

    def test_stretches_crossings_and_fluxes(self):
        st = flume.reversed_stretches(self.XS, self.U, 2.0)
        expect = [(2.5, 3.5, True, 0.5), (5 + 1 / 3, 7 + 2 / 3, True, 2 + 4 / 3),
                  (8.5, 10.0, False, 1.25)]
        self.assertEqual(len(st), len(expect))
        for got, want in zip(st, expect):
            for g, w in zip(got, want):
                self.assertAlmostEqual(g, w, places=12)

    def test_reversed_at_the_rear_face_and_dry_nodes(self):
        u = self.U.copy()
        u[2] = -1.0      # the first node behind the face is reversed: separation at the face
        u[4] = np.nan    # a dry node is skipped
        st = flume.reversed_stretches(self.XS, u, 2.0)
        self.assertAlmostEqual(st[0][0], 2.0, places=12)
        self.assertAlmostEqual(st[0][1], 3 + 1 / 2 * 2, places=12)  # -1 at x = 3 to +1 at x = 5

    def test_bridging_and_the_strongest_stretch(self):
        st = flume.reversed_stretches(self.XS, self.U, 2.0)
        # gaps: 3.5 -> 5.33 (1.83) and 7.67 -> 8.5 (0.83)
        cases = {0.0: (5 + 1 / 3, 7 + 2 / 3, True, 1), 1.0: (5 + 1 / 3, 10.0, False, 2),
                 2.0: (2.5, 10.0, False, 3)}
        for gap, want in cases.items():
            got = flume.main_recirculation(st, gap)
            for g, w in zip(got, want):
                self.assertAlmostEqual(g, w, places=12, msg=f"max_gap {gap}")
        self.assertIsNone(flume.main_recirculation([], 1.0))


class BackVortexWithNoise(unittest.TestCase):
    """The analytic bubble of the synthetic flume with a short weak reversed blip on the near-bed
    row upstream of it, as the time average of a real run shows (docs/post-processing.md): far
    from the bubble it is not the back vortex; within the bridge gap it joins it."""

    def run_blip(self, x_blip, bridge_gap=flume.BRIDGE_GAP_OVER_H):
        X, Y = np.meshgrid(XS, YS)
        u, _, w = field(X, Y)
        blip = (XS >= x_blip - 1e-9) & (XS <= x_blip + 0.02 + 1e-9)
        u[0, blip] = -1e-3
        mean = gridio.Grid(x=XS, y=YS, fields={"U_mean": u, "vorticity_mean": w})
        # The rear face taken 0.5 m upstream of the bubble, where U > 0 near the bed.
        block = flume.Block(x0=X0 - 0.5, x1=X1 - 0.5, y_bed=0.0, y_top=H, porosity=0.5)
        return flume.back_vortex(mean, block, bridge_gap), block

    def test_a_distant_blip_is_not_the_back_vortex(self):
        bv, block = self.run_blip(X1 - 0.4)  # gap 0.38 m > 0.5 H = 0.25 m
        ang = (L / math.pi) * math.asin(2 * YS[0] / B)
        self.assertEqual(len(bv.stretches), 2)
        self.assertEqual(bv.merged, 1)
        self.assertAlmostEqual(bv.x_separation, X1 + ang, delta=1e-3)
        self.assertAlmostEqual(bv.x_reattachment, X1 + L - ang, delta=1e-3)
        self.assertAlmostEqual(bv.length, X1 + L - ang - block.x1, delta=1e-3)
        area = 2 * B * L / math.pi
        self.assertAlmostEqual(bv.area, area, delta=0.005 * area)

    def test_a_near_blip_joins_the_bubble(self):
        bv, _ = self.run_blip(X1 - 0.2)  # gap 0.18 m <= 0.25 m
        ang = (L / math.pi) * math.asin(2 * YS[0] / B)
        self.assertEqual(bv.merged, 2)
        self.assertLess(bv.x_separation, X1 - 0.19)
        self.assertAlmostEqual(bv.x_reattachment, X1 + L - ang, delta=1e-3)
        area = 2 * B * L / math.pi
        self.assertAlmostEqual(bv.area, area, delta=0.005 * area)
        # With no bridging the blip stands alone, and the bubble is the stronger stretch.
        bv0, _ = self.run_blip(X1 - 0.2, bridge_gap=0.0)
        self.assertEqual(bv0.merged, 1)
        self.assertAlmostEqual(bv0.x_separation, X1 + ang, delta=1e-3)


class ShearLayerOfATanhProfile(unittest.TestCase):
    """The shear layer's vorticity thickness on U = (U1 + U2)/2 + (U1 - U2)/2 tanh(2 (y - y0) / d(x)),
    whose max dU/dy is (U1 - U2) / d: delta_w = d exactly, here growing linearly behind the
    block, d = d0 + s (x - x1). An intermittently wet surface node with a wild U is ignored."""

    U1, U2, Y0, D0, S = 2.0, -0.5, 0.5, 0.1, 0.04

    def test_thickness_and_spreading_rate(self):
        xs = np.round(np.arange(0.0, 3.0 + 1e-9, 0.05), 10)
        ys = np.round(0.001 + 0.002 * np.arange(500), 10)  # 0.001 ... 0.999
        X, Y = np.meshgrid(xs, ys)
        x1 = 1.5
        d = self.D0 + self.S * np.clip(X - x1, 0, None)
        u = 0.5 * (self.U1 + self.U2) + 0.5 * (self.U1 - self.U2) * np.tanh(2 * (Y - self.Y0) / d)
        wet = np.ones(u.shape)
        u[-1, :], wet[-1, :] = 10.0, 0.5   # the surface node: wet half the time, noisy
        mean = gridio.Grid(x=xs, y=ys, fields={"U_mean": u, "V_mean": 0 * u, "U_rms": 0 * u,
                                               "V_rms": 0 * u, "wet_fraction": wet})
        block = flume.Block(x0=1.0, x1=x1, y_bed=0.0, y_top=0.5, porosity=0.5)
        sl = flume.shear_layer(mean, block)
        self.assertEqual(sl.columns[0][0], x1)
        self.assertEqual(len(sl.columns), int(round((3.0 - x1) / 0.05)) + 1)
        for x, umax, umin, _, y_at, dw, _, _ in sl.columns:
            self.assertAlmostEqual(dw, self.D0 + self.S * (x - x1), delta=1e-3 * dw)
            self.assertAlmostEqual(y_at, self.Y0, delta=0.002)
            self.assertLess(umax, self.U1 + 1e-9)
        self.assertEqual(sl.fit_range, (x1, x1 + 2 * 0.5))
        self.assertAlmostEqual(sl.rate, self.S, delta=1e-3 * self.S)
        lam = (self.U1 - self.U2) / (self.U1 + self.U2)
        self.assertAlmostEqual(sl.lam, lam, delta=1e-6)
        self.assertAlmostEqual(sl.rate_mixing_layer, flume.MIXING_LAYER_RATE * lam, delta=1e-6)


class FieldFigureView(unittest.TestCase):
    """The field figures show 5 H before to 15 H behind the block, or the whole back vortex."""

    def test_view_follows_the_back_vortex(self):
        g = gridio.Grid(x=np.round(np.arange(0.0, 10.0 + 1e-9, 0.1), 10), y=np.array([0.05, 0.15]))
        block = flume.Block(x0=1.0, x1=1.5, y_bed=0.0, y_top=0.1, porosity=0.5)  # H = 0.1 m
        self.assertEqual(flume.view_window(g, block), (0.5, 3.0))
        short = flume.BackVortex(length=0.8, reattached=True, x_reattachment=2.3, centres=[(1.9, 0.05, -1.0)])
        self.assertEqual(flume.view_window(g, block, short), (0.5, 3.0))
        long = flume.BackVortex(length=4.0, reattached=True, x_reattachment=5.5,
                                centres=[(3.0, 0.05, -1.0), (5.8, 0.05, -0.2)])
        lo, hi = flume.view_window(g, block, long)
        self.assertEqual(lo, 0.5)
        self.assertAlmostEqual(hi, 6.0, delta=1e-12)  # the last centre + 2 H, past x_r + 2 H
        open_end = flume.BackVortex(length=8.5, reattached=False, x_reattachment=10.0)
        self.assertEqual(flume.view_window(g, block, open_end), (0.5, 10.0))


class DragWork(unittest.TestCase):
    """porosph_post.dissipation against hand-computed values."""

    ZONE = {"box": {"min": [1.0, -0.1], "max": [2.0, 0.5]}, "porosity": 0.4, "closure": "wu2020", "d50": 0.02}

    def test_closures(self):
        n, kp, cf = dissipation.zone_coefficients(self.ZONE)
        kp_hand = 1.643e-7 * 2.0 ** 1.57 * 0.4 ** 3 / 0.6 ** 2
        self.assertEqual(n, 0.4)
        self.assertAlmostEqual(kp / kp_hand, 1.0, delta=1e-14)
        self.assertAlmostEqual(cf, 100 * (0.02 * math.sqrt(0.4 / kp_hand)) ** -1.5, delta=1e-12)
        _, kp_e, cf_e = dissipation.zone_coefficients(
            {"porosity": 0.4, "closure": "engelund", "d50": 0.02, "alpha": 1000, "beta": 1.1})
        # olaFlow's convention: nu / Kp = alpha (1-n)^2 nu / (n^3 d50^2), Cf / sqrt(Kp) = beta (1-n) / (n^3 d50)
        self.assertAlmostEqual(1 / kp_e, 1000 * 0.36 / (0.064 * 4e-4), delta=1e-9 / kp_e)
        self.assertAlmostEqual(cf_e / math.sqrt(kp_e), 1.1 * 0.6 / (0.064 * 0.02), delta=1e-9)
        self.assertEqual(dissipation.zone_coefficients({"porosity": 0.3, "closure": "direct", "kp": 1e-8, "cf": 0.5}),
                         (0.3, 1e-8, 0.5))
        with self.assertRaises(ValueError):
            dissipation.zone_coefficients({"porosity": 0.3, "closure": "wu2020"})  # no d50

    def test_porosity_field_of_a_box(self):
        hw = 0.05
        X = np.array([1.5, 1.0, 0.95, 0.975, 1.025, 1.5, 2.5, 0.97])
        Y = np.array([0.2, 0.2, 0.2, 0.2, 0.2, 0.55, 0.2, 0.52])
        n = dissipation.box_porosity(self.ZONE, X, Y, hw)
        # inside; on the face (t = 1/2); at the layer's outer edge; a quarter in; a quarter out;
        # on the top's outer edge; far out; outside the corner at d = hypot(0.03, 0.02)
        d_corner = math.hypot(0.03, 0.02)
        t = [1.0, 0.5, 0.0, 0.25, 0.75, 0.0, 0.0, (hw - d_corner) / (2 * hw)]
        np.testing.assert_allclose(n, 1.0 - 0.6 * np.array(t), rtol=0, atol=1e-12)
        with self.assertRaises(ValueError):
            dissipation.box_porosity({"polygon": [[0, 0], [1, 0], [0, 1]], "porosity": 0.4}, X, Y, hw)

    def test_work_of_particles_and_of_a_mean_field(self):
        nu, kp, cf, mass = 1e-6, 2e-8, 0.4, 0.1
        v = np.array([[0.03, 0.04], [0.0, -0.1], [0.2, 0.0], [1.0, 1.0]])
        n = np.array([0.4, 0.7, 0.4, 1.0])
        zone = np.array([0, 0, 1, -1])  # the third particle is in another zone, the last in clear water
        d, f = dissipation.snapshot_power(v, n, zone, 0, mass, nu, kp, cf)
        a = nu * n[:2] / kp
        b = cf * n[:2] ** 2 / math.sqrt(kp)
        speed = np.array([0.05, 0.1])
        self.assertAlmostEqual(d, float(np.sum(mass * a * speed ** 2)), delta=1e-15)
        self.assertAlmostEqual(f, float(np.sum(mass * b * speed ** 3)), delta=1e-15)
        g = gridio.Grid(x=np.array([0.0, 0.1]), y=np.array([0.0, 0.1]),
                        fields={"U_mean": np.array([[0.03, 0.0], [np.nan, 2.0]]),
                                "V_mean": np.array([[0.04, -0.1], [0.0, 0.0]])})
        porosity = np.array([[0.4, 0.7], [0.4, 1.0]])  # the wet clear-water node does not count
        p = dissipation.mean_flow_power(g, porosity, 0.1, 1000.0, nu, kp, cf)
        hand = sum(1000.0 * nn * (nu * nn / kp * s ** 2 + cf * nn ** 2 / math.sqrt(kp) * s ** 3) * 0.01
                   for nn, s in ((0.4, 0.05), (0.7, 0.1)))
        self.assertAlmostEqual(p / hand, 1.0, delta=1e-12)


class PostFlumeConvergence(unittest.TestCase):
    def test_norms_of_scaled_profiles(self):
        tmp = Path(tempfile.mkdtemp(prefix="post_flume_conv_"))
        try:
            eps = {0.0104: 0.05, 0.01: 0.02, 0.0096: 0.0}
            dirs = [write_folder(tmp / f"dx{dx}", dx=dx, scale=1 + e) for dx, e in eps.items()]
            r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), "--convergence",
                                *map(str, dirs), "--out", str(tmp / "conv")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            for name in flume.CONVERGENCE_FILES + ("summary.md",):
                self.assertTrue((tmp / "conv" / name).is_file(), name)
            with open(tmp / "conv" / "convergence.csv") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 3 * len(SECTIONS))
            for row in rows:
                e = eps[float(row["dx"])]  # the reference is the smallest dx, eps_ref = 0
                self.assertAlmostEqual(float(row["L2_U_rel"]), e, delta=1e-9)
                self.assertEqual(int(row["points"]), 90)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def test_points_wet_in_few_samples_are_left_out(self):
        # The same scaled profiles, with section files that carry a wet_fraction column (as
        # porosph_post.window writes them): the top point, wet in half the samples, holds a
        # wild U in the reference run. It is left out of the differences and of the scale (the
        # reference's RMS U), so the norms stay |eps - eps_ref| / (1 + eps_ref) over the 89
        # other points.
        tmp = Path(tempfile.mkdtemp(prefix="post_flume_wet_"))
        try:
            eps = {0.01: 0.02, 0.0096: 0.0}
            dirs = [write_folder(tmp / f"dx{dx}", dx=dx, scale=1 + e) for dx, e in eps.items()]
            for d in dirs:
                for name, _ in SECTIONS:
                    path = d / "probes" / f"{name}_mean.csv"
                    lines = path.read_text().splitlines()
                    out = [lines[0] + ",wet_fraction"] + [ln + ",1" for ln in lines[1:-1]]
                    last = lines[-1].split(",")
                    if d.name == "dx0.0096":
                        last[1] = "25.0"
                    out.append(",".join(last) + ",0.5")
                    path.write_text("\n".join(out) + "\n")
            r = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "post_flume.py"), "--convergence",
                                *map(str, dirs), "--out", str(tmp / "conv")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(tmp / "conv" / "convergence.csv") as f:
                rows = list(csv.DictReader(f))
            for row in rows:
                e = eps[float(row["dx"])]
                self.assertEqual(int(row["points"]), 89)
                self.assertAlmostEqual(float(row["L2_U_rel"]), e, delta=1e-9)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


class CsvTables(unittest.TestCase):
    def test_round_trip_of_reals_integers_text_and_nan(self):
        # The writer both tools share: reals to the given significant digits (numpy's too), NaN
        # as nan, integers and text as they are, one '\n' per row.
        tmp = Path(tempfile.mkdtemp(prefix="post_tables_"))
        try:
            path = tmp / "t.csv"
            x = 1.0 / 3.0
            tables.write_csv(path, ["quantity", "value", "count"],
                             [["a, b", x, 7], ["c", np.float64(-x), np.int64(3)], ["d", math.nan, 0]],
                             digits=6)
            raw = path.read_bytes()
            self.assertNotIn(b"\r", raw)
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([r["quantity"] for r in rows], ["a, b", "c", "d"])
            self.assertEqual(rows[0]["value"], "0.333333")
            self.assertAlmostEqual(float(rows[1]["value"]), -x, delta=1e-6)
            self.assertTrue(math.isnan(float(rows[2]["value"])))
            self.assertEqual([r["count"] for r in rows], ["7", "3", "0"])
            tables.write_csv(path, ["v"], [[x]])  # default: 10 significant digits
            self.assertEqual(path.read_text().splitlines()[1], f"{x:.10g}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main(verbosity=2)
