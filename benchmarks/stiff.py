"""Stiff contact zones (issue 12 items 3, 6): single vs multiple shooting, a markdown table.

    python benchmarks/stiff.py            # per-state times and the success grid (before/after)
    python benchmarks/stiff.py --times    # per-state times only

Per-state time: the states of a frictionless inflation path and of an adhesive inflation march
(alpha 0.1, beta 1, l 0.5, n 100), re-solved from their converged neighbours, median and max, with
single shooting forced (multiple shooting switched off, ``layouts``) and with the automatic choice. Success grid:
alpha {0, 0.3, 1} x beta {1, 2, 3} x l {0.2, 1} at k = 1e3, 1e4, 1e6, frictionless inflation to
2 p_onset and adhesive inflation to 1.5 p_onset, before (single shooting only) and after.
"""
from __future__ import annotations

import argparse
import itertools
import statistics
import time
from contextlib import contextmanager

from membrane_contact import Case, Settings, SolveError, contact_onset, inflate
from membrane_contact import layouts, stiff
from membrane_contact.adhesive import AdhesiveSolver


@contextmanager
def single_only():
    saved = layouts.GROWTH_SWITCH, layouts.GROWTH_FALLBACK
    layouts.GROWTH_SWITCH = layouts.GROWTH_FALLBACK = float("inf")
    try:
        yield
    finally:
        layouts.GROWTH_SWITCH, layouts.GROWTH_FALLBACK = saved


def _timed_states(case, settings):
    """Per-state solve times (s) of the path of ``case`` and the shooting record."""
    times = []
    if case.contact == "frictionless":
        orig = stiff.solve_free_dispatch
    else:
        orig_i, orig_c = AdhesiveSolver.inflation_state, AdhesiveSolver.contact_state
    rec = {}
    try:
        if case.contact == "frictionless":
            def wrapped(solver, fix, z):
                t = time.perf_counter()
                r = orig(solver, fix, z)
                times.append(time.perf_counter() - t)
                rec["attr"] = solver.shooting
                return r
            stiff.solve_free_dispatch = wrapped
        else:
            def wrapped(self, lm, guess, x_edge=None, p=None):
                t = time.perf_counter()
                r = orig_i(self, lm, guess, x_edge, p)
                if lm.m > 0 or x_edge is None:
                    times.append(time.perf_counter() - t)
                rec["attr"] = self.shooting
                return r
            AdhesiveSolver.inflation_state = wrapped
        p_on = contact_onset(case, settings)
        try:
            inflate(case, settings, [(2.0 if case.contact == "frictionless" else 1.5) * p_on])
            ok = True
        except SolveError:
            ok = False
    finally:
        if case.contact == "frictionless":
            stiff.solve_free_dispatch = orig
        else:
            AdhesiveSolver.inflation_state = orig_i
    return ok, times, rec.get("attr", "single")


def times_table(ks=(50.0, 1e3, 1e4, 1e6)):
    rows = ["| contact | k | shooting | states | ok | median ms | max ms | attribute |",
            "|---|---|---|---|---|---|---|---|"]
    s = Settings(n=100)
    for contact in ("frictionless", "adhesive"):
        for k in ks:
            case = Case(0.1, 1.0, k, 0.5, contact, f"bench-{contact}-{k:g}")
            _timed_states(case, s)  # compile / warm
            for label in ("single", "auto"):
                if label == "single":
                    with single_only():
                        ok, t, attr = _timed_states(case, s)
                else:
                    ok, t, attr = _timed_states(case, s)
                med = f"{1e3 * statistics.median(t):.3f}" if t else "-"
                mx = f"{1e3 * max(t):.3f}" if t else "-"
                rows.append(f"| {contact} | {k:g} | {label} | {len(t)} | {'yes' if ok else 'no'} "
                            f"| {med} | {mx} | {attr} |")
    return "\n".join(rows)


def success_grid(ks=(1e3, 1e4, 1e6)):
    s = Settings(n=100)
    rows = ["| contact | k | before (single) | after (auto) | after: multiple used |",
            "|---|---|---|---|---|"]
    for contact in ("frictionless", "adhesive"):
        for k in ks:
            counts = {"before": 0, "after": 0, "multi": 0}
            total = 0
            for a, b, l in itertools.product((0.0, 0.3, 1.0), (1.0, 2.0, 3.0), (0.2, 1.0)):
                case = Case(a, b, k, l, contact, f"grid-{contact}")
                total += 1
                fac = 2.0 if contact == "frictionless" else 1.5
                for label in ("before", "after"):
                    try:
                        p_on = contact_onset(case, s)
                        if label == "before":
                            with single_only():
                                ds = inflate(case, s, [fac * p_on])
                        else:
                            ds = inflate(case, s, [fac * p_on])
                            if str(ds.attrs.get("shooting", "single")) != "single":
                                counts["multi"] += 1
                        counts[label] += 1
                    except (SolveError, ValueError):
                        pass
            rows.append(f"| {contact} | {k:g} | {counts['before']}/{total} | "
                        f"{counts['after']}/{total} | {counts['multi']} |")
    return "\n".join(rows)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--times", action="store_true", help="per-state times only")
    ap.add_argument("--grid", action="store_true", help="success grid only")
    a = ap.parse_args()
    if not a.grid:
        print(times_table())
        print()
    if not a.times:
        print(success_grid())
