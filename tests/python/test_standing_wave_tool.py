#!/usr/bin/python3
"""Check of tools/standing_wave.py on a synthetic output folder whose answers are known.

The folder holds the exact linear standing wave of cases/standing_wave.yaml (1 m periodic
channel, 0.25 m deep, dx = 0.01 m lattice): u = U(t) sin(k x) cosh(k y) sin(omega t),
v = -U(t) cos(k x) sinh(k y) sin(omega t), omega from linear theory, the amplitude decaying by a
factor 0.9 per period, snapshots every 0.02 s to 2.5 s. At the snapshot of t = 2 s the bottom
third carries an extra uniform 0.01 m/s along x (the noise: 800 particles of 0.1 kg, 4 mJ/m,
orthogonal to the mode); the last snapshot has density 990 kg/m^3 and every particle 1 mm
higher. The tool must return the period (to 0.5 %), the ratio 0.9 per period, the noise in the
bottom third only, the density and the rise. Run: /usr/bin/python3
tests/python/test_standing_wave_tool.py (ctest: `post_standing_wave`).
"""

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

import standing_wave  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import synthetic_vtp  # noqa: E402

DX, LENGTH, DEPTH, G, RHO0 = 0.01, 1.0, 0.25, 9.81, 1000.0
K = 2 * math.pi / LENGTH
OMEGA = math.sqrt(G * K * math.tanh(K * DEPTH))
PERIOD = 2 * math.pi / OMEGA
DECAY = 0.9  # amplitude factor per period
NOISE_T, NOISE_U = 2.0, 0.01

RESOLVED_CASE = """name: synthetic_wave
domain:
  min: [0, -0.04]
  max: [1, 0.4]
  periodic: [true, false]
physics:
  gravity: [0, -9.81]
  density: 1000
numerics:
  dx: 0.01
"""


def write_vtp(path, xy, velocity, density):
    n = len(xy)
    synthetic_vtp.write_vtp(path, xy, {"kind": np.zeros(n, dtype=np.uint8),
                                       "velocity": np.column_stack([velocity, np.zeros(n)]),
                                       "density": density})


def write_folder(out):
    (out / "vtk").mkdir(parents=True)
    xs = (np.arange(int(round(LENGTH / DX))) + 0.5) * DX
    ys = (np.arange(int(round(DEPTH / DX))) + 0.5) * DX
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    xy0 = np.column_stack([X.ravel(), Y.ravel()])
    times = np.round(np.arange(0, 2.5 + 1e-9, 0.02), 10)
    entries = []
    for k, t in enumerate(times):
        amp = 0.02 * DECAY ** (t / PERIOD) * math.sin(OMEGA * t)
        x, y = xy0[:, 0], xy0[:, 1]
        vel = amp * np.column_stack([np.sin(K * x) * np.cosh(K * y),
                                     -np.cos(K * x) * np.sinh(K * y)])
        if abs(t - NOISE_T) < 1e-9:
            vel[y < DEPTH / 3, 0] += NOISE_U
        xy = xy0.copy()
        density = np.full(len(xy), RHO0)
        if k == len(times) - 1:
            xy[:, 1] += 0.001
            density[:] = 990.0
        name = f"vtk/fluid_{k:06d}.vtp"
        write_vtp(out / name, xy, vel, density)
        entries.append(f'<DataSet timestep="{t!r}" group="" part="0" file="{name}"/>')
    (out / "particles.pvd").write_text(
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n<Collection>\n'
        + "\n".join(entries) + "\n</Collection>\n</VTKFile>\n")
    (out / "case.resolved.yaml").write_text(RESOLVED_CASE)


def check(cond, message):
    if not cond:
        sys.exit(f"test_standing_wave_tool: FAILED: {message}")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "wave"
        write_folder(out)
        r = standing_wave.analyse(out, NOISE_T)
        check(abs(r["T_linear"] - PERIOD) < 1e-9 * PERIOD,
              f"linear period {r['T_linear']} != {PERIOD}")
        check(abs(r["period"] - PERIOD) < 0.005 * PERIOD, f"period {r['period']} != {PERIOD}")
        check(len(r["extremes_mm_s"]) >= 5, f"only {len(r['extremes_mm_s'])} extremes")
        check(abs(r["ratio_per_period"] - DECAY) < 0.005,
              f"ratio per period {r['ratio_per_period']} != {DECAY}")
        bottom, middle, top = r["noise_mJ_m"]
        expected = 0.5 * 1e3 * (RHO0 * DX * DX) * 800 * NOISE_U ** 2
        check(abs(bottom - expected) < 1e-3 * expected, f"bottom noise {bottom} != {expected}")
        check(middle < 1e-6 and top < 1e-6, f"noise outside the bottom third: {middle}, {top}")
        check(abs(r["rho_interior_end"] - 990.0) < 1e-9, f"density {r['rho_interior_end']}")
        check(abs(r["rise_mm"] - 1.0) < 1e-9, f"rise {r['rise_mm']} mm")
        standing_wave.main([str(out)])  # the printed report runs too
    print("test_standing_wave_tool: passed")


if __name__ == "__main__":
    main()
