"""Quantities of interest at one point of a parameter study, through the public API.

The menu and its variables are declared in :mod:`membrane_contact.studies` (:data:`QUANTITIES`);
this module computes them: :func:`evaluate` for one point, :func:`run_chunk` for the points of one
workflow job (one row per point, with status and reason).
"""
from __future__ import annotations

import math
import time
import traceback
from typing import Any, Iterable, Mapping

import numpy as np
import xarray as xr

from . import datasets
from .studies import (CONTACTS, STATUS_FAILED, STATUS_NOTE, STATUS_OK, SWEEPABLE, StudyError,
                      axis_values, variables)


def _pressure(q: Mapping, key: str, p_onset: float | None) -> float:
    v = float(q[key])
    return v * p_onset if q.get("relative_to", "absolute") == "onset" else v


def _needs_onset(quantities) -> bool:
    return any(q["name"] in ("onset", "indentation") or q.get("relative_to") == "onset"
               for q in quantities)


def _peel_minimum(peel_ds, p):
    """``(G_min, rho*_min, interior)`` of the G(rho*) curve at pressure ``p`` of a peel dataset."""
    i = int(np.argmin(np.abs(peel_ds["pressure"].values - p)))
    if int(peel_ds["has_pulloff"].values[i]):
        return float(peel_ds["q_G"].values[i]), float(peel_ds["q_rho_star"].values[i]), True
    sel = np.isclose(peel_ds["p"].values, peel_ds["pressure"].values[i], rtol=1e-12, atol=0.0)
    G = peel_ds["G"].values[sel]
    j = int(np.argmin(G))
    return float(G[j]), float(peel_ds["rho_star"].values[sel][j]), False


def _sweep_stopped(peel_ds, p) -> bool:
    """The sweep at pressure ``p`` met a physical stop before its last extent."""
    i = int(np.argmin(np.abs(peel_ds["pressure"].values - p)))
    return "sweep_stopped" in peel_ds and bool(peel_ds["sweep_stopped"].values[i])


def evaluate(point: Mapping, quantities: Iterable[Mapping], settings, log=print) -> dict:
    """The quantities of interest at one point: ``{variable: value, ..., "notes": [...],
    "failures": [...]}``.

    A quantity whose solve fails (:class:`membrane_contact.SolveError`, naming the case and the
    reason) is left out with its reason in ``failures``; the others are still computed (a
    quantity that needs the onset pressure fails with it).
    """
    from membrane_contact import Case, SolveError, contact_onset, inflate, peel_sweep

    quantities = list(quantities)
    base = dict(alpha=point["alpha"], beta=point["beta"], k=point["k"], l=point["l"])
    tag = ", ".join(f"{k}={point[k]:g}" for k in SWEEPABLE)
    out: dict[str, Any] = {"notes": [], "failures": []}
    p_on = None
    onset_error = None
    if _needs_onset(quantities):
        try:
            p_on = float(contact_onset(Case(**base, contact="none", name=f"onset {tag}"),
                                       settings))
        except (SolveError, ArithmeticError, ValueError) as exc:
            onset_error = exc
    inflations: dict[tuple, Any] = {}

    def inflation(contact, p):
        key = (contact, p)
        if key not in inflations:
            inflations[key] = inflate(Case(**base, contact=contact, name=f"{contact} {tag}"),
                                      settings, [p], log=lambda *_: None)
        return inflations[key]

    for q in quantities:
        name = q["name"]
        try:
            if onset_error is not None and (name in ("onset", "indentation")
                                            or q.get("relative_to") == "onset"):
                raise onset_error
            _quantity(q, point, out, p_on, inflation, settings, peel_sweep)
        except (SolveError, ArithmeticError, ValueError) as exc:
            out["failures"].append(f"{name}: " + " ".join(f"{type(exc).__name__}: {exc}".split()))
    return out


def _quantity(q, point, out, p_on, inflation, settings, peel_sweep) -> None:
    """Compute one quantity of interest into ``out`` (see :func:`evaluate`)."""
    name = q["name"]
    if name == "onset":
        out["p_onset"] = p_on
    elif name == "indentation":
        p = _pressure(q, "p", p_on)
        out["p_indentation"] = p
        for c in q.get("contacts", list(CONTACTS)):
            # below the onset no contact model applies: the free membrane (an adhesive
            # inflation starts at the onset)
            st = datasets.at_pressure(inflation(c if p > p_on else "none", p), p)
            out[f"indentation_{c}"] = float(st["t0"]) - point["l"]
            out[f"rho_star_{c}"] = float(st["rho_star"])
            out[f"sigma_peak_{c}"] = float(np.min(st["sigma"].values))
        if all(f"indentation_{c}" in out for c in CONTACTS):
            out["indentation_excess"] = (out["indentation_adhesive"]
                                         - out["indentation_frictionless"])
    elif name == "pulloff":
        p_inf, p = _pressure(q, "p_inflate", p_on), _pressure(q, "p", p_on)
        out["p_pulloff"] = p
        peel = peel_sweep(inflation("adhesive", p_inf), settings, [p],
                          int(q.get("n_extent", 16)), log=lambda *_: None)
        G, rho, interior = _peel_minimum(peel, p)
        out["has_pulloff"] = float(interior)
        out["G_q"], out["rho_star_q"] = (G, rho) if interior else (math.nan, math.nan)
        if not interior:
            why = (f"the sweep towards the pole stopped first: {peel.attrs['sweep_stops']}"
                   if _sweep_stopped(peel, p) else "G(rho*) has no interior minimum")
            out["notes"].append(f"no pull-off point at p={p:.4g} ({why})")
    elif name == "detachment":
        res = _detachment(q, inflation, p_on, settings)
        note = res.pop("_note", None)
        out.update(res)
        if note:
            out["notes"].append(note)
    else:
        raise StudyError(f"unknown quantity {name!r}")


def _detachment(q, inflation, p_on, settings) -> dict:
    """``p_detach``: the deflation pressure where ``min G(rho*) = w`` (module docstring)."""
    from scipy.optimize import brentq

    from membrane_contact import peel_sweep

    w = float(q["w"])
    p_inf = _pressure(q, "p_inflate", p_on)
    scale = p_on if q.get("relative_to", "absolute") == "onset" else 1.0
    ps = sorted({float(v) * scale for v in axis_values(q["pressures"])}, reverse=True)
    parent = inflation("adhesive", p_inf)
    n_ext = int(q.get("n_extent", 16))
    peel = peel_sweep(parent, settings, ps, n_ext, log=lambda *_: None)
    gmin = [_peel_minimum(peel, p) for p in ps]
    f = [g[0] - w for g in gmin]
    for i in range(len(ps) - 1):  # from the highest pressure down: the first crossing
        if f[i] * f[i + 1] <= 0.0:
            def h(p):
                one = peel_sweep(parent, settings, [p], n_ext, log=lambda *_: None)
                return _peel_minimum(one, p)[0] - w
            pc = brentq(h, ps[i + 1], ps[i], xtol=1e-6, rtol=1e-8)
            one = peel_sweep(parent, settings, [pc], n_ext, log=lambda *_: None)
            return {"p_detach": pc, "rho_star_detach": _peel_minimum(one, pc)[1]}
    side = "below" if max(f) < 0 else "above"
    return {"p_detach": math.nan, "rho_star_detach": math.nan,
            "_note": f"min G stays {side} w={w:g} for p in [{ps[-1]:.4g}, {ps[0]:.4g}]"}


def run_chunk(task: Mapping, pts: list[Mapping], settings, log=print) -> xr.Dataset:
    """Evaluate ``pts`` for ``task`` (:func:`membrane_contact.studies.task`: the quantities and
    the study's path step); one row per point (dim ``point``) with status and reason."""
    from dataclasses import replace

    study = task
    if "path_step" in task:
        settings = replace(settings, path_step=float(task["path_step"]))
    names = variables(study["quantities"])
    rows, status, reason, wall = [], [], [], []
    for i, pt in enumerate(pts):
        tic = time.perf_counter()
        try:
            vals = evaluate(pt, study["quantities"], settings, log=log)
        except Exception:  # a bug, not a physical stop: fail the job loudly
            log(traceback.format_exc())
            raise
        notes, failures = vals.pop("notes"), vals.pop("failures")
        status.append(STATUS_FAILED if failures else STATUS_NOTE if notes else STATUS_OK)
        reason.append("; ".join(failures + notes))
        if failures:
            log(f"point {i}: {reason[-1]}")
        rows.append([float(vals.get(n, math.nan)) for n in names])
        wall.append(time.perf_counter() - tic)
    data = np.array(rows, dtype=float).reshape(len(pts), len(names))
    ds = xr.Dataset(
        {n: ("point", data[:, j]) for j, n in enumerate(names)},
        coords={p: ("point", [float(pt[p]) for pt in pts]) for p in SWEEPABLE})
    ds["status"] = ("point", np.array(status, dtype=np.int8))
    ds["reason"] = ("point", np.array(reason, dtype=object))
    ds["wall_time"] = ("point", np.array(wall))
    return ds
