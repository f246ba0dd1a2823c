"""CPU time per state of the package in another checkout (issue 23's per-state comparison).

    python benchmarks/per_state_cpu.py CHECKOUT [CHECKOUT ...] [--rounds 3]

For each checkout (a worktree of any commit back to ced48c7), in a fresh interpreter with its
own kernel cache: the bench_core section-2 states of the Fig 7b path (alpha 0.1, beta 1, k 50,
l 0.5, frictionless; free at t0 = 0.30, contact at t0 = 0.60), one fixed-t0 solve from a
predictor-quality guess (lam0, p off by 1e-3), fast method; CPU seconds per solve
(``time.process_time``), best of 7 blocks of 500 solves (n = 400: 150). The checkouts alternate
for ``--rounds`` rounds; the table gives the best round of each (CPU time of a process on a
shared machine is disturbed only upwards).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

CHILD = r'''
import sys, time
sys.path.insert(0, sys.argv[1] + "/src")
try:
    from membrane_contact import Case, Settings
    from membrane_contact.continuation import trace_inflation
    from membrane_contact.solvers import MembraneSolver
except ImportError:  # the layout of ced48c7
    from membrane_contact.paths import trace_inflation
    from membrane_contact.solvers import Case, MembraneSolver, Settings
CASE = Case(alpha=0.1, beta=1.0, k=50.0, l=0.5, contact="frictionless", name="fig07b")
pts = trace_inflation(MembraneSolver(CASE), [], p_end=7.0)
for label, t0, n in (("free (t0 = 0.30)", 0.30, 100), ("free (t0 = 0.30)", 0.30, 400),
                     ("contact (t0 = 0.60)", 0.60, 100)):
    s = min((q.state for q in pts), key=lambda q: abs(q.t0 - t0))
    solver = MembraneSolver(CASE, Settings(n=n))
    guess = (s.lam0 * (1 + 1e-3), s.t0, s.p * (1 - 1e-3))
    solver.solve_at_t0(s.t0, guess)
    reps, best = (500 if n == 100 else 150), 1e9
    for _ in range(7):
        c = time.process_time()
        for _ in range(reps):
            solver.solve_at_t0(s.t0, guess)
        best = min(best, (time.process_time() - c) / reps)
    print(f"{label}|{n}|{best * 1e3:.4f}")
'''


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkouts", nargs="+")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args(argv)
    best: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.rounds):
            for j, root in enumerate(a.checkouts):
                env = dict(os.environ, MEMBRANE_CONTACT_CACHE_DIR=f"{tmp}/cache{j}",
                           NUMBA_CACHE_DIR=f"{tmp}/numba{j}")
                out = subprocess.run([sys.executable, "-c", CHILD, root], env=env, check=True,
                                     capture_output=True, text=True).stdout
                for line in out.splitlines():
                    label, n, ms = line.split("|")
                    key = (label, int(n), root)
                    best[key] = min(best.get(key, 1e9), float(ms))
    rows = sorted({(lab, n) for lab, n, _ in best})
    print("| state | n | " + " | ".join(a.checkouts) + " |")
    print("|---|---|" + "---|" * len(a.checkouts))
    for lab, n in rows:
        print(f"| {lab} | {n} | " + " | ".join(f"{best[(lab, n, r)]:.4f} ms"
                                               for r in a.checkouts) + " |")


if __name__ == "__main__":
    main()
