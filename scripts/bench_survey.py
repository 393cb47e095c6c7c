#!/usr/bin/python3
"""Runs bench_qp's cold and warm + frozen (R = 5) benchmarks again and again, as the README's survey does.

    scripts/bench_survey.py [build/bench_qp] [--runs 20] [--pause 15]

This machine has calm phases and slow ones (everything about 1.2-1.6x slower, for minutes), so one
run of a benchmark says which phase it ran in as much as what it measures. Prints the time and both
medians (median_us) of every run, then the median over the runs and how many runs met the issue's
targets: cold <= 60 us, warm + frozen (R >= 5) <= 6 us.
"""
import argparse
import statistics
import sys
import time

import bench_ab  # (Python puts this script's directory first on its path)

TARGETS = {"Cold": 60.0, "WarmFrozen/R:5": 6.0}


def run(binary):
    medians = bench_ab.run(binary, "^Cold/|^WarmFrozen/R:5/")
    if set(medians) != set(TARGETS):
        sys.exit(f"{binary}: expected the median_us counters of {', '.join(TARGETS)} in its output")
    return medians


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("binary", nargs="?", default="build/bench_qp")
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--pause", type=float, default=15.0, help="seconds between runs")
    args = p.parse_args()
    if args.runs < 1 or args.pause < 0:
        sys.exit("--runs must be at least 1 and --pause not negative")
    names = list(TARGETS)
    print(f"{'UTC':8}  " + "  ".join(f"{n + ' µs':>16}" for n in names))
    series = {n: [] for n in names}
    for i in range(args.runs):
        if i:
            time.sleep(args.pause)
        stamp = time.strftime("%H:%M:%S", time.gmtime())
        medians = run(args.binary)
        for n in names:
            series[n].append(medians[n])
        print(f"{stamp:8}  " + "  ".join(f"{medians[n]:16.2f}" for n in names), flush=True)
    print()
    for n in names:
        v = series[n]
        met = sum(x <= TARGETS[n] for x in v)
        print(f"{n}: median over {len(v)} runs {statistics.median(v):.2f} µs (range {min(v):.2f}-{max(v):.2f}), "
              f"{met} of {len(v)} runs <= {TARGETS[n]:g} µs")


if __name__ == "__main__":
    main()
