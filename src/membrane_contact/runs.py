"""The runs of every stage: one load path in, one dataset out (the public Python API).

``from membrane_contact import Case, Settings, contact_onset, inflate, deflate, peel_sweep``
(README, "Use the solver from Python"); the workflow's run jobs call the same functions.

- :func:`contact_onset`: the pressure at which the pole reaches the substrate (``eta(0) = l``).
- :func:`inflate`: the inflation path through listed pressures. Without contact, and for
  frictionless contact on a Winkler substrate, one path from the flat state
  (:func:`membrane_contact.continuation.trace_inflation`); otherwise the free path to the onset
  and then the contact part of the case's model (:func:`membrane_contact.models.contact_march`:
  the adhesive locked-zone march, the rigid frictionless path or the rigid edge march).
- :func:`deflate`: deflation without peeling from the end state of an adhesive inflation.
- :func:`peel_sweep`: energy release rate ``G(x*)`` sweeps at deflated pressures, and the
  pull-off points. Both drive the locked-zone model of the inflation's substrate
  (:func:`membrane_contact.models.locked_zone_model`) through :mod:`membrane_contact.fixed_zone`.

Nothing here depends on the substrate (``k = inf``: :mod:`membrane_contact.rigid`; the datasets
have one schema). Every dataset is assembled by :func:`_dataset` (schema:
:mod:`membrane_contact.datasets`).

A run either converges or raises :class:`~membrane_contact.types.SolveError`; one that stops for a
physical reason carries its code in ``err.reason`` (:data:`membrane_contact.types.REASONS`:
``pressure_maximum``, ``compressive_stress``, ``meridian_axis``, ``contact_at_edge``), a numerical
failure a numerical code with its remedy in the message (:data:`membrane_contact.types.LIMITS`,
``numerical_*``; ``err.physical`` is False), a request the run cannot serve a code of
:data:`membrane_contact.types.REQUESTS`. Every state
records its smallest principal stress ``t_min``: a compressive state (``t_min < 0``) is flagged,
not stopped; a run stops with ``compressive_stress`` only where its next state cannot be solved
and the last converged one is compressive. Deflation and peel sweeps halve a failed step (down to
:data:`~.fixed_zone.STEP_FLOOR` of the run's scale, :func:`~.continuation.adaptive_step`) before
they stop.
"""
from __future__ import annotations

import functools
import time
from dataclasses import replace

import numpy as np

from . import datasets, fixed_zone
from .continuation import free_path, min_principal_stress, onset_state, trace_inflation
from .fixed_zone import Step
from .locked import LockedMap
from .models import contact_march, locked_zone_model
from .solvers import MembraneSolver
from .types import Case, Kind, Settings, SolveError, coded

__all__ = ["contact_onset", "inflate", "deflate", "peel_sweep"]

FIELDS = ("rho", "eta", "lam1", "lam2", "t1", "t2", "sigma")


def _quiet(*_):
    pass


def _coded(api):
    """Every :class:`SolveError` leaving the API function ``api`` carries a reason code: a
    numerical failure gets its numerical code and remedy (:func:`~.types.coded`)."""

    @functools.wraps(api)
    def wrapper(*args, **kwargs):
        try:
            return api(*args, **kwargs)
        except SolveError as err:
            out = coded(err)
            if out is err:
                raise
            raise out from err

    return wrapper


def _dataset(case: Case, settings: Settings, stage: str, data: dict, coords: dict, attrs: dict,
             registry=None):
    """The run dataset: ``data`` and ``coords`` with the case, stage and settings attributes."""
    a = dict(alpha=case.alpha, beta=case.beta, k=case.k, l=case.l, contact=case.contact,
             stage=stage, run=case.name, **settings.as_attrs(), **attrs)
    return datasets.build(data, coords, a, registry=registry)


def _steps_dataset(case, settings, stage, steps: list[Step], attrs, lm: LockedMap | None = None,
                   extra: dict | None = None):
    """Dataset of an inflation or deflation run (dims ``step``, ``x``; the locked map if any;
    ``extra``: further declared per-step variables)."""
    x = steps[0].profile.x
    data = {
        "p": [s.p for s in steps],
        "t0": [s.t0 for s in steps],
        "lam0": [s.lam0 for s in steps],
        "rho_star": [s.profile.rho_star for s in steps],
        "x_star": [s.profile.x_star for s in steps],
        "eta_star": [s.profile.eta_star for s in steps],
        "kind": np.array([s.kind for s in steps], dtype=np.int8),
        "iterations": np.array([s.iterations for s in steps], dtype=np.int32),
        "residual": [s.residual for s in steps],
        "t_min": [min_principal_stress(s.profile)[0] for s in steps],
    }
    for name in FIELDS:
        data[name] = np.stack([getattr(s.profile, name) for s in steps])
    data.update(extra or {})
    if lm is not None:
        data["lock_x"] = np.array(lm.nodes_x)
        data["lock_s"] = np.array(lm.nodes_s)
        data["rho_lock"] = lm(np.array(lm.nodes_x))
        attrs = dict(attrs, lock_h=lm.h)
    coords = {"step": np.arange(len(steps)), "x": x, "X": case.beta * x}
    return _dataset(case, settings, stage, data, coords, attrs)


def _done(log, case, what, n, tic, residual=None):
    log(f"[{case.name}] {what} done: {n}, {time.perf_counter() - tic:.3f} s"
        + ("" if residual is None else f", max residual {residual:.2e}"))


# ----------------------------------------------------------------------------------------------
# inflation


@_coded
def contact_onset(case: Case, settings: Settings | None = None) -> float:
    """Pressure at which the pole of the free membrane reaches the substrate (``t0 = l``); any
    substrate (:func:`membrane_contact.continuation.onset_state`)."""
    return float(onset_state(case, settings or Settings()).p)


@_coded
def inflate(case: Case, settings: Settings, pressures, p_end: float | None = None, log=_quiet):
    """Inflation path of ``case`` through ``pressures`` up to ``p_end`` (default: their maximum).

    Returns the run dataset (schema in :mod:`membrane_contact.datasets`); ``kind == Kind.LISTED``
    marks the states at the listed pressures. ``case.contact``: ``none``, ``frictionless`` or
    ``adhesive``. The contact onset (pole at ``eta = l``) is one of the steps and ``p_onset`` an
    attribute (``-1`` if a free or frictionless path ends before onset). An adhesive run also
    stores the locked map of its end state, where :func:`deflate` and :func:`peel_sweep` start.
    """
    march = contact_march(case)
    if march is not None:  # the free path to the onset, then the model's contact part
        tic = time.perf_counter()
        pressures = sorted(float(p) for p in pressures)
        p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures)))
        _, pts = free_path(case, settings, pressures, p_end, profiles=True)
        steps = [Step(pp.kind, pp.state.p, pp.state.t0, pp.state.lam0, pp.state.iterations,
                      pp.state.residual, pp.profile) for pp in pts]
        onset = pts[-1].state if pts[-1].kind == Kind.ONSET else None
        r = march(case, settings, onset, steps, pressures, p_end, log)
        ds = _steps_dataset(case, settings, "inflation", r.steps, r.attrs, r.locked_map, r.extra)
        _done(log, case, f"{case.contact} inflation", f"{len(r.steps)} steps", tic,
              max(s.residual for s in r.steps))
        return ds
    tic = time.perf_counter()
    solver = MembraneSolver(case, settings)

    def progress(n, st):
        if n % 50 == 0:
            log(f"[{case.name}] step {n}: t0={st.t0:.5f} p={st.p:.5f}")

    pts = trace_inflation(solver, pressures, p_end, progress=progress,
                          ds=min(0.03, settings.path_step), ds_max=settings.path_step,
                          profiles=True)
    steps = [Step(pp.kind, pp.state.p, pp.state.t0, pp.state.lam0, pp.state.iterations,
                  pp.state.residual, pp.profile) for pp in pts]
    onset = [pp.state.p for pp in pts if pp.kind == Kind.ONSET]
    attrs = dict(p_onset=onset[0] if onset else -1.0,
                 listed_pressures=list(map(float, pressures)),
                 p_end=float(max(pressures) if p_end is None else p_end),
                 shooting=solver.shooting)
    ds = _steps_dataset(case, settings, "inflation", steps, attrs)
    _done(log, case, "inflation", f"{len(steps)} steps", tic, max(s.residual for s in steps))
    return ds


# ----------------------------------------------------------------------------------------------
# deflation and peeling: from the end state of an adhesive inflation


@_coded
def deflate(inflation, settings: Settings, pressures, p_start: float | None = None, *,
            dp_max: float = 0.1, peel_dx: float | None = None, name: str | None = None,
            log=_quiet):
    """Deflation without peeling from the end state of an adhesive ``inflation`` dataset.

    The contact zone keeps the extent it had at ``p_start`` (default and only allowed value: the
    inflation's end pressure, where its locked map is stored); the pressure is lowered through
    ``pressures`` with intermediate steps no larger than ``dp_max`` (for the material-point
    paths); a failed step is retried at half the size (the extra states are path steps) down to
    ``STEP_FLOOR * p_start``, where the run stops with its physical reason. With ``peel_dx`` each
    listed state is followed by its peeled partner (``Kind.PEELED``): the same pressure with the
    contact zone shortened to ``x* - peel_dx`` (a computed peel pair, Fig. 2). ``name`` names
    the run (default: the inflation's run). Any substrate (:mod:`membrane_contact.fixed_zone`).
    """
    tic = time.perf_counter()
    p_end = float(inflation.attrs["p_end"])
    p_start = p_end if p_start is None else p_start
    if not np.isclose(p_end, p_start, rtol=1e-9, atol=0.0):
        raise ValueError(f"p_start={p_start} must be the inflation's end pressure "
                         f"{inflation.attrs['p_end']} (its locked map)")
    pressures = sorted((float(p) for p in pressures), reverse=True)
    if pressures and pressures[0] > p_start:
        raise ValueError(f"deflation pressures must be <= p_start={p_start}")
    model = locked_zone_model(inflation, settings, "deflation", name)
    case = model.case
    steps, force = fixed_zone.deflation(model, pressures, p_start, dp_max, peel_dx)
    t0 = float(inflation["t0"].values[-1])
    attrs = dict(p_onset=float(inflation.attrs["p_onset"]), listed_pressures=pressures,
                 p_start=p_start, parent_run=str(inflation.attrs["run"]),
                 parent_state=f"p={p_start} t0={t0:.12g} x_star={model.x_end:.12g}",
                 parent_git_commit=str(inflation.attrs["git_commit"]),
                 peel_dx=float(peel_dx or 0.0), **model.attrs("deflation"))
    extra = {"edge_line_force": np.array(force)} if model.line_force else None
    ds = _steps_dataset(case, settings, "deflation", steps, attrs, model.locked_map, extra)
    _done(log, case, "deflation", f"{len(steps)} steps", tic, max(s.residual for s in steps))
    return ds


@_coded
def peel_sweep(inflation, settings: Settings, pressures, n_extent: int = 40, *,
               x_min_frac: float = 0.02, dp_max: float = 0.1, name: str | None = None,
               log=_quiet):
    """Energy-release-rate sweeps over contact extents at each pressure (long-format dataset).

    From the end state of the adhesive ``inflation`` the full contact zone is deflated to each
    pressure (steps <= ``dp_max``); there ``G`` is evaluated at ``n_extent`` contact extents from
    the inflation's ``x*(p)`` (or ``x_min_frac`` of the end extent below onset) to the end
    extent, by the edge formula and by energy differences, with the pull-off point (the interior
    minimum of ``G``). ``name`` names the run (default ``<inflation run>_peel``). Any substrate
    (:func:`membrane_contact.fixed_zone.peel_pressures`).

    A sweep that stops for a physical reason (the meridian folding at the held edge as the
    full zone is deflated, or when peeling towards the pole) raises :class:`SolveError` with
    its ``reason``; ``err.partial`` is then the dataset of the pressures completed before the
    stop (attribute ``stopped``: the reason and message), or None if there are none.
    """
    tic = time.perf_counter()
    model = locked_zone_model(inflation, settings, "peeling", name)
    case = model.case
    pressures = sorted(float(p) for p in pressures)
    if pressures and pressures[-1] > model.p_inflate:
        raise ValueError(f"peel pressures must be <= the inflation's end pressure "
                         f"{model.p_inflate}")
    rows, prow, stops = [], [], []

    def assemble(done):
        data, coords = datasets.peel_columns(rows, prow, fixed_zone.point_columns(model))
        a = inflation.attrs
        attrs = dict(p_onset=model.p_onset, p_inflate=model.p_inflate, parent_run=str(a["run"]),
                     parent_git_commit=str(a["git_commit"]), n_extent=n_extent,
                     **model.attrs("peel"))
        if stops:
            attrs["sweep_stops"] = "; ".join(stops)
        if done is not None:
            attrs["stopped"] = done
        return _dataset(replace(case, name=name or f"{a['run']}_peel"), settings, "peel", data,
                        coords, attrs, registry=datasets.PEEL_VARIABLES)

    try:
        fixed_zone.peel_pressures(model, pressures, n_extent, x_min_frac, dp_max, rows, prow, log,
                                  stops)
    except SolveError as err:
        # a physical stop (a fold at the held edge on the way down, or peeling towards the
        # pole): the pressures completed before it are kept on the error
        if err.reason is not None and prow:
            err.partial = assemble(f"{err.reason}: {err}")
        raise
    ds = assemble(None)
    _done(log, case, "peel", f"{len(pressures)} pressures, {len(rows)} states", tic)
    return ds
