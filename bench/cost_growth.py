#!/usr/bin/env python3
# How the study's cost grows: the shipped experiment (scenarios/kharrazi2015.yaml)
# run at 1, 4 and 16 operating points and with 1, 3 and 10 seeds, with 1 and 2
# workers (`stabnet run --jobs`), timed phase by phase from the run's own
# progress lines. Writes a CSV, a gnuplot log-log plot (PNG and SVG) and a
# Markdown table.
#
#   bench/cost_growth.py [--stabnet build/stabnet] [--work DIR] [--points 1,4,16]
#                        [--seeds 1,3,10] [--jobs 1,2]
#
# Operating points: 1 is the shipped experiment as it is (every validation
# scenario at its own point); 4 is a sweep of P over 0.7, 0.85, 0.9 and 1.0 pu
# and 16 that times Q over 0.1, 0.2, 0.3 and 0.4 pu (`sweep.grid`, set in
# every validation and held-out scenario; docs/EXPERIMENTS.md). Seeds: the
# experiment's `seeds` list replaced by 1..S. Nothing else is changed.
#
# Every (workers, seeds, points) case runs in a fresh run directory, so it
# trains its networks and tunes its CPSS itself (the orchestrator reuses a
# phase whose settings and outputs are present: a shared directory would time
# validation only). Phases, from the "[ t s] phase ..." lines stabnet prints:
#   training   from the start to the first validation run: CPSS tuning,
#              identification, identifier and controller training, per seed
#   validation from the first validation run to the report
#   report     from there to the end (metrics, figures, report)
# and the total is the process's wall time. The phases are the orchestrator's
# own clock (its elapsed seconds since start); the total includes loading
# and exiting.
#
# This machine has 2 cores and other tenants: the figures are one run per
# case; compare the ratios, measured side by side in one session.
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
P_VALUES = [0.7, 0.85, 0.9, 1.0]
Q_VALUES = [0.1, 0.2, 0.3, 0.4]
PROGRESS = re.compile(r"^\[\s*([0-9.]+) s\] (\S.*)$")
DONE = re.compile(r"^done\s+(\d+) closed-loop runs in ([0-9.]+) s")


def experiment_text(shipped, seeds, points):
    text = open(shipped).read()
    seeds_line = re.compile(r"^seeds: \[[^\]]*\]\s*$", re.M)
    if not seeds_line.search(text):
        sys.exit(f"{shipped}: no 'seeds: [...]' line to replace")
    text = seeds_line.sub("seeds: [" + ", ".join(str(s) for s in range(1, seeds + 1)) + "]", text)
    if re.search(r"^sweep:", text, re.M):
        sys.exit(f"{shipped}: already has a sweep; this benchmark adds its own")
    if points == 4:
        text += "\nsweep:\n  grid:\n    operating_point.P: [" + ", ".join(map(str, P_VALUES)) + "]\n"
    elif points == 16:
        text += ("\nsweep:\n  grid:\n    operating_point.P: [" + ", ".join(map(str, P_VALUES)) + "]\n"
                 "    operating_point.Q: [" + ", ".join(map(str, Q_VALUES)) + "]\n")
    elif points != 1:
        sys.exit(f"--points: {points} is not one of 1, 4, 16")
    return text


def run_case(stabnet, work, jobs, seeds, points):
    case = os.path.join(work, f"jobs{jobs}_seeds{seeds}_points{points}")
    shutil.rmtree(case, ignore_errors=True)
    scen = os.path.join(case, "scenarios")
    shutil.copytree(os.path.join(SOURCE, "scenarios"), scen)
    exp = os.path.join(scen, "cost_growth.yaml")
    with open(exp, "w") as f:
        f.write(experiment_text(os.path.join(SOURCE, "scenarios", "kharrazi2015.yaml"), seeds, points))
    log_path = os.path.join(case, "stdout.log")
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        rc = subprocess.run([stabnet, "run", exp, "--out", os.path.join(case, "out"), "--jobs", str(jobs)],
                            stdout=log, stderr=subprocess.STDOUT).returncode
    total = time.perf_counter() - t0
    if rc != 0:
        sys.exit(f"{log_path}: stabnet run exited with {rc}")
    first_validation = report_start = None
    runs = None
    for line in open(log_path):
        m = PROGRESS.match(line)
        if m:
            t, what = float(m.group(1)), m.group(2)
            if what.startswith("validation") and first_validation is None:
                first_validation = t
            if what.startswith("report") and report_start is None:
                report_start = t
        d = DONE.match(line)
        if d:
            runs = int(d.group(1))
    if first_validation is None or report_start is None or runs is None:
        sys.exit(f"{log_path}: no validation, report or done line to time the phases by")
    return {"jobs": jobs, "seeds": seeds, "points": points, "validation_runs": runs, "total_s": total,
            "training_s": first_validation, "validation_s": report_start - first_validation,
            "report_s": total - report_start, "validation_s_per_run": (report_start - first_validation) / runs}


def plot(work, rows):
    # One data file per line (workers, seeds): validation runs and total wall time.
    body = ["set logscale xy", "set xlabel 'validation runs (log)'", "set ylabel 'wall time, s (log)'",
            "set title 'stabnet run: cost growth (1, 4, 16 operating points along each line)'", "set key left top"]
    plots = []
    for jobs in sorted({r["jobs"] for r in rows}):
        for seeds in sorted({r["seeds"] for r in rows}):
            line = sorted((r for r in rows if r["jobs"] == jobs and r["seeds"] == seeds), key=lambda r: r["points"])
            if not line:
                continue
            data = os.path.join(work, f"cost_growth_jobs{jobs}_seeds{seeds}.dat")
            with open(data, "w") as f:
                f.write("# validation_runs total_s points\n")
                for r in line:
                    f.write(f"{r['validation_runs']} {r['total_s']:.3f} {r['points']}\n")
            dash = "dt 1" if jobs == 1 else "dt 2"
            plots.append(f"'{data}' using 1:2 with linespoints {dash} title '{seeds} seed(s), {jobs} worker(s)'")
    body.append("plot " + ", \\\n     ".join(plots))
    made = []
    if shutil.which("gnuplot") is None:
        print("cost_growth: gnuplot not found, no plot")
        return made
    for term, ext in (("pngcairo size 900,560 font 'sans,10'", "png"), ("svg size 900,560 dynamic font 'sans,10'", "svg")):
        out = os.path.join(work, f"cost_growth.{ext}")
        script = os.path.join(work, f"cost_growth.{ext}.gp")
        with open(script, "w") as f:
            f.write(f"set terminal {term}\nset output '{out}'\nset termoption noenhanced\nset grid\n" + "\n".join(body) + "\n")
        if subprocess.run(["gnuplot", script]).returncode != 0:
            sys.exit(f"{script}: gnuplot failed")
        made.append(out)
    return made


def main():
    ap = argparse.ArgumentParser(description="How the shipped experiment's cost grows with points, seeds and workers")
    ap.add_argument("--stabnet", default=os.path.join(SOURCE, "build", "stabnet"))
    ap.add_argument("--work", default=os.path.join(SOURCE, "out", "cost_growth"))
    ap.add_argument("--points", default="1,4,16")
    ap.add_argument("--seeds", default="1,3,10")
    ap.add_argument("--jobs", default="1,2")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    points = [int(x) for x in a.points.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    jobs = [int(x) for x in a.jobs.split(",")]
    rows = []
    fields = ["jobs", "seeds", "points", "validation_runs", "total_s", "training_s", "validation_s", "report_s",
              "validation_s_per_run"]
    with open(os.path.join(a.work, "cost_growth.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for j in jobs:
            for s in seeds:
                for p in points:
                    r = run_case(a.stabnet, a.work, j, s, p)
                    rows.append(r)
                    w.writerow({k: (f"{v:.3f}" if isinstance(v, float) else v) for k, v in r.items()})
                    f.flush()
                    print(f"workers {j}  seeds {s:2d}  points {p:2d}: {r['validation_runs']:5d} runs, total {r['total_s']:7.1f} s "
                          f"(training {r['training_s']:6.1f}, validation {r['validation_s']:6.1f} = "
                          f"{1e3 * r['validation_s_per_run']:.0f} ms per run, report {r['report_s']:5.1f})", flush=True)
    made = plot(a.work, rows)
    md = os.path.join(a.work, "cost_growth.md")
    with open(md, "w") as f:
        f.write("| workers | seeds | points | validation runs | total s | training s | validation s | ms per run | report s |\n")
        f.write("|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['jobs']} | {r['seeds']} | {r['points']} | {r['validation_runs']} | {r['total_s']:.1f} | "
                    f"{r['training_s']:.1f} | {r['validation_s']:.1f} | {1e3 * r['validation_s_per_run']:.0f} | {r['report_s']:.1f} |\n")
    big = max(rows, key=lambda r: (r["seeds"] * r["points"], -r["jobs"]))
    share = {k: 100.0 * big[k] / big["total_s"] for k in ("training_s", "validation_s", "report_s")}
    print(f"largest case (workers {big['jobs']}, seeds {big['seeds']}, points {big['points']}): "
          f"training {share['training_s']:.0f} %, validation {share['validation_s']:.0f} %, report {share['report_s']:.0f} % "
          f"of {big['total_s']:.0f} s")
    for j in jobs[1:]:
        pairs = [(r, q) for r in rows for q in rows if r["jobs"] == jobs[0] and q["jobs"] == j
                 and r["seeds"] == q["seeds"] and r["points"] == q["points"]]
        if pairs:
            ratios = sorted(q["total_s"] / r["total_s"] for r, q in pairs)
            print(f"{j} workers / {jobs[0]} worker(s), total wall time: {ratios[0]:.2f}-{ratios[-1]:.2f}")
    print(f"table {md}; data {os.path.join(a.work, 'cost_growth.csv')}" + (f"; plot {', '.join(made)}" if made else ""))


if __name__ == "__main__":
    main()
