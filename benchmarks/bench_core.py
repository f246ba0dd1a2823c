"""Benchmark of the solver core: time per equilibrium state, per path, and the numba compile cost.

    PYTHONPATH=src python benchmarks/bench_core.py [--quick]

Prints
  1. one-time costs, each in a fresh subprocess: numba compile (empty NUMBA_CACHE_DIR) and
     import + first solve with a warm on-disk cache;
  2. per state: median wall time (>= 5 runs after a warm-up) of one equilibrium at fixed t0 from a
     predictor-quality guess (lam0, p off by 1e-3 relative), fast and paper methods, several n,
     with the error of p against a tight reference (fast, n = 2048) and the integrations per solve;
  3. per path: the Fig 7b frictionless inflation (alpha 0.1, beta 1, k 50, l 0.5) to p = 7 with the
     tracer's default step and with a step giving ~100 states, and where the time goes (solver
     calls vs Python in continuation.py).

Targets (brief): fast <= 0.2 ms per state, <= 50 ms per ~100-state path.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from membrane_contact import Case, Settings  # noqa: E402
from membrane_contact.continuation import trace_inflation  # noqa: E402
from membrane_contact.newton import free_residual  # noqa: E402
from membrane_contact.solvers import MembraneSolver  # noqa: E402

CASE = Case(alpha=0.1, beta=1.0, k=50.0, l=0.5, contact="frictionless", name="fig07b")
T0S = {"free (t0=0.30)": 0.30, "contact (t0=0.60)": 0.60}


def median_time(fn, repeat=7, warmup=2):
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


# ----------------------------------------------------------------------------------------------
# 1. one-time costs

_FIRST_SOLVE = textwrap.dedent("""
    import time, sys
    t = time.perf_counter()
    sys.path.insert(0, {src!r})
    from membrane_contact import Case, Settings
    from membrane_contact.solvers import MembraneSolver
    from membrane_contact.continuation import cap_guess
    t_imp = time.perf_counter() - t
    c = Case(0.1, 1.0, 50.0, 0.5, "frictionless")
    t = time.perf_counter()
    MembraneSolver(c).solve_at_t0(0.3, cap_guess(1.0, 0.1, 0.3))
    t_fast = time.perf_counter() - t
    t = time.perf_counter()
    MembraneSolver(c, Settings(method="paper")).solve_at_t0(0.3, cap_guess(1.0, 0.1, 0.3))
    t_paper = time.perf_counter() - t
    t = time.perf_counter()
    MembraneSolver(c).solve_at_t0(0.3, cap_guess(1.0, 0.1, 0.3))
    t_again = time.perf_counter() - t
    print(t_imp, t_fast, t_paper, t_again)
""")


def one_time_costs():
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        for label, env_cache in (("cold: empty NUMBA_CACHE_DIR (compile)", cache),
                                 ("warm: on-disk cache from the run above", cache)):
            env = dict(os.environ, NUMBA_CACHE_DIR=env_cache)
            out = subprocess.run([sys.executable, "-c", _FIRST_SOLVE.format(src=str(ROOT / "src"))],
                                 env=env, capture_output=True, text=True, check=True)
            rows.append((label, *map(float, out.stdout.split())))
    print("1. one-time costs (fresh subprocess each)")
    print(f"   {'':42s} {'import':>9s} {'1st fast':>9s} {'1st paper':>9s} {'2nd fast':>9s}")
    for label, a, b, c, d in rows:
        print(f"   {label:42s} {a:8.2f}s {b:8.2f}s {c:8.2f}s {d*1e3:7.2f}ms")
    print()


# ----------------------------------------------------------------------------------------------
# 2. per state


def path_states():
    solver = MembraneSolver(CASE)
    pts = trace_inflation(solver, [], p_end=7.0)
    return {k: min((pp.state for pp in pts), key=lambda s: abs(s.t0 - t0)) for k, t0 in T0S.items()}


def per_state(quick):
    states = path_states()
    ns = (50, 100, 200) if quick else (50, 100, 200, 400)
    print("2. one equilibrium at fixed t0 from a predictor-quality guess (lam0, p off by 1e-3)")
    print(f"   {'state':18s} {'method':6s} {'n':>5s} {'time/state':>11s} {'shoot':>9s} "
          f"{'shoots':>6s} {'Newton its':>10s} {'rel err p':>10s}")
    for label, s in states.items():
        ref = MembraneSolver(CASE, Settings(n=2048)).solve_at_t0(s.t0, (s.lam0, s.t0, s.p))
        for method in ("fast", "paper"):
            for n in ns:
                if method == "paper" and n > 200 and quick:
                    continue
                solver = MembraneSolver(CASE, Settings(method=method, n=n))
                guess = (s.lam0 * (1 + 1e-3), s.t0, s.p * (1 - 1e-3))
                st = solver.solve_at_t0(s.t0, guess)
                t = median_time(lambda: solver.solve_at_t0(s.t0, guess),
                                repeat=7 if method == "fast" else 5, warmup=1)
                nodes = solver.nodes if method == "fast" else solver.nodes_ext
                z = np.array([st.lam0, st.t0, st.p])
                t_shoot = median_time(lambda: free_residual(z, *solver.case_args, nodes, n,
                                                            solver.x0), repeat=21)
                if method == "fast":
                    # integrations of a fresh solve (no neighbouring Jacobian): State.shots
                    fresh = MembraneSolver(CASE, Settings(method=method, n=n))
                    st1 = fresh.solve_at_t0(s.t0, guess)
                    extra = f"{st1.shots:6d} {st1.iterations:10d}"
                else:
                    extra = f"{round(t / t_shoot):6d} {st.iterations:>10d}"  # approx. shoots
                err = abs(st.p - ref.p) / ref.p
                print(f"   {label:18s} {method:6s} {n:5d} {t*1e3:9.3f}ms {t_shoot*1e6:7.1f}us "
                      f"{extra} {err:10.2e}")
    print("   (shoots: integrations per solve; paper: estimated as time/state / time/shoot;"
          " 'Newton its' for paper = outer halvings)")
    print()


# ----------------------------------------------------------------------------------------------
# 3. per path


class TimedSolver:
    """Wraps a MembraneSolver and accumulates the time spent in its solve calls."""

    def __init__(self, solver):
        self._s = solver
        self.t = 0.0
        self.calls = 0
        self.its = 0

    def __getattr__(self, name):
        attr = getattr(self._s, name)
        # the continuation's entry points into the path model (continuation.trace)
        if name not in ("solve_at", "solve_between", "solve_onset", "path_start"):
            return attr

        def timed(*a, **kw):
            t = time.perf_counter()
            try:
                st = attr(*a, **kw)
                self.its += (st[2] if isinstance(st, tuple) and name == "path_start"
                             else st).iterations
                return st
            finally:
                self.t += time.perf_counter() - t
                self.calls += 1
        return timed


def per_path(quick):
    print("3. Fig 7b frictionless inflation path to p = 7 (alpha 0.1, beta 1, k 50, l 0.5)")
    print(f"   {'method':6s} {'step':22s} {'states':>6s} {'time/path':>10s} {'time/state':>10s} "
          f"{'solves':>6s} {'in solves':>9s} {'contin.py':>9s}")
    prof_note = []
    configs = [("default ds", {}), ("ds = ds_max = 0.018", dict(ds=0.018, ds_max=0.018))]
    for method in ("fast", "paper"):
        for label, kw in configs:
            solver = MembraneSolver(CASE, Settings(method=method))
            trace_inflation(solver, [], p_end=7.0, **kw)  # warm-up
            reps = 5 if method == "fast" else (1 if quick else 2)
            ts = []
            for _ in range(reps):
                t = time.perf_counter()
                pts = trace_inflation(solver, [], p_end=7.0, **kw)
                ts.append(time.perf_counter() - t)
            t = statistics.median(ts)
            timed = TimedSolver(solver)
            t1 = time.perf_counter()
            trace_inflation(timed, [], p_end=7.0, **kw)
            tt = time.perf_counter() - t1
            if method == "fast":
                t_prof = median_time(lambda: [solver.profile(pp.state) for pp in pts], repeat=3)
                prof_note.append(f"{label}: {t_prof*1e3:.1f} ms for {len(pts)} profiles")
            print(f"   {method:6s} {label:22s} {len(pts):6d} {t*1e3:8.1f}ms "
                  f"{t/len(pts)*1e3:8.3f}ms {timed.calls:6d} {timed.t/tt*100:8.0f}% "
                  f"{(tt-timed.t)*1e3:7.2f}ms")
    print("   (time/path: trace_inflation only; inflate adds solver.profile per state: "
          + "; ".join(prof_note) + ")")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer n values and repeats")
    ap.add_argument("--skip-compile", action="store_true")
    a = ap.parse_args()
    print(f"numba threads={os.environ.get('NUMBA_NUM_THREADS', 'default')}, python {sys.version.split()[0]}")
    print()
    if not a.skip_compile:
        one_time_costs()
    per_state(a.quick)
    per_path(a.quick)


if __name__ == "__main__":
    main()
