#!/usr/bin/python3
"""Plots the porosph_bench results (bench/results.csv, Google Benchmark CSV) for docs/performance.md.

    /usr/bin/python3 tools/plot_bench.py [bench/results.csv] [--out docs/figures] [--table]

Writes
  <out>/bench_time_per_particle.png   time per particle-step against N, log-log, per phase
                                      (neighbour rebuild, PPE assembly, PPE solve, whole step),
                                      one panel per PPE operator (and solver), one line style per problem;
  <out>/bench_ppe_iterations.png      PPE iterations per step against N, with a sqrt(N) guide.
With --table it prints the figures as a Markdown table (the table of docs/performance.md).
Needs numpy and matplotlib only (Debian python3-numpy, python3-matplotlib).
"""

import argparse
import csv
import io
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PHASES = [  # (counter, legend); ns_pp_rebuild is absent from CSVs written before it existed
    ("ns_pp_rebuild", "one neighbour-list rebuild"),
    ("ns_pp_neighbors", "neighbours, per step"),
    ("ns_pp_ppe_assembly", "PPE assembly"),
    ("ns_pp_ppe_solve", "PPE solve"),
    ("ns_pp_step", "whole step"),
]
COLORS = {"ns_pp_rebuild": "tab:olive", "ns_pp_neighbors": "tab:green", "ns_pp_ppe_assembly": "tab:orange",
          "ns_pp_ppe_solve": "tab:red", "ns_pp_step": "black"}
STYLES = {"tank": ("-", "o"), "channel": ("--", "s"), "channel_closed": (":", "^")}


def read_rows(path):
    """Rows of a Google Benchmark CSV as dicts; lines before the header are skipped."""
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    start = next((k for k, l in enumerate(lines) if l.startswith("name,")), None)
    if start is None:
        sys.exit(f"plot_bench: no 'name,' header in {path}")
    rows = []
    for r in csv.DictReader(io.StringIO("\n".join(lines[start:]))):
        if r.get("error_occurred") == "true":
            continue
        parts = r["name"].split("/")
        if len(parts) < 4:
            continue
        # problem/operator/N:n/threads:t, or problem/operator/solver/N:n/threads:t (the PPE
        # solver is then part of the "operator" column: "consistent + amg_pcg").
        if len(parts) >= 5 and not parts[2].startswith("N:"):
            parts = [parts[0], f"{parts[1]} + {parts[2]}"] + parts[3:]
        r["problem"], r["op"] = parts[0], parts[1]
        r["n_target"] = int(parts[2].split(":")[1])
        r["threads_n"] = int(parts[3].split(":")[1])
        rows.append(r)
    return rows


def num(r, key):
    v = r.get(key, "")
    return float(v) if v not in ("", None) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="?", default="bench/results.csv")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--table", action="store_true", help="print a Markdown table of the figures")
    a = ap.parse_args()

    rows = read_rows(a.csv)
    if not rows:
        sys.exit(f"plot_bench: no benchmark rows in {a.csv}")
    tmax = max(r["threads_n"] for r in rows)
    main_rows = [r for r in rows if r["threads_n"] == tmax]
    ops = sorted({r["op"] for r in main_rows}, key=lambda o: (not o.startswith("consistent"), o))
    problems = sorted({r["problem"] for r in main_rows}, key=lambda p: list(STYLES).index(p) if p in STYLES else 9)

    os.makedirs(a.out, exist_ok=True)
    fig, axes = plt.subplots(1, len(ops), figsize=(4.2 * len(ops), 5.2), sharey=True, squeeze=False)
    for ax, op in zip(axes[0], ops):
        for prob in problems:
            sel = sorted((r for r in main_rows if r["op"] == op and r["problem"] == prob),
                         key=lambda r: num(r, "particles"))
            if not sel:
                continue
            n = np.array([num(r, "particles") for r in sel])
            ls, mk = STYLES.get(prob, ("-.", "x"))
            for key, label in PHASES:
                t = np.array([num(r, key) for r in sel]) * 1e-3  # ns -> us
                if np.all(np.isnan(t)):
                    continue
                ax.loglog(n, t, ls=ls, marker=mk, color=COLORS[key],
                          label=f"{label} ({prob})")
        ax.set_title(f"{op} ({tmax} threads)", fontsize=9)
        ax.set_xlabel("particles N (fluid + wall)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("time per particle per step [µs]")
    handles, labels = axes[0][-1].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=4)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    f1 = os.path.join(a.out, "bench_time_per_particle.png")
    fig.savefig(f1, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.2, 4.2))
    for op, color in zip(ops, ["tab:blue", "tab:purple", "tab:gray", "tab:olive", "tab:cyan", "tab:brown"]):
        for prob in problems:
            sel = sorted((r for r in main_rows if r["op"] == op and r["problem"] == prob),
                         key=lambda r: num(r, "particles"))
            if not sel:
                continue
            n = np.array([num(r, "particles") for r in sel])
            it = np.array([num(r, "ppe_iters") for r in sel])
            ls, mk = STYLES.get(prob, ("-.", "x"))
            ax.loglog(n, it, ls=ls, marker=mk, color=color, label=f"{op}, {prob}")
    n_all = np.array(sorted({num(r, "particles") for r in main_rows}))
    its = [num(r, "ppe_iters") for r in main_rows]
    ax.loglog(n_all, np.nanmin(its) * np.sqrt(n_all / n_all[0]), color="0.6", lw=0.8,
              label="∝ sqrt(N)")
    ax.set_xlabel("particles N (fluid + wall)")
    ax.set_ylabel("PPE iterations per step")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    f2 = os.path.join(a.out, "bench_ppe_iterations.png")
    fig.savefig(f2, dpi=120)
    plt.close(fig)
    print(f"plot_bench: wrote {f1} and {f2}")

    if a.table:
        print()
        print("| problem | operator | threads | N (fluid + wall) | steps timed | step [ms] | "
              "step [ns/particle] | CPU [ns/particle] | neighbours | one rebuild | PPE assembly | PPE solve | "
              "PPE iterations | peak RSS [B/particle] |")
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in sorted(rows, key=lambda r: (list(STYLES).index(r["problem"]) if r["problem"] in STYLES else 9,
                                            not r["op"].startswith("consistent"), r["op"], r["n_target"], -r["threads_n"])):
            print(f"| {r['problem']} | {r['op']} | {r['threads_n']} | {num(r, 'particles'):.0f} | "
                  f"{int(float(r['iterations']))} | {num(r, 'real_time'):.0f} | "
                  f"{num(r, 'ns_pp_step'):.0f} | {num(r, 'cpu_pp_step'):.0f} | {num(r, 'ns_pp_neighbors'):.0f} | "
                  f"{num(r, 'ns_pp_rebuild'):.0f} | {num(r, 'ns_pp_ppe_assembly'):.0f} | {num(r, 'ns_pp_ppe_solve'):.0f} | "
                  f"{num(r, 'ppe_iters'):.0f} | {num(r, 'rss_pp'):.0f} |")
        speed = []
        for r1 in (r for r in rows if r["threads_n"] == 1):
            r2 = next((r for r in rows if r["threads_n"] == tmax and r["problem"] == r1["problem"]
                       and r["op"] == r1["op"] and r["n_target"] == r1["n_target"]), None)
            if r2:
                speed.append((r1, r2, num(r1, "real_time") / num(r2, "real_time")))
        if speed:
            print()
            print(f"| problem | operator | N | step, 1 thread [ms] | step, {tmax} threads [ms] | speed-up |")
            print("|---|---|---:|---:|---:|---:|")
            for r1, r2, s in speed:
                print(f"| {r1['problem']} | {r1['op']} | {num(r1, 'particles'):.0f} | "
                      f"{num(r1, 'real_time'):.0f} | {num(r2, 'real_time'):.0f} | {s:.2f} |")


if __name__ == "__main__":
    main()
