"""The runs of every stage: one load path in, one dataset out (the public Python API).

``from membrane_contact import Case, Settings, contact_onset, inflate, deflate, peel_sweep``
(README, "Use the solver from Python"); the workflow's run jobs call the same functions.

- :func:`contact_onset`: the pressure at which the pole reaches the substrate (``eta(0) = l``).
- :func:`inflate`: the inflation path through listed pressures; ``contact`` ``none`` or
  ``frictionless`` (continuation in pole height, :mod:`membrane_contact.continuation`) or
  ``adhesive`` (free path to the onset, then the locked-zone march in the edge ``x*``).
- :func:`deflate`: deflation without peeling from the end state of an adhesive inflation.
- :func:`peel_sweep`: energy release rate ``G(x*)`` sweeps at deflated pressures, and the
  pull-off points (:mod:`membrane_contact.peel`).

Every dataset is assembled by :func:`_dataset` (schema: :mod:`membrane_contact.datasets`).

``k = inf`` (``Case(k=math.inf)``, ``k: .inf`` in the config) is the rigid flat substrate: each
function dispatches to :mod:`membrane_contact.rigid` (``contact: none`` has no substrate, so its
free path is the same at any ``k``), and the datasets are built here with the same schema.

A run either converges or raises :class:`~membrane_contact.types.SolveError`; one that stops for a
physical reason carries its code in ``err.reason`` (:data:`membrane_contact.types.REASONS`:
``pressure_maximum``, ``compressive_stress``, ``meridian_axis``, ``contact_at_edge``). Every state
records its smallest principal stress ``t_min``: a compressive state (``t_min < 0``) is flagged,
not stopped; a run stops with ``compressive_stress`` only where its next state cannot be solved
and the last converged one is compressive. Deflation and peel sweeps halve a failed step (down to
:data:`~.fixed_zone.STEP_FLOOR` of the run's scale, :func:`~.continuation.adaptive_step`) before they stop.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from . import datasets, fixed_zone, rigid
from .adhesive import AdhesiveSolver
from .continuation import (free_path, min_principal_stress, onset_state, physical_stop,
                           trace_inflation)
from .fixed_zone import Step
from .locked import LockedMap
from .models import locked_zone_model
from .solvers import MembraneSolver
from .types import CLAMPED_EDGE, PRESSURE_MAXIMUM, Case, Kind, Settings, SolveError, stop

__all__ = ["contact_onset", "inflate", "deflate", "peel_sweep"]

FIELDS = ("rho", "eta", "lam1", "lam2", "t1", "t2", "sigma")


def _quiet(*_):
    pass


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


def contact_onset(case: Case, settings: Settings | None = None) -> float:
    """Pressure at which the pole of the free membrane reaches the substrate (``t0 = l``); any
    substrate (:func:`membrane_contact.continuation.onset_state`)."""
    return float(onset_state(case, settings or Settings()).p)


def inflate(case: Case, settings: Settings, pressures, p_end: float | None = None, log=_quiet):
    """Inflation path of ``case`` through ``pressures`` up to ``p_end`` (default: their maximum).

    Returns the run dataset (schema in :mod:`membrane_contact.datasets`); ``kind == Kind.LISTED``
    marks the states at the listed pressures. ``case.contact``: ``none``, ``frictionless`` or
    ``adhesive``. The contact onset (pole at ``eta = l``) is one of the steps and ``p_onset`` an
    attribute (``-1`` if a free or frictionless path ends before onset). An adhesive run also
    stores the locked map of its end state, where :func:`deflate` and :func:`peel_sweep` start.
    """
    if rigid.is_rigid(case) and case.contact != "none":  # k = inf (membrane_contact.rigid)
        tic = time.perf_counter()
        pressures = sorted(float(p) for p in pressures)
        p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures)))
        _, pts = free_path(case, settings, pressures, p_end, profiles=True)
        steps = [Step(pp.kind, pp.state.p, pp.state.t0, pp.state.lam0, pp.state.iterations,
                      pp.state.residual, pp.profile) for pp in pts]
        onset = pts[-1].state if pts[-1].kind == Kind.ONSET else None
        r = rigid.inflation_run(case, settings, onset, steps, pressures, p_end)
        ds = _steps_dataset(case, settings, "inflation", r.steps, r.attrs, r.locked_map, r.extra)
        _done(log, case, "rigid inflation", f"{len(r.steps)} steps", tic)
        return ds
    if case.contact == "adhesive":
        return _inflate_adhesive(case, settings, pressures, p_end, log)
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


def _extrapolate(hist, k=4):
    """Polynomial extrapolation of the next entry of equally spaced history rows."""
    hist = np.asarray(hist[-k:])
    m = len(hist)
    if m == 1:
        return hist[-1]
    # Lagrange extrapolation to the next equally spaced point
    wts = {2: [-1, 2], 3: [1, -3, 3], 4: [-1, 4, -6, 4]}[m]
    return np.tensordot(wts, hist, axes=1)


def _inflate_adhesive(case: Case, settings: Settings, pressures, p_end, log):
    """Adhesive inflation: free path to onset, then the locked-zone march in ``x*``.

    The dataset holds every state (free steps, onset, node states, listed-pressure side states)
    and the locked map of the end state (``lock_x``, ``lock_s``, ``rho_lock``) for deflation.
    """
    tic = time.perf_counter()
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures)))
    free, pts = free_path(case, settings, pressures, p_end)
    if pts[-1].kind != Kind.ONSET:
        raise SolveError(f"{case.describe()}: adhesive run ends at p={p_end} before contact onset")
    onset = pts[-1].state
    solver = AdhesiveSolver(case, settings)
    steps = [Step(pp.kind, pp.state.p, pp.state.t0, pp.state.lam0, pp.state.iterations,
                  pp.state.residual, free.profile(pp.state)) for pp in pts]
    remaining = [p for p in pressures if p > onset.p]
    lam0 = onset.lam0

    lm = LockedMap(solver.h, lam0, settings.lock_points)
    hist = [np.array([onset.t0, onset.p, lam0])]
    j = 0
    end_lm = None
    while True:
        j += 1
        x_new = j * solver.h
        p_top = max(h_[1] for h_ in hist)
        if j > settings.n - 2:
            if p_top < p_end and hist[-1][1] < p_top:
                raise stop(PRESSURE_MAXIMUM, case.describe(),
                           f"p={p_end:.6g} is not reached on the adhesive inflation path "
                           f"(maximum p={p_top:.6g}, then falling to the clamped edge)")
            raise stop(CLAMPED_EDGE, case.describe(), f"x*={lm.x_end:.6g} at p={hist[-1][1]:.6g}, "
                                                      f"before p={p_end:.6g}")
        guess = _extrapolate(hist) if len(hist) > 1 else hist[-1] + np.array([0.0, 0.0, 0.0])
        try:
            zz, it, res = solver.inflation_state(lm, guess, x_edge=x_new)
        except SolveError as err:
            raise _adhesive_stopped(case, steps[-1], p_top, p_end, hist, j, err) from err
        t0, p, s_new = zz
        prev = hist[-1]
        # listed pressures (and p_end) crossed between the previous state and this one
        for target in [q for q in remaining + [p_end] if prev[1] < q <= p]:
            f = (target - prev[1]) / (p - prev[1])
            g = (prev[0] + f * (t0 - prev[0]), lm.x_end + f * solver.h,
                 prev[2] + f * (s_new - prev[2]))
            zs, its, ress = solver.inflation_state(lm, g, p=target)
            side = LockedMap.from_nodes(solver.h, lm.nodes_x + [zs[1]], lm.nodes_s + [zs[2]],
                                        settings.lock_points)
            kind = Kind.LISTED if target in remaining else Kind.PATH
            steps.append(Step(kind, target, zs[0], lam0, its, ress,
                              solver.profile(side, zs[0], target, zs[1], 0, 0.0, lam0)))
            if target in remaining:
                remaining.remove(target)
            if target == p_end:
                end_lm = side
        if end_lm is not None:
            break
        lm.freeze(x_new, s_new)
        hist.append(zz)
        steps.append(Step(Kind.PATH, p, t0, lam0, it, res,
                          solver.profile(lm, t0, p, x_new, 0, 0.0, lam0)))
        if j % 20 == 0:
            log(f"[{case.name}] adhesive step {j}: x*={x_new:.4f} p={p:.5f}")
    attrs = dict(p_onset=onset.p, listed_pressures=pressures, p_end=p_end,
                 shooting=solver.shooting)
    ds = _steps_dataset(case, settings, "inflation", steps, attrs, end_lm)
    _done(log, case, "adhesive inflation", f"{len(steps)} steps ({j} edge steps)", tic,
          max(s.residual for s in steps))
    return ds


def _adhesive_stopped(case, last: Step, p_top, p_end, hist, j, err):
    """Why the adhesive march stops at edge step ``j``: ``p_end`` beyond the maximum of the
    path (the pressure has fallen since), a compressive stress or the meridian at the axis at
    the last converged state; else the numerical error ``err``."""
    where = case.describe()
    if p_top < p_end and hist[-1][1] < p_top:
        return stop(PRESSURE_MAXIMUM, where,
                    f"p={p_end:.6g} is not reached on the adhesive inflation path (maximum "
                    f"p={p_top:.6g}; followed beyond it to p={hist[-1][1]:.6g} at edge step {j})")
    return physical_stop(where, last.profile, f"edge step {j - 1} (p={last.p:.6g}, "
                                              f"x*={last.profile.x_star:.6g})", err) or err


# ----------------------------------------------------------------------------------------------
# deflation and peeling: from the end state of an adhesive inflation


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
    rows, prow = [], []

    def assemble(done):
        data, coords = datasets.peel_columns(rows, prow, fixed_zone.point_columns(model))
        a = inflation.attrs
        attrs = dict(p_onset=model.p_onset, p_inflate=model.p_inflate, parent_run=str(a["run"]),
                     parent_git_commit=str(a["git_commit"]), n_extent=n_extent,
                     **model.attrs("peel"))
        if done is not None:
            attrs["stopped"] = done
        return _dataset(replace(case, name=name or f"{a['run']}_peel"), settings, "peel", data,
                        coords, attrs, registry=datasets.PEEL_VARIABLES)

    try:
        fixed_zone.peel_pressures(model, pressures, n_extent, x_min_frac, dp_max, rows, prow, log)
    except SolveError as err:
        # a physical stop (a fold at the held edge on the way down, or peeling towards the
        # pole): the pressures completed before it are kept on the error
        if err.reason is not None and prow:
            err.partial = assemble(f"{err.reason}: {err}")
        raise
    ds = assemble(None)
    _done(log, case, "peel", f"{len(pressures)} pressures, {len(rows)} states", tic)
    return ds
