"""The continuation of every load path: passes pressure maxima, lands on listed pressures.

A *path model* (:class:`membrane_contact.solvers.MembraneSolver` for the free membrane and
frictionless Winkler contact, :class:`membrane_contact.rigid.RigidFrictionlessPath` for the rigid
frictionless zone) is seen only through this interface, as pacopy's continuation sees a problem
through its residual:

``unknowns``, ``vector(state)``
    the names and values of its three unknowns ``z = (lam0, q, p)``: the pole stretch, a
    geometric unknown ``q`` (the pole height ``t0``; the contact extent ``x*``) and the pressure;
``path_scale``
    the scale of ``q`` in the step metric (``l``; ``1/beta``);
``path_start(pressures)``
    ``(head, prev, cur)``: the states before the path (with their kinds) and its first two;
``solve_at(i, value, guess)``, ``solve_between(p, guess, a, b)``
    the state with the unknown ``i`` fixed (the natural parameter), and the state at a listed
    pressure between two path states;
``onset_height``, ``solve_onset(guess)``
    the height ``q`` of the contact onset (an event located between two states), or None;
``natural_parameters(order, z_prev, z_cur)``, ``bounded_predictor(z_cur, step, f, guess)``
    which natural parameters the model can be solved at, and a bound on the secant predictor
    (a stiff substrate: the penetration ``p/k``), or None;
``admit(state, p_max, targets)``
    raises the model's physical stop where the path may not go on past ``state`` (the clamp);
``profile(state)``, ``numerical_limit(state, err)``, ``discard_last()``
    the fields, the numerical failure with its remedy, forgetting a rejected state.

The path advances by a secant predictor with a step ``ds`` measured in the scaled plane
``(q / path_scale, p / p_end)``. Each corrector fixes whichever of ``q`` and ``p`` moves faster
along the secant (natural-parameter switching), so a pressure maximum, where ``dp/dq = 0``, is
passed at fixed ``q``. Where a corrector fails, the other of the two is tried, then the pole
stretch ``lam0`` (on a stiff substrate a path can turn into the ``lam0`` direction with ``t0``
and ``p`` both stationary: the pole region stretches at a fixed load while it sinks in; there the
predicted ``lam0`` moves by at most ``ds lam0`` per step), and only then is the step halved. The
paper's method is always run at fixed ``t0``, as the paper does.

Between two accepted states the tracer looks for the first crossing of every listed pressure and
of the contact onset and solves for that state exactly. The path ends at the first state with
``p >= p_end`` (landed exactly on ``p_end``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .physics import dw_dlam1
from .solvers import MembraneSolver
from .types import (AXIS, BREAKDOWN, COMPRESSIVE, NOTHING, NUM_SEARCH, PRESSURE_MAXIMUM, Kind,
                    SolveError, State, stop)

LAM_LIMIT = 25.0  #: a path stops (pressure_maximum) once the pole stretch passes this
LAM_AXIS = 1e-3  #: a principal stretch below this: the meridian has reached the axis
DS_FLOOR = 1e-7  #: smallest continuation step; below it the run stops with its reason
FOLD_SLOPE = 1e-3  #: a meridian slope d rho/dx below this: the meridian is folding back
LAM0, T0, P = 0, 1, 2  #: the natural parameters of the corrector (indices of (lam0, t0, p))


def min_principal_stress(profile) -> tuple[float, int, str]:
    """``(t_min, i, name)``: the smallest principal stress resultant of a profile, its node and
    whether it is ``t1`` (meridional) or ``t2`` (circumferential)."""
    i1, i2 = int(np.argmin(profile.t1)), int(np.argmin(profile.t2))
    t1, t2 = float(profile.t1[i1]), float(profile.t2[i2])
    return (t1, i1, "t1") if t1 <= t2 else (t2, i2, "t2")


def physical_stop(where: str, profile, step: str, err: Exception | None = None,
                  edge_slope: float | None = None):
    """The :class:`SolveError` with a physical reason for a run whose next state could not be
    solved (at the smallest step) although the last converged one (``profile``, at the load step
    ``step``) was: a compressive principal stress, the meridian at the axis (a principal stretch
    below ``LAM_AXIS``) or folding back at a fixed contact edge (the outer slope ``edge_slope =
    d rho/dx`` at ``x*+`` below ``FOLD_SLOPE``: the meridian turns back under the contact zone,
    ``lam1+ = rho'/cos th+ -> 0``); ``None`` if none holds."""
    t_min, i, name = min_principal_stress(profile)
    x, rho = float(profile.x[i]), float(profile.rho[i])
    if t_min <= 0.0:
        return stop(COMPRESSIVE, where, f"{name} = {t_min:.3g} at x={x:.4g} (rho={rho:.4g}) at "
                                        f"{step}")
    lam = np.minimum(profile.lam1, profile.lam2)
    j = int(np.argmin(lam))
    if lam[j] < LAM_AXIS:
        return stop(AXIS, where, f"principal stretch {lam[j]:.3g} at x={float(profile.x[j]):.4g} "
                                 f"at {step}")
    if edge_slope is not None and edge_slope < FOLD_SLOPE:
        return stop(AXIS, where, f"the meridian folds back at the contact edge "
                                 f"x*={profile.x_star:.4g} (d rho/dx at x*+ = {edge_slope:.3g} "
                                 f"-> 0, lam1 there -> 0) at {step}")
    return None


def secant(hist, s):
    """Linear extrapolation to ``s`` of the history ``[(s_j, z_j), ...]`` (its last two rows;
    the last row alone if there is one, or if the two share ``s``): the predictor of the
    adaptive steps of deflation and of the rigid paths."""
    if len(hist) < 2:
        return np.array(hist[-1][1], dtype=float)
    (s1, z1), (s2, z2) = hist[-2], hist[-1]
    if s2 == s1:
        return np.array(z2, dtype=float)
    return np.asarray(z2) + (np.asarray(z2) - np.asarray(z1)) * ((s - s2) / (s2 - s1))


def adaptive_step(solve, guess_at, s_from, s_to, on_sub, floor, why):
    """Solve at ``s_to`` (a pressure, pole height or contact extent) from the converged state at
    ``s_from``: the step control of deflation, peel sweeps and the rigid paths.

    ``solve(s, guess)`` returns a solution or raises :class:`SolveError`; ``guess_at(s)`` is the
    predictor from the states so far. A numerical failure (``err.reason is None``) is retried at
    half the distance from the last converged state (whose solution goes to ``on_sub(s, sol)``,
    which must extend what ``guess_at`` sees) until the step is below ``floor``; then
    ``why(s_last, s_failed, err)`` gives the error to raise (a physical reason,
    :func:`physical_stop`). A physical stop raised by ``solve`` passes through. With no failure
    this is exactly one ``solve(s_to, guess_at(s_to))``.
    """
    pending, last = [s_to], s_from
    while True:
        s = pending[-1]
        try:
            sol = solve(s, guess_at(s))
        except SolveError as err:
            if err.reason is not None:
                raise
            if abs(s - last) <= floor:
                raise why(last, s, err) from err
            pending.append(0.5 * (last + s))
            continue
        pending.pop()
        last = s
        if not pending:
            return sol
        on_sub(s, sol)


@dataclass
class PathPoint:
    """One state of a traced path and its kind."""

    state: State
    kind: Kind
    target: float | None = None  # the listed pressure this state was solved for
    profile: object = None  # its Profile, with ``trace_inflation(..., profiles=True)``


def cap_guess(beta: float, alpha: float, t0: float) -> tuple[float, float, float]:
    """Spherical-cap estimate of ``(lam0, t0, p)`` for a small pole height ``t0``."""
    R = (1.0 + t0 * t0) / (2.0 * t0)
    lam = beta * R * math.asin(1.0 / R)
    t = dw_dlam1(lam, lam, alpha) / lam
    return lam, t0, 2.0 * t / R


def trace_inflation(solver: MembraneSolver, pressures, p_end: float | None = None,
                    ds: float = 0.03, ds_max: float = 0.06, max_points: int = 20000,
                    t0_limit: float = 3.0, progress=None,
                    stop_at_onset: bool = False, profiles: bool = False) -> list[PathPoint]:
    """Trace the inflation path of ``solver.case`` from the flat state up to ``p_end`` (default:
    max of pressures): :func:`trace` of the free/frictionless model ``solver``, ending where
    the pole passes ``t0_limit`` or its stretch ``LAM_LIMIT``.

    Returns path points in path order, including one exact state per listed pressure (first
    crossing), the contact onset ``t0 = l`` and the flat start. Raises :class:`SolveError` naming
    the case if a listed pressure lies beyond what the path reaches.

    With ``stop_at_onset`` the path ends at the contact onset ``t0 = l`` (the start of an adhesive
    run); listed pressures above the onset are then left to the caller.

    With ``profiles`` every point carries its :class:`~membrane_contact.types.Profile`, built
    when the state is solved: a state solved by multiple shooting keeps its nodal solution only
    while it is recent (``stiff.StiffState``), and a single shot through a stiff zone
    cannot rebuild it.
    """
    return trace(solver, pressures, p_end, ds=ds, ds_max=ds_max, max_points=max_points,
                 beyond=lambda st: st.t0 > t0_limit or st.lam0 > LAM_LIMIT, progress=progress,
                 stop_at_onset=stop_at_onset, profiles=profiles)


def trace(model, pressures, p_end: float | None = None, *, ds: float = 0.03,
          ds_max: float = 0.06, max_points: int = 20000, beyond=None, progress=None,
          stop_at_onset: bool = False, profiles: bool = False) -> list[PathPoint]:
    """The load path of a path model (module docstring) up to ``p_end`` (default: the largest
    listed pressure), through the listed ``pressures``; ``beyond(state)``: the path ends before
    that state (its listed pressures not reached then stop it with ``pressure_maximum``)."""
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures, default=0.0)))
    if p_end <= 0.0:
        raise stop(NOTHING, model.case.describe(), f"p_end = {p_end}")
    return _Tracer(model, pressures, p_end, ds, ds_max, profiles).run(
        max_points, beyond or (lambda st: False), progress, stop_at_onset)


class _Tracer:
    """The state of one :func:`trace`: the points so far, the listed pressures still to land
    on, the step ``ds`` and its limit after a failure. ``z`` is the model's unknown vector
    ``(lam0, q, p)``; the step is measured in the scaled plane of ``q`` and ``p``."""

    def __init__(self, model, pressures, p_end, ds, ds_max, profiles):
        self.model, self.case, self.p_end = model, model.case, p_end
        self.ds, self.ds_max, self.profiles = ds, ds_max, profiles
        self.ds_limit = math.inf  # below the last step that failed (recovering slowly)
        self.tscale, self.pscale = model.path_scale, p_end
        self.q_name = model.unknowns[1]
        self.pressures = pressures
        self.remaining = [p for p in pressures if p > 0.0]
        self.onset_done = False
        self.pts = []

    def z(self, st) -> np.ndarray:
        return self.model.vector(st)

    def point(self, state, kind: Kind, target: float | None = None) -> PathPoint:
        return PathPoint(state, kind, target,
                         self.model.profile(state) if self.profiles else None)

    def dist(self, a, b) -> float:
        za, zb = self.z(a), self.z(b)
        return math.hypot((zb[1] - za[1]) / self.tscale, (zb[2] - za[2]) / self.pscale)

    def crossings(self, a, b):
        """Exact states between accepted neighbours a -> b, in path order: the listed pressures
        and the model's onset event (``model.onset_height``: ``q`` crossing it)."""
        found, za, zb = [], self.z(a), self.z(b)
        for p in list(self.remaining):
            if (a.p - p) * (b.p - p) <= 0.0 and a.p != b.p:
                f = (p - a.p) / (b.p - a.p)
                g = tuple(za + f * (zb - za))
                st = self.model.solve_between(p, g, a, b)
                found.append((f, self.point(st, Kind.LISTED, p)))
                self.remaining.remove(p)
        l = self.model.onset_height
        if (l is not None and not self.onset_done and (za[1] - l) * (zb[1] - l) <= 0.0
                and za[1] != zb[1]):
            f = (l - za[1]) / (zb[1] - za[1])
            g = tuple(za + f * (zb - za))
            found.append((f, self.point(self.model.solve_onset(g), Kind.ONSET)))
            self.onset_done = True
        return [pp for _, pp in sorted(found, key=lambda fp: fp[0])]

    def order(self, prev, cur, lam0_mode: bool):
        """The natural parameters in the order tried before a halving: the faster of ``p`` and
        ``q`` in the scaled plane, the other, then ``lam0`` (both stationary: the pole stretch
        runs at fixed ``p`` and ``q``); a path that moved on in ``lam0`` keeps it first; as the
        model allows (``model.natural_parameters``: the paper's method only ``t0``)."""
        step = self.z(cur) - self.z(prev)
        first = P if abs(step[2] / self.pscale) > abs(step[1] / self.tscale) else T0
        order = (LAM0, first, P + T0 - first) if lam0_mode else (first, P + T0 - first, LAM0)
        return self.model.natural_parameters(order, self.z(prev), self.z(cur))

    def correct(self, prev, cur, order, p_max: float):
        """The next state from ``cur`` (secant from ``prev``): each natural parameter of
        ``order`` in turn, then the step halved, down to ``DS_FLOOR`` (then the run stops with
        its reason, :meth:`stopped`). Returns ``(state, guess, fix, onset_step)``."""
        model, d_prev, zc = self.model, self.dist(prev, cur), self.z(cur)
        step = zc - self.z(prev)
        trial = 0
        while True:
            fix = order[trial]
            f = self.ds / d_prev
            if fix == LAM0 and step[0] != 0.0:  # the pole stretch moves by <= ds * lam0
                f = min(f, self.ds * zc[0] / abs(step[0]))
            guess = self.z(cur) + step * f
            onset_step = False
            if trial == 0:
                # the model may bound the secant (a stiff substrate: the penetration p/k), and
                # land at fixed p
                capped = model.bounded_predictor(self.z(cur), step, f, guess)
                if capped is not None:
                    guess, onset_step = capped
                    fix = P
            try:
                new = model.solve_at(fix, guess[fix], tuple(guess))
                if self.jumped(new, guess, step, f):
                    model.discard_last()  # not the next solve's neighbour
                    raise SolveError(f"{self.case.describe()}: the corrector left the path at "
                                     f"p={guess[2]:.6g}, {self.q_name}={guess[1]:.6g} (branch "
                                     f"jump)")
                return new, guess, fix, onset_step
            except SolveError as err:
                if err.reason is not None:
                    raise
                # the next natural parameter first, unless the predicted state itself could not
                # be integrated (every parameter starts from it), or the step was the landing
                # just past the onset on a stiff substrate: the other parameters' predictors
                # are the free path's secant, deep into the substrate; a shorter landing is what
                # works
                if (trial + 1 < len(order) and not onset_step
                        and getattr(err, "status", None) != BREAKDOWN):
                    trial += 1
                    continue
                trial = 0
                self.ds_limit = 0.7 * self.ds
                self.ds *= 0.5
                if self.ds < DS_FLOOR:
                    raise self.stopped(cur, p_max, len(self.pts), err) from err

    def jumped(self, new, guess, step, f) -> bool:
        """The corrector jumped to another branch: it moved farther from the predictor than the
        step itself (in the scaled plane), or the pole stretch moved by more than 5 % plus twice
        the predicted change."""
        zn = self.z(new)
        err = math.hypot((zn[1] - guess[1]) / self.tscale, (zn[2] - guess[2]) / self.pscale)
        return (err > 2.0 * self.ds
                or abs(zn[0] - guess[0]) > 0.05 * abs(guess[0]) + 2.0 * abs(f * step[0]))

    def adapt(self, prev, cur, guess, onset_step: bool) -> None:
        """Step control from the predictor error (method independent)."""
        zc = self.z(cur)
        err = math.hypot((zc[1] - guess[1]) / self.tscale, (zc[2] - guess[2]) / self.pscale)
        ds = self.ds
        if onset_step:  # the short step into contact: the next ones grow from it
            ds = self.dist(prev, cur)
        ds = min(self.ds_max, ds * (1.3 if err < 0.05 * ds else 0.7 if err > 0.2 * ds else 1.0))
        if self.ds_limit < math.inf:  # grow back towards a step that failed only slowly
            self.ds_limit *= 1.05
            ds = min(ds, self.ds_limit)
        self.ds = ds

    def run(self, max_points, beyond, progress, stop_at_onset) -> list[PathPoint]:
        model, pts = self.model, self.pts
        head, prev, cur = model.path_start(self.pressures)
        pts.extend(self.point(st, kind) for st, kind in head)
        pts.extend(self.crossings(prev, cur))
        pts.append(self.point(cur, Kind.PATH))
        p_max = cur.p
        lam0_mode = False
        while len(pts) < max_points:
            if cur.p >= self.p_end and not self.remaining:
                break
            new, guess, fix, onset_step = self.correct(prev, cur,
                                                       self.order(prev, cur, lam0_mode), p_max)
            lam0_mode = fix == LAM0
            if beyond(new):
                break
            pts.extend(self.crossings(cur, new))
            if stop_at_onset and self.onset_done:
                return pts[:1 + next(i for i, pp in enumerate(pts) if pp.kind == Kind.ONSET)]
            if self.remaining or new.p < self.p_end:  # the path goes on past ``new``: may it?
                model.admit(new, max(p_max, new.p), self.remaining or [self.p_end])
            pts.append(self.point(new, Kind.PATH))
            prev, cur = cur, new
            p_max = max(p_max, cur.p)
            self.adapt(prev, cur, guess, onset_step)
            if progress is not None:
                progress(len(pts), cur)
        if self.remaining:
            zc = self.z(cur)
            raise stop(PRESSURE_MAXIMUM, self.case.describe(),
                       f"p={self.remaining[0]:.6g} is not reached on the inflation path (maximum "
                       f"p={p_max:.6g} up to {self.q_name}={zc[1]:.4g}, lam0={zc[0]:.4g}); "
                       f"lower it below the maximum")
        return self.trim()

    def trim(self) -> list[PathPoint]:
        """The points up to ``p_end``: the overshoot beyond it replaced by the state at it."""
        out, p_end = [], self.p_end
        for pp in self.pts:
            out.append(pp)
            if pp.kind == Kind.LISTED and pp.target == p_end:
                break
            if pp.state.p > p_end:
                out.pop()
                a = out[-1].state
                out.append(self.point(self.model.solve_between(p_end, tuple(self.z(a)), a,
                                                               pp.state), Kind.PATH))
                break
        return out

    def stopped(self, cur, p_max: float, n_step: int, err):
        """Why a path stops at ``cur`` (its next state is not solved at the smallest step): the
        listed pressure beyond the path's maximum, a compressive stress or the meridian at the
        axis; else the numerical failure ``err`` itself (with the model's remedy,
        ``model.numerical_limit``)."""
        model = self.model
        target = self.remaining[0] if self.remaining else self.p_end
        where, zc, q = self.case.describe(), self.z(cur), self.q_name
        if target > p_max and cur.p < (1.0 - 1e-3) * p_max:  # past the maximum, descending
            return stop(PRESSURE_MAXIMUM, where,
                        f"p={target:.6g} is not reached on the inflation path (maximum "
                        f"p={p_max:.6g}; followed beyond it to {q}={zc[1]:.4g}, p={cur.p:.4g}); "
                        f"lower it below the maximum")
        try:
            prof = model.profile(cur)
        except SolveError as e:
            return e if e.reason is not None else model.numerical_limit(cur, err)
        return physical_stop(where, prof, f"load step {n_step} (p={cur.p:.6g}, {q}={zc[1]:.6g})",
                             err) or model.numerical_limit(cur, err)


def free_path(case, settings, pressures, p_end, profiles: bool = False):
    """The free membrane of ``case`` (no substrate, whatever ``case.k``) inflated from the flat
    state up to the contact onset ``t0 = l`` or ``p_end``, whichever comes first, through the
    listed ``pressures`` on the way: ``(solver, points)`` (:func:`trace_inflation` with
    ``stop_at_onset``; the onset is the last point if reached). The start of every contact
    model's inflation."""
    free = MembraneSolver(replace(case, contact="none"), settings)
    return free, trace_inflation(free, pressures, p_end, stop_at_onset=True,
                                 ds=min(0.03, settings.path_step), ds_max=settings.path_step,
                                 profiles=profiles)


def onset_state(case, settings) -> State:
    """The contact onset of ``case``: the free membrane whose pole reaches the substrate height
    ``l`` (:func:`free_path` towards a spherical cap's pressure at that height, twice and 8 and
    32 times it)."""
    p_cap = cap_guess(case.beta, case.alpha, case.l)[2]  # a spherical cap at height l
    for factor in (2.0, 8.0, 32.0):
        _, pts = free_path(case, settings, [], factor * p_cap)
        if pts[-1].kind == Kind.ONSET:
            return pts[-1].state
    raise _no_onset(case, pts, 32.0 * p_cap)


def _no_onset(case, pts, p_end) -> SolveError:
    """Why the free path ``pts`` (traced towards ``p_end``) ends short of the substrate: past a
    pressure maximum (the path fell from it by more than ``1e-3`` of it and ended at
    ``t0_limit`` or ``LAM_LIMIT`` of :func:`trace_inflation`), ``pressure_maximum``: under
    pressure control the membrane never reaches the onset, it snaps through at the maximum
    (neo-Hookean, ``beta = 5``: ``p_max = 4.0`` at ``t0 = 1.0``, and the path passes ``lam0 =
    25`` at ``t0 = 1.98`` before ``l = 2``); else the numerical limit of the search."""
    ps = np.array([q.state.p for q in pts])
    j = int(np.argmax(ps))
    last = pts[-1].state
    if 0 < j < ps.size - 1 and last.p < (1.0 - 1e-3) * ps[j]:
        top = pts[j].state
        return stop(PRESSURE_MAXIMUM, case.describe(),
                    f"the free path's pressure maximum p={top.p:.6g} (at t0={top.t0:.6g}) lies "
                    f"before the contact onset t0=l={case.l:g}: past it the path falls to "
                    f"p={last.p:.6g} at t0={last.t0:.6g}, lam0={last.lam0:.6g} without reaching "
                    f"the substrate; under pressure control the membrane snaps through at the "
                    f"maximum (a smaller gap l reaches contact)")
    return SolveError(f"{case.describe()}: no contact onset below p={p_end:.6g}",
                      limit=NUM_SEARCH)
