#!/usr/bin/python3
"""The Python bindings' overhead on the controller's QPs (`make bench`, not ctest).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py [--repeat K] [QPS ...]

Default problems: bench/data/qp_sequences/{push,walk}.qps, 100 recorded QPs each of the humanoid's
controller (n = 72, m = 92, inequalities active). Every problem is solved K times (default 20) by
each path, the paths interleaved problem by problem, in this one process:

  factorize+solve   Solver.factorize(G, C) then Solver.solve(a, l, u, xl, xu): the controller's
                    refresh period (r = 1) through the bindings;
  solve (frozen)    Solver.solve alone on a kept factorization: its periods in between (r > 1);
  solve_qp          frugal.solve_qp(P, q, G, h, A, b, lb, ub) in qpsolvers' convention (the rows
                    split into G x <= h and A x = b beforehand, outside the clock): a new solver,
                    its set-up, the factorization and the solve in one call.

For each, the wall time of the Python call (time.perf_counter_ns around it) and the C++ time of
the same call as the solver measured it inside (Info.factorize_time_us + Info.solve_time_us):
their difference is what the bindings add (argument conversion NumPy -> Eigen, the call, the
result). solve_qp's solver is internal, so its C++ column is the factorize + solve of the same
problem just before: its difference also holds solve_qp's own C++ work besides the bindings (a
solver's set-up and allocation, the assembly of C = [G; A] and the bounds). Medians over all problems and repetitions, with the 10th and 90th percentiles; x is
checked against the C++ result of the first path.
"""
import argparse
import os
import sys
import time

import numpy as np

import frugal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def timed(call):
    t0 = time.perf_counter_ns()
    r = call()
    return r, (time.perf_counter_ns() - t0) / 1e3


def qpsolvers_form(p):
    """The canonical problem in qpsolvers' form: one-sided rows as G x <= h, l = u rows as A x = b."""
    eq = p.l == p.u
    up = ~eq & np.isfinite(p.u)
    lo = ~eq & np.isfinite(p.l)
    G = np.vstack([p.C[up], -p.C[lo]])
    h = np.concatenate([p.u[up], -p.l[lo]])
    A, b = (p.C[eq], p.u[eq]) if eq.any() else (None, None)
    return dict(P=p.G, q=p.a, G=G if len(h) else None, h=h if len(h) else None, A=A, b=b, lb=p.xl, ub=p.xu)


def stats(values):
    v = np.asarray(values)
    return np.median(v), np.percentile(v, 10), np.percentile(v, 90)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("qps", nargs="*", default=[os.path.join(ROOT, "bench/data/qp_sequences", f)
                                                 for f in ("push.qps", "walk.qps")])
    ap.add_argument("--repeat", type=int, default=20, help="solves of each problem per path (default 20)")
    args = ap.parse_args()
    print(f"frugal bindings overhead: {frugal.__file__}; load average {os.getloadavg()[0]:.2f} "
          f"{os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    failures = 0
    for path in args.qps:
        problems = frugal.read_qp_sequence(path)
        n, m = problems[0].n, problems[0].m
        forms = [qpsolvers_form(p) for p in problems]
        wall = {k: [] for k in ("factorize+solve", "solve (frozen)", "solve_qp")}
        inside = {k: [] for k in wall}
        s = frugal.Solver()
        s.setup(n, m)
        deviation = 0.0
        for _ in range(args.repeat):
            for p, form in zip(problems, forms):
                _, w1 = timed(lambda: s.factorize(p.G, p.C))
                c1 = s.info.factorize_time_us
                status, w2 = timed(lambda: s.solve(p.a, p.l, p.u, p.xl, p.xu))
                if status != frugal.Status.optimal:
                    failures += 1
                wall["factorize+solve"].append(w1 + w2)
                inside["factorize+solve"].append(c1 + s.info.solve_time_us)
                x_ref = s.x
                _, w = timed(lambda: s.solve(p.a, p.l, p.u, p.xl, p.xu))  # the same factorization, kept
                wall["solve (frozen)"].append(w)
                inside["solve (frozen)"].append(s.info.solve_time_us)
                x, w = timed(lambda: frugal.solve_qp(**form))
                wall["solve_qp"].append(w)
                # solve_qp's solver is internal: its C++ time is that of the same factorize + solve.
                inside["solve_qp"].append(inside["factorize+solve"][-1])
                if x is None:
                    failures += 1
                else:
                    deviation = max(deviation, float(np.max(np.abs(x - x_ref))))
        print(f"\n{os.path.basename(path)}: {len(problems)} QPs, n = {n}, m = {m}, {args.repeat} solves each per path; "
              f"max |x(solve_qp) - x(Solver)| = {deviation:.1e}")
        print(f"  {'path':<16} {'Python call [µs]':>26} {'C++ inside [µs]':>26} {'overhead [µs]':>26}")
        print(f"  {'':<16} {'median (p10-p90)':>26} {'median (p10-p90)':>26} {'median (p10-p90)':>26}")
        for k in wall:
            w, c = np.array(wall[k]), np.array(inside[k])
            cols = [stats(w), stats(c), stats(w - c)]
            print(f"  {k:<16}" + "".join(f"{f'{a:.1f} ({b:.1f}-{d:.1f})':>27}" for a, b, d in cols))
    if failures:
        print(f"\n{failures} solves were not optimal", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
