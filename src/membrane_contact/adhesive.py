r"""Adhesive (no-slip) contact: inflation with stretch locking and deflation without peeling.

The reading of PHYSICS.md section 4 (not the paper's rigid-translation step).

Locked zone
-----------
A material point that touches the substrate keeps its deformed radius: ``rho = r(x)`` on
``[0, x*]``, where ``r`` is the *locked map*. There only the vertical equilibrium equation holds and
the spring acts in tension and compression (``q = p - k (eta - l)``)::

    (x W1 eta'/lam1)' = -q r r'.

With ``eta' = r' tan(th)`` (so ``lam1 = r'/cos th``, ``lam2 = r/x``) and ``V = x W1 sin th`` the
vertical membrane force, ``V' = -q r r'`` expands to::

    th' = [-q r r' - W1 sin th - sin th (x W11 r''/cos th + W12 (r' - lam2))]
          / (x (W1 cos th + W11 lam1 sin^2 th / cos th))

integrated, like the free equations, in ``u = x^2`` for the state ``(eta, T = th/x, Pi)``, where
``Pi`` accumulates the energy (eq. 10 with the eq. 9 substrate term)::

    dPi/du = w/2 + (p/4) r lam2 eta' + (k/4) (eta - l)^2 lam2 r'.

Edge ``x*``
-----------
``rho``, ``eta`` and ``V`` are continuous. During deflation and peeling ``rho'(x*+) = s+`` is an
unknown and ``th+`` follows from ``V`` continuity (a scalar Newton solve); during inflation the
advancing edge carries no tangential line load, so ``rho'`` is continuous too and the outer slope is
the slope of the locked map at its growing end, ``s(x*) = r'(x*)``.

History: the locked map
-----------------------
``r`` is stored through its slope ``s = r'`` at nodes ``x_0 = 0, x_1 = h, ...`` (the material grid),
``s_j`` being the outer slope of the state whose edge is at ``x_j``. On each interval
``[x_i, x_{i+1}]`` the slope is the polynomial through the nodes ``max(0, i+2-m) .. i+1``
(``m = Settings.lock_points`` nodes, backward stencil: a frozen interval never changes once its right
node is known), and ``r`` is its exact integral. Marching ``x*`` node by node is then an ODE solve in
``x*`` of order ``m`` for the locked map (``m = 1``: a strip locked per step with the slope at its
end, first order, the plain load stepping). Each state ``x* = x_j`` is one boundary-value problem in
``(t0, p, s_j)`` with conditions ``eta(x*) = l``, ``rho(1/beta) = 1``, ``eta(1/beta) = 0``. A listed
pressure between two nodes is a side state with unknowns ``(t0, x*, s*)`` on a trial interval
``[x_J, x*]``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
from .jit import njit

from . import datasets
from .integrator import _rhs_u
from .paths import KIND_LISTED, KIND_ONSET, KIND_PATH, trace_inflation
from .physics import (
    d2w_dlam1dlam1,
    dw_dlam1,
    strain_energy,
    stress_resultants,
)
from .solvers import Case, MembraneSolver, Settings, SolveError

KIND_PEELED = 4  # a listed deflation state peeled by peel_dx (datasets.KIND_NAMES)

# ----------------------------------------------------------------------------------------------
# the locked map


@njit(cache=True)
def poly_coefs(xn, sn, npts, xa):
    """Monomial coefficients ``c`` of the interpolant through ``(xn[:npts], sn[:npts])``.

    ``s(x) = c0 + c1 xi + c2 xi^2 + c3 xi^3`` with ``xi = x - xa`` (Newton form, then expanded).
    """
    d = np.zeros(4)
    for i in range(npts):
        d[i] = sn[i]
    for j in range(1, npts):
        for i in range(npts - 1, j - 1, -1):
            d[i] = (d[i] - d[i - 1]) / (xn[i] - xn[i - j])
    c = np.zeros(4)
    c[0] = d[npts - 1]
    deg = 0
    for i in range(npts - 2, -1, -1):
        y = xn[i] - xa
        # c <- c * (xi - y) + d[i]
        for kk in range(deg + 1, 0, -1):
            c[kk] = c[kk - 1] - y * c[kk]
        c[0] = -y * c[0] + d[i]
        deg += 1
    return c


@njit(cache=True)
def _lock_eval(x, h, coef, R, xa, m):
    """``(r, r', r'')`` of the locked map at ``x`` using its first ``m`` intervals."""
    i = int(x / h)
    if i >= m:
        i = m - 1
    if i < 0:
        i = 0
    xi = x - xa[i]
    c0, c1, c2, c3 = coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3]
    r = R[i] + xi * (c0 + xi * (0.5 * c1 + xi * (c2 / 3.0 + 0.25 * c3 * xi)))
    s = c0 + xi * (c1 + xi * (c2 + xi * c3))
    sp = c1 + xi * (2.0 * c2 + 3.0 * c3 * xi)
    return r, s, sp


@njit(cache=True)
def _interval_integral(c, length):
    return length * (c[0] + length * (0.5 * c[1] + length * (c[2] / 3.0 + 0.25 * c[3] * length)))


class LockedMap:
    """Locked deformed radius ``r(x)`` on ``[0, x_end]`` from slope nodes (module docstring).

    Attributes (arrays sized to capacity): ``coef (cap, 4)``, ``R (cap + 1,)`` (r at interval
    starts), ``xa (cap + 1,)`` (interval starts), ``m`` (frozen intervals), ``nodes_x``, ``nodes_s``.
    """

    def __init__(self, h: float, s0: float, points: int = 4, capacity: int = 4096):
        self.h, self.points = float(h), int(points)
        self.coef = np.zeros((capacity + 1, 4))
        self.R = np.zeros(capacity + 2)
        self.xa = np.zeros(capacity + 2)
        self.m = 0
        self.nodes_x = [0.0]
        self.nodes_s = [float(s0)]

    @classmethod
    def from_nodes(cls, h, nodes_x, nodes_s, points):
        lm = cls(h, nodes_s[0], points, capacity=len(nodes_x) + 8)
        for x, s in zip(nodes_x[1:], nodes_s[1:]):
            lm.freeze(x, s)
        return lm

    def stencil(self, x_new: float):
        """Stencil (x, s-without-new, npts) for the interval ending at ``x_new``."""
        npts = min(self.points, len(self.nodes_x) + 1)
        xs = np.zeros(4)
        ss = np.zeros(4)
        prev_x = self.nodes_x[len(self.nodes_x) - (npts - 1):] if npts > 1 else []
        prev_s = self.nodes_s[len(self.nodes_s) - (npts - 1):] if npts > 1 else []
        xs[:npts - 1], ss[:npts - 1] = prev_x, prev_s
        xs[npts - 1] = x_new
        return xs, ss, npts

    def freeze(self, x_new: float, s_new: float):
        """Append the interval ``[x_last, x_new]`` with slope ``s_new`` at its right node."""
        xs, ss, npts = self.stencil(x_new)
        ss[npts - 1] = s_new
        xa = self.nodes_x[-1]
        if npts == 1:  # lock_points = 1: the strip takes the slope at its right end
            c = np.array([s_new, 0.0, 0.0, 0.0])
        else:
            c = poly_coefs(xs, ss, npts, xa)
        i = self.m
        self.coef[i] = c
        self.xa[i] = xa
        self.R[i + 1] = self.R[i] + _interval_integral(c, x_new - xa)
        self.xa[i + 1] = x_new
        self.m += 1
        self.nodes_x.append(float(x_new))
        self.nodes_s.append(float(s_new))

    @property
    def x_end(self) -> float:
        return self.nodes_x[-1]

    def __call__(self, x):
        """``r(x)`` for an array of ``x`` in ``[0, x_end]``."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return np.array([_lock_eval(xx, self.h, self.coef, self.R, self.xa, self.m)[0]
                         for xx in x])

    def slope(self, x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return np.array([_lock_eval(xx, self.h, self.coef, self.R, self.xa, self.m)[1]
                         for xx in x])


# ----------------------------------------------------------------------------------------------
# compiled integration of a state with a locked zone


@njit(cache=True)
def _theta_from_force(V_over_x, s_plus, lam2, alpha, th_guess):
    """Solve ``f(th) = W1(s+/cos th, lam2) sin th - V/x = 0`` for the outer slope angle ``th``.

    ``f`` increases with ``th`` on ``(-pi/2, pi/2)`` wherever the meridian is in tension
    (``df/dth = W11 lam1 sin^2/cos + W1 cos``), so a Newton iteration safeguarded by bisection on
    that bracket converges from any guess.
    """
    lo = -0.5 * math.pi + 1e-9
    hi = 0.5 * math.pi - 1e-9
    th = min(max(th_guess, lo), hi)
    for _ in range(200):
        c = math.cos(th)
        sn = math.sin(th)
        lam1 = s_plus / c
        w1 = dw_dlam1(lam1, lam2, alpha)
        f = w1 * sn - V_over_x
        if f > 0.0:
            hi = th
        else:
            lo = th
        df = d2w_dlam1dlam1(lam1, lam2, alpha) * lam1 * sn * sn / c + w1 * c
        new = th - f / df if df > 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - th) < 1e-15 or hi - lo < 1e-15:
            th = new
            break
        th = new
    return th


@njit(cache=True)
def _lock_angle(x, Y, s, lam2, alpha):
    """Slope angle ``th`` in the locked zone from ``V = x^2 Y``: ``W1(s/cos th, lam2) sin th = x Y``."""
    g = x * Y / dw_dlam1(s, lam2, alpha)
    if g > 1.4:
        g = 1.4
    if g < -1.4:
        g = -1.4
    return _theta_from_force(x * Y, s, lam2, alpha, g)


@njit(cache=True)
def _rhs_lock_u(u, eta, Y, p, alpha, k, l, h, coef, R, xa, m):
    """``d(eta, Y, Pi)/du`` in the locked zone, ``Y = V/x^2`` (module docstring)."""
    x = math.sqrt(u)
    r, s, sp = _lock_eval(x, h, coef, R, xa, m)
    lam2 = r / x
    th = _lock_angle(x, Y, s, lam2, alpha)
    c = math.cos(th)
    lam1 = s / c
    q = p - k * (eta - l)
    deta_dx = s * math.tan(th)
    dY = (-0.5 * q * lam2 * s - Y) / u
    deta = 0.5 * s * (math.sin(th) / x) / c
    dpi = 0.5 * strain_energy(lam1, lam2, alpha) + 0.25 * p * r * lam2 * deta_dx \
        + 0.25 * k * (eta - l) ** 2 * lam2 * s
    return deta, dY, dpi


@njit(cache=True)
def _rk4_lock(u, H, eta, Y, p, alpha, k, l, h, coef, R, xa, m):
    """One RK4 step in ``u`` of the locked-zone state; returns ``(eta, Y, dPi)``."""
    a0, a1, a2 = _rhs_lock_u(u, eta, Y, p, alpha, k, l, h, coef, R, xa, m)
    h2 = 0.5 * H
    b0, b1, b2 = _rhs_lock_u(u + h2, eta + h2 * a0, Y + h2 * a1, p, alpha, k, l, h, coef, R, xa, m)
    c0, c1, c2 = _rhs_lock_u(u + h2, eta + h2 * b0, Y + h2 * b1, p, alpha, k, l, h, coef, R, xa, m)
    d0, d1, d2 = _rhs_lock_u(u + H, eta + H * c0, Y + H * c1, p, alpha, k, l, h, coef, R, xa, m)
    f = H / 6.0
    return (eta + f * (a0 + 2.0 * b0 + 2.0 * c0 + d0), Y + f * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            f * (a2 + 2.0 * b2 + 2.0 * c2 + d2))


@njit(cache=True)
def _rhs_free_energy_u(u, z0, z1, z2, z3, p, alpha, k, l):
    """Free-zone ``dz/du`` (integrator._rhs_u, no spring) and ``dPi/du = w/2 + (p/4) rho lam2 eta'``."""
    d0, d1, d2, d3 = _rhs_u(u, z0, z1, z2, z3, p, alpha, k, l, False)
    x = math.sqrt(u)
    deta_dx = 2.0 * x * d1
    dpi = 0.5 * strain_energy(z2, z0, alpha) + 0.25 * p * x * z0 * z0 * deta_dx
    return d0, d1, d2, d3, dpi


@njit(cache=True)
def _rk4_free(u, H, z0, z1, z2, z3, p, alpha, k, l):
    a0, a1, a2, a3, a4 = _rhs_free_energy_u(u, z0, z1, z2, z3, p, alpha, k, l)
    h2 = 0.5 * H
    b0, b1, b2, b3, b4 = _rhs_free_energy_u(u + h2, z0 + h2 * a0, z1 + h2 * a1, z2 + h2 * a2,
                                            z3 + h2 * a3, p, alpha, k, l)
    c0, c1, c2, c3, c4 = _rhs_free_energy_u(u + h2, z0 + h2 * b0, z1 + h2 * b1, z2 + h2 * b2,
                                            z3 + h2 * b3, p, alpha, k, l)
    d0, d1, d2, d3, d4 = _rhs_free_energy_u(u + H, z0 + H * c0, z1 + H * c1, z2 + H * c2,
                                            z3 + H * c3, p, alpha, k, l)
    f = H / 6.0
    return (z0 + f * (a0 + 2.0 * b0 + 2.0 * c0 + d0), z1 + f * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            z2 + f * (a2 + 2.0 * b2 + 2.0 * c2 + d2), z3 + f * (a3 + 2.0 * b3 + 2.0 * c3 + d3),
            f * (a4 + 2.0 * b4 + 2.0 * c4 + d4))


@njit(cache=True)
def shoot_locked(t0, p, x_edge, mode, s_plus, alpha, beta, k, l, h, coef, R, xa, m, n, x0,
                 out, shift=False):
    """Integrate a state with the locked zone ``[0, x_edge]`` and a free outer zone.

    ``mode`` 0 (inflation): the outer slope is the locked map's slope at the edge (rho' continuous);
    ``mode`` 1 (deflation, peeling): the outer slope is ``s_plus`` and ``th+`` follows from ``V``
    continuity. Nodes are ``x_i = i h``, ``i = 1 .. n`` (``n h = 1/beta``). ``out`` (n + 1, 4) or
    (0, 4) receives ``(rho, eta, lam1, th)`` at the nodes (contact side at a node on the edge).

    ``shift``: the locked-zone equations see ``t0`` and ``p`` only through ``q = p - k (eta - l)``,
    so the state ``(t0 + c, p + k c)`` has the same locked zone shifted up by ``c``. With ``shift``
    the locked zone is integrated from ``(t0, p)``, then shifted by ``c = l - eta(x_edge)`` so that
    the edge is at ``eta = l`` exactly, and the outer zone is integrated at ``p + k c`` (the paper
    method's inflation unknowns, ``bisection.py``). ``Pi`` and ``out`` then refer to the unshifted
    locked zone and are not meaningful.

    Returns ``(status, rho_f, eta_f, eta_edge, Pi, lam1_minus, s_edge, th_minus, th_plus, V,
    p_outer)``; ``eta_edge`` is before the shift, ``p_outer`` the outer zone's pressure.
    """
    store = out.shape[0] > 0
    r0, s0, sp0 = _lock_eval(0.0, h, coef, R, xa, m)
    lam0 = s0
    q0 = p - k * (t0 - l)
    w0 = dw_dlam1(lam0, lam0, alpha)
    th1 = -q0 * lam0 * lam0 / (2.0 * w0)
    eta = t0 + 0.5 * lam0 * th1 * x0 * x0
    T = w0 * th1  # Y = V/x^2 at the pole
    Pi = 0.5 * strain_energy(lam0, lam0, alpha) * x0 * x0
    if store:
        out[0, 0] = 0.0
        out[0, 1] = t0
        out[0, 2] = lam0
        out[0, 3] = 0.0
    u = x0 * x0
    u_edge = x_edge * x_edge
    i = 1
    # inner (locked) zone: graded entry into the first cell, then node to node, then to the edge
    while True:
        xi = i * h
        target = xi * xi if xi < x_edge else u_edge
        while u < target:
            H = target - u
            if i == 1 and H > u:
                H = u
            eta, T, dpi = _rk4_lock(u, H, eta, T, p, alpha, k, l, h, coef, R, xa, m)
            Pi += dpi
            u = u + H
            if abs(u - target) < 1e-14 * target:
                u = target
            if not (math.isfinite(eta) and math.isfinite(T)):
                return 1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p
        if xi <= x_edge * (1.0 + 1e-14):
            if store and i <= n:
                r, s, sp = _lock_eval(xi, h, coef, R, xa, m)
                th = _lock_angle(xi, T, s, r / xi, alpha)
                out[i, 0] = r
                out[i, 1] = eta
                out[i, 2] = s / math.cos(th)
                out[i, 3] = th
            i += 1
            if xi >= x_edge * (1.0 - 1e-14):
                break
        else:
            break
    # edge
    r, s, sp = _lock_eval(x_edge, h, coef, R, xa, m)
    lam2 = r / x_edge
    th_m = _lock_angle(x_edge, T, s, lam2, alpha)
    lam1_m = s / math.cos(th_m)
    V = x_edge * x_edge * T
    if mode == 0:
        sp_out = s
        th_p = th_m
    else:
        sp_out = s_plus
        th_p = _theta_from_force(V / x_edge, s_plus, lam2, alpha, th_m)
    eta_edge = eta
    if shift:
        p = p + k * (l - eta)
        eta = l
    z0, z1, z2, z3 = lam2, eta, sp_out / math.cos(th_p), th_p / x_edge
    # outer (free) zone from the edge to the clamped edge. A kink at the edge (rho' jumps) excites
    # the modes of the regular singular point, which vary on the scale x: steps stay below
    # 10 % of x (several substeps per cell only when the edge is within ten cells of the pole).
    while i <= n:
        xi = i * h
        target = xi * xi
        while u < target:
            x_next = min(xi, 1.1 * math.sqrt(u))
            H = target - u if x_next >= xi else x_next * x_next - u
            z0, z1, z2, z3, dpi = _rk4_free(u, H, z0, z1, z2, z3, p, alpha, k, l)
            Pi += dpi
            u = u + H
            if x_next >= xi:
                u = target
            if not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z1) and math.isfinite(z3)):
                return 1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p
        if store:
            out[i, 0] = xi * z0
            out[i, 1] = z1
            out[i, 2] = z2
            out[i, 3] = xi * z3
        i += 1
    xf = math.sqrt(u)
    return 0, xf * z0, z1, eta_edge, Pi, lam1_m, s, th_m, th_p, V, p


@njit(cache=True)
def _set_trial(coef, R, xa, mf, txs, tss, npts, s_new, x_new):
    """Write the trial interval ``[xa[mf], x_new]`` with slope ``s_new`` at its right node."""
    tss[npts - 1] = s_new
    txs[npts - 1] = x_new
    if npts == 1:
        coef[mf, 0] = s_new
        coef[mf, 1] = 0.0
        coef[mf, 2] = 0.0
        coef[mf, 3] = 0.0
    else:
        c = poly_coefs(txs, tss, npts, xa[mf])
        for j in range(4):
            coef[mf, j] = c[j]


@njit(cache=True)
def _solve_small(J, b):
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


@njit(cache=True)
def _inflation_residual(zz, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa, mf,
                        txs, tss, npts, n, x0):
    """Residuals of an adhesive inflation state. Unknowns ``zz = (t0, p or x*, s_edge)``."""
    if fix_x:
        x_edge, p = x_fixed, zz[1]
    else:
        x_edge, p = zz[1], p_fixed
    if x_edge <= xa[mf]:
        return 1, 0.0, 0.0, 0.0
    _set_trial(coef, R, xa, mf, txs, tss, npts, zz[2], x_edge)
    res = shoot_locked(zz[0], p, x_edge, 0, 0.0, alpha, beta, k, l, h, coef, R, xa, mf + 1, n,
                       x0, np.zeros((0, 4)))
    if res[0] != 0:
        return 1, 0.0, 0.0, 0.0
    return 0, res[3] - l, res[1] - 1.0, res[2]


@njit(cache=True)
def _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa, mf,
                        txs, tss, npts, n, x0):
    J = np.empty((3, 3))
    for j in range(3):
        hj = 1e-7 * max(1.0, abs(zz[j]))
        zp = zz.copy()
        zp[j] += hj
        st, a, b, c = _inflation_residual(zp, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h,
                                          coef, R, xa, mf, txs, tss, npts, n, x0)
        if st != 0:
            return False, J
        J[0, j] = (a - r[0]) / hj
        J[1, j] = (b - r[1]) / hj
        J[2, j] = (c - r[2]) / hj
    return True, J


@njit(cache=True)
def newton_inflation(zz_in, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef, R, xa, mf,
                     txs, tss, npts, n, x0, tol, max_iter, J_in, have_J):
    """Newton-Broyden for an adhesive inflation state (as solvers.newton_solve, 3 unknowns).

    ``J_in`` (the previous edge step's Jacobian, ``have_J``) is reused with rank-one updates and
    rebuilt by forward differences, with a backtracking line search, only when a step fails to
    halve the residual. Returns ``(status, zz, iterations, residual, J)``.
    """
    zz = zz_in.copy()
    J = J_in.copy()
    st, a, b, c = _inflation_residual(zz, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                      R, xa, mf, txs, tss, npts, n, x0)
    if st != 0:
        return 2, zz, 0, math.inf, J
    r = np.array([a, b, c])
    res = np.max(np.abs(r))
    fresh = False
    if not have_J:
        ok, J = _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                    R, xa, mf, txs, tss, npts, n, x0)
        if not ok:
            return 1, zz, 0, res, J
        fresh = True
    for it in range(max_iter):
        if res < tol:
            return 0, zz, it, res, J
        d = _solve_small(J, -r)
        if not (math.isfinite(d[0]) and math.isfinite(d[1]) and math.isfinite(d[2])):
            return 1, zz, it, res, J
        sc = 1.0
        ok = False
        for _ in range(30 if fresh else 1):
            zt = zz + sc * d
            st, a, b, c = _inflation_residual(zt, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h,
                                              coef, R, xa, mf, txs, tss, npts, n, x0)
            if st == 0:
                rt = np.array([a, b, c])
                rn = np.max(np.abs(rt))
                if rn < 0.5 * res or rn < tol or (fresh and rn < res):
                    e = sc * d
                    ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
                    for i in range(3):
                        yi = rt[i] - r[i] - (J[i, 0] * e[0] + J[i, 1] * e[1] + J[i, 2] * e[2])
                        for j in range(3):
                            J[i, j] += yi * e[j] / ee
                    zz, r, res = zt, rt, rn
                    ok = True
                    break
            sc *= 0.5
        if ok:
            fresh = False
            continue
        if fresh:
            return 1, zz, it + 1, res, J
        ok2, J = _inflation_jacobian(zz, r, fix_x, x_fixed, p_fixed, alpha, beta, k, l, h, coef,
                                     R, xa, mf, txs, tss, npts, n, x0)
        if not ok2:
            return 1, zz, it + 1, res, J
        fresh = True
    return (0 if res < tol else 1), zz, max_iter, res, J


@njit(cache=True)
def _contact_residual(zz, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0):
    res = shoot_locked(zz[0], p, x_edge, 1, zz[1], alpha, beta, k, l, h, coef, R, xa, m, n, x0,
                       np.zeros((0, 4)))
    if res[0] != 0:
        return 1, 0.0, 0.0
    return 0, res[1] - 1.0, res[2]


@njit(cache=True)
def newton_contact(zz_in, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0, tol,
                   max_iter):
    """Damped Newton for a state with a fixed locked zone: unknowns ``(t0, s+)`` at pressure ``p``."""
    zz = zz_in.copy()
    st, a, b = _contact_residual(zz, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n, x0)
    if st != 0:
        return 2, zz, 0, math.inf
    r = np.array([a, b])
    res = np.max(np.abs(r))
    for it in range(max_iter):
        if res < tol:
            return 0, zz, it, res
        J = np.empty((2, 2))
        for j in range(2):
            hj = 1e-7 * max(1.0, abs(zz[j]))
            zp = zz.copy()
            zp[j] += hj
            st, a, b = _contact_residual(zp, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n,
                                         x0)
            if st != 0:
                return 1, zz, it, res
            J[0, j] = (a - r[0]) / hj
            J[1, j] = (b - r[1]) / hj
        d = _solve_small(J, -r)
        sc = 1.0
        ok = False
        for _ in range(30):
            zt = zz + sc * d
            st, a, b = _contact_residual(zt, p, x_edge, alpha, beta, k, l, h, coef, R, xa, m, n,
                                         x0)
            if st == 0:
                rt = np.array([a, b])
                rn = np.max(np.abs(rt))
                if rn < res or rn < tol:
                    zz, r, res = zt, rt, rn
                    ok = True
                    break
            sc *= 0.5
        if not ok:
            return 1, zz, it + 1, res
    return (0 if res < tol else 1), zz, max_iter, res


# ----------------------------------------------------------------------------------------------
# states and profiles


@dataclass
class LockedState:
    """An equilibrium with a locked zone ``[0, x_star]``."""

    t0: float
    p: float
    x_star: float
    s_plus: float  # rho'(x*+)
    lam0: float
    rho_star: float
    Pi: float
    kind: int
    iterations: int
    residual: float


class AdhesiveSolver:
    """Adhesive states for one case: inflation march, side states, fixed-zone states."""

    def __init__(self, case: Case, settings: Settings):
        self.case, self.settings = case, settings
        self.n = settings.n
        self.h = 1.0 / (case.beta * settings.n)
        self.x0 = settings.x0_frac * self.h
        self._jac: dict[bool, np.ndarray] = {}  # last Jacobian per kind of inflation solve

    def _args(self):
        c = self.case
        return c.alpha, c.beta, c.k, c.l

    def fail(self, what, detail):
        raise SolveError(f"{self.case.describe()}: adhesive {what} did not converge ({detail})")

    # -- inflation --------------------------------------------------------------------------
    def inflation_state(self, lm: LockedMap, guess, x_edge=None, p=None):
        """Solve the state whose edge is ``x_edge`` (a new node) or whose pressure is ``p``.

        ``guess = (t0, p, s)`` for a node state, ``(t0, x*, s)`` for a pressure state. The trial
        interval is ``[lm.x_end, x*]``; ``lm`` is not changed.
        """
        s = self.settings
        fix_x = x_edge is not None
        if s.method == "paper":
            return (self._paper_node(lm, guess, x_edge) if fix_x
                    else self._paper_at_p(lm, guess, p))
        txs, tss, npts = lm.stencil(0.0)
        zz = np.array(guess, dtype=float)
        args = (fix_x, x_edge if fix_x else 0.0, p if p is not None else 0.0, *self._args(),
                self.h, lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts, self.n, self.x0, s.tol,
                s.max_iter)
        J = self._jac.get(fix_x)
        st, zz1, it, res, Jn = newton_inflation(zz, *args, J if J is not None else np.eye(3),
                                                J is not None)
        if st != 0 and J is not None:  # a stale Jacobian: start afresh
            st, zz1, it, res, Jn = newton_inflation(zz, *args, np.eye(3), False)
        zz = zz1
        if st == 0:
            self._jac[fix_x] = Jn
        what = f"inflation state x*={x_edge:.6g}" if fix_x else f"inflation state p={p:.6g}"
        if st != 0:
            self.fail(what, f"residual {res:.3g} after {it} iterations, guess {guess}")
        return zz, it, res

    def profile(self, lm_coef, lm_R, lm_xa, m, t0, p, x_edge, mode, s_plus):
        out = np.zeros((self.n + 1, 4))
        res = shoot_locked(t0, p, x_edge, mode, s_plus, *self._args(), self.h, lm_coef, lm_R,
                           lm_xa, m, self.n, self.x0, out)
        if res[0] != 0:
            raise SolveError(f"{self.case.describe()}: adhesive profile failed at p={p:.6g}")
        return out, res

    def contact_state(self, lm: LockedMap, p, guess, x_edge=None):
        """Locked zone ``[0, x_edge]`` (default ``lm.x_end``) at pressure ``p``; ``guess = (t0, s+)``."""
        s = self.settings
        x_edge = lm.x_end if x_edge is None else float(x_edge)
        if s.method == "paper":
            return self._paper_fixed_zone(lm, p, guess, x_edge)
        zz = np.array(guess, dtype=float)
        st, zz, it, res = newton_contact(zz, p, x_edge, *self._args(), self.h, lm.coef, lm.R,
                                         lm.xa, lm.m, self.n, self.x0, s.tol, s.max_iter)
        if st != 0:
            self.fail(f"state p={p:.6g} with x*={x_edge:.6g}",
                      f"residual {res:.3g} after {it} iterations")
        return zz, it, res

    # -- the paper's nested bisection (bisection.py) -------------------------------------------
    def _paper(self, mode, lm, a, b, p_fixed, x_edge, what):
        """One nested-bisection solve: ``(t0, p, a, b)``, outer halvings, residual; or a
        SolveError naming the state."""
        from . import bisection  # the paper method compiles on its first use only

        s = self.settings
        txs, tss, npts = lm.stencil(0.0)
        wa, wb = 1e-3 * max(1.0, abs(a)), 1e-3 * max(1.0, abs(b))
        st, t0, pp, aa, bb, halvings, shots, res = bisection.paper_pair(
            mode, a, b, wa, wb, p_fixed, x_edge, *self._args(), self.h, lm.coef, lm.R, lm.xa,
            lm.m, txs, tss, npts, self.n, self.x0, s.tol, s.max_iter)
        if st != 0:
            self.fail(what, f"nested bisection from ({a:.6g}, {b:.6g}): no bracket or no "
                            f"solution (residual {res:.3g}, {shots} shots)")
        return (t0, pp, aa, bb), halvings, res

    def _paper_node(self, lm, guess, x_edge):
        t0, p, s_edge = guess
        q0 = p - self.case.k * (t0 - self.case.l)
        (t0, p, _, s_edge), halvings, res = self._paper(0, lm, q0, s_edge, 0.0, x_edge,
                                                        f"inflation state x*={x_edge:.6g}")
        return np.array([t0, p, s_edge]), halvings, res

    def _paper_at_p(self, lm, guess, p):
        """Bisection on ``x*`` in the trial interval until the node-type solve lands on ``p``
        (as the free paper method bisects on ``t0``); its iterations are the ``x*`` halvings."""
        c, h = self.case, self.h
        t0, x_g, s_g = guess
        lo_lim, hi_lim = lm.x_end + 1e-6 * h, lm.x_end + h
        q0 = p - c.k * (t0 - c.l)

        def at(xe, q0, s_edge):
            (t0, pp, _, s_edge), _, res = self._paper(0, lm, q0, s_edge, 0.0, xe,
                                                      f"inflation state p={p:.6g} (x*={xe:.6g})")
            return (t0, pp, s_edge), res

        lo, hi = max(lo_lim, x_g - 0.05 * h), min(hi_lim, x_g + 0.05 * h)
        z_lo, _ = at(lo, q0, s_g)
        z_hi, _ = at(hi, q0, s_g)
        for _ in range(30):  # widen to the trial interval until p is bracketed
            if z_lo[1] <= p <= z_hi[1]:
                break
            if z_lo[1] > p:
                lo = max(lo_lim, lo - 2.0 * (hi - lo))
                z_lo, _ = at(lo, q0, s_g)
            if z_hi[1] < p:
                hi = min(hi_lim, hi + 2.0 * (hi - lo))
                z_hi, _ = at(hi, q0, s_g)
        if not z_lo[1] <= p <= z_hi[1]:
            self.fail(f"inflation state p={p:.6g}", f"p not bracketed on x* in [{lo:.6g}, {hi:.6g}]")
        z, res = z_lo, 0.0
        for halvings in range(1, 201):
            xm = 0.5 * (lo + hi)
            z, res = at(xm, z[1] - c.k * (z[0] - c.l), z[2])
            if z[1] > p:
                hi = xm
            else:
                lo = xm
            if abs(z[1] - p) <= self.settings.tol * p or hi - lo < 1e-15 * hi:
                break
        return np.array([z[0], xm, z[2]]), halvings, res

    def _paper_fixed_zone(self, lm, p, guess, x_edge):
        (t0, _, s_plus, _), halvings, res = self._paper(
            1, lm, float(guess[1]), float(guess[0]), p, x_edge,
            f"state p={p:.6g} with x*={x_edge:.6g}")
        return np.array([t0, s_plus]), halvings, res


def _fields(case: Case, x: np.ndarray, out: np.ndarray, lam0: float, x_star: float,
            locked_sigma: bool, eta_star: float = 0.0):
    """Per-node fields from the integrator output ``(rho, eta, lam1, th)``; ``eta_star`` is the
    edge height ``eta(x*)`` (the integrator's ``eta_edge``)."""
    rho, eta, lam1 = out[:, 0], out[:, 1], out[:, 2]
    lam2 = np.empty_like(rho)
    lam2[0] = lam0
    lam2[1:] = rho[1:] / x[1:]
    t1, t2 = stress_resultants.py_func(lam1, lam2, case.alpha)  # numpy: no array compile
    inside = x <= x_star * (1.0 + 1e-12)
    if locked_sigma:  # the spring acts on the whole locked zone, in tension too
        sigma = np.where(inside, -case.k * (eta - case.l), 0.0)
    else:
        sigma = -case.k * np.clip(eta - case.l, 0.0, None)
    return dict(rho=rho, eta=eta, lam1=lam1, lam2=lam2, t1=t1, t2=t2, sigma=sigma,
                eta_star=eta_star)


# ----------------------------------------------------------------------------------------------
# runs


def _extrapolate(hist, k=4):
    """Polynomial extrapolation of the next entry of equally spaced history rows."""
    hist = np.asarray(hist[-k:])
    m = len(hist)
    if m == 1:
        return hist[-1]
    # Lagrange extrapolation to the next equally spaced point
    wts = {2: [-1, 2], 3: [1, -3, 3], 4: [-1, 4, -6, 4]}[m]
    return np.tensordot(wts, hist, axes=1)


def run_adhesive_inflation(case: Case, settings: Settings, pressures, p_end=None, log=print):
    """Adhesive inflation: free path to onset, then the locked-zone march in ``x*``.

    The dataset holds every state (free steps, onset, node states, listed-pressure side states)
    and the locked map of the end state (``lock_x``, ``lock_s``, ``rho_lock``) for deflation.
    """
    tic = time.perf_counter()
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures)))
    free = MembraneSolver(replace(case, contact="none"), settings)
    pts = trace_inflation(free, pressures, p_end, stop_at_onset=True,
                          ds=min(0.03, settings.path_step), ds_max=settings.path_step)
    if pts[-1].kind != KIND_ONSET:
        raise SolveError(f"{case.describe()}: adhesive run ends at p={p_end} before contact onset")
    onset = pts[-1].state
    solver = AdhesiveSolver(case, settings)
    x = np.concatenate([[0.0], free.nodes])
    rows = []  # (kind, p, t0, lam0, x_star, rho_star, fields, iterations, residual)
    for pp in pts:
        pr = free.profile(pp.state)
        f = dict(rho=pr.rho, eta=pr.eta, lam1=pr.lam1, lam2=pr.lam2, t1=pr.t1, t2=pr.t2,
                 sigma=np.zeros_like(pr.eta))
        rows.append((pp.kind, pp.state.p, pp.state.t0, pp.state.lam0, 0.0, 0.0, f,
                     pp.state.iterations, pp.state.residual))
    remaining = [p for p in pressures if p > onset.p]
    p_onset = onset.p

    lm = LockedMap(solver.h, onset.lam0, settings.lock_points)
    hist = [np.array([onset.t0, onset.p, onset.lam0])]
    j = 0
    end_lm = None
    while True:
        j += 1
        x_new = j * solver.h
        if j > settings.n - 2:
            raise SolveError(f"{case.describe()}: contact zone reached the clamped edge before "
                             f"p={p_end:.6g}")
        guess = _extrapolate(hist) if len(hist) > 1 else hist[-1] + np.array([0.0, 0.0, 0.0])
        zz, it, res = solver.inflation_state(lm, guess, x_edge=x_new)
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
            out, r = solver.profile(side.coef, side.R, side.xa, side.m, zs[0], target, zs[1], 0,
                                    0.0)
            kind = KIND_LISTED if target in remaining else KIND_PATH
            rows.append((kind, target, zs[0], onset.lam0, zs[1], float(side(zs[1])[0]),
                         _fields(case, x, out, onset.lam0, zs[1], True, r[3]), its, ress))
            if target in remaining:
                remaining.remove(target)
            if target == p_end:
                end_lm = side
        if end_lm is not None:
            break
        lm.freeze(x_new, s_new)
        hist.append(zz)
        out, r = solver.profile(lm.coef, lm.R, lm.xa, lm.m, t0, p, x_new, 0, 0.0)
        rows.append((KIND_PATH, p, t0, onset.lam0, x_new, float(lm(x_new)[0]),
                     _fields(case, x, out, onset.lam0, x_new, True, r[3]), it, res))
        if j % 20 == 0:
            log(f"[{case.name}] adhesive step {j}: x*={x_new:.4f} p={p:.5f}")
    ds = _dataset(case, settings, "inflation", rows, x, p_onset,
                  dict(listed_pressures=pressures, p_end=p_end), end_lm)
    log(f"[{case.name}] adhesive inflation done: {len(rows)} steps ({j} edge steps), "
        f"{time.perf_counter() - tic:.3f} s, max residual {max(r[8] for r in rows):.2e}")
    return ds


def locked_map_of(ds) -> LockedMap:
    """Rebuild the locked map stored in an adhesive dataset."""
    return LockedMap.from_nodes(float(ds.attrs["lock_h"]), list(ds["lock_x"].values),
                                list(ds["lock_s"].values), int(ds.attrs["lock_points"]))


def case_of(ds, name=None) -> Case:
    a = ds.attrs
    return Case(float(a["alpha"]), float(a["beta"]), float(a["k"]), float(a["l"]),
                str(a["contact"]), name or str(a["run"]))


def run_deflation(inflation, settings: Settings, pressures, p_start, log=print,
                  dp_max: float = 0.1, name: str | None = None, peel_dx: float | None = None):
    """Deflation without peeling from the end state of an adhesive ``inflation`` dataset.

    The contact zone keeps the extent it had at ``p_start`` (which must be the inflation's end
    pressure, where its locked map is stored); the pressure is lowered through ``pressures`` with
    intermediate steps no larger than ``dp_max`` (for the material-point paths). With ``peel_dx``
    each listed state is followed by its peeled partner (``kind`` 4): the same pressure with the
    contact zone shortened to ``x* - peel_dx`` (a computed peel pair, Fig. 2).
    """
    tic = time.perf_counter()
    if inflation.attrs.get("contact") != "adhesive" or inflation.attrs.get("stage") != "inflation":
        raise ValueError("deflation needs an adhesive inflation dataset")
    if not np.isclose(float(inflation.attrs["p_end"]), p_start, rtol=1e-9, atol=0.0):
        raise ValueError(f"p_start={p_start} must be the inflation's end pressure "
                         f"{inflation.attrs['p_end']} (its locked map)")
    case = case_of(inflation, name)
    if settings.n != int(inflation.attrs["n_grid"]):
        raise ValueError("deflation must use the inflation's grid (solver.n)")
    pressures = sorted((float(p) for p in pressures), reverse=True)
    if pressures and pressures[0] > p_start:
        raise ValueError(f"deflation pressures must be <= p_start={p_start}")
    lm = locked_map_of(inflation)
    solver = AdhesiveSolver(case, settings)
    x = inflation["x"].values
    start = inflation.isel(step=-1)
    lam0 = float(start["lam0"])
    t0 = float(start["t0"])
    zz = np.array([t0, float(lm.slope(lm.x_end)[0])])
    # the path: p_start, intermediate steps, the listed pressures
    stops = [p_start]
    for ptarget in pressures:
        if ptarget >= stops[-1]:
            continue
        nsub = max(1, int(math.ceil((stops[-1] - ptarget) / dp_max - 1e-12)))
        stops.extend(np.linspace(stops[-1], ptarget, nsub + 1)[1:].tolist())
    rows = []
    prev = []
    listed = set(pressures)
    for i, p in enumerate(stops):
        guess = zz if len(prev) < 2 else zz + (zz - prev[-2]) * (
            (p - stops[i - 1]) / (stops[i - 1] - stops[i - 2]))
        zz, it, res = solver.contact_state(lm, p, guess)
        prev.append(zz.copy())
        out, r = solver.profile(lm.coef, lm.R, lm.xa, lm.m, zz[0], p, lm.x_end, 1, zz[1])
        kind = KIND_LISTED if (p in listed and i > 0) or (i == 0 and p_start in listed) \
            else KIND_PATH
        rows.append((kind, p, zz[0], lam0, lm.x_end, float(lm(lm.x_end)[0]),
                     _fields(case, x, out, lam0, lm.x_end, True, r[3]), it, res))
        if peel_dx and kind == KIND_LISTED:
            xp = lm.x_end - peel_dx
            if xp <= 0.0:
                raise ValueError(f"peel_dx={peel_dx} must be smaller than x*={lm.x_end:.6g}")
            zp, itp, resp = solver.contact_state(lm, p, zz, x_edge=xp)
            outp, rp = solver.profile(lm.coef, lm.R, lm.xa, lm.m, zp[0], p, xp, 1, zp[1])
            rows.append((KIND_PEELED, p, zp[0], lam0, xp, float(lm(xp)[0]),
                         _fields(case, x, outp, lam0, xp, True, rp[3]), itp, resp))
    ds = _dataset(case, settings, "deflation", rows, x, float(inflation.attrs["p_onset"]),
                  dict(listed_pressures=pressures, p_start=p_start,
                       parent_run=str(inflation.attrs["run"]),
                       parent_state=f"p={p_start} t0={t0:.12g} x_star={lm.x_end:.12g}",
                       parent_git_commit=str(inflation.attrs["git_commit"]),
                       peel_dx=float(peel_dx or 0.0)), lm)
    log(f"[{case.name}] deflation done: {len(rows)} steps, {time.perf_counter() - tic:.3f} s, "
        f"max residual {max(r[8] for r in rows):.2e}")
    return ds


def _dataset(case, settings, stage, rows, x, p_onset, attrs, lm):
    data = {
        "kind": np.array([r[0] for r in rows], dtype=np.int8),
        "p": [r[1] for r in rows],
        "t0": [r[2] for r in rows],
        "lam0": [r[3] for r in rows],
        "x_star": [r[4] for r in rows],
        "rho_star": [r[5] for r in rows],
        "eta_star": [r[6].get("eta_star", 0.0) for r in rows],
        "iterations": np.array([r[7] for r in rows], dtype=np.int32),
        "residual": [r[8] for r in rows],
    }
    for name in ("rho", "eta", "lam1", "lam2", "t1", "t2", "sigma"):
        data[name] = np.stack([r[6][name] for r in rows])
    coords = {"step": np.arange(len(rows)), "x": x, "X": case.beta * x}
    a = dict(alpha=case.alpha, beta=case.beta, k=case.k, l=case.l, contact="adhesive",
             stage=stage, run=case.name, p_onset=p_onset, **settings.as_attrs(), **attrs)
    if lm is not None:
        data["lock_x"] = np.array(lm.nodes_x)
        data["lock_s"] = np.array(lm.nodes_s)
        data["rho_lock"] = lm(np.array(lm.nodes_x))
        a.update(lock_h=lm.h)
    return datasets.build(data, coords, a)
