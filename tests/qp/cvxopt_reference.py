#!/usr/bin/python3
"""Independent reference solutions of the .qp files of a directory, with CVXOPT.

Usage: /usr/bin/python3 cvxopt_reference.py DIR

Reads every DIR/*.qp with its own reader (not frugal's), solves

    minimize 1/2 x'Gx + a'x + c0   s.t.  l <= Cx <= u,  xl <= x <= xu

with cvxopt.solvers.qp (kktsolver='ldl', tight tolerances, loosened step by step only if the
tight run does not report 'optimal'), and prints one JSON object on stdout:

    {"NAME": {"status": "optimal", "objective": f (incl. c0), "x": [...], "tol": 1e-12}, ...}

Exit code 3 when cvxopt (or numpy) cannot be imported, so that the caller can skip.
"""
import json
import math
import os
import sys

try:
    import numpy as np
    import cvxopt
    from cvxopt import solvers
except ImportError as e:  # the C++ test skips on this exit code
    print(f"cvxopt_reference.py: {e}", file=sys.stderr)
    sys.exit(3)


def read_qp(path):
    with open(path) as f:
        tokens = [t for line in f if not line.lstrip().startswith("#") for t in line.split()]
    pos = 0

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def keyword(kw):
        t = take()
        if t != kw:
            raise ValueError(f"{path}: expected {kw!r}, found {t!r}")

    n, m = int(take()), int(take())
    keyword("G")
    G = np.zeros((n, n))
    for _ in range(int(take())):
        i, j, v = int(take()), int(take()), float(take())
        G[i, j] = v
    keyword("a")
    if int(take()) != n:
        raise ValueError(f"{path}: bad count for a")
    a = np.array([float(take()) for _ in range(n)])
    keyword("C")
    C = np.zeros((m, n))
    for _ in range(int(take())):
        i, j, v = int(take()), int(take()), float(take())
        C[i, j] = v
    vecs = {}
    for kw, size in (("l", m), ("u", m), ("lb", n), ("ub", n)):
        keyword(kw)
        if int(take()) != size:
            raise ValueError(f"{path}: bad count for {kw}")
        vecs[kw] = np.array([float(take()) for _ in range(size)])
    keyword("c0")
    c0 = float(take())
    keyword("end")
    return G, a, C, vecs["l"], vecs["u"], vecs["lb"], vecs["ub"], c0


def standard_form(G, a, C, l, u, xl, xu):
    """Rows of [C; I] as equalities A x = b and inequalities H x <= h, each scaled to unit inf-norm."""
    n = G.shape[0]
    rows = np.vstack([C, np.eye(n)])
    lo = np.concatenate([l, xl])
    hi = np.concatenate([u, xu])
    eq_rows, eq_rhs, in_rows, in_rhs = [], [], [], []
    for r, lo_i, hi_i in zip(rows, lo, hi):
        s = np.max(np.abs(r))
        if s == 0:
            continue  # an empty row is trivially satisfied
        if lo_i == hi_i:
            eq_rows.append(r / s)
            eq_rhs.append(lo_i / s)
            continue
        if math.isfinite(hi_i):
            in_rows.append(r / s)
            in_rhs.append(hi_i / s)
        if math.isfinite(lo_i):
            in_rows.append(-r / s)
            in_rhs.append(-lo_i / s)
    return eq_rows, eq_rhs, in_rows, in_rhs


def solve(G, a, C, l, u, xl, xu, c0):
    n = G.shape[0]
    eq_rows, eq_rhs, in_rows, in_rhs = standard_form(G, a, C, l, u, xl, xu)
    P = cvxopt.matrix(G)
    q = cvxopt.matrix(a)
    A = cvxopt.matrix(np.array(eq_rows)) if eq_rows else None
    b = cvxopt.matrix(np.array(eq_rhs)) if eq_rows else None
    H = cvxopt.matrix(np.array(in_rows)) if in_rows else None
    h = cvxopt.matrix(np.array(in_rhs)) if in_rows else None
    last = None
    for tol in (1e-12, 1e-11, 1e-10, 1e-9, 1e-8):
        solvers.options.update({"show_progress": False, "abstol": tol, "reltol": tol, "feastol": tol,
                                "maxiters": 300, "refinement": 2})
        sol = solvers.qp(P, q, H, h, A, b, kktsolver="ldl")
        last = {"status": sol["status"], "x": np.array(sol["x"]).ravel(), "tol": tol}
        if sol["status"] == "optimal":
            return last
    return last


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    d = sys.argv[1]
    out = {}
    for name in sorted(os.listdir(d)):
        if not name.endswith(".qp"):
            continue
        G, a, C, l, u, xl, xu, c0 = read_qp(os.path.join(d, name))
        r = solve(G, a, C, l, u, xl, xu, c0)
        x = r["x"]
        out[name[:-3]] = {"status": r["status"], "objective": float(0.5 * x @ G @ x + a @ x + c0),
                          "x": [float(v) for v in x], "tol": r["tol"]}
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
