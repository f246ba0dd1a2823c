r"""The free zone of a rigid contact state, shot from its edge; the Newton of a state; its profile.

Every contact state on the rigid substrate is a flat zone ``[0, x*]`` (closed form) and a free
zone ``[x*, 1/beta]`` that starts at height ``l`` from the edge state ``(rho, lam1, th)`` and
must meet the clamp, ``rho(1/beta) = 1``, ``eta(1/beta) = 0``. The free zone is integrated by
RK4 in ``u = x^2`` on ``(lam2, eta, lam1, T = th/x)`` with its energy (the step of every free
zone, :func:`membrane_contact.locked.rk4_free`) on ``n`` uniform cells of ``[x*, 1/beta]``, with a
graded entry from the edge (docs/physics.md, 'Rigid free-zone shots'). A state is the root of
that clamp residual in two unknowns (docs/physics.md, 'Unknowns of the rigid states'), found by
:func:`membrane_contact.newton.newton_dense`. Profiles are on the material grid of every run
dataset: the flat zone from its closed form, the free zone integrated through the grid nodes above
``x*``; ``sigma = -p`` on the zone (docs/physics.md, 'Rigid frictionless contact').

Imports: continuation (the physical stops), locked (the RK4 step), newton, physics, solvers (the
free membrane's profile), types.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..continuation import physical_stop
from ..jit import njit
from ..locked import rk4_free
from ..newton import DenseNewton, low_tension, low_tension_rel, newton_dense, strain_scale
from ..physics import stress_resultants
from ..solvers import MembraneSolver
from ..types import AXIS, BREAKDOWN, OK, Profile, SolveError, State, stop

REASON = {BREAKDOWN: "the integration breaks down (lam1 <= 0, lam2 <= 0 or a non-finite state)"}
EDGE_GRADE = 0.1  #: graded entry from a contact edge: RK4 steps H <= EDGE_GRADE u
ETA_CROSS = 1e-9  #: eta above l + this on the free zone of a contact state: it crosses the plane


class RigidError(SolveError):
    """A rigid-substrate state failed or a rigid run stopped (a
    :class:`~membrane_contact.types.SolveError`, so callers of the API catch one type). The
    message names the case and the load step; ``reason`` is the physical reason code of
    :data:`membrane_contact.types.REASONS` (docs/physics.md, 'Physical stops and reason codes')
    or ``None`` for a numerical failure."""


def rigid_stop(reason: str, where: str, detail: str) -> RigidError:
    """:func:`membrane_contact.types.stop` as a :class:`RigidError`."""
    return RigidError(stop(reason, where, detail).args[0], reason)


# ----------------------------------------------------------------------------------------------
# compiled free-zone shots


@njit(cache=True)
def _check(z0, z2, z3):
    """Status of a node: ``BREAKDOWN`` for ``lam2 <= 0``, ``lam1 <= 0`` or a non-finite state
    (``th`` itself is free: a meridian past the vertical is a physical state)."""
    if not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z0) and math.isfinite(z2)
            and math.isfinite(z3)):
        return BREAKDOWN
    return OK


@njit(cache=True)
def shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out, grade=1.0):
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` through the
    increasing ``nodes`` (all ``> xa``; the last is the end), in steps ``H <= grade u``.

    ``out`` is ``(len(nodes) + 1, 5)`` (filled with ``x, rho, eta, lam1, th`` at ``xa`` and the
    nodes) or ``(0, 5)``. Returns ``status, rho(end), eta(end), Pi_free, x_fail``.
    """
    u = xa * xa
    pi = 0.0
    store = out.shape[0] > 0
    st = _check(z0, z2, z3)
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
        st = _check(z0, z2, z3)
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
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` to ``1/beta``
    on ``n`` uniform cells (:func:`shoot_nodes`); ``out`` is ``(n + 1, 5)`` or ``(0, 5)``.
    Returns ``status, rho(1/beta), eta(1/beta), Pi_free, x_fail``."""
    xb = 1.0 / beta
    hx = (xb - xa) / n
    nodes = np.empty(n)
    for i in range(1, n + 1):
        nodes[i - 1] = xb if i == n else xa + i * hx
    return shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out, grade)


_EMPTY = np.zeros((0, 5))


def shoot_from(case, n, xa, rho_a, lam1_a, th_a, p, out=_EMPTY):
    """The free zone from ``x_a`` at height ``l`` with ``(rho, lam1, th)``: :func:`shoot_free`'s
    tuple."""
    return shoot_free(xa, rho_a / xa, case.l, lam1_a, th_a / xa, p, case.alpha, case.beta, n, out,
                      EDGE_GRADE)


def clamp(r):
    """``(status, residual)`` of a free-zone shot: ``(rho(1/beta) - 1, eta(1/beta))``."""
    return r[0], np.array([r[1] - 1.0, r[2]])


# ----------------------------------------------------------------------------------------------
# the Newton of a state, the stops


def typ_p(z, j):
    """Typical sizes of unknowns ``z`` whose entry ``j`` is a pressure: 1, and ``min(1, |p|)``
    for the pressure (floored at ``1e-12``)."""
    typ = np.ones(len(z))
    typ[j] = max(1e-12, min(1.0, abs(float(z[j]))))
    return typ


#: the kinds of unknown of a rigid state (:func:`low_tension_scales`)
STRETCH, PRESSURE, EXTENT, ANGLE = "stretch", "pressure", "extent", "angle"


def low_tension_scales(case, z, kinds, p):
    """``(steps, weights)`` of :func:`~membrane_contact.newton.newton_dense` for the rigid state
    of unknowns ``z`` of the ``kinds`` (:data:`STRETCH` ... :data:`ANGLE`) at the pressure
    ``p``, or ``(None, None)`` (the plain arithmetic) where the strain scale ``e``
    (:func:`~membrane_contact.newton.strain_scale` of the stretch unknown and the height ``l``)
    is at least :data:`~membrane_contact.newton.LOWT_STRAIN` and ``l`` at least
    :data:`~membrane_contact.newton.LOWT_HEIGHT`. Else, as for the free membrane
    (:func:`membrane_contact.solvers.low_tension_scales`): difference steps ``rel`` times the
    unknowns' own scales (a stretch ``e``, the pressure ``p``, an angle ``max(|th|, sqrt(e))``;
    the extent keeps its plain step) and the clamp residual ``(rho(1/beta) - 1, eta(1/beta))``
    weighted by ``(1/e, 1/l)``. At ``l = 1e-4`` the plain steps ``1e-7`` are ten times the strain
    ``1e-8`` (docs/physics.md, 'The low-tension regime')."""
    stretch = [float(v) for v, kd in zip(z, kinds) if kd == STRETCH]
    e = strain_scale(case.beta, stretch[0] if stretch else case.beta, case.l)
    if not low_tension(e, case.l) or not p > 0.0:
        return None, None
    rel = low_tension_rel(e)
    own = {STRETCH: lambda v: rel * e, PRESSURE: lambda v: rel * p, EXTENT: lambda v: 0.0,
           ANGLE: lambda v: rel * max(abs(v), math.sqrt(e))}
    steps = np.array([own[kd](float(v)) for v, kd in zip(z, kinds)])
    return steps, np.array([1.0 / e, 1.0 / case.l])


def pressure_tol(case, p) -> float:
    """The tolerance of a landing on the listed pressure ``p`` (the Illinois iteration on
    ``x*``): ``1e-13 max(1, |p|)``, relative (``1e-13 |p|``) where the case's onset is in the
    low-tension regime (strain scale ``max(beta - 1, l^2)`` below
    :data:`~membrane_contact.newton.LOWT_STRAIN` or ``l`` below
    :data:`~membrane_contact.newton.LOWT_HEIGHT`): at ``l = 1e-4`` the onset pressure is
    ``3e-11``, and an absolute ``1e-13`` landed ``rho*`` 2.4e-4 off (against 4e-7 at ``l =
    1e-3`` and n doubled)."""
    low = low_tension(strain_scale(case.beta, case.beta, case.l), case.l)
    return 1e-13 * (abs(p) if low else max(1.0, abs(p)))


def solve(fun, guess, settings, what, case, lower=None, upper=None, typ=None,
          scales=(None, None)) -> DenseNewton:
    """The unknowns of one state: :func:`membrane_contact.newton.newton_dense` on the residual
    ``fun`` from ``guess`` at the settings' tolerance (``scales``: its ``(steps, weights)``,
    :func:`low_tension_scales`); a :class:`RigidError` without reason (a numerical failure)
    naming the case and ``what`` where it fails."""
    r = newton_dense(fun, guess, settings.residual_tol, settings.newton_max_iter, lower, upper,
                     typ, REASON.__getitem__, *scales)
    if r.failure is not None:
        raise RigidError(f"{case.describe()}: {what}: {r.failure}")
    return r


def stopped(where, profile, step, err, edge_slope=None):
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


# ----------------------------------------------------------------------------------------------
# profiles on the material grid


def grid(case, settings) -> np.ndarray:
    return np.arange(settings.n + 1, dtype=float) / (case.beta * settings.n)


def grid_profile(case, settings, p, x_star, flat, edge) -> Profile:
    """A contact state on the material grid: ``flat(x) -> (rho, lam1)`` on ``[0, x*]`` and
    ``edge = (rho*, lam1+, th+)`` the start of the free zone (integrated through the grid nodes
    above ``x*``). The free part rising above the plane stops the run (``meridian_axis``)."""
    x = grid(case, settings)
    n = settings.n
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
        raise RigidError(f"{case.describe()}: profile at p={p:.6g}: {REASON[st]}")
    if above.size and np.max(out[1:, 2]) > case.l + ETA_CROSS:
        i = int(np.argmax(out[1:, 2]))
        raise rigid_stop(AXIS, f"{case.describe()}: the state p={p:.6g}, x*={x_star:.6g}",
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


def clamp_residual(case, settings, p, xs, rs, l1, tp) -> float:
    """Max-norm of the clamp residual of a contact state on its solve grid."""
    r = shoot_from(case, settings.n, xs, rs, l1, tp, p)
    return max(abs(r[1] - 1.0), abs(r[2]))


def free_zone_profile(case, settings, x_star, rho_star, lam1_plus, th_plus, p):
    """Nodes ``(x, rho, eta, lam1, th)`` of the free zone of a contact state, ``(n + 1, 5)``."""
    out = np.zeros((settings.n + 1, 5))
    r = shoot_from(case, settings.n, x_star, rho_star, lam1_plus, th_plus, p, out)
    if r[0] != OK:
        raise RigidError(f"{case.describe()}: profile at p={p:.6g}: {REASON[r[0]]}")
    return out


def onset_profile(case, settings, on: State) -> Profile:
    """The profile of the onset (a free state) on the material grid."""
    return MembraneSolver(replace(case, contact="none"), settings).profile(on)
