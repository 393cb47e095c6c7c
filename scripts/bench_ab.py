#!/usr/bin/python3
"""Compares two benchmark binaries in alternating runs, as the README's solver table does.

    scripts/bench_ab.py OLD/bench_qp NEW/bench_qp [--pairs 7] [--pause 2]
    scripts/bench_ab.py OLD/bench_control NEW/bench_control --metric real_time,cpu_time [--filter REGEX]

Without --metric it reads bench_qp's median_us counters; with it, any Google Benchmark binary's
real_time, cpu_time (in each benchmark's own unit) or counters of those names, from its JSON output.

This machine changes speed from one process to the next, and the second of two back-to-back
processes is often the slower one, so the runs alternate in order (old, new, new, old, ...) with a
pause between them. Prints, per benchmark, the median over the runs of each binary of its
median_us counter (read from Google Benchmark's JSON output), and the median of the per-pair
ratios new/old.
"""
import argparse
import json
import re
import statistics
import subprocess
import sys
import time

FILTER = "Cold|Warm/|WarmFrozen/|WarmFrozenEvicted"


def medians_from_json(text):
    """median_us of each benchmark in Google Benchmark's JSON output, by name without /iterations:N.

    The JSON holds every counter as a plain number; the console output abbreviates them with SI
    suffixes (8010 shows as 8.01k), which a text parser must not drop.
    """
    report = json.loads(text)
    medians = {}
    for b in report.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration" or "median_us" not in b:
            continue
        name = re.sub(r"/(iterations|repeats):\d+", "", b.get("run_name", b["name"]))
        medians[name] = float(b["median_us"])
    return medians


def benchmark_output(binary, benchmark_filter):
    """The JSON text of one run of a Google Benchmark binary (exits with the reason when it cannot run)."""
    try:
        out = subprocess.run([binary, f"--benchmark_filter={benchmark_filter}", "--benchmark_format=json"],
                             capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"cannot run {binary}: {e.strerror}")
    if out.returncode != 0:
        sys.exit(f"{binary} failed: {out.stderr.strip()}")
    return out.stdout


def run(binary, benchmark_filter=FILTER):
    """The median_us counter of each benchmark of one run of a bench_qp binary, by name (Cold, WarmFrozen/R:5, ...)."""
    text = benchmark_output(binary, benchmark_filter)
    try:
        medians = medians_from_json(text)
    except (ValueError, KeyError, TypeError) as e:
        sys.exit(f"{binary}: unreadable JSON output ({e})")
    if not medians:
        sys.exit(f"{binary}: no median_us counters in its output")
    return medians


def run_metric(binary, benchmark_filter, metrics):
    """One run of any Google Benchmark binary: {"benchmark metric": value} for each of the comma-separated
    metrics (real_time, cpu_time or counter names) that the benchmark reports."""
    text = benchmark_output(binary, benchmark_filter)
    values = {f"{b['name']} {m}": float(b[m]) for b in json.loads(text)["benchmarks"]
              for m in metrics.split(",") if b.get("run_type") != "aggregate" and m in b}
    if not values:
        sys.exit(f"{binary}: no benchmark reports {metrics}")
    return values


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--pairs", type=int, default=7)
    p.add_argument("--pause", type=float, default=2.0, help="seconds between runs")
    p.add_argument("--metric", help="real_time, cpu_time or counter names, comma-separated (default: bench_qp's median_us)")
    p.add_argument("--filter", help="--benchmark_filter of every run (default: bench_qp's Cold and Warm ones, or all)")
    a = p.parse_args()
    if a.pairs < 1:
        sys.exit("--pairs must be at least 1")
    runs = {"old": [], "new": []}
    for i in range(a.pairs):
        for which in (("old", "new") if i % 2 == 0 else ("new", "old")):
            time.sleep(a.pause)
            binary = getattr(a, which)
            runs[which].append(run_metric(binary, a.filter or ".", a.metric) if a.metric
                               else run(binary, a.filter or FILTER))
    names = [k for k in runs["old"][0] if all(k in r for r in runs["old"] + runs["new"])]
    unit = a.metric or "median_us"
    width = max([26] + [len(k) for k in names])
    print(f"{'benchmark':{width}s} {'old':>10s} {'new':>10s} {'new/old':>8s}   ({unit}; {a.pairs} pairs, medians; "
          f"new/old: median of the per-pair ratios, min-max)")
    for k in names:
        old = statistics.median(r[k] for r in runs["old"])
        new = statistics.median(r[k] for r in runs["new"])
        ratios = [n[k] / o[k] for o, n in zip(runs["old"], runs["new"])]
        print(f"{k:{width}s} {old:10.3f} {new:10.3f} {statistics.median(ratios):8.3f}   "
              f"({min(ratios):.3f}-{max(ratios):.3f})")


if __name__ == "__main__":
    main()
