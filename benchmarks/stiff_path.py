"""Per-state cost of frictionless inflation paths on a very stiff substrate (k = 1e6, issue 12).

    PYTHONPATH=src python benchmarks/stiff_path.py

For three cases (beta = 1 slack sheets, whose grid cells are 10-36 decay lengths long, and a
pre-stretched one) the path is traced to 2 p_onset (default settings, n = 100); the wall time
between accepted states in contact (failed trials included) is reported: median and max per
state, and the sum (after an untimed warm-up path that loads the compiled kernels). Prints a
markdown table.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

from membrane_contact import Case, Settings, contact_onset  # noqa: E402
from membrane_contact.continuation import trace_inflation  # noqa: E402
from membrane_contact.solvers import MembraneSolver  # noqa: E402

CASES = ((1.0, 1.0, 0.3), (0.3, 3.0, 0.3), (0.0, 1.0, 0.1))  # (alpha, beta, l)


def main():
    # untimed: load (or compile) the kernels on a short path into contact
    a, b, l = CASES[0]
    warm = Case(a, b, 1e6, l, "frictionless", "warm-up")
    trace_inflation(MembraneSolver(warm, Settings()), [1.2 * contact_onset(warm, Settings())])
    print("| alpha | beta | l | states in contact | median / max per state | path total |")
    print("|---|---|---|---|---|---|")
    for a, b, l in CASES:
        c = Case(a, b, 1e6, l, "frictionless", "stiff-path")
        s = Settings()
        p_on = contact_onset(c, s)
        solver = MembraneSolver(c, s)
        stamps, steps = [time.perf_counter()], []

        def progress(_i, st, l=l):
            now = time.perf_counter()
            if st.t0 > l:
                steps.append(now - stamps[-1])
            stamps.append(now)
        tic = time.perf_counter()
        trace_inflation(solver, [2.0 * p_on], progress=progress)
        dt = np.array(steps)
        print(f"| {a} | {b} | {l} | {dt.size} | {1e3 * np.median(dt):.1f} ms / "
              f"{1e3 * dt.max():.0f} ms | {time.perf_counter() - tic:.1f} s |")


if __name__ == "__main__":
    main()
