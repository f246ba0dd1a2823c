"""Continuation of free/frictionless load paths: passes pressure maxima, lands on listed pressures.

The path starts from the flat state ``(lam0, t0, p) = (beta, 0, 0)`` and advances by a secant
predictor with a step ``ds`` measured in the scaled plane ``(t0 / l, p / p_end)``. Each corrector
fixes whichever of ``t0`` and ``p`` moves faster along the secant (natural-parameter switching), so
a pressure maximum, where ``dp/dt0 = 0``, is passed at fixed ``t0``. Where a corrector fails, the
other of the two is tried, then the pole stretch ``lam0`` (on a stiff substrate a path can turn
into the ``lam0`` direction with ``t0`` and ``p`` both stationary: the pole region stretches at a
fixed load while it sinks in; there the predicted ``lam0`` moves by at most ``ds lam0`` per step),
and only then is the step halved. The paper's method is always run at fixed ``t0``, as the paper
does.

Between two accepted states the tracer looks for the first crossing of every listed pressure and
of the contact onset ``t0 = l`` and solves for that state exactly. The path ends at the first state
with ``p >= p_end`` (landed exactly on ``p_end``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .physics import dw_dlam1
from .solvers import MembraneSolver
from .types import (AXIS, BREAKDOWN, COMPRESSIVE, OK, PRESSURE_MAXIMUM, Kind, SolveError,
                    State, stop)

LAM_LIMIT = 25.0  #: a path stops (pressure_maximum) once the pole stretch passes this
LAM_AXIS = 1e-3  #: a principal stretch below this: the meridian has reached the axis
DS_FLOOR = 1e-7  #: smallest continuation step; below it the run stops with its reason
FOLD_SLOPE = 1e-3  #: a meridian slope d rho/dx below this: the meridian is folding back
STIFF_K = 1e3  #: from this k on a predicted pole height is bounded by the penetration p/k
PENETRATION_BOUND = 10.0  #: ... a predicted t0 - l beyond this many p/k is reset to p/k
ONSET_OVERSHOOT = 0.05  #: ... and a step from out of contact lands this fraction past the onset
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
    """Trace the inflation path of ``solver.case`` up to ``p_end`` (default: max of pressures).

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
    case = solver.case
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures, default=0.0)))
    if p_end <= 0.0:
        raise SolveError(f"{case.describe()}: nothing to trace (p_end = {p_end})")
    fixed_t0_only = solver.settings.method == "paper"
    # a stiff frictionless substrate: predictors of t0 are bounded by the penetration p/k
    stiff_cap = case.contact == "frictionless" and not fixed_t0_only and case.k >= STIFF_K
    ds_limit = math.inf  # below the last step that failed (recovering slowly)
    tscale, pscale = case.l, p_end

    def point(state: State, kind: Kind, target: float | None = None) -> PathPoint:
        return PathPoint(state, kind, target, solver.profile(state) if profiles else None)

    remaining = [p for p in pressures if p > 0.0]
    pts = [point(State(case.beta, 0.0, 0.0, OK, 0, 0.0),
                 Kind.LISTED if any(p == 0.0 for p in pressures) else Kind.FLAT)]
    onset_done = False

    t0 = min(0.02, 0.1 * case.l)
    cur = solver.solve_at_t0(t0, cap_guess(case.beta, case.alpha, t0))
    prev = pts[0].state

    def z(s):
        return np.array([s.lam0, s.t0, s.p])

    def crossings(a: State, b: State):
        """Exact states between accepted neighbours a -> b, in path order."""
        found = []
        for p in list(remaining):
            if (a.p - p) * (b.p - p) <= 0.0 and a.p != b.p:
                f = (p - a.p) / (b.p - a.p)
                g = tuple(z(a) + f * (z(b) - z(a)))
                st = solver.solve_at_p(p, g, t0_bracket=(a.t0, b.t0))
                found.append((f, point(st, Kind.LISTED, p)))
                remaining.remove(p)
        nonlocal onset_done
        if not onset_done and (a.t0 - case.l) * (b.t0 - case.l) <= 0.0 and a.t0 != b.t0:
            f = (case.l - a.t0) / (b.t0 - a.t0)
            g = tuple(z(a) + f * (z(b) - z(a)))
            found.append((f, point(solver.solve_onset(g), Kind.ONSET)))
            onset_done = True
        return [pp for _, pp in sorted(found, key=lambda fp: fp[0])]

    def dist(a: State, b: State):
        return math.hypot((b.t0 - a.t0) / tscale, (b.p - a.p) / pscale)

    pts.extend(crossings(prev, cur))
    pts.append(point(cur, Kind.PATH))
    p_max = cur.p
    lam0_mode = False
    while len(pts) < max_points:
        if cur.p >= p_end and not remaining:
            break
        d_prev = dist(prev, cur)
        step = z(cur) - z(prev)
        dt_hat, dp_hat = step[1] / tscale, step[2] / pscale
        first = P if (not fixed_t0_only) and abs(dp_hat) > abs(dt_hat) else T0
        # natural parameters in the order tried before a halving: the faster of p and t0, the
        # other, then lam0 (both stationary: the pole stretch runs at fixed p and t0); a path
        # that moved on in lam0 keeps it first
        order = ((T0,) if fixed_t0_only else
                 (LAM0, first, P + T0 - first) if lam0_mode else (first, P + T0 - first, LAM0))
        if stiff_cap and cur.t0 > case.l:
            # in contact on a stiff substrate the pole height is pinned, t0 - l ~ p/k: a step
            # in t0 is a step in p magnified k times (its trials fail with residuals ~1e4);
            # and from the landing just past the onset (the state before it out of contact)
            # the secant is the free path's, no turn into the pole stretch: p only (the lam0
            # trials there failed with residuals 1e1-1e3, 0.2 s of k = 1e6, (0, 1, 0.1))
            order = tuple(q for q in order if q != T0 and (q != LAM0 or prev.t0 > case.l))
        new = None
        trial = 0
        while new is None:
            fix = order[trial]
            f = ds / d_prev
            if fix == LAM0 and step[0] != 0.0:  # the pole stretch moves by <= ds * lam0
                f = min(f, ds * cur.lam0 / abs(step[0]))
            guess = z(cur) + step * f
            onset_step = False
            if (stiff_cap and trial == 0
                    and guess[1] > case.l + PENETRATION_BOUND * abs(guess[2]) / case.k):
                # the secant of the free path runs deep into a stiff substrate: in contact the
                # spring carries the pressure at the pole plus the membrane's push, k (t0 - l)
                # = p + O(T curvature), a penetration of order p/k (1-2 p/k measured), not the
                # free path's slope; predict p/k and land on the pressure
                if cur.t0 < case.l < guess[1]:
                    # from out of contact: land just past the onset. The contact zone grows
                    # like sqrt(p - p_on) there (by many cells in one step of the free path's
                    # length); the steps after it grow from this one (ds below)
                    f_on = (case.l - cur.t0) / (guess[1] - cur.t0)
                    guess = z(cur) + step * f * (f_on + ONSET_OVERSHOOT * (1.0 - f_on))
                    onset_step = True
                guess[1] = case.l + abs(guess[2]) / case.k
                fix = P
            try:
                if fix == P:
                    new = solver.solve_at_p(guess[2], tuple(guess))
                elif fix == T0:
                    new = solver.solve_at_t0(guess[1], tuple(guess))
                else:
                    new = solver.solve_at_lam0(guess[0], tuple(guess))
                if _jumped(new, guess, step, f, tscale, pscale, ds):
                    new = None
                    solver.discard_last()  # not the next solve's neighbour
                    raise SolveError(f"{case.describe()}: the corrector left the path at "
                                     f"p={guess[2]:.6g}, t0={guess[1]:.6g} (branch jump)")
            except SolveError as err:
                # the next natural parameter first, unless the predicted state itself could not
                # be integrated (every parameter starts from it), or the step was the landing
                # just past the onset on a stiff substrate: the other parameters' predictors
                # are the free path's secant, deep into the substrate (residuals ~1e3, 0.13 s
                # of trials at k = 1e6); a shorter landing is what works
                if (trial + 1 < len(order) and not onset_step
                        and getattr(err, "status", None) != BREAKDOWN):
                    trial += 1
                    continue
                trial = 0
                ds_limit = 0.7 * ds
                ds *= 0.5
                if ds < DS_FLOOR:
                    raise _stopped(solver, cur, p_max, remaining, p_end, len(pts), err) from err
        lam0_mode = fix == LAM0
        if new.t0 > t0_limit or new.lam0 > LAM_LIMIT:
            break
        pts.extend(crossings(cur, new))
        if stop_at_onset and onset_done:
            return pts[:1 + next(i for i, pp in enumerate(pts) if pp.kind == Kind.ONSET)]
        pts.append(point(new, Kind.PATH))
        prev, cur = cur, new
        p_max = max(p_max, cur.p)
        # step control from the predictor error (method independent)
        err = math.hypot((new.t0 - guess[1]) / tscale, (new.p - guess[2]) / pscale)
        if onset_step:  # the short step into contact: the next ones grow from it
            ds = dist(prev, cur)
        ds = min(ds_max, ds * (1.3 if err < 0.05 * ds else 0.7 if err > 0.2 * ds else 1.0))
        if ds_limit < math.inf:  # grow back towards a step that failed only slowly
            ds_limit *= 1.05
            ds = min(ds, ds_limit)
        if progress is not None:
            progress(len(pts), cur)
    if remaining:
        raise stop(PRESSURE_MAXIMUM, case.describe(),
                   f"p={remaining[0]:.6g} is not reached on the inflation path (maximum "
                   f"p={p_max:.6g} up to t0={cur.t0:.4g}, lam0={cur.lam0:.4g}); lower it below "
                   f"the maximum")
    # trim the overshoot beyond p_end: the path ends exactly at p_end
    out = []
    for pp in pts:
        out.append(pp)
        if pp.kind == Kind.LISTED and pp.target == p_end:
            break
        if pp.state.p > p_end:
            out.pop()
            out.append(point(solver.solve_at_p(p_end, tuple(z(out[-1].state)),
                                               t0_bracket=(out[-1].state.t0, pp.state.t0)),
                             Kind.PATH))
            break
    return out


def _jumped(new: State, guess, step, f, tscale, pscale, ds) -> bool:
    """The corrector jumped to another branch: it moved farther from the predictor than the
    step itself (in the scaled plane), or the pole stretch moved by more than 5 % plus twice the
    predicted change."""
    err = math.hypot((new.t0 - guess[1]) / tscale, (new.p - guess[2]) / pscale)
    return err > 2.0 * ds or abs(new.lam0 - guess[0]) > 0.05 * abs(guess[0]) + 2.0 * abs(f * step[0])


def _stopped(solver, cur: State, p_max: float, remaining, p_end: float, n_step: int, err):
    """Why a path stops at ``cur`` (its next state is not solved at the smallest step): the
    listed pressure beyond the path's maximum, a compressive stress or the meridian at the axis;
    else the numerical failure ``err`` itself."""
    case = solver.case
    target = remaining[0] if remaining else p_end
    where = case.describe()
    if target > p_max and cur.p < (1.0 - 1e-3) * p_max:  # past the maximum, descending
        return stop(PRESSURE_MAXIMUM, where,
                    f"p={target:.6g} is not reached on the inflation path (maximum p={p_max:.6g}; "
                    f"followed beyond it to t0={cur.t0:.4g}, p={cur.p:.4g}); lower it below the "
                    f"maximum")
    try:
        prof = solver.profile(cur)
    except SolveError:
        return _numerical(solver, cur, err)
    return physical_stop(where, prof, f"load step {n_step} (p={cur.p:.6g}, t0={cur.t0:.6g})",
                         err) or _numerical(solver, cur, err)


def _numerical(solver, cur: State, err: SolveError) -> SolveError:
    """The numerical failure ``err`` of a path, with what the user can do about it on a very stiff
    frictionless substrate: there the penetration ``t0 - l`` is a few ulps of ``t0`` times the
    contact zone's amplification (README, "Acceptance"), and the rigid model is the limit."""
    case = solver.case
    if case.contact != "frictionless" or not case.k >= STIFF_K or math.isinf(case.k):
        return err
    pen = cur.t0 - case.l
    return SolveError(f"{err} [the path stopped at p={cur.p:.6g} with a penetration t0 - l = "
                      f"{pen:.3g} on k={case.k:g}: the residual there stays above residual_tol "
                      f"(the penetration is a few ulps of t0 times the contact zone's "
                      f"amplification); a finer grid (solver.n) or the rigid substrate "
                      f"(k: .inf, penetration 0) may go on]")
