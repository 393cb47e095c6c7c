#!/usr/bin/python3
"""The exact optimum of a small .qp problem, in rational arithmetic (an independent reference for
tests/qp/test_fuzz_findings.cpp, whose problems have data from 1e-150 to 1.8e308 that no floating-
point solver can be trusted with by itself).

    exact_qp.py FILE.qp X0 X1 ...

X0 X1 ... is a candidate solution (e.g. the solver's x): the constraints tight at it (within a
relative 1e-6) are the candidates for the active set. Every subset of them, largest first, is
tried: the KKT system of the equality-constrained QP on the subset is solved exactly (fractions),
and the first solution that is feasible with multipliers of the right sign is the optimum (G is
positive definite, so it is unique). Prints one JSON object: {"x": [...], "objective": value or
null when it exceeds the double range, "active": [...]}, or {"error": ...}. Uses the standard
library only, and is meant for n of a few variables (the subsets are enumerated).
"""
import itertools
import json
import sys
from fractions import Fraction


def read_qp(path):
    records = [line.split() for line in open(path) if line.strip() and not line.lstrip().startswith('#')]
    it = iter(records)
    n, m = map(int, next(it))

    def triplets(rows):
        count = int(next(it)[1])
        M = [[Fraction(0)] * n for _ in range(rows)]
        for _ in range(count):
            i, j, v = next(it)
            M[int(i)][int(j)] = Fraction(v)
        return M

    def vector(size):
        next(it)
        out = []
        for _ in range(size):
            t = next(it)[0]
            out.append(None if 'inf' in t.lower() else Fraction(t))
        return out

    G = triplets(n)
    next(it)
    a = [Fraction(next(it)[0]) for _ in range(n)]
    C = triplets(m)
    return n, m, G, a, C, vector(m), vector(m), vector(n), vector(n)


def solve_linear(A, b):
    n = len(A)
    M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = next((r for r in range(c, n) if M[r][c] != 0), None)
        if p is None:
            return None
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c and M[r][c] != 0:
                f = M[r][c] / M[c][c]
                M[r] = [x - f * y for x, y in zip(M[r], M[c])]
    return [M[i][n] / M[i][i] for i in range(n)]


def main():
    path, x0 = sys.argv[1], [float(v) for v in sys.argv[2:]]
    n, m, G, a, C, l, u, xl, xu = read_qp(path)
    if len(x0) != n:
        print(json.dumps({"error": f"{len(x0)} values given for n = {n}"}))
        return

    def row_value(i, x):
        return sum(C[i][j] * x[j] for j in range(n))

    def near(value, bound, terms):
        return abs(value - bound) <= Fraction(1, 10**6) * (terms + abs(bound)) or value == bound

    candidates = []
    xf = [Fraction(v) for v in x0]
    for i in range(m):
        v = row_value(i, xf)
        terms = sum(abs(C[i][j] * xf[j]) for j in range(n))
        if l[i] is not None and near(v, l[i], terms):
            candidates.append(('l', i))
        if u[i] is not None and u[i] != l[i] and near(v, u[i], terms):
            candidates.append(('u', i))
    for j in range(n):
        if xl[j] is not None and near(xf[j], xl[j], abs(xf[j])):
            candidates.append(('xl', j))
        if xu[j] is not None and xu[j] != xl[j] and near(xf[j], xu[j], abs(xf[j])):
            candidates.append(('xu', j))

    def normal(c):
        kind, i = c
        if kind in ('l', 'u'):
            row, b = C[i], (l[i] if kind == 'l' else u[i])
        else:
            row = [Fraction(1) if k == i else Fraction(0) for k in range(n)]
            b = xl[i] if kind == 'xl' else xu[i]
        sign = 1 if kind in ('l', 'xl') else -1
        return [sign * v for v in row], sign * b

    def feasible(x):
        for i in range(m):
            v = row_value(i, x)
            if (l[i] is not None and v < l[i]) or (u[i] is not None and v > u[i]):
                return False
        return all((xl[j] is None or x[j] >= xl[j]) and (xu[j] is None or x[j] <= xu[j]) for j in range(n))

    for size in range(len(candidates), -1, -1):
        for subset in itertools.combinations(candidates, size):
            normals = [normal(c) for c in subset]
            q = len(subset)
            N = n + q
            A = [[Fraction(0)] * N for _ in range(N)]
            b = [Fraction(0)] * N
            for i in range(n):
                for j in range(n):
                    A[i][j] = G[i][j]
                for k in range(q):
                    A[i][n + k] = -normals[k][0][i]
                b[i] = -a[i]
            for k in range(q):
                for j in range(n):
                    A[n + k][j] = normals[k][0][j]
                b[n + k] = normals[k][1]
            sol = solve_linear(A, b)
            if sol is None:
                continue
            x, lam = sol[:n], sol[n:]
            # Equalities (l = u) may have either sign; inequalities need λ ≥ 0.
            signs_ok = all(lam[k] >= 0 or (subset[k][0] in ('l', 'u') and l[subset[k][1]] == u[subset[k][1]]) or
                           (subset[k][0] in ('xl', 'xu') and xl[subset[k][1]] == xu[subset[k][1]]) for k in range(q))
            if not signs_ok or not feasible(x):
                continue
            f = sum(x[i] * G[i][j] * x[j] for i in range(n) for j in range(n)) / 2 + sum(a[i] * x[i] for i in range(n))
            try:
                objective = float(f)
            except OverflowError:
                objective = None
            print(json.dumps({"x": [float(v) for v in x], "objective": objective,
                              "active": [f"{k}{i}" for k, i in subset]}))
            return
    print(json.dumps({"error": "no active set among the candidates gives a feasible KKT point"}))


if __name__ == '__main__':
    main()
