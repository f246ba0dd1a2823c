r"""The compiled Newton-Broyden root finders of every state (the ``fast`` method).

One module for the three kinds of unknowns the solvers meet; each is Newton's method on the edge
residual with a forward-difference Jacobian (step ``1e-7 max(1, |z_j|)``, the pole height's step
on a stiff substrate scaled to the penetration, :func:`fd_step`) and a backtracking line search,
and shares the pieces below:

:func:`newton_free`
    free and frictionless states, two unknowns of ``z = (lam0, t0, p)`` (``t0`` or ``p`` fixed),
    residual ``(rho(1/beta) - 1, eta(1/beta))`` (:func:`membrane_contact.integrator.shoot`).
:func:`newton_inflation`
    adhesive inflation states, unknowns ``(t0, p or x*, s_edge)`` with a trial interval on the
    locked map, residual ``(eta(x*) - l, rho(1/beta) - 1, eta(1/beta))``
    (:func:`membrane_contact.locked.shoot_locked`, mode 0).
:func:`newton_contact`
    states with a fixed locked zone (deflation, peeling), unknowns ``(t0, s+)`` at pressure ``p``,
    residual ``(rho(1/beta) - 1, eta(1/beta))`` (mode 1).
:func:`newton_dense`
    the same Newton (forward differences, backtracking, the acceptance below) in Python, on any
    residual ``fun(z) -> (status, r)`` of 2 or 3 unknowns with bounds and typical sizes: the
    states of the rigid substrate, whose shots are compiled but whose residuals are closures.

The first two reuse the Jacobian of the previous state (``J_in``, ``have_J``) with Broyden's
rank-one update (:func:`broyden_update`) and rebuild it only when a step fails to halve the
residual; the third, cheap and called from arbitrary guesses (peel sweeps), rebuilds it every
iteration. Each returns its status (:mod:`membrane_contact.types`: ``OK``, ``BREAKDOWN`` at the
start point, ``NOT_CONVERGED``), the unknowns, the iterations and the residual max-norm;
:func:`newton_free` also the integrations it used (``shots``).

Acceptance (scale-aware)
------------------------
A state is accepted when its residual max-norm is below ``tol`` (``Settings.residual_tol``), or,
when the iteration can lower it no further (its line search fails, or the iterations run out),
when it sits at the round-off floor of the problem (:func:`at_roundoff`): the residual is within
``ROUNDOFF_ULPS`` ulps of the unknowns' own effect on it, ``|r_i| <= ROUNDOFF_ULPS eps sum_j
|J_ij| |z_j|``, or the Newton update is within ``ROUNDOFF_ULPS`` ulps of every unknown,
``|d_j| <= ROUNDOFF_ULPS eps |z_j|``; either only below ``ROUNDOFF_CAP tol``, so an
ill-conditioned shot (a huge Jacobian) never passes a large residual. A stiff substrate
(``|dr/dt0| ~ 1e4`` at ``k = 1e3``) has a floor of a few ``1e-12``, which the absolute test
alone would reject. The round-off test runs only where the absolute one has failed, so a state
the absolute test accepts keeps the same numbers and the same iterations.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from .jit import njit

from . import integrator as itg
from .locked import set_trial, shoot_locked
from .types import BREAKDOWN, NOT_CONVERGED, OK, status_message


# ----------------------------------------------------------------------------------------------
# shared pieces


@njit(cache=True)
def broyden_update(J, e, r_old, r_new):
    """Broyden's rank-one update of ``J`` in place after the step ``e``:
    ``J += ((r_new - r_old) - J e) e^T / (e . e)``."""
    m = e.shape[0]
    ee = 0.0
    for j in range(m):
        ee += e[j] * e[j]
    for i in range(m):
        acc = 0.0
        for j in range(m):
            acc += J[i, j] * e[j]
        yi = r_new[i] - r_old[i] - acc
        for j in range(m):
            J[i, j] += yi * e[j] / ee


@njit(cache=True)
def solve_small(J, b):
    """Solve ``J d = b`` for 2x2 or 3x3 ``J`` by Gaussian elimination with partial pivoting.

    (numba's ``np.linalg.solve`` binds LAPACK and costs seconds of compile time per caller.)
    """
    m = b.shape[0]
    A = J.copy()
    x = b.copy()
    for c in range(m):
        piv = c
        for r in range(c + 1, m):
            if abs(A[r, c]) > abs(A[piv, c]):
                piv = r
        if piv != c:
            for cc in range(m):
                A[c, cc], A[piv, cc] = A[piv, cc], A[c, cc]
            x[c], x[piv] = x[piv], x[c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            for cc in range(c, m):
                A[r, cc] -= f * A[c, cc]
            x[r] -= f * x[c]
    for c in range(m - 1, -1, -1):
        acc = x[c]
        for cc in range(c + 1, m):
            acc -= A[c, cc] * x[cc]
        x[c] = acc / A[c, c]
    return x


ROUNDOFF_ULPS = 16.0  # the round-off floor: residual / Newton update within this many ulps
ROUNDOFF_CAP = 1e4  # ... and below ROUNDOFF_CAP * tol (k = 1e6: the ulp of t0 times |dr/dt0| ~ 1e9)
EPS = 2.220446049250313e-16


LOWT_STRAIN = 1e-4  #: below this strain scale the Newtons run on low-tension scales
LOWT_HEIGHT = 1e-3  #: ... and below this pole height (a pre-stretched, linear membrane)


def strain_scale(beta: float, lam0: float, t0: float) -> float:
    """The strain scale of a state near the flat one: the pre-stretch ``beta - 1``, the pole's
    stretch beyond it and the slope's share ``t0^2`` (docs/physics.md, 'The low-tension
    regime')."""
    return max(beta - 1.0, abs(lam0 - beta), t0 * t0)


def low_tension(e: float, height: float) -> bool:
    """Whether a state of strain scale ``e`` (:func:`strain_scale`) and pole or gap height
    ``height`` is in the low-tension regime, where the Newtons run on the low-tension scales:
    ``e < LOWT_STRAIN`` (a near-flat membrane) or ``height < LOWT_HEIGHT`` (a pre-stretched,
    linear one; docs/physics.md, 'The low-tension regime')."""
    return e < LOWT_STRAIN or height < LOWT_HEIGHT


def low_tension_rel(e: float) -> float:
    """The relative difference step on the strain scale ``e``: ``max(1e-7, 1e-8 / sqrt(e))``,
    at most ``1e-3``; it balances the residual's round-off, ``~1e-16/e`` relative, against its
    curvature on the scale ``e`` (docs/physics.md, 'The low-tension regime')."""
    return min(1e-3, max(1e-7, 1e-8 / math.sqrt(e)))


PENETRATION_SCALES = 1e4  # the pole height's difference step spans at most this many penetrations


@njit(cache=True)
def fd_step(j, z, k, l, contact):
    """Forward-difference step of the unknown ``z[j]`` of ``z = (lam0, t0, p)``: ``1e-7 max(1,
    |z_j|)``, except the pole height ``t0`` (``j = 1``) in frictionless contact. There the
    residual bends on the scale of the penetration ``delta ~ max(|t0 - l|, p/k)`` (the spring
    force ``k (eta - l)`` at the pole is ``~ p``): a step of ``1e-7`` is ``O(1)`` of ``delta``
    at ``k = 1e6`` and the Jacobian is wrong. The step is ``1e-7 min(max(1, |t0|),
    PENETRATION_SCALES delta)``: unchanged wherever ``delta >= 1e-4`` (every ``k <= 1e4`` case
    of the box; the paper's numbers stay bit for bit), ``1e-9`` at ``delta = 1e-6``. (A bound of
    ``1e3 delta``, active from ``k ~ 1e4``, made the k = 1e4 paths of
    tests/test_hard_cases.py fail: the stiff continuation there is sensitive to the Jacobian.)"""
    base = max(1.0, abs(z[j]))
    if j == 1 and contact != 0 and k > 0.0:
        delta = max(abs(z[1] - l), abs(z[2]) / k)
        base = min(base, PENETRATION_SCALES * delta)
    return 1e-7 * base


@njit(cache=True)
def at_roundoff(J, r, z, res, tol):
    """True if the residual ``r`` (max-norm ``res``) of the unknowns ``z`` (Jacobian ``J``) is at
    the round-off floor of the problem (module docstring, "Acceptance"), below ``ROUNDOFF_CAP
    tol``."""
    if not res < ROUNDOFF_CAP * tol:
        return False
    m = r.shape[0]
    floor = True
    for i in range(m):
        scale = 0.0
        for j in range(m):
            scale += abs(J[i, j]) * abs(z[j])
        if not abs(r[i]) <= ROUNDOFF_ULPS * EPS * scale:
            floor = False
    if floor:
        return True
    d = solve_small(J, -r)
    for j in range(m):
        if not abs(d[j]) <= ROUNDOFF_ULPS * EPS * abs(z[j]):
            return False
    return True


# ----------------------------------------------------------------------------------------------
# free and frictionless states


@njit(cache=True)
def free_residual(z, alpha, beta, k, l, contact, nodes, n, x0):
    """``(status, rho(1/beta) - 1, eta(1/beta))`` of the free/frictionless state ``z``."""
    st, rf, ef, xf, xs, rs = itg.shoot(z[0], z[1], z[2], alpha, beta, k, l, contact, nodes, n,
                                       x0, False, np.zeros((0, 4)))
    return st, rf - 1.0, ef


@njit(cache=True)
def _free_jacobian(z, r0, r1, j0, j1, alpha, beta, k, l, contact, nodes, n, x0, sc):
    """Forward-difference Jacobian of the weighted edge residual (``sc``: :func:`newton_free`)
    in the unknowns ``(z[j0], z[j1])`` (a backward difference where the forward trial breaks
    down). Returns ``(ok, J, shots)``."""
    J = np.empty((2, 2))
    shots = 0
    for col in range(2):
        j = j0 if col == 0 else j1
        h = fd_step(j, z, k, l, contact)
        if sc[j] > 0.0:  # the low-tension step (docs/physics.md, 'The low-tension regime')
            h = min(h, sc[j]) if (j == 1 and contact != 0) else sc[j]
        zp = z.copy()
        zp[j] += h
        stp, a0, a1 = free_residual(zp, alpha, beta, k, l, contact, nodes, n, x0)
        shots += 1
        if stp != OK:
            zp[j] = z[j] - h
            stp, a0, a1 = free_residual(zp, alpha, beta, k, l, contact, nodes, n, x0)
            shots += 1
            h = -h
            if stp != OK:
                return False, J, shots
        J[0, col] = (a0 * sc[3] - r0) / h
        J[1, col] = (a1 * sc[4] - r1) / h
    return True, J, shots


@njit(cache=True)
def newton_free(fix, z_in, alpha, beta, k, l, contact, nodes, n, x0, tol, max_iter, J_in,
                have_J, sc):
    """Newton-Broyden on the two unknowns other than ``z[fix]`` (``fix`` = 0: lam0, 1: t0,
    2: p; the continuation fixes lam0 where both t0 and p are stationary along the path).

    The Jacobian ``J_in`` of a neighbouring state (``have_J``) is reused and updated by Broyden's
    rank-one formula after each step; it is rebuilt by forward differences only when a step fails
    to halve the residual, and then a backtracking line search guards the step. Returns
    ``(status, z, iterations, residual, J, shots)``: status ``OK``, ``NOT_CONVERGED`` or
    ``BREAKDOWN`` (at the start point); ``shots`` = integrations used.

    ``sc = (h_lam0, h_t0, h_p, w_rho, w_eta)``: difference steps of the unknowns (0: the step of
    :func:`fd_step`) and weights of the two residuals; Newton runs on the weighted residual
    ``(w_rho r_rho, w_eta r_eta)`` (``J`` and ``J_in`` are its Jacobian). ``(0, 0, 0, 1, 1)``
    is the plain residual, bit for bit; the low-tension scales are
    :func:`membrane_contact.solvers.low_tension_scales`. The round-off cap of
    :func:`at_roundoff` applies to the unweighted residual, and the residual returned is the
    unweighted max-norm.
    """
    z = z_in.copy()
    j0 = 1 if fix == 0 else 0  # the unknowns z[j0], z[j1]
    j1 = 1 if fix == 2 else 2
    st, r0, r1 = free_residual(z, alpha, beta, k, l, contact, nodes, n, x0)
    shots = 1
    J = J_in.copy()
    if st != OK:
        return BREAKDOWN, z, 0, math.inf, J, shots
    w0, w1 = sc[3], sc[4]
    ra = max(abs(r0), abs(r1))  # the unweighted max-norm
    r0, r1 = r0 * w0, r1 * w1
    res = max(abs(r0), abs(r1))
    fresh = False
    if not have_J:
        ok, J, ns = _free_jacobian(z, r0, r1, j0, j1, alpha, beta, k, l, contact, nodes, n, x0,
                                   sc)
        shots += ns
        if not ok:
            return NOT_CONVERGED, z, 0, ra, J, shots
        fresh = True
    for it in range(max_iter):
        if res < tol:
            return OK, z, it, ra, J, shots
        det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
        if det == 0.0 or not math.isfinite(det):
            return NOT_CONVERGED, z, it, ra, J, shots
        d0 = -(J[1, 1] * r0 - J[0, 1] * r1) / det
        d1 = -(-J[1, 0] * r0 + J[0, 0] * r1) / det
        s = 1.0
        accepted = False
        for _ in range(30 if fresh else 1):
            zt = z.copy()
            zt[j0] += s * d0
            zt[j1] += s * d1
            if zt[0] > 0.0:
                stt, t0_, t1_ = free_residual(zt, alpha, beta, k, l, contact, nodes, n, x0)
                shots += 1
                if stt == OK:
                    rta = max(abs(t0_), abs(t1_))
                    t0_, t1_ = t0_ * w0, t1_ * w1
                    rt = max(abs(t0_), abs(t1_))
                    if rt < 0.5 * res or rt < tol or (fresh and rt < res):
                        broyden_update(J, np.array([s * d0, s * d1]), np.array([r0, r1]),
                                       np.array([t0_, t1_]))
                        z = zt
                        r0, r1, res, ra = t0_, t1_, rt, rta
                        accepted = True
                        break
            s *= 0.5
        if accepted:
            fresh = False
            continue
        if fresh:
            ok_ = at_roundoff(J, np.array([r0, r1]), np.array([z[j0], z[j1]]), ra, tol)
            return (OK if ok_ else NOT_CONVERGED), z, it + 1, ra, J, shots
        ok, J, ns = _free_jacobian(z, r0, r1, j0, j1, alpha, beta, k, l, contact, nodes, n, x0,
                                   sc)
        shots += ns
        if not ok:
            return NOT_CONVERGED, z, it + 1, ra, J, shots
        fresh = True
    if res < tol or at_roundoff(J, np.array([r0, r1]), np.array([z[j0], z[j1]]), ra, tol):
        return OK, z, max_iter, ra, J, shots
    return NOT_CONVERGED, z, max_iter, ra, J, shots


# ----------------------------------------------------------------------------------------------
# states with a locked zone


@njit(cache=True)
def _inflation_residual(zz, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa, mf,
                        txs, tss, npts, n, x0):
    """Residuals of an adhesive inflation state. Unknowns ``zz = (t0, p or x*, s_edge)``."""
    if fix_x:
        x_edge, p = x_fixed, zz[1]
    else:
        x_edge, p = zz[1], p_fixed
    if x_edge <= xa[mf]:
        return BREAKDOWN, 0.0, 0.0, 0.0
    set_trial(coef, R, xa, mf, txs, tss, npts, zz[2], x_edge)
    res = shoot_locked(zz[0], p, x_edge, 0, 0.0, alpha, beta, k, l, h, coef, R, xa, mf + 1, n,
                       x0, np.zeros((0, 4)))
    if res[0] != OK:
        return BREAKDOWN, 0.0, 0.0, 0.0
    return OK, res[3] - l, res[1] - 1.0, res[2]


@njit(cache=True)
def _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa, mf,
                        txs, tss, npts, n, x0, sc):
    J = np.empty((3, 3))
    for j in range(3):
        hj = sc[j] if sc[j] > 0.0 else 1e-7 * max(1.0, abs(zz[j]))
        zp = zz.copy()
        zp[j] += hj
        st, a, b, c = _inflation_residual(zp, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h,
                                          coef, R, xa, mf, txs, tss, npts, n, x0)
        if st != OK:
            return False, J
        J[0, j] = (a * sc[3] - r[0]) / hj
        J[1, j] = (b * sc[4] - r[1]) / hj
        J[2, j] = (c * sc[5] - r[2]) / hj
    return True, J


PLAIN_INFLATION = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])


@njit(cache=True)
def newton_inflation(zz_in, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa,
                     mf, txs, tss, npts, n, x0, tol, max_iter, J_in, have_J, sc):
    """Newton-Broyden for an adhesive inflation state (as :func:`newton_free`, 3 unknowns).

    ``J_in`` (the previous edge step's Jacobian, ``have_J``) is reused with rank-one updates and
    rebuilt by forward differences, with a backtracking line search, only when a step fails to
    halve the residual. ``sc``: difference steps of the three unknowns (0: ``1e-7 max(1,
    |z_j|)``) and weights of the three residuals, as in :func:`newton_free`
    (:data:`PLAIN_INFLATION`: the plain residual, bit for bit; the low-tension scales:
    :func:`membrane_contact.adhesive.low_tension_scales`). Returns ``(status, zz, iterations,
    residual, J)`` (the unweighted residual max-norm).
    """
    zz = zz_in.copy()
    J = J_in.copy()
    w = sc[3:]
    st, a, b, c = _inflation_residual(zz, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                      R, xa, mf, txs, tss, npts, n, x0)
    if st != OK:
        return BREAKDOWN, zz, 0, math.inf, J
    ra = max(abs(a), abs(b), abs(c))
    r = np.array([a, b, c]) * w
    res = np.max(np.abs(r))
    fresh = False
    if not have_J:
        ok, J = _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                    R, xa, mf, txs, tss, npts, n, x0, sc)
        if not ok:
            return NOT_CONVERGED, zz, 0, ra, J
        fresh = True
    for it in range(max_iter):
        if res < tol:
            return OK, zz, it, ra, J
        d = solve_small(J, -r)
        if not (math.isfinite(d[0]) and math.isfinite(d[1]) and math.isfinite(d[2])):
            return NOT_CONVERGED, zz, it, ra, J
        sc_ = 1.0
        ok = False
        for _ in range(30 if fresh else 1):
            zt = zz + sc_ * d
            st, a, b, c = _inflation_residual(zt, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h,
                                              coef, R, xa, mf, txs, tss, npts, n, x0)
            if st == OK:
                rt = np.array([a, b, c]) * w
                rn = np.max(np.abs(rt))
                if rn < 0.5 * res or rn < tol or (fresh and rn < res):
                    broyden_update(J, sc_ * d, r, rt)
                    zz, r, res, ra = zt, rt, rn, max(abs(a), abs(b), abs(c))
                    ok = True
                    break
            sc_ *= 0.5
        if ok:
            fresh = False
            continue
        if fresh:
            return (OK if at_roundoff(J, r, zz, ra, tol) else NOT_CONVERGED), zz, it + 1, ra, J
        ok2, J = _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                     R, xa, mf, txs, tss, npts, n, x0, sc)
        if not ok2:
            return NOT_CONVERGED, zz, it + 1, ra, J
        fresh = True
    conv = res < tol or at_roundoff(J, r, zz, ra, tol)
    return (OK if conv else NOT_CONVERGED), zz, max_iter, ra, J


@njit(cache=True)
def _contact_residual(zz, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0):
    res = shoot_locked(zz[0], p, x_edge, 1, zz[1], alpha, beta, k, l, h, coef, R, xa, m, n, x0,
                       np.zeros((0, 4)))
    if res[0] != OK:
        return BREAKDOWN, 0.0, 0.0
    return OK, res[1] - 1.0, res[2]


@njit(cache=True)
def newton_contact(zz_in, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0, tol,
                   max_iter):
    """Damped Newton for a state with a fixed locked zone: unknowns ``(t0, s+)`` at pressure ``p``."""
    zz = zz_in.copy()
    st, a, b = _contact_residual(zz, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0)
    if st != OK:
        return BREAKDOWN, zz, 0, math.inf
    r = np.array([a, b])
    res = np.max(np.abs(r))
    for it in range(max_iter):
        if res < tol:
            return OK, zz, it, res
        J = np.empty((2, 2))
        for j in range(2):
            hj = 1e-7 * max(1.0, abs(zz[j]))
            zp = zz.copy()
            zp[j] += hj
            st, a, b = _contact_residual(zp, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n,
                                         x0)
            if st != OK:
                return NOT_CONVERGED, zz, it, res
            J[0, j] = (a - r[0]) / hj
            J[1, j] = (b - r[1]) / hj
        d = solve_small(J, -r)
        sc = 1.0
        ok = False
        for _ in range(30):
            zt = zz + sc * d
            st, a, b = _contact_residual(zt, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n,
                                         x0)
            if st == OK:
                rt = np.array([a, b])
                rn = np.max(np.abs(rt))
                if rn < res or rn < tol:
                    zz, r, res = zt, rt, rn
                    ok = True
                    break
            sc *= 0.5
        if not ok:
            return (OK if at_roundoff(J, r, zz, res, tol) else NOT_CONVERGED), zz, it + 1, res
    return (OK if res < tol else NOT_CONVERGED), zz, max_iter, res


# ----------------------------------------------------------------------------------------------
# any residual (Python closures over compiled shots)


class DenseNewton(NamedTuple):
    """Result of :func:`newton_dense`: the unknowns, iterations and residual max-norm reached,
    and ``failure`` (None when accepted; else why not, as a sentence)."""

    z: np.ndarray
    iterations: int
    residual: float
    failure: str | None = None


def _fd_jacobian(fun, z, r, typ, explain, steps=None):
    """Forward-difference Jacobian of ``fun`` at ``z`` (step ``1e-7 max(typ_j, |z_j|)``, or
    ``steps[j]`` where given and positive; backward where the forward shot fails): ``(J,
    None)``, or ``(None, failure)`` where both fail."""
    m = z.size
    J = np.empty((m, m))
    for j in range(m):
        dz = 1e-7 * max(typ[j], abs(z[j]))
        if steps is not None and steps[j] > 0.0:
            dz = float(steps[j])
        zp = z.copy()
        zp[j] += dz
        stp, rp = fun(zp)
        if stp != OK:
            zp[j] -= 2 * dz
            dz = -dz
            stp, rp = fun(zp)
            if stp != OK:
                return None, f"the shots around {z} fail ({explain(stp)})"
        J[:, j] = (rp - r) / dz
    return J, None


def newton_dense(fun, z, tol, max_iter, lower=None, upper=None, typ=None,
                 explain=status_message, steps=None, weights=None) -> DenseNewton:
    """Damped Newton on ``fun(z) -> (status, r)`` (as many residuals as unknowns).

    Forward-difference Jacobian (step ``1e-7 max(typ_j, |z_j|)``, ``typ`` the unknowns' typical
    sizes, default 1: a pressure unknown passes ``min(1, |p|)``, so that the pressure ``~1e-7`` of
    a barely inflated sheet is not stepped by more than itself; backward where the forward shot
    fails), numpy's LU solve, and a backtracking line search on the residual max-norm within the
    bounds ``lower``, ``upper``. Accepted when the max-norm is below ``tol`` or, when the line
    search can lower it no further or the iterations run out, at the round-off floor
    (:func:`at_roundoff`). ``explain(status)`` words a failed shot's status.

    ``steps``, ``weights`` (the low-tension scales of the rigid states,
    :func:`membrane_contact.rigid.free_zone.low_tension_scales`; None: the plain arithmetic):
    difference steps of the unknowns (where positive) and weights of the residuals, as in
    :func:`newton_free`: Newton runs on the weighted residual; the round-off cap of
    :func:`at_roundoff` applies to the unweighted one, and the residual returned is unweighted.
    """
    z = np.array(z, dtype=float)
    typ = np.ones(z.size) if typ is None else np.asarray(typ, dtype=float)
    raw = {}  # weighted: the unweighted max-norm of each residual evaluated
    if weights is not None:
        fun = _weighted(fun, np.asarray(weights, dtype=float), raw)

    def plain(zz, res_):
        return raw.get(zz.tobytes(), res_) if raw else res_

    st, r = fun(z)
    if st != OK:
        return DenseNewton(z, 0, math.inf, f"the shot from the initial guess {z} fails "
                                           f"({explain(st)})")
    res = float(np.max(np.abs(r)))
    J, note, it = None, "iteration limit", 0
    for it in range(max_iter + 1):
        if res < tol:
            return DenseNewton(z, it, plain(z, res))
        if it == max_iter:
            break
        J, failure = _fd_jacobian(fun, z, r, typ, explain, steps)
        if J is None:
            return DenseNewton(z, it, plain(z, res), failure)
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            step = np.full(z.size, np.nan)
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
            if at_roundoff(J, np.ascontiguousarray(r, dtype=float), z, plain(z, res), tol):
                return DenseNewton(z, it, plain(z, res))
            note = "the line search finds no decrease"
            break
        z, r, res = zt, rt, float(np.max(np.abs(rt)))
    if res < tol or (J is not None and at_roundoff(J, np.ascontiguousarray(r, dtype=float), z,
                                                     plain(z, res), tol)):
        return DenseNewton(z, it, plain(z, res))
    return DenseNewton(z, it, plain(z, res), f"Newton stopped after {it} iterations at {z} "
                                             f"(residual {plain(z, res):.3g}: {note})")


def _weighted(fun, w, raw):
    """``fun`` with its residual weighted by ``w``; ``raw`` records the unweighted max-norm of
    each point evaluated (keyed by its bytes)."""
    def fw(zz):
        st, r = fun(zz)
        r = np.asarray(r, dtype=float)
        raw[zz.tobytes()] = float(np.max(np.abs(r))) if st == OK else math.inf
        return st, r * w
    return fw
