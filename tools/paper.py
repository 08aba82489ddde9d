#!/usr/bin/python3
"""Run the paper's whole study (Wu, Rubinato & Gui 2020, sections 4-5) and post-process it.

    make paper                                   (all cases, the paper's end times: hours)
    make paper PAPER_END_TIME=2                  (smoke check: every run cut to 2 s simulated)
    make paper PAPER_JOBS=1                      (one run at a time, with every core)
    /usr/bin/python3 tools/paper.py [--end-time T] [--only PATTERN] [--jobs N] [--threads N]
                                    [--post-only] [--rerun] [--out DIR]

For each case of STUDY that exists under cases/ (a missing one is skipped with a message), runs
`porosph run` into OUT/<case>/ (default OUT = output/paper; the solver's log in OUT/<case>.log),
post-processes it with porosph_post.flume into OUT/<case>/post/, compares the convergence sets
across dx into OUT/convergence_<set>/, and writes OUT/summary.md with one table of every run's
back vortex and internal velocity, the block-size and porosity trends (trends.png, trends.csv)
and links.

--jobs N runs N cases at once (default: one per core), each with --threads threads (default:
the cores divided among the jobs). Every --progress-interval seconds a line gives each running
case's simulated time, percentage and the solver's ETA.

Each run uses a copy of its case, OUT/<case>.run.yaml: unchanged, except that
  - a case without output.grid gets one (spacing dx, from 5 H upstream to 15 H downstream of
    the block, from the bed to the top of the initial water), since the back-vortex metrics
    need the time-averaged grid;
  - with --end-time (or PAPER_END_TIME) time.end is T and probes.averaging becomes the second
    half of the shortened run [T/2, T], so that the smoke check has means to plot.
A run whose OUT/<case>/summary.json says "completed" at the run copy's end time, for the same
run copy, is not repeated. One that stopped before its end with a checkpoint (Ctrl-C or SIGTERM
to paper.py stops every running solver cleanly; a killed machine leaves the last periodic
checkpoint) is resumed from it (`porosph run --resume`), unless its case has changed since it
started. --rerun starts every run anew.
"""

import argparse
import fnmatch
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO_ROOT / "tools"))

from porosph_post import flume  # noqa: E402

#: The paper's study: (case, what it is).
STUDY = [
    ("chan2007_n0349", "verification flume (Chan et al. 2007), n = 0.349, dx = 0.01 m"),
    ("chan2007_n0475", "verification flume, n = 0.475, dx = 0.01 m"),
    ("chan2007_n0349_dx0104", "verification flume, n = 0.349, dx = 0.0104 m (convergence)"),
    ("flume60_b06_n050", "60 m flume, 0.6 m block, n = 0.5"),
    ("flume60_b09_n050", "60 m flume, 0.9 m block, n = 0.5"),
    ("flume60_b12_n050", "60 m flume, 1.2 m block, n = 0.5, dx = 0.1 m"),
    ("flume60_b15_n050", "60 m flume, 1.5 m block, n = 0.5"),
    ("flume60_b12_n025", "60 m flume, 1.2 m block, n = 0.25"),
    ("flume60_b12_n0125", "60 m flume, 1.2 m block, n = 0.125"),
    ("flume60_b12_n050_dx0096", "60 m flume, 1.2 m block, n = 0.5, dx = 0.096 m (convergence)"),
    ("flume60_b12_n050_dx0104", "60 m flume, 1.2 m block, n = 0.5, dx = 0.104 m (convergence)"),
]
#: Convergence sets (figs. 8, 21, 22): name -> cases of one set-up at different dx.
CONVERGENCE = {
    "chan2007_n0349": ["chan2007_n0349", "chan2007_n0349_dx0104"],
    "flume60_b12_n050": ["flume60_b12_n050_dx0096", "flume60_b12_n050", "flume60_b12_n050_dx0104"],
}
#: The trends of the paper's section 5: name -> cases, varied quantity.
TRENDS = {
    "block size (n = 0.5)": (["flume60_b06_n050", "flume60_b09_n050", "flume60_b12_n050",
                              "flume60_b15_n050"], "block height H [m]"),
    "porosity (1.2 m block)": (["flume60_b12_n0125", "flume60_b12_n025", "flume60_b12_n050"],
                               "porosity n"),
}


def hms(seconds):
    s = int(round(seconds))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def run_case_file(case, src, out_root, end_time):
    """Write OUT/<case>.run.yaml (see the module doc) and return its path and a note."""
    spec = yaml.safe_load(src.read_text())
    notes = []
    output = spec.setdefault("output", {}) or {}
    spec["output"] = output
    if "grid" not in output and spec.get("porous"):
        dx = float(spec["numerics"]["dx"])
        b = flume.block_of(spec)
        lo, hi = spec["domain"]["min"], spec["domain"]["max"]
        tops = [flume.shape_bounds(f)[3] for f in spec.get("fluid") or []]
        top = min(float(hi[1]), (max(tops) if tops else float(hi[1])) + 2 * dx)
        x_a = max(float(lo[0]), b.x0 - 5 * b.height)
        x_b = min(float(hi[0]), b.x1 + 15 * b.height)
        y_a = b.y_bed + 0.5 * dx
        output["grid"] = {"min": [round(x_a, 9), round(y_a, 9)], "max": [round(x_b, 9), round(top, 9)],
                          "spacing": dx}
        notes.append(f"output.grid added: {output['grid']}")
    if end_time is not None:
        spec.setdefault("time", {})["end"] = end_time
        probes = spec.get("probes")
        if probes:
            probes["averaging"] = {"start": end_time / 2, "end": end_time}
            # at least ~5 samples in the window, at a multiple of dt_max (the time step is
            # shortened to land on each sample: a spacing below dt_max would cut every step)
            interval = float(probes.get("interval", output.get("interval", 0.1)))
            dt_max = float((spec.get("numerics") or {}).get("dt_max", 1e-3))
            if interval > end_time / 10:
                probes["interval"] = max(dt_max, math.floor(end_time / 10 / dt_max) * dt_max)
        output["interval"] = min(float(output.get("interval", 0.1)), end_time / 4)
        if float(output.get("checkpoint_interval", 0)) > end_time:
            output["checkpoint_interval"] = 0
        notes.append(f"shortened to {end_time:g} s, averaging over [{end_time / 2:g}, {end_time:g}] s")
    dest = out_root / f"{case}.run.yaml"
    header = (f"# Run copy of {src.relative_to(REPO_ROOT) if src.is_relative_to(REPO_ROOT) else src}"
              f" written by tools/paper.py\n" + "".join(f"# {n}\n" for n in notes))
    text = header + yaml.safe_dump(spec, sort_keys=False, default_flow_style=None)
    if not dest.is_file() or dest.read_text() != text:
        dest.write_text(text)
    return dest, notes


def already_done(out_dir, run_file):
    """True when OUT/<case> holds a run of this run copy that reached its end time."""
    summary = out_dir / "summary.json"
    if not summary.is_file() or not (out_dir / "case.resolved.yaml").is_file():
        return False
    try:
        s = json.loads(summary.read_text())
        end = float((yaml.safe_load(run_file.read_text()).get("time") or {}).get("end", math.inf))
    except (ValueError, yaml.YAMLError):
        return False
    # A run cut short by hand (`porosph run ... --end-time T`) also says "completed".
    reached = float(s.get("simulated_time", -math.inf)) >= end - 1e-9 * max(1.0, abs(end))
    return (s.get("status") == "completed" and reached
            and summary.stat().st_mtime > run_file.stat().st_mtime)


def resumable(out_dir, run_file):
    """True when OUT/<case> holds a checkpoint of a run of this run copy that did not finish.

    The run copy must be older than the run's case.resolved.yaml (written when that run
    started): a case edited since is run anew. porosph itself checks that the checkpoint belongs
    to the case (its fingerprint) and refuses a resume otherwise.
    """
    resolved = out_dir / "case.resolved.yaml"
    if not resolved.is_file() or run_file.stat().st_mtime > resolved.stat().st_mtime:
        return False
    if not any((out_dir / f).is_file() for f in CHECKPOINT_FILES):
        return False
    try:
        status = json.loads((out_dir / "summary.json").read_text()).get("status")
    except (OSError, ValueError):
        status = None  # killed hard: no summary yet, or one of an earlier part of the run
    return status != "unstable"


def default_jobs():
    return max(1, os.cpu_count() or 1)


class Job:
    """One `porosph run` of the study, in its own session (a Ctrl-C reaches paper.py, which
    forwards one SIGINT: a second would kill the solver before it writes its checkpoint)."""

    def __init__(self, case, k, cmd, out_dir, log_path):
        self.case, self.k, self.out_dir, self.log_path = case, k, out_dir, log_path
        self.t0 = time.monotonic()
        with open(log_path, "a") as log:
            log.write(f"\n# paper.py {time.strftime('%Y-%m-%d %H:%M:%S')}: {' '.join(cmd)}\n")
        self.log = open(log_path, "a")
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)
        self.signalled = False

    def interrupt(self):
        if self.proc.poll() is None and not self.signalled:
            self.proc.send_signal(signal.SIGINT)
            self.signalled = True

    def progress(self):
        """The solver's last progress line: "t = ... (...%) ... ETA hh:mm:ss", shortened."""
        try:
            with open(self.log_path, "rb") as f:
                f.seek(0, os.SEEK_END)
                f.seek(max(0, f.tell() - 4096))
                tail = f.read().decode(errors="replace")
        except OSError:
            return "starting"
        found = PROGRESS_LINE.findall(tail)
        if not found:
            return "starting"
        t, pct, eta = found[-1]
        return f"t = {float(t):.4g} s ({float(pct):.1f} %, ETA {eta})"


#: The solver's periodic progress line (src/porosph/app/runner.cpp, Progress) in its log.
PROGRESS_LINE = re.compile(r"t = ([0-9.eE+-]+) s \(\s*([0-9.]+)%\).*?ETA (\d+:\d\d:\d\d)")
#: The checkpoint files of a run folder (src/porosph/app/runner.hpp).
CHECKPOINT_FILES = ("checkpoint.bin", "checkpoint.prev.bin")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--porosph", type=Path, default=REPO_ROOT / "build" / "bin" / "porosph")
    p.add_argument("--out", type=Path, default=REPO_ROOT / "output" / "paper")
    p.add_argument("--cases-dir", type=Path, default=REPO_ROOT / "cases",
                   help="folder of the case files (default cases/)")
    env_end = os.environ.get("PAPER_END_TIME", "").strip()
    p.add_argument("--end-time", type=float, default=float(env_end) if env_end else None,
                   help="simulated end time of every run [s] (smoke check; env PAPER_END_TIME)")
    p.add_argument("--only", default="*", help="glob of the cases to run (default all)")
    env_jobs = os.environ.get("PAPER_JOBS", "").strip()
    p.add_argument("--jobs", type=int, default=int(env_jobs) if env_jobs else default_jobs(),
                   help="runs at once (default: one per core; env PAPER_JOBS)")
    p.add_argument("--threads", type=int, default=0,
                   help="OpenMP threads per run (default: the cores shared among the jobs)")
    p.add_argument("--progress-interval", type=float, default=60.0,
                   help="seconds between progress lines (default 60)")
    p.add_argument("--post-only", action="store_true", help="post-process existing runs only")
    p.add_argument("--rerun", action="store_true",
                   help="rerun completed runs too, and start interrupted ones anew")
    a = p.parse_args(argv)
    if a.jobs < 1 or a.threads < 0 or not a.progress_interval > 0:
        p.error("--jobs must be >= 1, --threads >= 0 and --progress-interval > 0")
    a.out.mkdir(parents=True, exist_ok=True)
    cases = [(c, what) for c, what in STUDY if fnmatch.fnmatch(c, a.only)]
    present = [(c, what) for c, what in cases if (a.cases_dir / f"{c}.yaml").is_file()]
    for c, _ in cases:
        if (c, _) not in present:
            print(f"paper: skip {c}: {a.cases_dir / (c + '.yaml')} does not exist yet", flush=True)
    if not a.post_only and not a.porosph.is_file():
        print(f"paper: error: no solver at {a.porosph} (make build)", file=sys.stderr)
        return 2
    mode = f"end time {a.end_time:g} s (smoke check)" if a.end_time else "the cases' own end times"
    threads = a.threads or max(1, default_jobs() // a.jobs)
    print(f"paper: {len(present)} of {len(STUDY)} cases, {mode}, into {a.out}"
          + ("" if a.post_only else f"; {a.jobs} run(s) at once, {threads} thread(s) each"),
          flush=True)
    status = {}
    t_all = time.monotonic()
    queue = []  # (k, case, out_dir, run_file, resume)
    for k, (case, what) in enumerate(present, 1):
        out_dir = a.out / case
        run_file, notes = run_case_file(case, a.cases_dir / f"{case}.yaml", a.out, a.end_time)
        print(f"paper: [{k}/{len(present)}] {case}: {what}", flush=True)
        for n in notes:
            print(f"paper:     {n}", flush=True)
        if a.post_only:
            status[case] = "post-only" if (out_dir / "case.resolved.yaml").is_file() else "not run"
        elif not a.rerun and already_done(out_dir, run_file):
            print("paper:     completed earlier; not rerun (--rerun to force)", flush=True)
            status[case] = "completed (earlier)"
            postprocess(out_dir, case, status)  # with the current post-processing
        else:
            queue.append((k, case, out_dir, run_file, not a.rerun and resumable(out_dir, run_file)))
    if a.post_only:
        for case, _ in present:
            postprocess(a.out / case, case, status)
    else:
        interrupted = run_queue(a, queue, threads, len(present), status, t_all)
        if interrupted:
            print(f"\npaper: interrupted after {hms(time.monotonic() - t_all)}; the runs stopped "
                  "with a checkpoint. Run the same command again to resume them.", flush=True)
            write_summary(a.out, present, status, [], a.end_time)
            return 130
    conv_done = []
    for name, members in CONVERGENCE.items():
        dirs = [a.out / c for c in members if (a.out / c / "post" / "metrics.json").is_file()]
        if len(dirs) < 2:
            print(f"paper: convergence {name}: {len(dirs)} of {len(members)} runs available; skipped",
                  flush=True)
            continue
        try:
            flume.convergence(dirs, a.out / f"convergence_{name}")
        except Exception as e:  # noqa: BLE001 (reported, the study goes on)
            print(f"paper: convergence {name} failed: {e}", flush=True)
            continue
        conv_done.append(name)
        print(f"paper: convergence {name} -> {a.out / f'convergence_{name}' / 'summary.md'}", flush=True)
    write_summary(a.out, present, status, conv_done, a.end_time)
    print(f"\npaper: done in {hms(time.monotonic() - t_all)} -> {a.out / 'summary.md'}", flush=True)
    return 0 if all(s.startswith("completed") or s == "post-only" for s in status.values()) else 1


def postprocess(out_dir, case, status):
    if not (out_dir / "case.resolved.yaml").is_file():
        return
    try:
        flume.postprocess(out_dir)
        print(f"paper:     {case}: post-processed -> {out_dir / 'post' / 'summary.md'}", flush=True)
    except Exception as e:  # noqa: BLE001 (a broken run must not stop the study)
        print(f"paper:     {case}: post-processing failed: {e}", flush=True)
        status[case] += f"; post-processing failed: {e}"


def run_queue(a, queue, threads, n_cases, status, t_all):
    """Runs the queued cases, a.jobs at a time, printing their progress; post-processes each
    as it ends. Returns True when interrupted (SIGINT or SIGTERM to paper.py): every running
    solver is then asked to stop once, writes its checkpoint, and is waited for."""
    pending, running = list(queue), []
    last_progress = time.monotonic()

    def on_term(signum, frame):  # SIGTERM as Ctrl-C: stop the runs cleanly
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, on_term)
    try:
        while pending or running:
            while pending and len(running) < a.jobs:
                k, case, out_dir, run_file, resume = pending.pop(0)
                cmd = [str(a.porosph), "run", str(run_file), "--threads", str(threads)]
                cmd += ["--resume", str(out_dir)] if resume else ["--out", str(out_dir), "--overwrite"]
                log_path = a.out / f"{case}.log"
                running.append(Job(case, k, cmd, out_dir, log_path))
                print(f"paper: start [{k}/{n_cases}] {case}"
                      + (" (resuming from its checkpoint)" if resume else "")
                      + f", log {log_path}  (elapsed {hms(time.monotonic() - t_all)})", flush=True)
            time.sleep(0.1)
            for job in [j for j in running if j.proc.poll() is not None]:
                running.remove(job)
                job.log.close()
                rc = job.proc.returncode
                took = hms(time.monotonic() - job.t0)
                status[job.case] = ("completed" if rc == 0 else
                                    "interrupted (resumable)" if rc == 130 else f"failed (exit {rc})")
                print(f"paper: [{job.k}/{n_cases}] {job.case} {status[job.case]} in {took}"
                      + ("" if rc == 0 else f"; see {job.log_path}"), flush=True)
                postprocess(job.out_dir, job.case, status)
            if running and time.monotonic() - last_progress >= a.progress_interval:
                last_progress = time.monotonic()
                print(f"paper: {hms(time.monotonic() - t_all)}  running "
                      + "; ".join(f"{j.case} {j.progress()}" for j in running)
                      + f"  | {len(pending)} waiting", flush=True)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not abandon them
        for job in running:
            job.interrupt()
        for job in running:
            rc = job.proc.wait()
            job.log.close()
            status[job.case] = "interrupted (resumable)" if rc == 130 else f"failed (exit {rc})"
            print(f"paper: [{job.k}/{n_cases}] {job.case} {status[job.case]}", flush=True)
        for k, case, *_ in pending:
            status[case] = "not run (interrupted)"
        return True
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, signal.default_int_handler)
    return False


def _metrics(out_root, case):
    p = out_root / case / "post" / "metrics.json"
    return json.loads(p.read_text()) if p.is_file() else None


def _f(v, digits=3):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}g}"


def write_summary(out_root, present, status, conv_done, end_time):
    lines = ["# The paper's study: porosph results", "",
             "Written by `tools/paper.py` (`make paper`"
             + (f" with PAPER_END_TIME={end_time:g}: a SMOKE CHECK, not the paper's runs" if end_time else "")
             + "). Metrics: docs/post-processing.md.", "",
             "| case | status | dx [m] | block L x H [m] | n | L_r [m] | L_r/H | area [m^2] | "
             "circulation [m^2/s] | psi_min [m^2/s] | max speed in block (mean) [m/s] | in 0-0.2 m/s | "
             "superficial n U in the core [m/s] | shear-layer spreading / mixing layer's | "
             "inflow: largest 1 s deviation after spin-up, within 2 % from [s] | "
             "drag work of the block (of the mean flow) [W/m] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, _ in present:
        m = _metrics(out_root, case)
        if m is None:
            lines.append(f"| {case} | {status.get(case, '-')} | | | | | | | | | | | | | | |")
            continue
        b, bv, iv = m["block"], m["back_vortex"], m["internal_velocity_mean"]
        tf, sl = m.get("through_flow") or {}, m.get("shear_layer") or {}
        inf, dw = m.get("inflow") or {}, m.get("drag_work") or {}
        inflow = (f"{_f(100 * inf['max_deviation'])} %, {_f(inf.get('held_from'))}"
                  if inf.get("max_deviation") is not None else "n/a")
        H = b["y_top"] - b["y_bed"]
        # A recirculation that reaches the grid's end has only a lower bound for its length.
        bound = ">= " if bv.get("length") and not bv.get("reattached", True) else ""
        lines.append(
            f"| [{case}]({case}/post/summary.md) | {status.get(case, '-')} | {m['dx']:g} | "
            f"{b['x1'] - b['x0']:g} x {H:g} | {b['porosity']:g} | {bound}{_f(bv['length'])} | "
            f"{bound}{_f(bv['length'] / H if bv['length'] is not None else None)} | {_f(bv['area'])} | "
            f"{_f(bv['circulation'])} | {_f(bv['psi_min'])} | {_f(iv['speed_max'])} | "
            f"{'yes' if iv['within_paper_range'] else 'no'} | {_f(tf.get('core_nu'))} | "
            f"{_f(sl.get('rate'))} / {_f(sl.get('rate_mixing_layer'))} | {inflow} | "
            f"{_f(dw.get('total'))} ({_f(dw.get('mean_flow'))}) |")
    lines.append("")
    trend_rows = []
    for name, (members, label) in TRENDS.items():
        pts = []
        for c in members:
            m = _metrics(out_root, c)
            if m is None:
                continue
            b, bv = m["block"], m["back_vortex"]
            xval = b["y_top"] - b["y_bed"] if label.startswith("block") else b["porosity"]
            area, gamma = bv["area"], bv["circulation"]
            strength = abs(gamma) / area if area and math.isfinite(area) and area > 0 else math.nan
            pts.append((xval, area, abs(gamma) if gamma is not None else math.nan, strength, c))
            trend_rows.append([name, c, xval, area, gamma, strength, bv["length"]])
        lines.append(f"Trend with {name}: " + (", ".join(
            f"{c}: area {_f(ar)} m^2, |circulation| {_f(g)} m^2/s, mean |vorticity| {_f(s)} 1/s"
            for _, ar, g, s, c in sorted(pts)) if pts else "no runs yet") + ".")
        lines.append("")
    with open(out_root / "trends.csv", "w") as f:
        f.write("trend,case,value,area,circulation,mean_abs_vorticity,recirculation_length\n")
        for r in trend_rows:
            f.write(",".join(str(v) for v in r) + "\n")
    if trend_rows:
        plot_trends(out_root, trend_rows)
        lines += ["![back-vortex trends](trends.png)", ""]
    for name in conv_done:
        lines.append(f"Convergence across dx, {name}: [summary](convergence_{name}/summary.md)")
        lines.append(f"![U across dx](convergence_{name}/convergence_U.png)")
        lines.append("")
    (out_root / "summary.md").write_text("\n".join(lines) + "\n")


def plot_trends(out_root, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = sorted({r[0] for r in rows})
    fig, axes = plt.subplots(len(names), 2, figsize=(9, 3 * len(names)), squeeze=False)
    for k, name in enumerate(names):
        pts = sorted((r for r in rows if r[0] == name), key=lambda r: r[2])
        x = [r[2] for r in pts]
        axes[k][0].plot(x, [r[3] for r in pts], "o-")
        axes[k][0].set_ylabel("back-vortex area [m^2]")
        axes[k][1].plot(x, [r[5] for r in pts], "s-r")
        axes[k][1].set_ylabel("mean |vorticity| [1/s]")
        for ax in axes[k]:
            ax.set_xlabel(TRENDS[name][1])
            ax.set_title(name, fontsize=9)
    fig.tight_layout()
    fig.savefig(out_root / "trends.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
