"""Robustness map (issue 12): outcome, reason and time of every stage over a grid of the box.

    PYTHONPATH=src python benchmarks/robustness.py OUTDIR [--quick] [--jobs N]

writes ``OUTDIR/robustness.nc`` (dims ``case`` x ``stage``), ``robustness.pdf``/``.png`` (per stage,
the cases laid out by k and l, alpha x beta inside each cell, marked by outcome) and
``robustness.md`` (counts of each reason per stage, median and max time per stage).

Box: alpha in [0, 1], beta in [1, 3], k in [1, 1e6] (and k = inf when the package supports it),
l in [0.1, 1]. Stages per case, ``p_on`` the contact-onset pressure (default settings):

    low            free inflation through 1e-8, 1e-5 and 1e-3 p_on (not below p = 1e-12);
                   only with ``--edges``
    frictionless   frictionless inflation to 2 p_on
    adhesive       adhesive inflation to 1.5 p_on
    deflation      deflation of that adhesive state down to 0.05 p_on
    peel           peel sweeps at 0.3 and 0.95 p_on, 10 extents each

``--edges``: the edges of what users try (:data:`EDGES`: alpha in [0, 5], beta in [1, 5] with
beta = 1 and 1.001, k in [1e-2, 1e9] and inf, l in [1e-4, 2]), with the ``low`` stage and the
deflation taken down to 1e-3 p_on.

Outcome per case and stage: ``ok`` (converged), ``stopped`` (a :class:`SolveError` with one of
the physical reason codes of :data:`membrane_contact.types.REASONS`), ``failed`` (any other
error: a numerical failure, with its numerical code ``numerical_*``, which the box must not
contain) or
``skipped`` (the adhesive inflation a deflation or peel starts from did not finish).

:func:`run_case` is what tests/test_robustness.py samples.
"""
from __future__ import annotations

import argparse
import itertools
import math
import random
import signal
import sys
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

from membrane_contact import Case, Settings, SolveError  # noqa: E402

STAGES = ("low", "frictionless", "adhesive", "deflation", "peel")  # "low": --edges only
BOX_STAGES = STAGES[1:]
OUTCOMES = ("ok", "stopped", "failed", "skipped")
GRID = dict(alpha=(0.0, 0.3, 1.0), beta=(1.0, 2.0, 3.0), k=(1.0, 10.0, 100.0, 1e3, 1e4, 1e6),
            l=(0.1, 0.3, 1.0))
QUICK = dict(alpha=(0.0, 1.0), beta=(1.0, 3.0), k=(1.0, 100.0, 1e4), l=(0.1, 1.0))
# the edges of what users try: near-flat membranes, tiny and large gaps, soft and very stiff
# substrates; with the low-pressure stage and deflation to P_DEFLATE_EDGES of the onset
EDGES = dict(alpha=(0.0, 1.0, 5.0), beta=(1.0, 1.001, 2.0, 5.0),
             k=(1e-2, 1.0, 1e3, 1e6, 1e9), l=(1e-4, 1e-2, 0.3, 2.0))
P_LOW, P_FLOOR, P_DEFLATE_EDGES = (1e-8, 1e-5, 1e-3), 1e-12, 1e-3
P_FRICTIONLESS, P_ADHESIVE, P_DEFLATE, P_PEEL, N_EXTENT = 2.0, 1.5, 0.05, (0.3, 0.95), 10


STAGE_TIMEOUT = {"s": 0}  # CPU seconds a stage may take (--stage-timeout; 0: no limit)


class StageTimeout(Exception):
    """A stage used more than ``--stage-timeout`` CPU seconds (recorded as failed, message
    ``timeout``). CPU, not wall time (``ITIMER_PROF``): on a shared machine the same stage gets
    the same limit whatever else runs, and a paused sweep (SIGSTOP) loses nothing."""


def _timed_out(signum, frame):
    raise StageTimeout(f"timeout: the stage used more than {STAGE_TIMEOUT['s']} s of CPU")


def _timed_out_in(err: BaseException) -> bool:
    """Whether ``err`` is the stage limit, or was caused by it: the signal can arrive while a
    compiled kernel returns, and numba then raises a ``SystemError`` whose cause is the
    :class:`StageTimeout`."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, StageTimeout):
            return True
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return False


def reason_of(err: BaseException) -> str:
    """The reason code of a stopped stage (``""`` if the error carries none)."""
    return str(getattr(err, "reason", None) or "")


def run_case(alpha, beta, k, l, settings: Settings | None = None, stages=BOX_STAGES,
             p_deflate=P_DEFLATE, p_peel=P_PEEL, n_extent=N_EXTENT):
    """Run the stages of one case. Returns ``{stage: (outcome, reason, message, seconds, states)}``;
    the contact onset is part of the first stage's time. ``states`` is the number of states the
    stage returned (path steps, or admissible peel points), 0 if it stopped."""
    from membrane_contact import contact_onset, deflate, inflate, peel_sweep

    s = settings or Settings()
    out, states = {}, {}
    fr = Case(alpha, beta, k, l, "frictionless", f"rob_a{alpha}_b{beta}_k{k}_l{l}")
    adh = Case(alpha, beta, k, l, "adhesive", fr.name + "_adh")
    state = {}

    def stage(name, fun):
        tic = time.perf_counter()
        try:
            if STAGE_TIMEOUT["s"]:
                signal.signal(signal.SIGPROF, _timed_out)
                signal.setitimer(signal.ITIMER_PROF, STAGE_TIMEOUT["s"])
            value = fun()
            out[name] = ("ok", "", "", time.perf_counter() - tic)
            states[name] = states_of(value)
            return value
        except SolveError as err:
            code = reason_of(err)
            out[name] = ("stopped" if err.physical else "failed", code, str(err),
                         time.perf_counter() - tic)
        except Exception as err:  # noqa: BLE001 - a map records every failure
            if _timed_out_in(err):  # the sweep's limit, not the solver's: its own code
                out[name] = ("failed", "timeout", f"timeout ({type(err).__name__}: {err})",
                             time.perf_counter() - tic)
                return None
            out[name] = ("failed", "", f"{type(err).__name__}: {err}\n"
                         + traceback.format_exc(limit=3), time.perf_counter() - tic)
        finally:
            if STAGE_TIMEOUT["s"]:
                signal.setitimer(signal.ITIMER_PROF, 0)
        return None

    def onset():
        if "p_on" not in state:
            state["p_on"] = contact_onset(fr, s)
        return state["p_on"]

    if "low" in stages:
        stage("low", lambda: inflate(Case(alpha, beta, k, l, "none",
                                          fr.name + "_low"), s,
                                     [max(f * onset(), P_FLOOR) for f in P_LOW]))
    if "frictionless" in stages:
        stage("frictionless", lambda: inflate(fr, s, [P_FRICTIONLESS * onset()]))
    parent = None
    if any(st in stages for st in ("adhesive", "deflation", "peel")):
        parent = stage("adhesive", lambda: inflate(adh, s, [P_ADHESIVE * onset()]))
    for name in ("deflation", "peel"):
        if name not in stages:
            continue
        if parent is None:
            out[name] = ("skipped", "", "the adhesive inflation did not finish", 0.0)
            continue
        p_on = state["p_on"]
        if name == "deflation":
            stage(name, lambda: deflate(parent, s, [p_deflate * p_on]))
        else:
            stage(name, lambda: peel_sweep(parent, s, [f * p_on for f in p_peel], n_extent))
    if "adhesive" not in stages:
        out.pop("adhesive", None)
    return {st: (*r, states.get(st, 0)) for st, r in out.items()}


def states_of(ds) -> int:
    """States in a stage's dataset: the path's steps, or the sweep's admissible points."""
    for dim in ("step", "point"):
        if dim in ds.sizes:
            return int(ds.sizes[dim])
    return 0


def _one(args):
    return args, run_case(*args)


def _one_edges(args):
    return args, run_case(*args, stages=STAGES, p_deflate=P_DEFLATE_EDGES)


def cases_of(grid, with_rigid=False):
    ks = tuple(grid["k"]) + ((math.inf,) if with_rigid else ())
    return list(itertools.product(grid["alpha"], grid["beta"], ks, grid["l"]))


def rigid_supported() -> bool:
    """True once ``inflate`` accepts ``k = inf`` (the rigid substrate)."""
    try:
        from membrane_contact import contact_onset
        contact_onset(Case(0.1, 1.0, math.inf, 0.5, "frictionless"), Settings(n=20))
        return True
    except Exception:  # noqa: BLE001
        return False


def sweep(cases, jobs=1, log=print, edges=False):
    import multiprocessing as mp

    one = _one_edges if edges else _one
    results = []
    if jobs > 1:
        with mp.get_context("fork").Pool(jobs) as pool:
            for i, r in enumerate(pool.imap(one, cases)):
                results.append(r)
                log(f"{i + 1}/{len(cases)} {r[0]}: "
                    + " ".join(f"{k}={v[0]}{'(' + v[1] + ')' if v[1] else ''}"
                               for k, v in r[1].items()))
    else:
        for i, c in enumerate(cases):
            r = one(c)
            results.append(r)
            log(f"{i + 1}/{len(cases)} {c}: "
                + " ".join(f"{k}={v[0]}{'(' + v[1] + ')' if v[1] else ''}"
                           for k, v in r[1].items()))
    return results


def stages_of(results):
    """The stages of the dataset: all of :data:`STAGES` if the ``low`` stage ran (``--edges``)."""
    return STAGES if any("low" in r for _, r in results) else BOX_STAGES


def to_dataset(results):
    import numpy as np
    import xarray as xr

    stages = stages_of(results)
    nc, ns = len(results), len(stages)
    outcome = np.full((nc, ns), "", dtype=object)
    reason = np.full((nc, ns), "", dtype=object)
    message = np.full((nc, ns), "", dtype=object)
    seconds = np.zeros((nc, ns))
    count = np.zeros((nc, ns), dtype=int)
    for i, (_, r) in enumerate(results):
        for j, st in enumerate(stages):
            o, c, m, t, q = r.get(st, ("skipped", "", "", 0.0, 0))
            outcome[i, j], reason[i, j], message[i, j], seconds[i, j], count[i, j] = o, c, m, t, q
    par = np.array([c for c, _ in results], dtype=float)
    return xr.Dataset(
        {"alpha": ("case", par[:, 0]), "beta": ("case", par[:, 1]), "k": ("case", par[:, 2]),
         "l": ("case", par[:, 3]),
         "outcome": (("case", "stage"), outcome.astype(str)),
         "reason": (("case", "stage"), reason.astype(str)),
         "message": (("case", "stage"), message.astype(str)),
         "time": (("case", "stage"), seconds, {"units": "s"}),
         "states": (("case", "stage"), count,
                    {"units": "1", "long_name": "states returned (0: the stage stopped)"})},
        coords={"case": np.arange(nc), "stage": list(stages)},
        attrs={"title": "robustness map (benchmarks/robustness.py)",
               "p_frictionless": P_FRICTIONLESS, "p_adhesive": P_ADHESIVE,
               "p_deflate": P_DEFLATE, "p_peel": list(P_PEEL), "n_extent": N_EXTENT})


def summary(ds) -> str:
    import numpy as np

    lines = ["| stage | ok | stopped (reason: count) | failed | skipped | median time | max time "
             "| per state, k >= 1e3 finished: median / max |",
             "|---|---|---|---|---|---|---|---|"]
    for st in ds["stage"].values.tolist():
        o = ds["outcome"].sel(stage=st).values
        rs = ds["reason"].sel(stage=st).values
        t = ds["time"].sel(stage=st).values[o != "skipped"]
        done = (o == "ok") & (ds["k"].values >= 1e3) & (ds["states"].sel(stage=st).values > 0)
        per = (ds["time"].sel(stage=st).values[done]
               / ds["states"].sel(stage=st).values[done]) if "states" in ds else np.zeros(0)
        codes = sorted(set(rs[o == "stopped"]))
        stopped = ", ".join(f"{c}: {int(np.sum((o == 'stopped') & (rs == c)))}" for c in codes)
        lines.append(f"| {st} | {int(np.sum(o == 'ok'))} | {stopped or '-'} | "
                     f"{int(np.sum(o == 'failed'))} | {int(np.sum(o == 'skipped'))} | "
                     f"{np.median(t) if t.size else 0:.2f} s | {t.max() if t.size else 0:.2f} s | "
                     + (f"{1e3 * np.median(per):.1f} ms / {1e3 * per.max():.1f} ms |"
                        if per.size else "- |"))
    return "\n".join(lines) + "\n"


def plot(ds, path_base):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ks = sorted(set(ds["k"].values.tolist()))
    ls = sorted(set(ds["l"].values.tolist()))
    als = sorted(set(ds["alpha"].values.tolist()))
    bes = sorted(set(ds["beta"].values.tolist()))
    reasons = sorted(set(ds["reason"].values.ravel()) - {""})
    style = {"ok": ("o", "tab:green"), "failed": ("x", "tab:red"), "skipped": (".", "0.7")}
    rcol = dict(zip(reasons, ["tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:olive",
                              "tab:cyan"]))
    stages = ds["stage"].values.tolist()
    fig, axes = plt.subplots(1, len(stages), figsize=(4.2 * len(stages), 4.0), sharey=True)
    for ax, st in zip(axes, stages):
        o = ds["outcome"].sel(stage=st).values
        r = ds["reason"].sel(stage=st).values
        for i in range(ds.sizes["case"]):
            ik = ks.index(float(ds["k"][i]))
            il = ls.index(float(ds["l"][i]))
            ia = als.index(float(ds["alpha"][i]))
            ib = bes.index(float(ds["beta"][i]))
            x = ik + (ia + 0.5) / len(als) - 0.5
            y = il + (ib + 0.5) / len(bes) - 0.5
            if o[i] == "stopped":
                ax.plot(x, y, "s", color=rcol[r[i]], ms=4)
            else:
                m, c = style[o[i]]
                ax.plot(x, y, m, color=c, ms=4)
        ax.set_xticks(range(len(ks)), [("inf" if math.isinf(k) else f"{k:g}") for k in ks])
        ax.set_yticks(range(len(ls)), [f"{v:g}" for v in ls])
        for g in np.arange(-0.5, len(ks), 1.0):
            ax.axvline(g, color="0.85", lw=0.5)
        for g in np.arange(-0.5, len(ls), 1.0):
            ax.axhline(g, color="0.85", lw=0.5)
        ax.set_xlabel("k (alpha across a cell)")
        ax.set_title(st)
    axes[0].set_ylabel("l (beta up a cell)")
    handles = [plt.Line2D([], [], ls="", marker=m, color=c, label=o)
               for o, (m, c) in style.items()]
    handles += [plt.Line2D([], [], ls="", marker="s", color=c, label=f"stopped: {r}")
                for r, c in rcol.items()]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 6), frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    for ext in ("pdf", "png"):
        fig.savefig(f"{path_base}.{ext}", dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--quick", action="store_true", help="a 24-case grid")
    ap.add_argument("--edges", action="store_true",
                    help="the 288-case grid of the edges users try, with the low-pressure stage")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--stage-timeout", type=int, default=0,
                    help="CPU seconds a stage may take before it is recorded as failed (0: no "
                         "limit)")
    ap.add_argument("--sample", type=int, default=0,
                    help="a seeded random sample of this many cases of the grid (0: all)")
    ap.add_argument("--shuffle", action="store_true",
                    help="run the cases in a seeded random order (a sweep stopped early has "
                         "logged a random sample)")
    a = ap.parse_args(argv)
    out = Path(a.outdir)
    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    cases = cases_of(EDGES if a.edges else QUICK if a.quick else GRID, with_rigid=rigid_supported())
    STAGE_TIMEOUT["s"] = a.stage_timeout
    if a.sample:
        cases = sorted(random.Random(0).sample(cases, min(a.sample, len(cases))))
    if a.shuffle:  # any prefix of the log is then a random sample of the grid
        random.Random(1).shuffle(cases)
    ds = to_dataset(sweep(cases, a.jobs, edges=a.edges))
    ds.attrs["grid"] = "edges" if a.edges else "quick" if a.quick else "box"
    ds.attrs["wall_time_s"] = time.perf_counter() - tic
    ds.attrs["jobs"] = a.jobs
    table = summary(ds)
    (out / "robustness.md").write_text(
        f"# Robustness map\n\n{len(cases)} cases x {ds.sizes['stage']} stages, "
        f"{ds.attrs['wall_time_s']:.0f} s wall, {a.jobs} job(s)\n\n" + table)
    plot(ds, out / "robustness")
    tmp = out / "robustness.nc.part"
    ds.to_netcdf(tmp, engine="netcdf4")
    tmp.replace(out / "robustness.nc")
    print(table)


if __name__ == "__main__":
    main()
