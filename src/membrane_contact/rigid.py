r"""The rigid substrate as an exact model (``k = inf``): frictionless and adhesive contact.

``Case(k=math.inf)`` (``k: .inf`` in the configuration) is a rigid flat substrate at height ``l``:
``eta = l`` on the contact zone ``[0, x*]``; the substrate supplies whatever normal reaction (and,
with no slip, tangential traction) equilibrium asks and stores no energy. The derivations are in
docs/physics.md, 'Rigid substrate' (the flat zone, 'Rigid frictionless contact' and 'Rigid
adhesive contact'; the edge, 'Rigid edge conditions'; the unknowns of each state, 'Unknowns of the
rigid states'), 'G on a rigid substrate' (the closed-form :func:`edge_G`) and 'The Winkler edge
layer and the limit of G' (:func:`winkler_edge_limit`). In short:

* frictionless: the zone is stretched uniformly, ``rho = lam0 x``; the free zone leaves the plane
  tangentially (``th^+ = 0``, ``lam1`` continuous); state unknowns ``(lam0, x*)`` at fixed ``p``;
* adhesive inflation: ``rho = r(x)`` (the locked map) and the advancing edge is smooth as well, so
  the history is the scalar ODE ``dr/dx* = s(x*, r)`` (:func:`adhesive_inflation`, RK4 in ``x*``,
  a cubic Hermite locked map); unknowns ``(s, p)`` at an edge;
* fixed zone (deflation, peeling, :class:`RigidLockedZone`): the outer slope ``th^+`` is free;
  unknowns ``(lam1^+, th^+)``; the edge ring carries the line force ``-t1^+ sin th^+``
  (``edge_line_force``, tensile > 0), and ``G`` has the closed form of :func:`edge_G`;
* the pole height is ``t0 = l`` in every contact state, and ``sigma = -p`` on the zone.

The free membrane (no contact, up to the onset) is the same at any ``k``: it is the free path of
:mod:`membrane_contact.continuation`. Here only the contact zones and their free parts are
integrated: RK4 in ``u = x^2`` on ``(lam2, eta, lam1, T = th/x)`` plus the energy, on ``n``
uniform cells of ``[x*, 1/beta]`` (smooth in ``x*``, as energy differences need), with a graded
entry from the edge (steps ``H <= EDGE_GRADE u``: the free zone of a small zone varies on the
scale ``x*`` itself). Each state is a small Newton (:func:`_newton`: forward-difference
Jacobian, backtracking, accepted at ``residual_tol`` or at its round-off floor,
:func:`membrane_contact.newton.at_roundoff`). The frictionless contact path is followed by
pseudo-arclength in ``(lam0, x*, p)``, which passes maxima of ``p`` and turning points of
``x*``; a listed pressure is landed on by Newton at fixed ``p`` or by Illinois on the path
parameter.

Why a run stops (docs/physics.md, 'Physical stops and reason codes'): ``pressure_maximum`` (a
listed pressure above the path's maximum; ``lam0 > continuation.LAM_LIMIT``),
``compressive_stress``, ``meridian_axis`` (a stretch at the axis; at a held edge the meridian
folding back, ``rho'(x*+) = lam1^+ cos th^+ -> 0``, or the free part rising above the plane,
``th^+ > 0`` or ``eta > l`` on the free zone), ``contact_at_edge`` (the zone reaches the clamp).
A state that fails numerically is retried at half the step down to
:data:`~membrane_contact.fixed_zone.STEP_FLOOR` of the run's scale; only there does the run stop,
with the physical reason of its last converged state or the numerical error.

Through the public API: ``inflate`` (frictionless, adhesive) runs the free path and then
:func:`inflation_run` here; ``deflate`` and ``peel_sweep`` drive :class:`RigidLockedZone`, this
substrate's locked-zone model, through the stage drivers of :mod:`membrane_contact.fixed_zone`.
The datasets have the schema of every run (README, "The rigid substrate (k = inf)", with the
measured approach ``k -> inf`` of the Winkler model).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from . import continuation
from .continuation import LAM_LIMIT, physical_stop
from .continuation import adaptive_step as _adaptive, secant as _secant
from .fixed_zone import STEP_FLOOR, Edge, FixedState, Step, advance, substeps
from .jit import njit
from .newton import at_roundoff
from .locked import rk4_free
from .physics import dw_dlam1, strain_energy, stress_resultants
from .solvers import MembraneSolver
from .types import (AXIS, CLAMPED_EDGE, PRESSURE_MAXIMUM, ContactRun, Kind, Profile, SolveError,
                    State, stop)

__all__ = [
    "RigidError", "FrictionlessState", "EdgeState", "FixedZoneState",
    "InflationState", "RigidLockedMap", "AdhesiveInflation", "onset_state",
    "frictionless_state", "adhesive_inflation", "fixed_zone_state", "adhesive_deflation",
    "edge_G", "RigidLockedZone", "winkler_edge_limit", "free_zone_profile", "is_rigid",
    "frictionless_path", "edge_at_pressure", "edge_slope", "STEP_FLOOR", "EDGE_GRADE",
]

OK, BREAKDOWN = 0, 1
_REASON = {BREAKDOWN: "the integration breaks down (lam1 <= 0, lam2 <= 0 or a non-finite state)"}


class RigidError(SolveError):
    """A rigid-substrate state failed or a rigid run stopped (a
    :class:`~membrane_contact.types.SolveError`, so callers of the API catch one type). The
    message names the case and the load step; ``reason`` is the physical reason code of
    :data:`membrane_contact.types.REASONS` (module docstring, "Admissibility and why a run
    stops") or ``None`` for a numerical failure."""


def _stop(reason: str, where: str, detail: str) -> RigidError:
    """:func:`membrane_contact.types.stop` as a :class:`RigidError`."""
    return RigidError(stop(reason, where, detail).args[0], reason)


def is_rigid(case) -> bool:
    """True for the rigid substrate ``k = inf``."""
    return math.isinf(float(case.k))


def _describe(case) -> str:
    return case.describe()


# ----------------------------------------------------------------------------------------------
# compiled free-zone integration in u = x^2 (the RK4 step of every free zone with its energy,
# locked.rk4_free; here the grid of n uniform cells of [x*, 1/beta] and the graded entry)


@njit(cache=True)
def _check(x, z0, z2, z3, alpha):
    """Status of a node: ``BREAKDOWN`` for ``lam2 <= 0``, ``lam1 <= 0`` or a non-finite state
    (``th`` itself is free: a meridian past the vertical is a physical state)."""
    if not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z0) and math.isfinite(z2)
            and math.isfinite(z3)):
        return BREAKDOWN
    return OK


@njit(cache=True)
def shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out, grade=1.0):
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` through the
    increasing ``nodes`` (all ``> xa``; the last is the end).

    ``out`` is ``(len(nodes) + 1, 5)`` (filled with ``x, rho, eta, lam1, th`` at ``xa`` and the
    nodes) or ``(0, 5)``. Returns ``status, rho(end), eta(end), Pi_free, x_fail``.
    """
    u = xa * xa
    pi = 0.0
    store = out.shape[0] > 0
    st = _check(xa, z0, z2, z3, alpha)
    if st != OK:
        return st, 0.0, 0.0, 0.0, xa
    if store:
        out[0, 0] = xa
        out[0, 1] = xa * z0
        out[0, 2] = z1
        out[0, 3] = z2
        out[0, 4] = xa * z3
    xe = xa
    for i in range(nodes.shape[0]):
        xe = nodes[i]
        ue = xe * xe
        for _ in range(200):
            if u >= ue:
                break
            H = ue - u
            if H > grade * u:
                H = grade * u
            y0, y1, y2, y3, dpi = rk4_free(u, H, z0, z1, z2, z3, p, alpha, 0.0, 0.0)
            if not (y0 > 0.0 and y2 > 0.0 and math.isfinite(y1) and math.isfinite(y3)):
                return BREAKDOWN, 0.0, 0.0, 0.0, math.sqrt(u)
            z0, z1, z2, z3 = y0, y1, y2, y3
            pi += dpi
            u = u + H
            if abs(u - ue) < 1e-14 * ue:
                u = ue
        st = _check(xe, z0, z2, z3, alpha)
        if st != OK:
            return st, 0.0, 0.0, 0.0, xe
        if store:
            out[i + 1, 0] = xe
            out[i + 1, 1] = xe * z0
            out[i + 1, 2] = z1
            out[i + 1, 3] = z2
            out[i + 1, 4] = xe * z3
    return OK, xe * z0, z1, pi, xe


@njit(cache=True)
def shoot_free(xa, z0, z1, z2, z3, p, alpha, beta, n, out, grade=1.0):
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` to ``1/beta``.

    ``n`` uniform cells in ``x`` (:func:`shoot_nodes`); ``out`` is ``(n + 1, 5)`` (filled with
    ``x, rho, eta, lam1, th`` at the nodes) or ``(0, 5)``. Returns ``status, rho(1/beta),
    eta(1/beta), Pi_free, x_fail``.
    """
    xb = 1.0 / beta
    hx = (xb - xa) / n
    nodes = np.empty(n)
    for i in range(1, n + 1):
        nodes[i - 1] = xb if i == n else xa + i * hx
    return shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out, grade)


# ----------------------------------------------------------------------------------------------
# small named results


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


class EdgeState(NamedTuple):
    """Edge quantities at ``x*`` (contact side ``-``, free side ``+``)."""
    x_star: float
    rho_star: float
    lam2: float
    lam1_minus: float
    lam1_plus: float
    th_plus: float
    w_minus: float
    w_plus: float
    t1_plus: float
    V_plus: float        # vertical membrane force per radian on the free side, x W1 sin th
    line_force: float    # substrate line force per unit edge length, tensile > 0: -t1 sin th


class FixedZoneState(NamedTuple):
    """A state with the locked zone ``[0, x*]`` fixed (deflation, peeling)."""
    p: float
    x_star: float
    rho_star: float
    lam1_plus: float
    th_plus: float
    t0: float
    Pi: float
    G: float
    edge: EdgeState
    iterations: int
    residual: float
    status: str = "ok"


class InflationState(NamedTuple):
    """An adhesive inflation state (no contact: ``x_star = 0``, ``t0 < l``)."""
    p: float
    x_star: float
    rho_star: float
    s: float            # rho'(x*) on both sides (= r'(x*)); lam0 for a free state
    t0: float
    kind: str           # "free", "onset", "contact"


# ----------------------------------------------------------------------------------------------
# numerical set-up, Newton, adaptive steps


TH_CROSS = 1e-8  #: th+ above this at a held edge: the free part rises above the plane


def _num(settings):
    """``(n, x0_frac, residual tolerance, Newton iterations)`` of the :class:`Settings`."""
    return settings.n, settings.x0_frac, settings.residual_tol, settings.newton_max_iter


def _newton(fun, z, tol, max_iter, what, case, lower=None, upper=None, typ=None):
    """Damped Newton on ``fun(z) -> (status, r)`` (as many residuals as unknowns, 2 or 3).

    Forward-difference Jacobian (step ``1e-7 max(typ_j, |z_j|)``, ``typ`` the unknowns' typical
    sizes, default 1: a pressure unknown passes ``min(1, |p|)``, so that the pressure ``~1e-7`` of
    a barely inflated sheet at ``beta = 1`` is not stepped by more than itself; backward where
    the forward shot breaks down), a backtracking line search on the residual max-norm. Accepted when the
    max-norm is below ``tol`` or, when the line search can lower it no further or the iterations
    run out, at the round-off floor of the problem (:func:`membrane_contact.newton.at_roundoff`).
    Returns ``(z, iterations, residual)``; a :class:`RigidError` without reason (a numerical
    failure) otherwise.
    """
    z = np.array(z, dtype=float)
    m = z.size
    typ = np.ones(m) if typ is None else np.asarray(typ, dtype=float)
    st, r = fun(z)
    where = f"{_describe(case)}: {what}"
    if st != OK:
        raise RigidError(f"{where}: the shot from the initial guess {z} fails ({_REASON[st]})")
    res = float(np.max(np.abs(r)))
    J = None
    note = "iteration limit"
    it = 0
    for it in range(max_iter + 1):
        if res < tol:
            return z, it, res
        if it == max_iter:
            break
        J = np.empty((m, m))
        for j in range(m):
            dz = 1e-7 * max(typ[j], abs(z[j]))
            zp = z.copy()
            zp[j] += dz
            stp, rp = fun(zp)
            if stp != OK:
                zp[j] -= 2 * dz
                dz = -dz
                stp, rp = fun(zp)
                if stp != OK:
                    raise RigidError(f"{where}: the shots around {z} fail ({_REASON[stp]})")
            J[:, j] = (rp - r) / dz
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            note = "singular Jacobian"
            break
        if not np.all(np.isfinite(step)):
            note = "singular Jacobian"
            break
        lam = 1.0
        for _ in range(30):
            zt = z + lam * step
            if lower is not None:
                zt = np.maximum(zt, lower)
            if upper is not None:
                zt = np.minimum(zt, upper)
            stt, rt = fun(zt)
            if stt == OK and np.max(np.abs(rt)) < (1.0 - 1e-4 * lam) * res + 1e-15:
                break
            lam *= 0.5
        else:
            if at_roundoff(J, np.ascontiguousarray(r, dtype=float), z, res, tol):
                return z, it, res
            note = "the line search finds no decrease"
            break
        z, r, res = zt, rt, float(np.max(np.abs(rt)))
    if res < tol or (J is not None and at_roundoff(J, np.ascontiguousarray(r, dtype=float), z,
                                                     res, tol)):
        return z, it, res
    raise RigidError(f"{where}: Newton stopped after {it} iterations at {z} (residual "
                     f"{res:.3g}: {note})")


def _typ_p(z, j):
    """Typical sizes of unknowns ``z`` whose entry ``j`` is a pressure: 1, and ``min(1, |p|)``
    for the pressure (floored at ``1e-12``)."""
    typ = np.ones(len(z))
    typ[j] = max(1e-12, min(1.0, abs(float(z[j]))))
    return typ


def _stopped(where, profile, step, err, edge_slope=None):
    """The physical reason a run stops at its last converged state where the next cannot be
    solved: :func:`membrane_contact.continuation.physical_stop` (compressive stress, stretch at
    the axis, fold at a held edge with outer slope ``edge_slope``) on ``profile()`` (a callable:
    the state's grid profile, at the load step ``step``), as a :class:`RigidError`; else the
    numerical error ``err`` (also where the profile itself cannot be built)."""
    try:
        prof = profile()
    except RigidError as e:
        if e.reason is not None:
            return e
        return err
    e = physical_stop(where, prof, step, err, edge_slope)
    return err if e is None else RigidError(str(e), e.reason)


_EMPTY = np.zeros((0, 5))
EDGE_GRADE = 0.1  #: graded entry from a contact edge: RK4 steps H <= EDGE_GRADE u (module docstring)


def _shoot_from(case, n, xa, rho_a, lam1_a, th_a, p, out=_EMPTY):
    """Free zone from ``x_a`` at height ``l`` with ``(rho, lam1, th)``; returns shoot_free's tuple."""
    return shoot_free(xa, rho_a / xa, case.l, lam1_a, th_a / xa, p, case.alpha, case.beta, n, out,
                      EDGE_GRADE)


def _clamp(r):
    """``(status, residual)`` of a free-zone shot: ``(rho(1/beta) - 1, eta(1/beta))``."""
    return r[0], np.array([r[1] - 1.0, r[2]])


def _illinois(f, a, b, fa, fb, tol, max_iter=80):
    """Root of ``f`` in the bracket ``[a, b]`` (``fa fb <= 0``) by the Illinois variant of regula
    falsi; ``f(x) -> (value, payload)``, stops at ``|value| <= tol``. Returns ``(x, payload)``."""
    x, pay = (a, None) if fa == 0.0 else (b, None)
    side = 0
    for _ in range(max_iter):
        x = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        fx, pay = f(x)
        if abs(fx) <= tol:
            return x, pay
        if (fx > 0) == (fb > 0):
            b, fb = x, fx
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = x, fx
            if side == 1:
                fb *= 0.5
            side = 1
    return x, pay


# ----------------------------------------------------------------------------------------------
# free states and onset


def _at_pressure_between(a, b, p, s_name, solve_p, solve_s, where):
    """The state at pressure ``p`` between the states ``a`` and ``b`` of a path (``p`` between
    their pressures; the path parameter ``s`` is the field ``s_name``: ``t0`` of a free path,
    ``x_star`` of a frictionless one; the other unknown is ``lam0``). Newton at fixed ``p``
    (``solve_p(guess of (lam0, s))``) from the interpolated guess, or, where that fails (``p``
    near a maximum of the path, where the fixed-``p`` system is singular), Illinois on ``s``
    in its bracket with states at fixed ``s`` (``solve_s(s, guess of (lam0, p))``), to
    ``|p(s) - p| <= 1e-13 max(1, |p|)``. The state returned carries ``p`` exactly."""
    f = (p - a.p) / (b.p - a.p) if b.p != a.p else 0.5
    sa, sb = getattr(a, s_name), getattr(b, s_name)
    try:
        return solve_p((a.lam0 + f * (b.lam0 - a.lam0), sa + f * (sb - sa)))
    except RigidError as err:
        if err.reason is not None:
            raise
    g = {"z": (a.lam0 + f * (b.lam0 - a.lam0), a.p + f * (b.p - a.p))}

    def gap(sv):
        st = solve_s(sv, g["z"])
        g["z"] = (st.lam0, st.p)
        return st.p - p, st

    tol = 1e-13 * max(1.0, abs(p))
    _, st = _illinois(gap, sa, sb, a.p - p, b.p - p, tol)
    if st is None or abs(st.p - p) > 10.0 * tol:
        raise RigidError(f"{where}: no root of p({s_name}) = {p:.6g} found in {s_name} in "
                         f"[{sa:.6g}, {sb:.6g}]")
    return st._replace(p=float(p))


def onset_state(case, settings) -> State:
    """The contact onset: the free membrane whose pole touches the plane (``t0 = l``; the free
    membrane does not see the substrate, :func:`membrane_contact.continuation.onset_state`)."""
    return continuation.onset_state(case, settings)


def _onset_profile(case, settings, on: State) -> Profile:
    """The profile of the onset (a free state) on the material grid."""
    return MembraneSolver(replace(case, contact="none"), settings).profile(on)


# ----------------------------------------------------------------------------------------------
# frictionless


def _fric_shot(case, n, lam0, xs, p, out=_EMPTY):
    """The free zone of a frictionless state: it leaves the flat zone ``rho = lam0 x`` at ``x*``
    tangentially (``th^+ = 0``, ``lam1`` continuous)."""
    return _shoot_from(case, n, xs, lam0 * xs, lam0, 0.0, p, out)


def _fric_state(case, settings, lam0, xs, p, it, res) -> FrictionlessState:
    n = _num(settings)[0]
    r = _fric_shot(case, n, lam0, xs, p)
    Pi = strain_energy(lam0, lam0, case.alpha) * 0.5 * xs * xs + r[3]
    return FrictionlessState(float(p), float(lam0), float(xs), float(lam0 * xs), case.l,
                             -float(p), float(Pi), it, res)


def _fric_at_p(case, settings, p, guess) -> FrictionlessState:
    """Frictionless state at pressure ``p``: unknowns ``(lam0, x*)``, ``guess`` of them."""
    n, _, tol, mi = _num(settings)
    xb = 1.0 / case.beta
    z, it, res = _newton(lambda z: _clamp(_fric_shot(case, n, z[0], z[1], p)), guess, tol, mi,
                         f"frictionless state p={p:.6g}", case,
                         lower=np.array([1e-6, 1e-9 * xb]), upper=np.array([np.inf, xb * 0.999]))
    return _fric_state(case, settings, z[0], z[1], p, it, res)


def _fric_at_x(case, settings, xs, guess):
    """Frictionless state with the edge at ``x*``: unknowns ``(lam0, p)``."""
    n, _, tol, mi = _num(settings)
    z, it, res = _newton(lambda z: _clamp(_fric_shot(case, n, z[0], xs, z[1])), guess, tol, mi,
                         f"frictionless state x*={xs:.6g}", case, typ=_typ_p(guess, 1))
    return _fric_state(case, settings, z[0], xs, z[1], it, res)


def _fric_at_lam0(case, settings, lam0, guess):
    """Frictionless state with the pole stretch ``lam0``: unknowns ``(x*, p)``."""
    n, _, tol, mi = _num(settings)
    xb = 1.0 / case.beta
    z, it, res = _newton(lambda z: _clamp(_fric_shot(case, n, lam0, z[0], z[1])), guess, tol, mi,
                         f"frictionless state lam0={lam0:.6g}", case, typ=_typ_p(guess, 1),
                         lower=np.array([1e-9 * xb, -np.inf]),
                         upper=np.array([xb * 0.999, np.inf]))
    return _fric_state(case, settings, lam0, z[0], z[1], it, res)


def _fric_between(case, settings, a: FrictionlessState, b: FrictionlessState, p):
    """The frictionless state at ``p`` between the path states ``a`` and ``b``
    (:func:`_at_pressure_between` in ``x*``)."""
    st = _at_pressure_between(
        a, b, p, "x_star", lambda g: _fric_at_p(case, settings, p, g),
        lambda xs, g: _fric_at_x(case, settings, xs, g),
        f"{_describe(case)}: frictionless state p={p:.6g}")
    return st._replace(contact_stress=-float(p))


def _fric_profile(case, settings, fs):
    lam0 = fs.lam0
    return _profile(case, settings, fs.p, case.l, fs.x_star,
                    lambda x: (lam0 * x, np.full_like(x, lam0)), (fs.rho_star, lam0, 0.0))


def frictionless_path(case, settings, onset: State, pressures, p_end, path_step=0.02):
    """The rigid frictionless contact path from the onset to ``p_end``: ``[(state, kind,
    profile)]`` in path order (``Kind.PATH`` steps, ``Kind.LISTED`` at the first crossing of each
    listed pressure above the onset; the last entry is the state at ``p_end``; ``profile`` on the
    material grid, built as each state is accepted, which stops the path where the free part
    would cross the substrate plane).

    The continuation of every load path (:func:`membrane_contact.continuation.trace`) on the
    unknowns ``(lam0, x*, p)`` of :class:`RigidFrictionlessPath`: natural-parameter switching
    between ``x*`` and ``p`` (in the plane of ``x* beta`` and ``p/p_end``) and the pole stretch,
    which passes maxima of ``p`` and turning points of ``x*``. Stops (module docstring):
    ``pressure_maximum`` once ``lam0`` passes ``LAM_LIMIT`` or the path, past its maximum,
    cannot be followed further; ``contact_at_edge`` at ``x* >= 1/beta - 2/(beta n)``; else the
    reason of the last state.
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

    unknowns = ("lam0", "x*", "p")
    onset_height = None  # the path starts at the onset

    def __init__(self, case, settings, onset: State, path_step: float):
        self.case, self.settings, self.onset, self.path_step = case, settings, onset, path_step
        self.n, self.xb = _num(settings)[0], 1.0 / case.beta
        self.path_scale = self.xb
        self.where = f"{_describe(case)}: frictionless inflation"

    @staticmethod
    def vector(st) -> np.ndarray:
        return np.array([st.lam0, st.x_star, st.p])

    def profile(self, st) -> Profile:
        return _onset_profile(self.case, self.settings, self.onset) if st.x_star == 0.0 else \
            _fric_profile(self.case, self.settings, st)

    def path_start(self, pressures):
        """The onset (as a contact state of zero extent) and the first state, at fixed
        ``x* = path_step / beta`` (a failed step halved from the onset)."""
        case, settings, on = self.case, self.settings, self.onset
        start = FrictionlessState(on.p, on.lam0, 0.0, 0.0, case.l, -on.p, math.nan,
                                  on.iterations, on.residual)
        hist = [(0.0, np.array([on.lam0, on.p]))]

        def why(a, b, err):
            return _stopped(f"{self.where} from x*={a:.6g} to x*={b:.6g}",
                            lambda: self.profile(start), "the contact onset", err)

        cur = _adaptive(lambda xs, g: _fric_at_x(case, settings, xs, g),
                        lambda xs: _secant(hist, xs), 0.0, self.path_step * self.xb,
                        lambda xs, fs: hist.append((xs, np.array([fs.lam0, fs.p]))),
                        STEP_FLOOR * self.xb, why)
        return [], start, cur

    def solve_at(self, i: int, value: float, guess) -> FrictionlessState:
        """The state with the unknown ``i`` of ``(lam0, x*, p)`` fixed at ``value``."""
        if i == 2:
            return _fric_at_p(self.case, self.settings, value, (guess[0], guess[1]))
        if i == 1:
            return _fric_at_x(self.case, self.settings, value, (guess[0], guess[2]))
        return _fric_at_lam0(self.case, self.settings, value, (guess[1], guess[2]))

    def solve_between(self, p, guess, a, b) -> FrictionlessState:
        return _fric_between(self.case, self.settings, a, b, p)

    def admit(self, st, p_max: float, targets) -> None:
        """The path stops at the clamp (``contact_at_edge``, or ``pressure_maximum`` if the
        pressure has fallen since its maximum) and once ``lam0 > LAM_LIMIT``."""
        xb = self.xb
        if st.x_star >= xb - 2.0 * xb / self.n:
            if targets[0] > p_max and st.p < (1.0 - 1e-3) * p_max:
                raise self.maximum_stop(st, p_max, targets, "the clamp")
            raise _stop(CLAMPED_EDGE, self.where, f"x*={st.x_star:.6g} (rho*={st.rho_star:.6g}) "
                                                  f"at p={st.p:.6g}, before p={targets[0]:.6g}")
        if st.lam0 > LAM_LIMIT:
            raise self.maximum_stop(st, p_max, targets, f"lam0 > {LAM_LIMIT:g}")

    def maximum_stop(self, st, p_max, targets, what):
        how = (f"followed beyond it to {what}" if st.p < p_max else
               f"the highest pressure of the path followed up to {what}")
        return _stop(PRESSURE_MAXIMUM, self.where,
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
        return _fric_at_p(case, settings, p, guess)
    on = onset_state(case, settings)
    if p <= on.p:
        return continuation.free_path(case, settings, [p], p)[1][-1].state
    return frictionless_path(case, settings, on, [p], p)[-1][0]


# ----------------------------------------------------------------------------------------------
# the locked map


@dataclass
class RigidLockedMap:
    """Locked positions ``r(x)`` on ``[0, x_end]``: cubic Hermite through ``(x_j, r_j, s_j)``."""

    case: object
    settings: object
    x: np.ndarray
    r: np.ndarray
    s: np.ndarray

    def __post_init__(self):
        self.x, self.r, self.s = (np.asarray(a, dtype=float) for a in (self.x, self.r, self.s))

    @property
    def x_end(self) -> float:
        return float(self.x[-1])

    # the names the run datasets store (runs._steps_dataset: lock_x, lock_s, rho_lock, lock_h)
    @property
    def nodes_x(self) -> list:
        return self.x.tolist()

    @property
    def nodes_s(self) -> list:
        return self.s.tolist()

    @property
    def h(self) -> float:
        """Step of the edge march (the last node may be closer: the end state)."""
        return float(self.x[1] - self.x[0]) if len(self.x) > 2 else float(self.x[-1])

    @classmethod
    def from_dataset(cls, ds, case, settings) -> "RigidLockedMap":
        """The locked map an adhesive rigid inflation dataset stores (its nodes ``lock_x``,
        ``rho_lock``, ``lock_s``: the Hermite data itself, so the rebuilt map is the same)."""
        return cls(case, settings, ds["lock_x"].values, ds["rho_lock"].values, ds["lock_s"].values)

    def _eval(self, x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        i = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, len(self.x) - 2)
        x0, x1 = self.x[i], self.x[i + 1]
        h = x1 - x0
        t = (x - x0) / h
        r0, r1, s0, s1 = self.r[i], self.r[i + 1], self.s[i] * h, self.s[i + 1] * h
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, \
            t**3 - t**2
        d00, d10, d01, d11 = 6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, \
            3 * t**2 - 2 * t
        return (h00 * r0 + h10 * s0 + h01 * r1 + h11 * s1,
                (d00 * r0 + d10 * s0 + d01 * r1 + d11 * s1) / h)

    def __call__(self, x):
        return self._eval(x)[0]

    def slope(self, x):
        return self._eval(x)[1]

    def energy(self, a: float, b: float) -> float:
        """``int_a^b w(r', r/x) x dx`` (Gauss-Legendre, 6 points on each piece between nodes)."""
        if b <= a:
            return 0.0
        cuts = np.concatenate([[a], self.x[(self.x > a) & (self.x < b)], [b]])
        g, wg = np.polynomial.legendre.leggauss(6)
        tot = 0.0
        alpha = float(self.case.alpha)
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            xx = 0.5 * (hi + lo) + 0.5 * (hi - lo) * g
            rr, ss = self._eval(xx)
            ww = np.array([strain_energy(s_, r_ / x_, alpha) for s_, r_, x_ in zip(ss, rr, xx)])
            tot += 0.5 * (hi - lo) * float(np.sum(wg * ww * xx))
        return tot

    def check_admissible(self):
        """Raise (``meridian_axis``) if the locked map folds (``r' <= 0``). Its stresses are those
        of the inflation states that locked it (tensile or flagged there, ``t_min``): not
        checked here."""
        xx = np.linspace(0, self.x_end, 4 * len(self.x) + 1)[1:]
        ss = self._eval(xx)[1]
        if np.any(ss <= 0):
            i = int(np.argmin(ss))
            raise _stop(AXIS, f"{_describe(self.case)}: locked zone",
                        f"r' = {ss[i]:.3g} <= 0 at x={xx[i]:.4g}")


# ----------------------------------------------------------------------------------------------
# adhesive inflation: the history ODE dr/dx* = S(x*, r)


@dataclass
class AdhesiveInflation:
    """Result of :func:`adhesive_inflation`."""

    case: object
    settings: object
    p_onset: float
    lam0_onset: float
    p_end: float
    locked_map: RigidLockedMap
    nodes_p: np.ndarray          # pressure at the locked-map nodes
    states: list = field(default_factory=list)   # InflationState at the listed pressures
    status: str = "ok"

    @property
    def x_end(self) -> float:
        return self.locked_map.x_end

    @property
    def end(self) -> InflationState:
        lm = self.locked_map
        return InflationState(self.p_end, lm.x_end, float(lm.r[-1]), float(lm.s[-1]),
                              float(self.case.l), "contact")


def inflation_slope(case, settings, x_star, r_star, guess):
    """``(s, p) = S(x*, r)``: the adhesive inflation state with the edge at ``x*`` (``th^+ = 0``,
    ``rho'`` continuous) and ``rho(x*) = r``; ``guess = (s, p)``."""
    n, _, tol, mi = _num(settings)
    z, it, res = _newton(lambda z: _clamp(_shoot_from(case, n, x_star, r_star, z[0], 0.0, z[1])),
                         guess, tol, mi, f"adhesive inflation state x*={x_star:.6g}", case)
    return float(z[0]), float(z[1])


def edge_at_pressure(lm: RigidLockedMap, p, x_path, p_path):
    """The adhesive-inflation edge where the path first reaches ``p``: ``(x*, s)``.

    ``x_path``, ``p_path``: the edge march in march order (increasing ``x*``; ``p_path`` need not
    be monotonic, the first bracketing interval is taken). Illinois on ``x*`` in that interval,
    each value ``p(x*)`` the state :func:`inflation_slope` at ``(x*, r(x*))`` on the locked map
    (the cubic Hermite of the march nodes), to ``|p(x*) - p| <= 1e-13 max(1, |p|)``.
    """
    x_path, p_path = np.asarray(x_path, dtype=float), np.asarray(p_path, dtype=float)
    d = p_path - p
    js = np.flatnonzero(d[:-1] * d[1:] <= 0.0)
    if js.size == 0:
        raise ValueError(f"p={p} is not reached on the inflation path")
    j = int(js[0])
    if d[j + 1] == 0.0:
        return float(x_path[j + 1]), float(lm.slope(x_path[j + 1])[0])
    if d[j] == 0.0:
        return float(x_path[j]), float(lm.slope(x_path[j])[0])
    g = {"z": np.array([float(lm.slope(x_path[j + 1])[0]), p_path[j + 1]])}

    def gap(x):
        s_, p_ = inflation_slope(lm.case, lm.settings, x, float(lm(x)[0]), g["z"])
        g["z"] = np.array([s_, p_])
        return p_ - p, s_

    x, s = _illinois(gap, float(x_path[j]), float(x_path[j + 1]), float(d[j]), float(d[j + 1]),
                     1e-13 * max(1.0, abs(p)))
    return float(x), float(s)


def _edge_march(case, settings, on: State, p_end: float, hx: float):
    """The nodes ``(x*, r, s, p)`` of the rigid adhesive edge march from the onset ``on`` (steps
    of ``hx``, RK4 in ``x*`` on ``dr/dx* = s(x*, r)``, a failed step halved with the extra node
    kept) up to the first node with ``p >= p_end``; the stops of :func:`adhesive_inflation`."""
    xb = 1.0 / case.beta
    where = f"{_describe(case)}: adhesive inflation"
    X, R, S, P = [0.0], [0.0], [on.lam0], [on.p]
    g = np.array([on.lam0, on.p])

    def slope(xs, rs):
        nonlocal g
        s, p = inflation_slope(case, settings, xs, rs, g)
        g = np.array([s, p])
        return s, p

    def rk4(x1, _guess):
        """One RK4 step of ``dr/dx* = s`` from the last node to ``x1``: ``(r1, s1, p1)``."""
        nonlocal g
        x, r, k1 = X[-1], R[-1], S[-1]
        h = x1 - x
        g_in = g.copy()
        try:
            k2, _ = slope(x + 0.5 * h, r + 0.5 * h * k1)
            k3, _ = slope(x + 0.5 * h, r + 0.5 * h * k2)
            k4, _ = slope(x + h, r + h * k3)
            r1 = r + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            s1, p1 = slope(x + h, r1)
        except RigidError:
            g = g_in
            raise
        return r1, s1, p1

    def take(x1, sol):
        X.append(x1)
        R.append(sol[0])
        S.append(sol[1])
        P.append(sol[2])

    def falling():
        return p_end > max(P) and P[-1] < max(P)

    def maximum_stop(what):
        return _stop(PRESSURE_MAXIMUM, where,
                     f"p={p_end:.6g} is not reached on the adhesive inflation path (maximum "
                     f"p={max(P):.6g}; followed beyond it to {what}, p={P[-1]:.6g} at "
                     f"x*={X[-1]:.6g}); lower it below the maximum")

    def why(a, b, err):
        if falling():
            return maximum_stop("its last solvable edge step")
        def prof():
            if len(X) == 1:
                return _onset_profile(case, settings, on)
            lm_ = RigidLockedMap(case, settings, X, R, S)
            return _profile(case, settings, P[-1], case.l, X[-1], _locked_flat(lm_),
                            (R[-1], S[-1], 0.0))

        return _stopped(f"{where} from x*={a:.6g} to x*={b:.6g}", prof,
                        f"edge step {len(X) - 1} (p={P[-1]:.6g}, x*={X[-1]:.6g})", err)

    while P[-1] < p_end:
        on_grid = abs(X[-1] / hx - round(X[-1] / hx)) < 1e-9
        x1 = X[-1] + hx if on_grid else math.ceil(X[-1] / hx) * hx
        if x1 >= xb * (1.0 - 1e-12):
            if falling():
                raise maximum_stop("the clamp")
            raise _stop(CLAMPED_EDGE, where, f"x*={X[-1]:.6g} at p={P[-1]:.6g}, before "
                                             f"p={p_end:.6g}")
        take(x1, _adaptive(rk4, lambda x: None, X[-1], x1, take, STEP_FLOOR * xb, why))
    return tuple(map(np.array, (X, R, S, P)))


def adhesive_inflation(case, settings, pressures=(), p_end=None, n_lock=None,
                       onset: State | None = None) -> AdhesiveInflation:
    """Rigid adhesive inflation through the listed ``pressures`` above the onset up to ``p_end``
    (``onset``: the contact onset, default :func:`onset_state`; the listed pressures below it
    are states of the free path).

    The edge is marched by RK4 in ``x*`` (``n_lock`` steps per ``1/beta``, default
    ``settings.n``; a step whose stage solves fail is retried at half the length, the extra node
    kept in the locked map); the locked map ends exactly at the state of pressure ``p_end`` (its
    first crossing). Past a maximum of ``p(x*)`` the march goes on (the path may rise again); it
    stops with ``pressure_maximum`` where it cannot (the clamp, or no solvable step) and the
    pressure has fallen, ``contact_at_edge`` at the clamp otherwise, or the reason of the last
    state (module docstring).
    """
    n, _, tol, mi = _num(settings)
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else p_end)
    if pressures and pressures[-1] > p_end:
        raise ValueError("listed pressures must be <= p_end")
    on = onset_state(case, settings) if onset is None else onset
    xb = 1.0 / case.beta
    hx = xb / int(n_lock or n)
    states = []
    if p_end <= on.p:
        raise RigidError(f"{_describe(case)}: adhesive inflation to p={p_end:.6g} ends before "
                         f"the contact onset (p_onset = {on.p:.6g}): no locked zone")
    X, R, S, P = _edge_march(case, settings, on, p_end, hx)
    lm_all = RigidLockedMap(case, settings, X, R, S)

    def state_at(p):
        xs, ss = edge_at_pressure(lm_all, p, X, P)
        return xs, float(lm_all(xs)[0]) if xs > 0 else 0.0, ss

    for p in pressures:
        if p >= on.p:
            xs, rs, ss = state_at(p) if p > on.p else (0.0, 0.0, on.lam0)
            states.append(InflationState(p, float(xs), float(rs), float(ss), float(case.l),
                                         "onset" if p == on.p else "contact"))
    xe, re, se = state_at(p_end)
    keep = X < xe - 1e-9 * hx
    lm = RigidLockedMap(case, settings, np.append(X[keep], xe), np.append(R[keep], re),
                        np.append(S[keep], se))
    lm.check_admissible()
    return AdhesiveInflation(case, settings, on.p, on.lam0, p_end, lm,
                             np.append(P[keep], p_end), states)


# ----------------------------------------------------------------------------------------------
# fixed locked zone: deflation and peeling; the energy release rate


def edge_G(alpha, x_star, rho_star, lam1_minus, lam1_plus, th_plus):
    """Closed-form energy release rate at a rigid no-slip edge (module docstring), and the edge
    quantities: returns ``(G, EdgeState)``."""
    lam2 = rho_star / x_star
    wm = float(strain_energy(lam1_minus, lam2, alpha))
    wp = float(strain_energy(lam1_plus, lam2, alpha))
    W1p = float(dw_dlam1(lam1_plus, lam2, alpha))
    t1p = W1p / lam2
    G = (wm - wp) / (lam1_minus * lam2) + t1p * (lam1_plus / lam1_minus - math.cos(th_plus))
    V = x_star * W1p * math.sin(th_plus)
    return G, EdgeState(x_star, rho_star, lam2, lam1_minus, lam1_plus, th_plus, wm, wp, t1p, V,
                        -t1p * math.sin(th_plus))


def winkler_edge_limit(alpha, edge: EdgeState, G: float):
    """The ``k -> inf`` limit of the Winkler edge of a fixed-zone state (module docstring,
    "The Winkler edge layer"): ``(th_minus, lam1_minus, G_winkler)``, from ``V`` continuity
    ``x W1(r'/cos th^-, lam2) sin th^- = V^+`` and ``G_winkler = G cos th^-``."""
    x, lam2, rp, V = edge.x_star, edge.lam2, edge.lam1_minus, edge.V_plus
    f = lambda t: x * float(dw_dlam1(rp / math.cos(t), lam2, alpha)) * math.sin(t) - V
    lo, hi = (-0.5 * math.pi + 1e-9, 0.0) if V < 0 else (0.0, 0.5 * math.pi - 1e-9)
    if V == 0.0:
        return 0.0, rp, G
    for _ in range(200):  # bisection: f increases with t wherever the meridian is in tension
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    th = 0.5 * (lo + hi)
    return th, rp / math.cos(th), G * math.cos(th)


def _fixed_fun(lm, n, xe, re, p):
    case = lm.case
    return lambda z: _clamp(_shoot_from(case, n, xe, re, z[0], z[1], p))


def fixed_zone_state(locked_map: RigidLockedMap, p, guess, x_edge=None) -> FixedZoneState:
    """Equilibrium at pressure ``p`` with the locked zone ``[0, x_edge]`` (default: all of it).

    ``guess = (lam1^+, th^+)`` (the end of inflation: ``(s_end, 0)``). ``th^+`` is free in
    ``[-pi, pi]``: a solution may be folded (``rho'(x*+) = lam1^+ cos th^+ <= 0``) or rise above
    the plane (``th^+ > 0``); the runs stop there (:meth:`RigidLockedZone.admissible`).
    """
    lm = locked_map
    case = lm.case
    n, _, tol, mi = _num(lm.settings)
    xe = lm.x_end if x_edge is None else float(x_edge)
    if not 0.0 < xe <= lm.x_end * (1 + 1e-12):
        raise ValueError(f"x_edge={xe} outside the locked zone (0, {lm.x_end}]")
    re, sm = float(lm(xe)[0]), float(lm.slope(xe)[0])
    z, it, res = _newton(_fixed_fun(lm, n, xe, re, p), guess, tol, mi,
                         f"fixed-zone state p={p:.6g} x*={xe:.6g}", case,
                         lower=np.array([1e-6, -math.pi]), upper=np.array([np.inf, math.pi]))
    lam1p, thp = float(z[0]), float(z[1])
    r = _shoot_from(case, n, xe, re, lam1p, thp, p)
    Pi = lm.energy(0.0, xe) + r[3]
    G, edge = edge_G(case.alpha, xe, re, sm, lam1p, thp)
    return FixedZoneState(float(p), xe, re, lam1p, thp, float(case.l), float(Pi), G, edge, it,
                          res)


def _z(st: FixedZoneState):
    return np.array([st.lam1_plus, st.th_plus])


def edge_slope(st: FixedZoneState) -> float:
    """``rho'(x*+) = lam1^+ cos th^+``: the outer slope at a held edge (``<= 0``: folded)."""
    return st.lam1_plus * math.cos(st.th_plus)


def _fixed_profile(lm, st):
    return _profile(lm.case, lm.settings, st.p, lm.case.l, st.x_star, _locked_flat(lm),
                    (st.rho_star, st.lam1_plus, st.th_plus))


class RigidLockedZone:
    """The rigid locked-zone model (the interface of :mod:`membrane_contact.fixed_zone`): the
    locked zone ``[0, x*]`` flat on the plane at a pressure, unknowns ``z = (lam1^+, th^+)``
    (:func:`fixed_zone_state`), the closed-form edge ``G`` (:func:`edge_G`) and the edge line
    force. A state whose free side folds back at the held edge (``rho'(x*+) <= 0``) or rises above
    the plane (``th^+ > TH_CROSS``) is not admissible: the run stops there with
    ``meridian_axis`` at the parameter of the crossing (Illinois between the last good and the
    new state)."""

    line_force = True  #: the edge ring carries a line force (module docstring, "Edge conditions")

    def __init__(self, case, settings, lm: RigidLockedMap, p_inflate, p_onset, x_path, p_path):
        self.case, self.settings, self.locked_map = case, settings, lm
        self.x_end, self.p_inflate, self.p_onset = lm.x_end, float(p_inflate), float(p_onset)
        self.lam0 = float(lm.s[0])
        self._x_path, self._p_path = np.asarray(x_path), np.asarray(p_path)

    @classmethod
    def from_dataset(cls, inflation, settings, stage="peeling", name=None) -> "RigidLockedZone":
        """The model of a rigid adhesive inflation dataset (its stored locked map and path) for
        ``stage``."""
        case, lm = parent_of(inflation, settings, stage, name)
        p_onset = float(inflation.attrs["p_onset"])
        adh = inflation["x_star"].values > 0.0
        p_path = np.concatenate([[p_onset], inflation["p"].values[adh]])
        x_path = np.concatenate([[0.0], inflation["x_star"].values[adh]])
        order = np.argsort(x_path, kind="stable")  # march order
        return cls(case, settings, lm, float(inflation.attrs["p_end"]), p_onset, x_path[order],
                   p_path[order])

    @classmethod
    def from_inflation(cls, inf: "AdhesiveInflation") -> "RigidLockedZone":
        lm = inf.locked_map
        return cls(inf.case, inf.settings, lm, inf.p_end, inf.p_onset,
                   np.concatenate([[0.0], lm.x]), np.concatenate([[inf.p_onset], inf.nodes_p]))

    def x_inflation(self, p: float) -> float:
        """Material contact extent ``x*`` the adhesive inflation reaches at ``p`` (0 below onset,
        ``x_end`` above the path's end): its first crossing of ``p`` along the march
        (:func:`edge_at_pressure`)."""
        pp = self._p_path
        if p <= self.p_onset:
            return 0.0
        if p >= pp[-1] and np.all(pp <= pp[-1]):
            return self.x_end
        return edge_at_pressure(self.locked_map, p, self._x_path, pp)[0]

    def start_guess(self) -> np.ndarray:
        """The inflation's end state: ``th^+ = 0``, ``lam1^+ = r'(x*_end)``."""
        return np.array([float(self.locked_map.s[-1]), 0.0])

    def solve(self, p, x_edge, guess) -> FixedState:
        st = fixed_zone_state(self.locked_map, p, guess, x_edge=x_edge)
        return FixedState(st.p, st.x_star, np.array([st.lam1_plus, st.th_plus]), st.t0,
                          st.iterations, st.residual, st)

    def edge_slope(self, st: FixedState) -> float:
        return edge_slope(st.data)

    def profile(self, st: FixedState):
        return _fixed_profile(self.locked_map, st.data)

    def edge(self, st: FixedState) -> Edge:
        d = st.data
        prof = self.profile(st)
        return Edge(d.rho_star, d.t0, edge_slope(d), d.edge.lam1_minus, d.Pi, d.G,
                    float(min(prof.t1.min(), prof.t2.min())), d.edge.line_force)

    def energy_drop(self, a, edge_a, b, edge_b) -> float:
        """``Pi(a) - Pi(b)``: the locked-zone energy of ``[x*_b, x*_a]`` plus the difference of
        the free zones (no cancellation of the whole locked-zone energy)."""
        n, p, case = _num(self.settings)[0], a.p, self.case
        free_a = _shoot_from(case, n, a.x_star, a.data.rho_star, a.data.lam1_plus,
                             a.data.th_plus, p)[3]
        free_b = _shoot_from(case, n, b.x_star, b.data.rho_star, b.data.lam1_plus,
                             b.data.th_plus, p)[3]
        return self.locked_map.energy(b.x_star, a.x_star) + free_a - free_b

    def fd_step(self, x_edge: float) -> float:
        """A quarter of the march step, kept inside the locked-map piece of ``x_edge`` (the
        energy is smooth within a piece; across a node its second derivative jumps, which would
        spoil the Richardson table)."""
        lm = self.locked_map
        below = lm.x[lm.x < x_edge * (1.0 - 1e-12)]
        room = x_edge - (below[-1] if below.size else 0.0)
        return min(0.25 * lm.h, 0.45 * room, 0.1 * x_edge)

    def attrs(self, stage: str) -> dict:
        a = {"substrate": "rigid (k = inf): flat zone eta = l; sigma = -p on the zone, the edge "
                          "line force in edge_line_force (rigid.py)"}
        if stage == "peel":
            a["G_fd_dx"] = "rigid.RigidLockedZone.fd_step: dx* = min(h/4, 0.45 room, x*/10), /2, " \
                           "/4 with Richardson"
            a["G_definition"] = ("eq. 25 per deformed contact area: dPi/dx* / (rho* lam1^- ); "
                                 "rigid closed form rigid.edge_G (a stiff Winkler G tends to "
                                 "G cos(th^-), README 'The rigid substrate (k = inf)')")
        return a

    def admissible(self, prev: FixedState, new: FixedState, where: str, label) -> None:
        st = new.data
        folded, crossing = edge_slope(st) <= 0.0, st.th_plus > TH_CROSS
        if not (folded or crossing):
            return
        by_p = new.p != prev.p
        value = edge_slope if folded else (lambda q: TH_CROSS - q.th_plus)
        sa, sb = (prev.p, new.p) if by_p else (prev.x_star, new.x_star)
        g = {"z": prev.z}

        def f(s):
            q = self.solve(s, new.x_star, g["z"]) if by_p else self.solve(new.p, s, g["z"])
            g["z"] = q.z
            return value(q.data), q

        try:
            s_c, _ = _illinois(f, sa, sb, value(prev.data), value(st), 1e-10, max_iter=40)
        except RigidError:
            s_c = None
        if s_c is None:
            at = f"{'p' if by_p else 'x*'} between {sa:.6g} and {sb:.6g}"
        elif by_p:
            at = f"x*={new.x_star:.6g} at p={s_c:.6g}"
        else:
            at = f"x*={s_c:.6g} at p={new.p:.6g}"
        after = label(prev)
        if folded:
            raise _stop(AXIS, where,
                        f"the meridian folds back at the held contact edge, {at} (d rho/dx at "
                        f"x*+ = lam1+ cos th+ -> 0: th+ -> -pi/2), after {after}")
        raise _stop(AXIS, where,
                    f"the free part crosses the substrate plane at the held contact edge, {at} "
                    f"(th+ -> 0+: it would penetrate the rigid substrate), after {after}")


def _fixed_label(st: FixedState) -> str:
    return f"the state p={st.p:.6g}, x*={st.x_star:.6g}"


def adhesive_deflation(inflation: AdhesiveInflation, pressures, dp_max=0.1, x_edge=None):
    """Deflation without peeling (or with the zone peeled to ``x_edge``) from the end state of a
    rigid adhesive inflation through ``pressures`` (decreasing): a list of FixedZoneState
    (:func:`membrane_contact.fixed_zone.advance` along the pressures, secant predictor)."""
    model = RigidLockedZone.from_inflation(inflation)
    where = f"{_describe(model.case)}: deflation"
    cur = model.solve(inflation.p_end, model.x_end, model.start_guess())
    hist = [(cur.p, cur.z)]
    out = []
    for p in sorted((float(q) for q in pressures), reverse=True):
        if p > inflation.p_end:
            raise ValueError("deflation pressures must be <= the inflation's end pressure")
        for pp in substeps(cur.p, p, dp_max) if p < cur.p else [p]:
            cur = advance(model, cur, p=pp, floor=STEP_FLOOR * inflation.p_end, where=where,
                          label=_fixed_label, history=hist)
        st = cur
        if x_edge is not None:
            st = advance(model, cur, x=x_edge, floor=STEP_FLOOR * model.x_end, where=where,
                         label=_fixed_label)
        out.append(st.data)
    return out


def free_zone_profile(case, settings, x_star, rho_star, lam1_plus, th_plus, p):
    """Nodes ``(x, rho, eta, lam1, th)`` of the free zone of a contact state, ``(n + 1, 5)``."""
    n = _num(settings)[0]
    out = np.zeros((n + 1, 5))
    r = _shoot_from(case, n, x_star, rho_star, lam1_plus, th_plus, p, out)
    if r[0] != OK:
        raise RigidError(f"{_describe(case)}: profile at p={p:.6g}: {_REASON[r[0]]}")
    return out


# ----------------------------------------------------------------------------------------------
# the runs of the public API at k = inf (runs.contact_onset / inflate / deflate / peel_sweep
# dispatch here; runs._steps_dataset and runs._dataset build the datasets, same schema)
#
# Profiles are on the material grid x_i = i/(beta n) of every run dataset: the flat zone
# x_i <= x* from its closed form (frictionless: rho = lam0 x; adhesive: rho = r(x)), the free zone
# integrated from the edge state through the grid nodes above x* (the states themselves are
# solved on n uniform cells of [x*, 1/beta], so the grid profile meets the clamp to the RK4 error
# of that grid, not to the residual). sigma = -p on the zone (the distributed reaction, q = 0);
# the edge line force is the declared variable ``edge_line_force``.


ETA_CROSS = 1e-9  #: eta above l + this on the free zone of a contact state: it crosses the plane


def _grid(case, settings) -> np.ndarray:
    n = _num(settings)[0]
    return np.arange(n + 1, dtype=float) / (case.beta * n)


def _profile(case, settings, p, t0, x_star, flat, edge):
    """A contact state on the material grid: ``flat(x) -> (rho, lam1)`` on ``[0, x*]`` and
    ``edge = (rho*, lam1+, th+)`` the start of the free zone (integrated through the grid nodes
    above ``x*``)."""
    x = _grid(case, settings)
    n = _num(settings)[0]
    rho, eta, lam1, th = (np.zeros_like(x) for _ in range(4))
    above = np.flatnonzero(x > x_star * (1.0 + 1e-14))
    on = np.setdiff1d(np.arange(n + 1), above)
    rho[on], lam1[on] = flat(x[on])
    eta[on] = case.l
    rs, l1, tp = edge
    out = np.zeros((len(above) + 1, 5))
    st = shoot_nodes(x_star, x[above], rs / x_star, case.l, l1, tp / x_star, p, case.alpha, out,
                     EDGE_GRADE)[0]
    if st != OK:
        raise RigidError(f"{_describe(case)}: profile at p={p:.6g}: {_REASON[st]}")
    if above.size and np.max(out[1:, 2]) > case.l + ETA_CROSS:
        i = int(np.argmax(out[1:, 2]))
        raise _stop(AXIS, f"{_describe(case)}: the state p={p:.6g}, x*={x_star:.6g}",
                    f"the free part crosses the substrate plane (eta = {out[1 + i, 2]:.6g} > "
                    f"l = {case.l:g} at x={out[1 + i, 0]:.4g}: it would penetrate the rigid "
                    f"substrate)")
    rho[above], eta[above], lam1[above], th[above] = out[1:, 1], out[1:, 2], out[1:, 3], \
        out[1:, 4]
    lam2 = np.empty_like(x)
    lam2[1:] = rho[1:] / x[1:]
    lam2[0] = lam1[0]
    t1, t2 = stress_resultants.py_func(lam1, lam2, case.alpha)
    sigma = np.zeros_like(x)
    sigma[x <= x_star * (1.0 + 1e-14)] = -p
    return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, x_star, float(edge[0]), case.l)


def _residual(case, settings, p, xs, rs, l1, tp):
    """Max-norm of the clamp residual of a contact state on its solve grid."""
    r = _shoot_from(case, _num(settings)[0], xs, rs, l1, tp, p)
    return max(abs(r[1] - 1.0), abs(r[2]))


def _locked_flat(lm):
    def flat(x):
        x = np.asarray(x, dtype=float)
        return lm(x), lm.slope(x)
    return flat




def inflation_run(case, settings, onset: State | None, steps, pressures, p_end,
                  log=None) -> ContactRun:
    """The contact part of a rigid inflation (``contact`` frictionless or adhesive) after the
    free path ``steps`` (:func:`membrane_contact.continuation.free_path`), which ends at the
    contact ``onset`` (None: at ``p_end`` before it): frictionless, :func:`frictionless_path`
    (pseudo-arclength from the onset); adhesive, the history march of
    :func:`adhesive_inflation`, whose nodes are the path states. Stops with a reason code where
    the path does (module docstring)."""
    on, path_step = onset, settings.path_step
    attrs = dict(p_onset=on.p if on else -1.0, listed_pressures=pressures, p_end=p_end,
                 substrate="rigid (k = inf): flat zone eta = l; sigma = -p on the zone, the edge "
                           "line force in edge_line_force (rigid.py)")
    lm = None
    if case.contact == "adhesive":
        if on is None:
            raise RigidError(f"{_describe(case)}: adhesive run ends at p={p_end} before contact "
                             f"onset")
        inf = adhesive_inflation(case, settings, pressures, p_end, onset=on)
        lm = inf.locked_map
        flat = _locked_flat(lm)
        rows = [(x, r, s, p, Kind.PATH, 0) for x, r, s, p in
                zip(lm.x[1:-1], lm.r[1:-1], lm.s[1:-1], inf.nodes_p[1:-1])]
        rows += [(st.x_star, st.rho_star, st.s, st.p, Kind.LISTED, 1) for st in inf.states
                 if st.kind == "contact" and st.p < p_end]
        end_kind = Kind.LISTED if p_end in pressures else Kind.PATH
        rows.sort(key=lambda r: (r[0], r[5]))
        rows.append((lm.x_end, float(lm.r[-1]), float(lm.s[-1]), p_end, end_kind, 1))
        for xs, rs, ss, p, kind, _ in rows:
            steps.append(Step(kind, p, case.l, inf.lam0_onset, 0,
                                 _residual(case, settings, p, xs, rs, ss, 0.0),
                                 _profile(case, settings, p, case.l, xs, flat, (rs, ss, 0.0))))
    elif on is not None:
        for fs, kind, prof in frictionless_path(case, settings, on, pressures, p_end, path_step):
            steps.append(Step(kind, fs.p, case.l, fs.lam0, fs.iterations, fs.residual, prof))
    extra = {"edge_line_force": np.zeros(len(steps))}
    return ContactRun(steps, attrs, lm, extra)


def parent_of(inflation, settings, stage, name=None):
    """``(case, locked map)`` of the rigid adhesive ``inflation`` dataset a deflation or peel
    run starts from (its stored nodes, :meth:`RigidLockedMap.from_dataset`)."""
    from .types import Case

    if inflation.attrs.get("contact") != "adhesive" or inflation.attrs.get("stage") != "inflation":
        raise ValueError(f"{stage} needs an adhesive inflation dataset")
    if _num(settings)[0] != int(inflation.attrs["n_grid"]):
        raise ValueError(f"{stage} must use the inflation's grid (solver.n)")
    case = Case.from_attrs(inflation.attrs, name)
    return case, RigidLockedMap.from_dataset(inflation, case, settings)
