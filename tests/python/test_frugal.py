"""The Python module `frugal`: solve_qp cross-checked against CVXOPT, the Solver's lifecycle
(factorize once, warm-started solves), statuses, and a short closed-loop simulation, also writing
the files of `frugal simulate --out` (compared with the CLI's when FRUGAL_CLI names the program).
Run: PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python"""
import json
import os
import pathlib
import subprocess
import tempfile
import time
import unittest

import numpy as np

import frugal

try:
    import cvxopt
    import cvxopt.solvers
except ImportError:  # deps.sh installs python3-cvxopt; without it the cross-checks are skipped, visibly
    cvxopt = None

INF = np.inf


def cvxopt_qp(P, q, G=None, h=None, A=None, b=None, lb=None, ub=None):
    """The same problem with CVXOPT's interior-point solver (bounds as rows of G)."""
    n = len(q)
    rows, rhs = [], []
    if G is not None:
        rows.append(G), rhs.append(h)
    for bound, sign in ((ub, 1.0), (lb, -1.0)):
        if bound is not None:
            finite = np.isfinite(bound)
            rows.append(sign * np.eye(n)[finite]), rhs.append(sign * bound[finite])
    m = lambda M: cvxopt.matrix(np.asarray(M, dtype=float))
    args = [m(P), m(q.reshape(-1, 1))]
    if rows:
        args += [m(np.vstack(rows)), m(np.concatenate(rhs).reshape(-1, 1))]
    else:
        args += [None, None]
    if A is not None:
        args += [m(A), m(b.reshape(-1, 1))]
    cvxopt.solvers.options.update(show_progress=False, abstol=1e-9, reltol=1e-9, feastol=1e-9)
    r = cvxopt.solvers.qp(*args)
    assert r["status"] == "optimal", r["status"]
    return np.array(r["x"]).ravel()


def objective(P, q, x):
    return 0.5 * x @ P @ x + q @ x


def random_qp(rng, n, mi, me):
    B = rng.standard_normal((n, n))
    P = B @ B.T + 0.1 * np.eye(n)
    q = 10 * rng.standard_normal(n)
    x0 = rng.uniform(-0.5, 0.5, n)  # a feasible point: the constraints hold at x0 with slack
    G = rng.standard_normal((mi, n))
    h = G @ x0 + rng.uniform(0, 1, mi)
    A = rng.standard_normal((me, n)) if me else None
    b = A @ x0 if me else None
    return P, q, G, h, A, b, -np.ones(n), np.ones(n)


# Small problems of the Maros-Meszaros set (from Hock and Schittkowski), with their known optima
# (objective without the constant term).
HOCK_SCHITTKOWSKI = {
    # HS21: min 0.01 x1^2 + x2^2 - 100, 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50.
    "HS21": dict(P=np.diag([0.02, 2.0]), q=np.zeros(2), G=np.array([[-10.0, 1.0]]), h=np.array([-10.0]),
                 lb=np.array([2.0, -50.0]), ub=np.array([50.0, 50.0]), f=0.04, x=[2.0, 0.0]),
    # HS35: min 9 - 8x1 - 6x2 - 4x3 + 2x1^2 + 2x2^2 + x3^2 + 2x1x2 + 2x1x3, x1 + x2 + 2x3 <= 3, x >= 0.
    "HS35": dict(P=np.array([[4.0, 2, 2], [2, 4, 0], [2, 0, 2]]), q=np.array([-8.0, -6, -4]),
                 G=np.array([[1.0, 1, 2]]), h=np.array([3.0]), lb=np.zeros(3), ub=None,
                 f=1 / 9 - 9, x=[4 / 3, 7 / 9, 4 / 9]),
    # HS76: four variables, two <= rows, one >= row, x >= 0.
    "HS76": dict(P=np.array([[2.0, 0, -1, 0], [0, 1, 0, 0], [-1, 0, 2, 1], [0, 0, 1, 1]]),
                 q=np.array([-1.0, -3, 1, -1]),
                 G=np.array([[1.0, 2, 1, 1], [3, 1, 2, -1], [0, -1, -4, 0]]), h=np.array([5.0, 4, -1.5]),
                 lb=np.zeros(4), ub=None, f=-4.681818181818, x=None),
}


class SolveQP(unittest.TestCase):
    @unittest.skipIf(cvxopt is None, "python3-cvxopt is not installed")
    def test_random_convex_qps_agree_with_cvxopt(self):
        rng = np.random.default_rng(21)
        for trial in range(40):
            n = int(rng.integers(2, 25))
            P, q, G, h, A, b, lb, ub = random_qp(rng, n, int(rng.integers(0, 2 * n)), int(rng.integers(0, n // 2 + 1)))
            if G.shape[0] == 0:
                G = h = None
            x = frugal.solve_qp(P, q, G, h, A, b, lb, ub)
            self.assertIsNotNone(x, f"trial {trial}")
            ref = cvxopt_qp(P, q, G, h, A, b, lb, ub)
            scale = max(1.0, abs(objective(P, q, ref)))
            self.assertLess(abs(objective(P, q, x) - objective(P, q, ref)), 1e-7 * scale, f"trial {trial}")
            self.assertLess(np.max(np.abs(x - ref)), 1e-5, f"trial {trial}")
            if G is not None:
                self.assertLessEqual(np.max(G @ x - h), 1e-9)
            if A is not None:
                self.assertLess(np.max(np.abs(A @ x - b)), 1e-9)
            self.assertTrue(np.all(x >= lb - 1e-12) and np.all(x <= ub + 1e-12))

    def test_hock_schittkowski_known_optima(self):
        for name, p in HOCK_SCHITTKOWSKI.items():
            x = frugal.solve_qp(p["P"], p["q"], p["G"], p["h"], lb=p["lb"], ub=p["ub"])
            self.assertIsNotNone(x, name)
            self.assertAlmostEqual(objective(p["P"], p["q"], x), p["f"], places=9, msg=name)
            if p["x"] is not None:
                np.testing.assert_allclose(x, p["x"], atol=1e-9, err_msg=name)
            if cvxopt is not None:
                ref = cvxopt_qp(p["P"], p["q"], p["G"], p["h"], lb=p["lb"], ub=p["ub"])
                self.assertAlmostEqual(objective(p["P"], p["q"], x), objective(p["P"], p["q"], ref), places=7)

    def test_semidefinite_P_is_solved_in_proximal_mode(self):
        # min x0 (P = 0 on x0) + (x1 - 1)^2 over 0 <= x <= 2: x = (0, 1).
        x = frugal.solve_qp(np.diag([0.0, 2.0]), np.array([1.0, -2.0]), lb=np.zeros(2), ub=np.full(2, 2.0))
        np.testing.assert_allclose(x, [0.0, 1.0], atol=1e-6)

    def test_infeasible_returns_none(self):
        # x0 <= -1 and x0 >= 1.
        x = frugal.solve_qp(np.eye(2), np.zeros(2), np.array([[1.0, 0], [-1, 0]]), np.array([-1.0, -1]))
        self.assertIsNone(x)

    def test_bad_sizes_are_clear_errors(self):
        with self.assertRaisesRegex(ValueError, "P must be 3×3"):
            frugal.solve_qp(np.eye(2), np.zeros(3))
        with self.assertRaisesRegex(ValueError, "G and h go together"):
            frugal.solve_qp(np.eye(2), np.zeros(2), G=np.ones((1, 2)))


class Solver(unittest.TestCase):
    def problem(self):
        rng = np.random.default_rng(5)
        n, m = 12, 16
        B = rng.standard_normal((n, n))
        return n, m, B @ B.T + n * np.eye(n), rng.standard_normal((m, n)), rng

    def test_lifecycle_kept_factorization_and_warm_start(self):
        n, m, G, C, rng = self.problem()
        s = frugal.Solver()
        s.setup(n, m)
        self.assertFalse(s.factorized)
        self.assertTrue(s.factorize(G, C))
        fresh = frugal.Solver()
        fresh.setup(n, m)
        fresh.factorize(G, C)
        l, u, xl, xu = -np.ones(m), np.ones(m), -np.ones(n), np.ones(n)
        a0 = 50 * rng.standard_normal(n)
        warm = None
        for k in range(8):
            a = a0 + 5 * np.sin(k) * np.ones(n)
            self.assertEqual(s.solve(a, l, u, xl, xu, warm), frugal.Status.optimal)
            warm = s.active_set
            self.assertEqual(fresh.solve(a, l, u, xl, xu), frugal.Status.optimal)
            np.testing.assert_allclose(s.x, fresh.x, atol=1e-9)
            info = s.info
            self.assertEqual(info.status, frugal.Status.optimal)
            self.assertEqual(info.active_set_size, len(warm))
            self.assertGreater(info.active_set_size, 0)
            kkt = frugal.kkt_residuals(G, a, C, l, u, xl, xu, s.x, s.active_set)
            self.assertLess(max(kkt.stationarity, kkt.primal, kkt.complementarity, kkt.dual_sign), 1e-8)
            if k > 0:  # from the previous active set: fewer changes than the cold start
                self.assertLess(info.iterations, fresh.info.iterations)

    def test_dense_multipliers_satisfy_stationarity_and_signs(self):
        n, m, G, C, rng = self.problem()
        s = frugal.Solver()
        s.setup(n, m)
        s.factorize(G, C)
        l, u, xl, xu = -np.ones(m), np.ones(m), -np.ones(n), np.ones(n)
        a = 50 * rng.standard_normal(n)
        self.assertEqual(s.solve(a, l, u, xl, xu), frugal.Status.optimal)
        x, y, z = s.x, s.row_multipliers, s.bound_multipliers
        self.assertEqual((y.shape, z.shape), ((m,), (n,)))
        np.testing.assert_allclose(G @ x + a, C.T @ y + z, atol=1e-8 * (1 + np.abs(a).max()))
        self.assertGreater(np.count_nonzero(y) + np.count_nonzero(z), 0)
        cx = C @ x
        for v, lo, hi, mult in ((cx, l, u, y), (x, xl, xu, z)):
            self.assertTrue(np.all(np.abs(v[mult > 0] - lo[mult > 0]) < 1e-9))   # positive: at its lower bound
            self.assertTrue(np.all(np.abs(v[mult < 0] - hi[mult < 0]) < 1e-9))   # negative: at its upper bound

    def test_statuses(self):
        s = frugal.Solver()
        s.setup(2, 2)
        self.assertFalse(s.factorize(np.array([[1.0, 0], [0, -1]]), np.eye(2)))
        self.assertEqual(s.status, frugal.Status.non_convex)
        self.assertTrue(s.factorize(np.eye(2), np.array([[1.0, 0], [1, 0]])))
        status = s.solve(np.zeros(2), np.array([-INF, 1.0]), np.array([-1.0, INF]), -np.ones(2) * 5, np.ones(2) * 5)
        self.assertEqual(status, frugal.Status.infeasible)
        self.assertTrue(np.all(np.isfinite(s.x)))
        settings = frugal.Settings()
        settings.max_iterations = 1
        s.setup(2, 2, settings)
        s.factorize(np.eye(2), np.eye(2))
        self.assertEqual(s.solve(-10 * np.ones(2), -np.ones(2), np.ones(2), -5 * np.ones(2), 5 * np.ones(2)),
                         frugal.Status.max_iterations)

    def test_misuse_raises(self):
        s = frugal.Solver()
        s.setup(2, 1)
        with self.assertRaises(ValueError):  # solve before factorize
            s.solve(np.zeros(2), np.zeros(1), np.zeros(1), np.zeros(2), np.zeros(2))


class RecordedQPs(unittest.TestCase):
    def test_read_qp_sequence_gives_the_controllers_qps(self):
        path = pathlib.Path(__file__).resolve().parents[2] / "bench/data/qp_sequences/push.qps"
        problems = frugal.read_qp_sequence(str(path))
        self.assertEqual(len(problems), 100)
        p = problems[0]
        self.assertEqual((p.n, p.m, p.G.shape, p.C.shape), (72, 92, (72, 72), (92, 72)))
        np.testing.assert_array_equal(p.G, p.G.T)
        s = frugal.Solver()
        s.setup(p.n, p.m)
        self.assertTrue(s.factorize(p.G, p.C))
        self.assertEqual(s.solve(p.a, p.l, p.u, p.xl, p.xu), frugal.Status.optimal)
        kkt = frugal.kkt_residuals(p.G, p.a, p.C, p.l, p.u, p.xl, p.xu, s.x, s.active_set)
        self.assertLess(kkt.stationarity, 1e-8)
        self.assertLess(kkt.primal, 1e-8)
        with self.assertRaisesRegex(RuntimeError, "no_such.qps"):
            frugal.read_qp_sequence(str(path.parent / "no_such.qps"))


class Simulate(unittest.TestCase):
    def test_short_closed_loop_stays_up_and_tracks(self):
        summary, trajectory = frugal.simulate({"duration_s": 0.5})
        self.assertFalse(summary["fell"])
        self.assertEqual(summary["control_periods"], 100)
        self.assertEqual(trajectory.shape, (100, len(frugal.trajectory_columns)))
        col = {name: i for i, name in enumerate(frugal.trajectory_columns)}
        np.testing.assert_allclose(np.diff(trajectory[:, col["t_s"]]), 1 / 200, rtol=1e-12)
        self.assertTrue(np.all(trajectory[:, col["qp_status"]] == 0))
        self.assertLess(trajectory[:, col["e_hand_position_m"]].max(), 0.01)
        # The summary is the trajectory's statistics.
        self.assertEqual(summary["errors"]["hand_position_m"]["max"], trajectory[:, col["e_hand_position_m"]].max())
        self.assertEqual(summary["qp_failures"], 0)
        # The hand moved along the square's reference.
        ref = trajectory[:, col["ref_x_m"]:col["ref_z_m"] + 1]
        self.assertGreater(np.linalg.norm(ref[-1] - ref[0]), 1e-3)

    def test_bad_config_names_the_key(self):
        with self.assertRaisesRegex(Exception, "duration_s"):
            frugal.simulate({"duration_s": -1})


def read_csv(path):
    """trajectory.csv as (header, rows of strings)."""
    with open(path) as f:
        lines = f.read().splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


class SimulateOutDir(unittest.TestCase):
    """simulate(config, out_dir=DIR) writes what `frugal simulate --out DIR` writes."""

    CONFIG = {"duration_s": 0.3, "controller": {"update_ratio": 3}}

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="frugal-py-")
        self.addCleanup(self.tmp.cleanup)

    def test_writes_the_clis_files(self):
        out = pathlib.Path(self.tmp.name) / "nested" / "run"  # a path object; missing parents are created
        summary, trajectory = frugal.simulate(self.CONFIG, out_dir=out)
        # The returned values are what the files hold.
        with open(out / "summary.json") as f:
            written = json.load(f)
        self.assertEqual(written, summary)
        self.assertEqual(summary["schema"], "frugal-simulate/1")
        self.assertEqual(summary["config"]["controller"]["update_ratio"], 3)
        header, rows = read_csv(out / "trajectory.csv")
        self.assertEqual(tuple(header), frugal.trajectory_columns)
        self.assertEqual(len(rows), trajectory.shape[0])
        status = header.index("qp_status")
        for row, values in zip(rows, trajectory):
            self.assertEqual(row[status], "optimal" if values[status] == 0 else row[status])
            numbers = [float(v) for i, v in enumerate(row) if i != status]
            np.testing.assert_array_equal(numbers, np.delete(values, status))  # shortest round-trip decimals
        # The same configuration through the CLI: the same files, the same motion.
        cli = os.environ.get("FRUGAL_CLI")
        if not cli:
            self.skipTest("FRUGAL_CLI (the frugal program) is not set; ctest sets it")
        config = pathlib.Path(self.tmp.name) / "config.json"
        config.write_text(json.dumps(self.CONFIG))
        cli_out = pathlib.Path(self.tmp.name) / "cli"
        subprocess.run([cli, "simulate", "--config", str(config), "--out", str(cli_out)], check=True,
                       stdout=subprocess.DEVNULL)
        self.assertEqual(sorted(p.name for p in cli_out.iterdir()), sorted(p.name for p in out.iterdir()))
        with open(cli_out / "summary.json") as f:
            from_cli = json.load(f)
        self.assertEqual(sorted(from_cli), sorted(written))
        self.assertEqual(from_cli["errors"], written["errors"])
        self.assertEqual(from_cli["control_periods"], written["control_periods"])
        cli_header, cli_rows = read_csv(cli_out / "trajectory.csv")
        self.assertEqual(cli_header, header)
        timing = {header.index(c) for c in ("qp_solve_us", "controller_us")}
        strip = lambda rs: [[v for i, v in enumerate(r) if i not in timing] for r in rs]
        self.assertEqual(strip(cli_rows), strip(rows))

    def test_unusable_directory_fails_before_the_run(self):
        blocker = pathlib.Path(self.tmp.name) / "a_file"
        blocker.write_text("not a directory\n")
        for bad in (blocker, blocker / "run"):
            start = time.monotonic()
            with self.assertRaisesRegex(OSError, "out_dir '.*a_file.*' cannot hold the results"):
                frugal.simulate({"duration_s": 60}, out_dir=bad)
            self.assertLess(time.monotonic() - start, 5)  # before the run, not after a minute of simulation
        self.assertEqual(blocker.read_text(), "not a directory\n")  # nothing lost
        with self.assertRaisesRegex(ValueError, "out_dir is empty"):
            frugal.simulate({"duration_s": 0.1}, out_dir="")
        with self.assertRaises(TypeError):
            frugal.simulate({"duration_s": 0.1}, out_dir=3)


if __name__ == "__main__":
    unittest.main()
