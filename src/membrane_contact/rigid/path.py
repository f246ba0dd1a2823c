r"""Rigid frictionless contact: the flat zone uniformly stretched, and its load path.

The zone ``[0, x*]`` is stretched uniformly and equibiaxially, ``rho = lam0 x``, and the free
zone leaves the plane tangentially (``th^+ = 0``, ``lam1`` continuous): docs/physics.md, 'Rigid
frictionless contact' and 'Rigid edge conditions'. A state has the unknowns ``(lam0, x*, p)``,
one of them fixed. :class:`RigidFrictionlessPath` is the path model of
:func:`membrane_contact.continuation.trace` (natural-parameter switching between ``x*``, ``p``
and ``lam0``; docs/physics.md, 'Unknowns of the rigid states'); a listed pressure is landed on
by Newton at fixed ``p`` or, near a maximum of ``p`` where that system is singular, by the
Illinois iteration on ``x*`` (:func:`membrane_contact.integrator.find_root`).

Imports: continuation, fixed_zone (the step floor), integrator (the root finder), physics,
types, and the free zone of :mod:`.free_zone`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import continuation
from ..continuation import LAM_LIMIT, adaptive_step, secant
from ..fixed_zone import STEP_FLOOR
from ..integrator import find_root
from ..physics import strain_energy
from ..types import CLAMPED_EDGE, PRESSURE_MAXIMUM, Profile, State
from .free_zone import (EXTENT, PRESSURE, STRETCH, RigidError, clamp, grid_profile,
                        low_tension_scales, onset_profile, pressure_tol, rigid_stop, shoot_from,
                        solve, stopped, typ_p)


class FrictionlessState(NamedTuple):
    """Rigid frictionless contact: flat zone ``[0, x*]`` uniformly stretched by ``lam0``."""
    p: float
    lam0: float
    x_star: float
    rho_star: float
    t0: float           # = l
    contact_stress: float  # -p on the whole zone (compressive); no edge line force
    Pi: float
    iterations: int
    residual: float
    status: str = "ok"


UNKNOWNS = ("lam0", "x*", "p")


def _shot(case, n, lam0, xs, p):
    """The free zone of a frictionless state: it leaves the flat zone ``rho = lam0 x`` at ``x*``
    tangentially (``th^+ = 0``, ``lam1`` continuous)."""
    return shoot_from(case, n, xs, lam0 * xs, lam0, 0.0, p)


def _state(case, settings, lam0, xs, p, it, res) -> FrictionlessState:
    r = _shot(case, settings.n, lam0, xs, p)
    Pi = strain_energy(lam0, lam0, case.alpha) * 0.5 * xs * xs + r[3]
    return FrictionlessState(float(p), float(lam0), float(xs), float(lam0 * xs), case.l,
                             -float(p), float(Pi), it, res)


def solve_fixed(case, settings, fix, value, guess) -> FrictionlessState:
    """The frictionless state with the unknown ``fix`` of ``(lam0, x*, p)`` at ``value``;
    ``guess`` of the other two, in that order. ``x*`` is kept inside ``(0, 0.999/beta)``, and
    ``lam0 >= 1e-6`` at fixed ``p``; a pressure unknown has the typical size ``min(1, |p|)``."""
    xb = 1.0 / case.beta
    lower = {0: np.array([1e-9 * xb, -np.inf]), 1: None, 2: np.array([1e-6, 1e-9 * xb])}[fix]
    upper = {0: np.array([xb * 0.999, np.inf]), 1: None, 2: np.array([np.inf, xb * 0.999])}[fix]
    typ = None if fix == 2 else typ_p(guess, 1)

    def fun(z):
        u = np.insert(z, fix, value)
        return clamp(_shot(case, settings.n, u[0], u[1], u[2]))

    kinds = [kd for j, kd in enumerate((STRETCH, EXTENT, PRESSURE)) if j != fix]
    p = value if fix == 2 else float(guess[1])
    r = solve(fun, guess, settings, f"frictionless state {UNKNOWNS[fix]}={value:.6g}", case,
              lower, upper, typ, low_tension_scales(case, guess, kinds, p))
    u = np.insert(r.z, fix, value)
    return _state(case, settings, u[0], u[1], value if fix == 2 else u[2], r.iterations,
                  r.residual)


def _between(case, settings, a: FrictionlessState, b: FrictionlessState, p):
    """The state at pressure ``p`` between the path states ``a`` and ``b``: Newton at fixed ``p``
    from the interpolated guess, or, where that fails (``p`` near a maximum of the path), the
    Illinois iteration on ``x*`` in its bracket with states at fixed ``x*``, to ``|p(x*) - p| <=
    tol`` (:func:`~.free_zone.pressure_tol`). The state returned carries ``p`` exactly."""
    f = (p - a.p) / (b.p - a.p) if b.p != a.p else 0.5
    sa, sb = a.x_star, b.x_star
    try:
        st = solve_fixed(case, settings, 2, p, (a.lam0 + f * (b.lam0 - a.lam0), sa + f * (sb - sa)))
        return st._replace(contact_stress=-float(p))
    except RigidError as err:
        if err.reason is not None:
            raise
    g = {"z": (a.lam0 + f * (b.lam0 - a.lam0), a.p + f * (b.p - a.p))}

    def gap(sv):
        st = solve_fixed(case, settings, 1, sv, g["z"])
        g["z"] = (st.lam0, st.p)
        return st.p - p, st

    tol = pressure_tol(case, p)
    _, st = find_root(gap, sa, sb, a.p - p, b.p - p, tol)
    if st is None or abs(st.p - p) > 10.0 * tol:
        raise RigidError(f"{case.describe()}: frictionless state p={p:.6g}: no root of "
                         f"p(x_star) = {p:.6g} found in x_star in [{sa:.6g}, {sb:.6g}]")
    return st._replace(p=float(p), contact_stress=-float(p))


def fric_profile(case, settings, fs) -> Profile:
    lam0 = fs.lam0
    return grid_profile(case, settings, fs.p, fs.x_star,
                        lambda x: (lam0 * x, np.full_like(x, lam0)), (fs.rho_star, lam0, 0.0))


def frictionless_path(case, settings, onset: State, pressures, p_end, path_step=0.02):
    """The rigid frictionless contact path from the onset to ``p_end``: ``[(state, kind,
    profile)]`` in path order (``Kind.PATH`` steps, ``Kind.LISTED`` at the first crossing of each
    listed pressure above the onset; the last entry is the state at ``p_end``; ``profile`` on the
    material grid, built as each state is accepted, which stops the path where the free part
    would cross the substrate plane): :func:`membrane_contact.continuation.trace` of
    :class:`RigidFrictionlessPath`. Stops: ``pressure_maximum`` once ``lam0`` passes
    ``LAM_LIMIT`` or the path, past its maximum, cannot be followed further; ``contact_at_edge``
    at ``x* >= 1/beta - 2/(beta n)``; else the reason of the last state.
    """
    model = RigidFrictionlessPath(case, settings, onset, path_step)
    pts = continuation.trace(model, [q for q in pressures if q > onset.p], p_end,
                             ds=min(0.03, path_step), ds_max=path_step, profiles=True)
    return [(pp.state, pp.kind, pp.profile) for pp in pts]


class RigidFrictionlessPath:
    """The rigid frictionless contact path as a path model of
    :func:`membrane_contact.continuation.trace`: unknowns ``(lam0, x*, p)``, states
    :class:`FrictionlessState`, starting at the onset (``x* = 0``) with a first step at fixed
    ``x* = path_step / beta``."""

    unknowns = UNKNOWNS
    onset_height = None  # the path starts at the onset

    def __init__(self, case, settings, onset: State, path_step: float):
        self.case, self.settings, self.onset, self.path_step = case, settings, onset, path_step
        self.n, self.xb = settings.n, 1.0 / case.beta
        self.path_scale = self.xb
        self.where = f"{case.describe()}: frictionless inflation"

    @staticmethod
    def vector(st) -> np.ndarray:
        return np.array([st.lam0, st.x_star, st.p])

    def profile(self, st) -> Profile:
        return onset_profile(self.case, self.settings, self.onset) if st.x_star == 0.0 else \
            fric_profile(self.case, self.settings, st)

    def path_start(self, pressures):
        """The onset (as a contact state of zero extent) and the first state, at fixed
        ``x* = path_step / beta`` (a failed step halved from the onset)."""
        case, settings, on = self.case, self.settings, self.onset
        start = FrictionlessState(on.p, on.lam0, 0.0, 0.0, case.l, -on.p, math.nan,
                                  on.iterations, on.residual)
        hist = [(0.0, np.array([on.lam0, on.p]))]

        def why(a, b, err):
            return stopped(f"{self.where} from x*={a:.6g} to x*={b:.6g}",
                           lambda: self.profile(start), "the contact onset", err)

        cur = adaptive_step(lambda xs, g: solve_fixed(case, settings, 1, xs, g),
                            lambda xs: secant(hist, xs), 0.0, self.path_step * self.xb,
                            lambda xs, fs: hist.append((xs, np.array([fs.lam0, fs.p]))),
                            STEP_FLOOR * self.xb, why)
        return [], start, cur

    def solve_at(self, i: int, value: float, guess) -> FrictionlessState:
        """The state with the unknown ``i`` of ``(lam0, x*, p)`` fixed at ``value``."""
        return solve_fixed(self.case, self.settings, i, value,
                           tuple(g for j, g in enumerate(guess) if j != i))

    def solve_between(self, p, guess, a, b) -> FrictionlessState:
        return _between(self.case, self.settings, a, b, p)

    def admit(self, st, p_max: float, targets) -> None:
        """The path stops at the clamp (``contact_at_edge``, or ``pressure_maximum`` if the
        pressure has fallen since its maximum) and once ``lam0 > LAM_LIMIT``."""
        xb = self.xb
        if st.x_star >= xb - 2.0 * xb / self.n:
            if targets[0] > p_max and st.p < (1.0 - 1e-3) * p_max:
                raise self.maximum_stop(st, p_max, targets, "the clamp")
            raise rigid_stop(CLAMPED_EDGE, self.where, f"x*={st.x_star:.6g} "
                             f"(rho*={st.rho_star:.6g}) at p={st.p:.6g}, before "
                             f"p={targets[0]:.6g}")
        if st.lam0 > LAM_LIMIT:
            raise self.maximum_stop(st, p_max, targets, f"lam0 > {LAM_LIMIT:g}")

    def maximum_stop(self, st, p_max, targets, what):
        how = (f"followed beyond it to {what}" if st.p < p_max else
               f"the highest pressure of the path followed up to {what}")
        return rigid_stop(PRESSURE_MAXIMUM, self.where,
                          f"p={targets[0]:.6g} is not reached on the frictionless contact path "
                          f"(maximum p={p_max:.6g}; {how} at p={st.p:.6g}, x*={st.x_star:.6g}, "
                          f"lam0={st.lam0:.6g}); lower it below the maximum")

    # nothing of the stiff-substrate rules: the rigid zone has no penetration
    def natural_parameters(self, order, z_prev, z_cur):
        return order

    def bounded_predictor(self, z_cur, step, f, guess):
        return None

    def numerical_limit(self, cur, err):
        return err

    def discard_last(self) -> None:
        pass


def frictionless_state(case, settings, p, guess=None) -> FrictionlessState | State:
    """Rigid frictionless equilibrium at pressure ``p``; ``guess = (lam0, x*)``.

    Below the onset pressure the membrane does not touch: the free state is returned. With
    no guess the contact path is followed from the onset to the first crossing of ``p``
    (:func:`frictionless_path`; a :class:`RigidError` with its reason where it stops first).
    """
    if guess is not None:
        return solve_fixed(case, settings, 2, p, guess)
    on = continuation.onset_state(case, settings)
    if p <= on.p:
        return continuation.free_path(case, settings, [p], p)[1][-1].state
    return frictionless_path(case, settings, on, [p], p)[-1][0]
