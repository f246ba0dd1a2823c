r"""The fixed-zone stages, written once for every substrate: deflation and the peel sweep.

After an adhesive inflation the contact zone ``[0, x*]`` is held at the positions it locked
(its locked map). Deflation lowers the pressure with the zone held; a peel sweep, at each of a
set of deflated pressures, shortens the held zone and evaluates the energy release rate ``G`` at
each extent (docs/physics.md, 'Energy release rate'). Both are paths of *fixed-zone states*
``(p, x*)``; what a state is, how it is solved and what its energy and edge quantities are is the
physics of a contact model, supplied through the interface below. Nothing here knows which
substrate it drives.

The locked-zone model interface
-------------------------------
A model (:class:`membrane_contact.peel.WinklerLockedZone`, :class:`membrane_contact.rigid.
RigidLockedZone`; :func:`membrane_contact.models.locked_zone_model` picks one for a dataset) has

``case``, ``locked_map``, ``x_end``, ``p_inflate``, ``p_onset``, ``lam0``
    the case, its locked map (``nodes_x``, ``nodes_s``, ``h``, called for ``rho_lock(x)``), the
    full extent, the inflation's end pressure, the onset pressure and the locked pole stretch;
``start_guess()``
    the unknowns of the inflation's end state (the fixed-zone state at ``p_inflate``, ``x_end``);
``solve(p, x_edge, guess) -> FixedState``
    one equilibrium; a :class:`~membrane_contact.types.SolveError` with ``reason None`` is a
    numerical failure (the driver halves its step), one with a reason a physical stop;
``admissible(prev, new, where, label)``
    raises a physical stop where ``new``, reached from the accepted ``prev``, is not a state of
    the model (the rigid model: a fold or a crossing of the plane at the held edge); ``where``
    names the stage and ``label(prev)`` the state, for the message;
``edge(state) -> Edge``
    the edge quantities (contact radius, pole height, outer slope, contact-side stretch, energy,
    ``G`` by the edge formula, smallest principal stress, edge line force or None);
``edge_slope(state)``, ``profile(state)``
    the outer meridian slope ``d rho/dx`` at ``x*+`` (the fold test) and the fields on the grid;
``energy_drop(a, edge_a, b, edge_b)``
    ``Pi(a) - Pi(b)`` of two states at one pressure (``x*_b < x*_a``);
``fd_step(x_edge)``
    the first peel step of the energy-difference table at ``x_edge``;
``x_inflation(p)``
    the extent the adhesive inflation reaches at ``p`` (0 below the onset);
``line_force``
    True if the substrate can carry an edge line force (the datasets then hold
    ``edge_line_force``);
``attrs(stage)``
    the model's own dataset attributes.

Step control
------------
Every move from a converged state to a new ``(p, x*)`` is :func:`advance`: one solve from a
predictor, and, where it fails numerically, the step halved from the last converged state down
to a floor (:func:`membrane_contact.continuation.adaptive_step`); at the floor the run stops
with the physical reason of its last converged state (:func:`~.continuation.physical_stop`:
a compressive stress, a stretch at the axis, the meridian folding at the held edge) or the
numerical error. The predictor is the secant of the path so far (deflation), or the last
converged state (peel sweeps, where extents jump back and forth).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .continuation import adaptive_step, physical_stop, secant
from .types import Kind, Profile, SolveError

STEP_FLOOR = 1e-6  #: smallest retried step, relative to the run's scale (p or x*)


class FixedState(NamedTuple):
    """One fixed-zone equilibrium: pressure, edge, the model's unknowns ``z`` (what predictors
    extrapolate), pole height, Newton iterations, residual, and the model's own record."""

    p: float
    x_star: float
    z: np.ndarray
    t0: float
    iterations: int
    residual: float
    data: object = None


class Edge(NamedTuple):
    """Edge quantities of a fixed-zone state (the columns of a peel dataset)."""

    rho_star: float
    t0: float
    s_plus: float  #: outer meridian slope d rho/dx at x*+
    lam1_contact: float  #: meridional stretch on the contact side of the edge
    Pi: float  #: total potential energy
    G: float  #: energy release rate by the edge formula
    t_min: float  #: smallest principal stress resultant over the membrane
    line_force: float | None = None  #: substrate line force at the edge (tensile > 0)


class Step(NamedTuple):
    """One state of an inflation or deflation run (a row of its dataset)."""

    kind: Kind
    p: float
    t0: float
    lam0: float
    iterations: int
    residual: float
    profile: Profile


def advance(model, start: FixedState, *, p=None, x=None, floor: float, where: str, label,
            history=None, on_sub=None, guard: bool = True) -> FixedState:
    """The state at pressure ``p`` (edge held at ``start.x_star``) or at extent ``x`` (pressure
    held at ``start.p``), from the converged ``start``.

    Predictor: the secant of ``history`` (``[(s, z), ...]``, extended here by every state solved
    on the way) if given, else the last converged state. A numerical failure is retried at half
    the distance down to ``floor``; intermediate states go to ``on_sub(state)``. ``where``
    names the stage in messages, ``label(state)`` a converged state. With ``guard`` every new
    state is checked by ``model.admissible`` (off for the energy-difference states, which probe
    both sides of ``Pi(x*)``).
    """
    by_p = p is not None
    name = "p" if by_p else "x*"
    last = [start]

    def solve(s, guess):
        st = model.solve(s, start.x_star, guess) if by_p else model.solve(start.p, s, guess)
        if guard:
            model.admissible(last[0], st, where, label)
        return st

    def guess_at(s):
        return secant(history, s) if history else last[0].z

    def sub(s, st):
        last[0] = st
        if history is not None:
            history.append((s, st.z))
        if on_sub is not None:
            on_sub(st)

    def why(a, b, err):
        try:
            prof = model.profile(last[0])
        except SolveError as e:
            return e if e.reason is not None else err
        return physical_stop(f"{where} from {name}={a:.6g} to {name}={b:.6g}", prof,
                             label(last[0]), err, model.edge_slope(last[0])) or err

    s_from = start.p if by_p else start.x_star
    st = adaptive_step(solve, guess_at, s_from, p if by_p else x, sub, floor, why)
    if history is not None:
        history.append((p if by_p else x, st.z))
    return st


def substeps(p_from: float, p_to: float, dp_max: float) -> np.ndarray:
    """Pressures from ``p_from`` (excluded) to ``p_to`` (included) in steps of at most ``dp_max``."""
    nsub = max(1, int(math.ceil((p_from - p_to) / dp_max - 1e-12)))
    return np.linspace(p_from, p_to, nsub + 1)[1:]


def _describe(model) -> str:
    return model.case.describe()


def _label(st) -> str:
    return f"the state p={st.p:.6g}, x*={st.x_star:.6g}"


# ----------------------------------------------------------------------------------------------
# deflation


def deflation(model, pressures, p_start: float, dp_max: float, peel_dx: float | None):
    """The deflation states of ``model`` from its full zone at ``p_start`` through the descending
    ``pressures`` (steps of at most ``dp_max``, secant predictor): ``(steps, line_forces)``,
    with ``Kind.LISTED`` at the listed pressures and, with ``peel_dx``, each listed state followed
    by its partner peeled to ``x* - peel_dx`` (``Kind.PEELED``)."""
    stops = [p_start]
    for q in pressures:
        if q < stops[-1]:
            stops.extend(substeps(stops[-1], q, dp_max).tolist())
    listed = set(pressures)
    steps, force = [], []
    where = f"{_describe(model)}: deflation"

    def record(kind, st):
        steps.append(Step(kind, st.p, st.t0, model.lam0, st.iterations, st.residual,
                          model.profile(st)))
        if model.line_force:
            force.append(model.edge(st).line_force)

    hist: list = []

    def label(st):
        return f"load step {len(steps) - 1} (p={st.p:.6g})"

    cur = model.solve(p_start, model.x_end, model.start_guess())
    hist.append((p_start, cur.z))
    for i, p in enumerate(stops):
        if i > 0:
            cur = advance(model, cur, p=p, floor=STEP_FLOOR * p_start, where=where, label=label,
                          history=hist, on_sub=lambda st: record(Kind.PATH, st))
        kind = Kind.LISTED if (p in listed and i > 0) or (i == 0 and p_start in listed) \
            else Kind.PATH
        record(kind, cur)
        if peel_dx and kind == Kind.LISTED:
            xp = model.x_end - peel_dx
            if xp <= 0.0:
                raise ValueError(f"peel_dx={peel_dx} must be smaller than x*={model.x_end:.6g}")
            record(Kind.PEELED, advance(model, cur, x=xp, floor=STEP_FLOOR * model.x_end,
                                        where=f"{where}, peeled partner", label=_label))
    return steps, force


# ----------------------------------------------------------------------------------------------
# G by energy differences, pull-off points, the peel sweep


def G_by_energy(model, st: FixedState, edge: Edge | None = None, d: float | None = None,
                levels: int = 3):
    """Eq. 25 by energy differences: ``st`` peeled by ``dx* = d, d/2, ...`` (``levels`` of
    them; default ``d = model.fd_step(x*)``), one-sided quotients ``(Pi(x*) - Pi(x* - dx)) /
    (rho* lam1^- dx)``, Richardson-extrapolated in powers of ``dx``. Returns ``(G, quotients)``."""
    edge = model.edge(st) if edge is None else edge
    d = model.fd_step(st.x_star) if d is None else d
    where = f"{_describe(model)}: peel at p={st.p:.6g}"  # a state of the sweep's
    raw = []
    for j in range(levels):
        dx = d / 2**j
        st2 = advance(model, st, x=st.x_star - dx, floor=STEP_FLOOR * st.x_star, where=where,
                      label=_label, guard=False)
        drop = model.energy_drop(st, edge, st2, model.edge(st2))
        raw.append(drop / (edge.rho_star * edge.lam1_contact * dx))
    table = list(raw)
    for order in range(1, len(table)):
        fac = 2.0 ** order
        table = [(fac * table[i + 1] - table[i]) / (fac - 1.0) for i in range(len(table) - 1)]
    return float(table[0]), raw


def pull_off(model, p: float, states, G, where: str):
    """The pull-off point at ``p``: the interior minimum of ``G`` over the extents of ``states``
    (values ``G``), refined by a bounded scalar minimisation between the neighbours of the
    discrete minimum, each trial solved from the nearest converged extent. ``(x*, G)``, or None
    where the minimum is at an end of the sweep."""
    i = int(np.argmin(G))
    if not 0 < i < len(states) - 1:
        return None
    known = list(states)

    def g_of(xe):
        near = min(known, key=lambda q: abs(q.x_star - xe))
        st = advance(model, near, x=float(xe), floor=STEP_FLOOR * near.x_star, where=where,
                     label=_label)
        known.append(st)
        return model.edge(st).G

    lo, hi = sorted((states[i - 1].x_star, states[i + 1].x_star))
    from scipy.optimize import minimize_scalar  # here: a peel job's import only

    opt = minimize_scalar(g_of, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
    return float(opt.x), float(opt.fun)


POINT_COLUMNS = ("p", "x_star", "rho_star", "t0", "s_plus", "lam1_contact", "Pi", "G", "G_fd",
                 "edge_line_force", "t_min")


def point_columns(model) -> tuple:
    """The per-point columns of a peel dataset of ``model`` (``edge_line_force`` only where the
    substrate carries one)."""
    return tuple(c for c in POINT_COLUMNS if model.line_force or c != "edge_line_force")


def peel_pressures(model, pressures, n_extent: int, x_min_frac: float, dp_max: float, rows,
                   prow, log, stops=None):
    """The peel sweeps of ``model``, from the highest pressure down: the full zone deflated to
    each pressure (steps of at most ``dp_max``), then ``n_extent`` extents from ``x_end`` down
    to the inflation's extent at that pressure (or ``x_min_frac x_end`` below the onset), each
    with ``G`` (edge formula) and ``G_fd`` (energy differences), the pull-off point and ``G`` at
    the inflation's extent. Each completed pressure appends its rows (``rows``: one per extent,
    the values of :func:`point_columns`; ``prow``: the pull-off point).

    A sweep towards the pole that meets a physical stop (the fold of the held edge) keeps the
    extents it passed: the pull-off point is an interior minimum of those (one at the last
    extent before the stop is none), ``sweep_stopped`` is 1 and the stop's message goes to
    ``stops``. A stop on the way down to a pressure (the full zone) ends the whole sweep."""
    case, x_end = model.case, model.x_end
    stops = [] if stops is None else stops
    cur = FixedState(model.p_inflate, x_end, model.start_guess(), float("nan"), 0, 0.0)
    for p in sorted(pressures, reverse=True):
        for pp in substeps(cur.p, p, dp_max) if p < cur.p else []:
            cur = advance(model, cur, p=pp, floor=STEP_FLOOR * model.p_inflate,
                          where=f"{_describe(model)}: peel full-zone deflation",
                          label=lambda q: f"the full-zone state at p={q.p:.6g}")
        x_inf = model.x_inflation(p)
        x_lo = max(x_inf, x_min_frac * x_end)
        where = f"{_describe(model)}: peel at p={p:.6g}"
        curve, st, stopped = [], cur, None
        for xe in np.linspace(x_end, x_lo, n_extent):
            try:
                st = advance(model, st, x=float(xe), floor=STEP_FLOOR * x_end, where=where,
                             label=_label)
            except SolveError as err:
                if err.reason is None or not curve:
                    raise
                stopped = err  # a physical stop towards the pole: keep the extents passed
                break
            e = model.edge(st)
            curve.append((st, e, G_by_energy(model, st, e)[0]))
        G = np.array([c[1].G for c in curve])
        # an interior minimum of the extents passed; one at the last extent before a stop is not
        q = pull_off(model, p, [c[0] for c in curve], G, where)
        has_q = q is not None
        qx, qG = q if has_q else (0.0, 0.0)
        qrho = float(model.locked_map(qx)[0]) if has_q else 0.0
        G_inf = rho_inf = 0.0
        if x_inf > 0.0 and stopped is None:
            ei = model.edge(advance(model, st, x=x_inf, floor=STEP_FLOOR * x_end, where=where,
                                    label=_label))
            G_inf, rho_inf = ei.G, ei.rho_star
        prow.append((p, qx, qrho, qG, int(has_q), int(p > model.p_onset), rho_inf, G_inf,
                     int(stopped is not None)))
        if stopped is not None:
            stops.append(f"p={p:.6g}: {stopped.reason}: {stopped}")
        for st_, e, G_fd in reversed(curve):
            row = (p, st_.x_star, e.rho_star, e.t0, e.s_plus, e.lam1_contact, e.Pi, e.G, G_fd,
                   e.line_force, e.t_min)
            rows.append(row if model.line_force else row[:9] + row[10:])
        log(f"[{case.name}] peel p={p}: {len(curve)} extents, x* in [{x_lo:.4f}, {x_end:.4f}], "
            f"min G={G.min():.4g}" + (f", pull-off rho*={qrho:.4f} G={qG:.4g}" if has_q else ""))
