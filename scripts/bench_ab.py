#!/usr/bin/python3
"""Compares two bench_qp binaries in alternating runs, as the README's solver table does.

    scripts/bench_ab.py OLD/bench_qp NEW/bench_qp [--pairs 7] [--pause 2]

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


def run(binary, benchmark_filter=FILTER):
    """The median_us counter of each benchmark of one run of a bench_qp binary, by name (Cold, WarmFrozen/R:5, ...)."""
    try:
        out = subprocess.run([binary, f"--benchmark_filter={benchmark_filter}", "--benchmark_format=json"],
                             capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"cannot run {binary}: {e.strerror}")
    if out.returncode != 0:
        sys.exit(f"{binary} failed: {out.stderr.strip()}")
    try:
        medians = medians_from_json(out.stdout)
    except (ValueError, KeyError, TypeError) as e:
        sys.exit(f"{binary}: unreadable JSON output ({e})")
    if not medians:
        sys.exit(f"{binary}: no median_us counters in its output")
    return medians


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--pairs", type=int, default=7)
    p.add_argument("--pause", type=float, default=2.0, help="seconds between runs")
    a = p.parse_args()
    if a.pairs < 1:
        sys.exit("--pairs must be at least 1")
    runs = {"old": [], "new": []}
    for i in range(a.pairs):
        for which in (("old", "new") if i % 2 == 0 else ("new", "old")):
            time.sleep(a.pause)
            runs[which].append(run(getattr(a, which)))
    names = [k for k in runs["old"][0] if all(k in r for r in runs["old"] + runs["new"])]
    print(f"{'benchmark':26s} {'old µs':>9s} {'new µs':>9s} {'new/old':>8s}   ({a.pairs} pairs, medians)")
    for k in names:
        old = statistics.median(r[k] for r in runs["old"])
        new = statistics.median(r[k] for r in runs["new"])
        ratio = statistics.median(n[k] / o[k] for o, n in zip(runs["old"], runs["new"]))
        print(f"{k:26s} {old:9.2f} {new:9.2f} {ratio:8.3f}")


if __name__ == "__main__":
    main()
