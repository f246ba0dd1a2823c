"""The low-tension acceptance matrix of the unstretched membrane (beta = 1): does every stage finish?

``PYTHONPATH=src python benchmarks/low_tension_matrix.py [--alpha 0,0.1,1] [--k 50,inf]
[--refine] [--stage-timeout S] [--jobs 2]``

Through the public API (``inflate``, ``deflate``, ``peel_sweep`` with ``Case``), for each alpha:

* ``free``: free inflation through ``p = 1e-12 ... 1e-2`` (one decade a state);
* for each substrate ``k`` (Winkler, ``inf``: rigid) and gap ``l`` in ``1e-4, 1e-3, 1e-2, 0.05``:
  ``frictionless`` and ``adhesive`` inflation through ``2 p_on, 4 p_on`` (``p_on``: the
  contact onset, part of the first stage's time);
* for ``l`` in ``1e-2, 0.05``: ``deflation`` of the adhesive run to ``2 p_on, 0.8 p_on`` and a
  ``peel`` sweep at ``2 p_on`` (8 extents).

Prints one row a stage: the case, the stage, ``ok`` or the reason code (``-`` where an error
carries none), the CPU seconds of the stage (``time.process_time`` of its process) and, with
``--refine``, the largest relative difference against the same stage at ``n`` doubled over the
listed states' ``t0 - l`` (``t0`` when free), ``lam0 - 1``, ``p``, ``rho_star`` (peel: ``G``,
``rho_star`` of the points), so that the accuracy per variable can be set beside the ordinary
states' (the reference rows ``l = 0.5``).
"""
from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

import numpy as np

from membrane_contact import Case, Settings, contact_onset, deflate, inflate, peel_sweep
from membrane_contact.types import SolveError

FREE_P = [10.0 ** e for e in range(-12, -1)]
LS = (1e-4, 1e-3, 1e-2, 0.05)
LS_FIXED = (1e-2, 0.05)  # deflation and peel
L_REFERENCE = 0.5  # an ordinary state's accuracy, beside the low-tension ones
TIMEOUT = {"s": 0}


class StageTimeout(Exception):
    pass


def _alarm(signum, frame):
    raise StageTimeout(f"timeout after {TIMEOUT['s']} s")


def _listed(ds, l):
    """The compared quantities of a run dataset (listed states) or a peel sweep (points)."""
    if "point" in ds.sizes:
        return {"G": ds["G"].values, "rho_star": ds["rho_star"].values}
    m = ds["kind"].values == 1
    out = {"p": ds["p"].values[m], "lam0-1": ds["lam0"].values[m] - 1.0}
    t0 = ds["t0"].values[m]
    out["t0-l" if l is not None else "t0"] = t0 - l if l is not None else t0
    if "rho_star" in ds:
        out["rho_star"] = ds["rho_star"].values[m]
    return out


def rel_diff(a, b) -> float:
    """Largest relative difference of the shared quantities (scale: the finer run's largest
    magnitude of each, so that a zero G at the inflation's radius does not divide)."""
    worst = 0.0
    for key, va in a.items():
        vb = b.get(key)
        if vb is None or len(va) != len(vb) or len(va) == 0:
            continue
        scale = np.maximum(np.abs(vb), 1e-3 * np.max(np.abs(vb)))
        scale[scale == 0.0] = 1.0
        worst = max(worst, float(np.max(np.abs(va - vb) / scale)))
    return worst


@contextmanager
def time_limit():
    """SIGALRM after ``--stage-timeout`` seconds (none if 0)."""
    if TIMEOUT["s"]:
        signal.signal(signal.SIGALRM, _alarm)
        signal.alarm(TIMEOUT["s"])
    try:
        yield
    finally:
        if TIMEOUT["s"]:
            signal.alarm(0)


def _record(out, name, outcome, t_start, message):
    """A stage that did not finish: its outcome (reason code), CPU s and message; None."""
    out[name] = (outcome, time.process_time() - t_start, None, message)
    return None


def run_stages(alpha: float, k: float | None, l: float | None, n: int, stages):
    """``{stage: (outcome, cpu_s, quantities or None, message)}`` of one case at grid ``n``."""
    s = Settings(n=n)
    out = {}
    keep = {}

    def stage(name, fun):
        t = time.process_time()
        try:
            with time_limit():
                ds = fun()
        except SolveError as err:
            return _record(out, name, err.reason or "-", t, str(err)[:300])
        except StageTimeout as err:
            return _record(out, name, "timeout", t, str(err))
        except Exception as err:  # noqa: BLE001 - the table records every failure
            return _record(out, name, type(err).__name__, t, str(err)[:300])
        out[name] = ("ok", time.process_time() - t,
                     _listed(ds, l if name in ("frictionless", "adhesive", "deflation") else None),
                     "")
        return ds

    if k is None:
        stage("free", lambda: inflate(Case(alpha, 1.0, 0.0, 1.0, "none", "free"), s, FREE_P))
        return out
    fr = Case(alpha, 1.0, k, l, "frictionless", "fr")
    adh = Case(alpha, 1.0, k, l, "adhesive", "adh")

    def onset():
        if "p_on" not in keep:
            keep["p_on"] = contact_onset(fr, s)
        return keep["p_on"]

    stage("frictionless", lambda: inflate(fr, s, [2 * onset(), 4 * onset()]))
    parent = stage("adhesive", lambda: inflate(adh, s, [2 * onset(), 4 * onset()]))
    if "deflation" in stages:
        if parent is None:
            out["deflation"] = out["peel"] = ("skipped", 0.0, None, "")
        else:
            p_on = keep["p_on"]
            stage("deflation", lambda: deflate(parent, s, [2 * p_on, 0.8 * p_on]))
            stage("peel", lambda: peel_sweep(parent, s, [2 * p_on], n_extent=8))
    return out


def one(args):
    alpha, k, l, stages, refine, n = args
    coarse = run_stages(alpha, k, l, n, stages)
    fine = run_stages(alpha, k, l, 2 * n, stages) if refine else {}
    return args, coarse, fine


def cases(alphas, ks, refine, n):
    out = []
    for a in alphas:
        out.append((a, None, None, (), refine, n))
        for k in ks:
            for l in LS + ((L_REFERENCE,) if refine else ()):
                st = ("deflation", "peel") if l in LS_FIXED + (L_REFERENCE,) else ()
                out.append((a, k, l, st, refine, n))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--alpha", default="0,0.1,1")
    ap.add_argument("--k", default="50,inf")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--refine", action="store_true", help="also at n doubled: relative accuracy")
    ap.add_argument("--stage-timeout", type=int, default=0, help="seconds a stage may take")
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args(argv)
    TIMEOUT["s"] = a.stage_timeout
    alphas = [float(v) for v in a.alpha.split(",")]
    ks = [float(v) for v in a.k.split(",")]
    todo = cases(alphas, ks, a.refine, a.n)
    hdr = "| alpha | k | l | stage | outcome | CPU s |" + (" rel. diff n vs 2n |" if a.refine else "")
    print(hdr)
    print("|" + "---|" * (hdr.count("|") - 1))
    tally = {"ok": 0, "not ok": 0}
    cpu = 0.0
    with ProcessPoolExecutor(a.jobs) as ex:
        for (alpha, k, l, _, refine, _), coarse, fine in ex.map(one, todo):
            for name, (outcome, sec, q, msg) in coarse.items():
                cpu += sec
                tally["ok" if outcome == "ok" else "not ok"] += 1
                row = (f"| {alpha:g} | {'-' if k is None else f'{k:g}'} | "
                       f"{'-' if l is None else f'{l:g}'} | {name} | {outcome} | {sec:.1f} |")
                if refine:
                    f = fine.get(name)
                    d = rel_diff(q, f[2]) if q is not None and f and f[2] is not None else math.nan
                    row += f" {d:.1e} |"
                print(row, flush=True)
                if outcome != "ok" and msg:
                    print(f"<!-- {msg} -->", file=sys.stderr, flush=True)
    print(f"\n{tally['ok']} ok, {tally['not ok']} not ok; {cpu:.0f} CPU s in the stages")


if __name__ == "__main__":
    main()
