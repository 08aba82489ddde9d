#!/usr/bin/python3
"""Self-contained check of the Python post-processing (tools/porosph_post, tools/plot_dambreak.py,
tools/interface_band.py).

Writes a tiny synthetic porosph output folder with vtk (particles.pvd, three .vtp snapshots whose
dam-break front is known: z = 0.2, 0.3, 0.4 m, plus an isolated droplet ahead of the front and a
wall particle that must both be ignored, and a case.resolved.yaml), then checks the readers, the
front extraction (to 1e-9), the error table against a synthetic reference, and that
plot_dambreak.py writes a non-empty PNG and CSV. Run: /usr/bin/python3 tests/python/test_post_tools.py
(registered in ctest as `post_tools`); also tools/inflow.py on a synthetic timeseries.csv. Exits non-zero with the failing check's message.
"""

import csv
import math
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "tools"))

import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util import numpy_support  # noqa: E402

from porosph_post import dambreak, io  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import synthetic_vtp  # noqa: E402

DX = 0.01  # m
TIMES = [0.0, 0.05, 0.1]  # s
FRONTS = [0.2, 0.3, 0.4]  # m, known front of each snapshot
A = 0.1  # m, column width used for the synthetic comparison
G = 5.0  # m/s^2, so that sqrt(2 g / a) = 10 and T* = 10 t

RESOLVED_CASE = """\
# porosph case, fully resolved (synthetic, for test_post_tools.py)
name: "synthetic"
domain:
  min: [-0.03, -0.03]
  max: [0.614, 0.45]
physics:
  gravity: [0, -5]
  density: 1000
numerics:
  dx: 0.01
  ppe:
    tolerance: 1e-06
fluid:
  - box: {min: [0, 0], max: [0.146, 0.292]}
    initial_velocity: {type: uniform, value: [0, 0]}
walls:
  - tank: {min: [0, 0], max: [0.584, 0.42], sides: [left, right, bottom]}
output:
  interval: 0.05
time:
  end: 0.1
"""


def lattice(front, dx=DX, height=0.05):
    """Fluid particles on the dx lattice from x = dx/2 to front - dx/2 (front exactly at `front`)."""
    nx = int(round(front / dx))
    ny = int(round(height / dx))
    xs = (np.arange(nx) + 0.5) * dx
    ys = (np.arange(ny) + 0.5) * dx
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel()])


def write_vtp(path, xy, kind):
    """A binary VTK XML PolyData file with points, verts and point arrays kind, pressure, velocity."""
    n = len(xy)
    synthetic_vtp.write_vtp(path, xy, {
        "id": np.arange(n, dtype=np.int64),
        "kind": np.asarray(kind, dtype=np.uint8),
        "pressure": np.asarray(xy)[:, 0] * 100.0,
        "velocity": np.tile([1.0, 0.0, 0.0], (n, 1)),
    }, verts=True)


def write_output_folder(out):
    """The synthetic porosph output folder: particles.pvd, vtk/fluid_00000k.vtp, case.resolved.yaml."""
    (out / "vtk").mkdir(parents=True)
    entries = []
    for k, (t, front) in enumerate(zip(TIMES, FRONTS)):
        fluid = lattice(front)
        droplet = np.array([[front + 0.05, 0.01]])  # 5 dx ahead: isolated, must be ignored
        wall = np.array([[0.55, 0.0]])  # a wall particle (kind 1) far right: must be ignored
        xy = np.vstack([fluid, droplet, wall])
        kind = [0] * (len(fluid) + 1) + [1]
        name = f"vtk/fluid_{k:06d}.vtp"
        write_vtp(out / name, xy, kind)
        entries.append(f'<DataSet timestep="{t!r}" group="" part="0" file="{name}"/>')
    # Entries deliberately written out of time order: the reader sorts them.
    entries = [entries[1], entries[0], entries[2]]
    (out / "particles.pvd").write_text(
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n<Collection>\n'
        + "\n".join(entries) + "\n</Collection>\n</VTKFile>\n")
    (out / "case.resolved.yaml").write_text(RESOLVED_CASE)


def write_synthetic_reference(ref_dir):
    """Reference files under the names dambreak.REFERENCES expects, with known errors.

    The simulated series is T* = 10 t = 0, 0.5, 1.0 and Z* = z/a = 2, 3, 4 (a = 0.1 m):
      (0.25, 2.0): simulated Z* = 2.5 (interpolated), error 0.25
      (1.0, 5.0):  simulated Z* = 4.0, error 0.2
      (1.5, 5.0):  T* <= tmax = 2 but beyond the simulation: uncovered
      (3.0, 6.0):  T* > tmax: not compared
    """
    ref_dir.mkdir(parents=True)
    for file, _ in dambreak.REFERENCES.values():
        (ref_dir / file).write_text(
            "T_star=t*sqrt(2g/a),Z_star=z/a\n0.25,2.0\n1.0,5.0\n1.5,5.0\n3.0,6.0\n")


class PostToolsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls._tmp = tempfile.TemporaryDirectory(prefix="porosph_post_test_")
        cls.tmp = Path(cls._tmp.name)
        cls.out = cls.tmp / "out"
        write_output_folder(cls.out)
        cls.ref_dir = cls.tmp / "reference"
        write_synthetic_reference(cls.ref_dir)

    @classmethod
    def tearDownClass(cls):
        cls._tmp.cleanup()

    def test_read_series(self):
        series = io.read_series(self.out / "particles.pvd")
        self.assertEqual([t for t, _ in series], TIMES, "series not read in time order")
        for (t, fields), front in zip(series, FRONTS):
            n = len(lattice(front)) + 2
            self.assertEqual(fields["points"].shape, (n, 3), f"points at t = {t}")
            self.assertEqual(fields["velocity"].shape, (n, 3), f"velocity at t = {t}")
            self.assertEqual(fields["kind"].shape, (n,))
            np.testing.assert_allclose(fields["pressure"], fields["points"][:, 0] * 100.0)
            fluid = io.fluid_only(fields)
            self.assertEqual(len(fluid["points"]), n - 1, "fluid_only kept a wall particle")

    def test_case_reader(self):
        values = io.read_case_scalars(self.out / "case.resolved.yaml")
        self.assertEqual(values["numerics.dx"], "0.01")
        self.assertEqual(values["numerics.ppe.tolerance"], "1e-06")
        self.assertEqual(values["name"], "synthetic")
        self.assertEqual(values["time.end"], "0.1")
        self.assertNotIn("fluid.initial_velocity", values, "list items must not leak into keys")
        self.assertAlmostEqual(dambreak.case_dx(self.out), DX, delta=1e-15)
        self.assertAlmostEqual(dambreak.case_gravity(self.out), G, delta=1e-12)
        self.assertEqual(dambreak.case_back_wall(self.out), 0.0)

    def test_front_series(self):
        front = dambreak.front_series(self.out)
        self.assertEqual(len(front.t), 3, f"expected 3 front values, got {front.z}")
        np.testing.assert_allclose(front.t, TIMES, rtol=0, atol=1e-12)
        np.testing.assert_allclose(front.z, FRONTS, rtol=0, atol=1e-9,
                                   err_msg="front positions (max x of non-isolated fluid + dx/2)")
        shifted = dambreak.front_series(self.out, dx=DX, x_wall=0.05)
        np.testing.assert_allclose(shifted.z, np.array(FRONTS) - 0.05, rtol=0, atol=1e-9,
                                   err_msg="front measured from the back wall at x_wall")

    def test_front_neighbour_rule(self):
        block = lattice(0.2)
        edge = 0.2 - DX / 2  # x of the right-most lattice column
        # A particle 1.9 dx beyond the edge has a neighbour within 2 dx: it is the front.
        near = np.vstack([block, [[edge + 1.9 * DX, 0.005]]])
        self.assertAlmostEqual(dambreak.front_position(near, DX), edge + 2.4 * DX, delta=1e-9)
        # At 2.1 dx it is isolated and ignored.
        far = np.vstack([block, [[edge + 2.1 * DX, 0.005]]])
        self.assertAlmostEqual(dambreak.front_position(far, DX), 0.2, delta=1e-9)
        # Two droplets close to each other count as fluid (they are not isolated).
        pair = np.vstack([block, [[0.5, 0.005], [0.5 + DX, 0.005]]])
        self.assertAlmostEqual(dambreak.front_position(pair, DX), 0.5 + 1.5 * DX, delta=1e-9)
        self.assertTrue(math.isnan(dambreak.front_position(np.array([[0.1, 0.1]]), DX)))

    def test_error_table(self):
        result = dambreak.analyse(self.out, a=A, tmax=2.0, reference_dir=self.ref_dir)
        self.assertAlmostEqual(result.g, G, delta=1e-12, msg="g read from case.resolved.yaml")
        np.testing.assert_allclose(result.T_sim, [0.0, 0.5, 1.0], atol=1e-12)
        np.testing.assert_allclose(result.Z_sim, [2.0, 3.0, 4.0], atol=1e-9)
        self.assertEqual(set(result.comparisons), set(dambreak.REFERENCES))
        for c in result.comparisons.values():
            np.testing.assert_allclose(c.T_ref, [0.25, 1.0], atol=1e-12, err_msg=c.name)
            np.testing.assert_allclose(c.Z_sim, [2.5, 4.0], atol=1e-9, err_msg=c.name)
            np.testing.assert_allclose(c.rel_error, [0.25, 0.2], atol=1e-9, err_msg=c.name)
            self.assertEqual(c.uncovered, 1, f"{c.name}: uncovered reference points")
            self.assertAlmostEqual(c.max_error, 0.25, delta=1e-9)
            self.assertAlmostEqual(c.rms_error, math.sqrt((0.25**2 + 0.2**2) / 2), delta=1e-9)

        csv_path = self.tmp / "errors.csv"
        dambreak.write_error_csv(result, csv_path)
        with open(csv_path, newline="") as f:
            rows = list(csv.DictReader(f))
        ko = [r for r in rows if r["reference"] == "koshizuka_oka_1996"]
        points = [r for r in ko if r["kind"] == "point"]
        self.assertEqual(len(points), 2, f"K&O point rows in {csv_path}: {points}")
        self.assertAlmostEqual(float(points[0]["rel_error"]), 0.25, delta=1e-6)
        self.assertAlmostEqual(float(points[1]["Z_star_sim"]), 4.0, delta=1e-6)
        (max_row,) = [r for r in ko if r["kind"] == "max"]
        self.assertAlmostEqual(float(max_row["rel_error"]), 0.25, delta=1e-6)

    def test_plot_dambreak_cli(self):
        png, csv_path = self.tmp / "cli" / "front.png", self.tmp / "cli" / "errors.csv"
        png.parent.mkdir()
        cmd = [sys.executable, str(REPO_ROOT / "tools" / "plot_dambreak.py"), str(self.out),
               "--png", str(png), "--csv", str(csv_path)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0,
                         f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}")
        self.assertIn("Koshizuka & Oka", proc.stdout)
        for path in (png, csv_path):
            self.assertTrue(path.is_file() and path.stat().st_size > 0, f"{path} missing or empty")
        self.assertEqual(png.read_bytes()[:8], b"\x89PNG\r\n\x1a\n", "not a PNG file")
        # Defaults: the plot and table go into OUTDIR.
        proc = subprocess.run(cmd[:3], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        for name in ("dambreak_front.png", "dambreak_errors.csv"):
            path = self.out / name
            self.assertTrue(path.is_file() and path.stat().st_size > 0, f"{path} missing or empty")

    def test_interface_band(self):
        """tools/interface_band.py: the porosity ramp, the band's expected counts (clear water: the
        band's area / dx^2) and the counts of a dx lattice, whose every window mean is exact."""
        import interface_band as ib

        x0, x1, top, dx, n_w = 0.1, 0.2, 0.05, 0.01, 0.5
        n = ib.porosity(np.array([0.15, 0.1, 0.1 - dx, 0.15]), np.array([0.0, 0.02, 0.02, 0.05]),
                        x0, x1, top, n_w, dx)
        np.testing.assert_allclose(n, [n_w, 0.75, 1.0, 0.75], atol=1e-12)
        # The band of a block on the bed, from a dx lattice: 12 x 6 columns and rows minus the
        # core's 8 x 4 = 40 particles, the band's area (0.12 x 0.06 - 0.08 x 0.04) / dx^2.
        xy = lattice(0.3, dx, 0.1)
        counts = {k: int(m.sum()) for k, m in ib.masks(xy[:, 0], xy[:, 1], x0, x1, top, dx).items()}
        self.assertEqual(counts["all"], 40)
        self.assertEqual(counts["up"] + counts["down"] + counts["top"], 40)
        self.assertEqual(counts["top_in"] + counts["top_out"], counts["top"])
        self.assertEqual(counts["below_top"], 16)  # the core's 8 columns, its top 2 rows
        out = self.tmp / "band"
        (out / "vtk").mkdir(parents=True)
        for k, t in enumerate((0.0, 0.5, 1.0, 1.5)):
            write_vtp(out / f"vtk/fluid_{k:06d}.vtp", xy, [0] * len(xy))
        (out / "particles.pvd").write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n'
            + "\n".join(f'<DataSet timestep="{t!r}" group="" part="0" file="vtk/fluid_{k:06d}.vtp"/>'
                        for k, t in enumerate((0.0, 0.5, 1.0, 1.5)))
            + "\n</Collection>\n</VTKFile>\n")
        proc = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "interface_band.py"),
                               str(out), "--block", str(x0), str(x1), str(top), "--n", "1.0",
                               "--dx", str(dx)], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("all 40.00", proc.stdout)
        self.assertIn("largest deviation of a window mean of the whole band: 0.0 %", proc.stdout)

    def test_inflow_one_second_means(self):
        # u = U0 (1 + a sin(pi t) + b cos(pi t)): the mean over (s, s + 1] is
        # U0 (1 + 2 a cos(pi s) / pi), a deviation of 2 a / pi in every window; the cosine adds
        # nothing. The steps are 1 ms in the first half of each second and 4 ms in the second, so
        # an unweighted mean of the samples would weigh the first half 4:1 and take about
        # 0.6 (2 b / pi) = 1.9 % from the cosine; the dt-weighted (right-end) sum is off by
        # ~dt max|u'| / 2 = 4e-4 U0.
        out = self.tmp / "inflow_run"
        out.mkdir()
        u0, a, b = 0.13, 0.05, 0.05
        (out / "case.resolved.yaml").write_text(
            f"flow:\n  damping_zone: {{x_min: 5.5, x_max: 6.0, velocity: {u0}, spin_up: 2}}\n")
        t, dts, now = [], [], 0.0
        while now < 9.0:
            step = 1e-3 if (now % 1.0) < 0.5 - 1e-9 else 4e-3
            now = round(now + step, 9)
            t.append(now)
            dts.append(step)
        t, dts = np.array(t), np.array(dts)
        u = u0 * (1 + a * np.sin(np.pi * t) + b * np.cos(np.pi * t))
        with open(out / "timeseries.csv", "w") as f:
            f.write("t,dt,step,ppe_iterations,fluid_volume,inflow_u\n")
            for k in range(len(t)):
                f.write(f"{t[k]:.10g},{dts[k]:.10g},{k + 1},20,1.32,{u[k]:.12g}\n")
        csv_path = out / "windows.csv"
        proc = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "inflow.py"), str(out),
                               "--to", "8", "--csv", str(csv_path)], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("6 windows of 1 s from 2 to 8 s", proc.stdout)
        self.assertIn("windows beyond 2 %: 6", proc.stdout)
        # every window is 2 a / pi = 3.18 % off, so that is their RMS too (to the windows'
        # 5e-4 of the right-end sum, below)
        rms = re.search(r"RMS deviation of the 1 s means from U0: ([0-9.]+) %", proc.stdout)
        self.assertIsNotNone(rms, proc.stdout)
        self.assertAlmostEqual(float(rms.group(1)) / 100, 2 * a / math.pi, delta=5e-4)
        with open(csv_path) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([int(r["t_start"]) for r in rows], [2, 3, 4, 5, 6, 7])
        for r in rows:
            s0 = int(r["t_start"])
            self.assertAlmostEqual(float(r["deviation"]), 2 * a * math.cos(math.pi * s0) / math.pi,
                                   delta=5e-4)
        # A run without a damping zone has no inflow column.
        (out / "timeseries.csv").write_text("t,dt,step\n0.1,0.1,1\n")
        proc = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "inflow.py"), str(out)],
                              capture_output=True, text=True)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("no column 'inflow_u'", proc.stderr)
        # A malformed table: a clear message with the file, exit 2, no traceback.
        (out / "timeseries.csv").write_text("t,dt,inflow_u\n0.1,0.1,1\n0.2,0.1\n")
        proc = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "inflow.py"), str(out)],
                              capture_output=True, text=True)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("timeseries.csv: not a readable table", proc.stderr)
        self.assertNotIn("Traceback", proc.stderr)


if __name__ == "__main__":
    program = unittest.main(exit=False, verbosity=2)
    if not program.result.wasSuccessful():
        print("test_post_tools: FAILED (see the messages above)", file=sys.stderr)
        sys.exit(1)
