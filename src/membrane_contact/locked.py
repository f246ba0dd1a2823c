r"""The locked map and the integration of a state with a locked zone (adhesive contact).

The reading of docs/physics.md, 'Winkler contact: adhesive' (not the paper's rigid-translation
step: docs/physics.md, 'The rigid-translation step of the paper'). The solvers of such states are
in :mod:`membrane_contact.adhesive` (their root finders in :mod:`~membrane_contact.newton` and
:mod:`~membrane_contact.bisection`); this module holds what they integrate.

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

History: the locked map (docs/physics.md, 'The locked map')
------------------------------------------------------------
``r`` is stored through its slope ``s = r'`` at nodes ``x_0 = 0, x_1 = h, ...`` (the material grid),
``s_j`` being the outer slope of the state whose edge is at ``x_j``. On each interval
``[x_i, x_{i+1}]`` the slope is the polynomial through the nodes ``max(0, i+2-m) .. i+1``
(``m = Settings.lock_points`` nodes, backward stencil: a frozen interval never changes once its right
node is known), and ``r`` is its exact integral. Marching ``x*`` node by node is then an ODE solve in
``x*`` of order ``m`` for the locked map (``m = 1``: a strip locked per step with the slope at its
end, first order, the plain load stepping). Each state ``x* = x_j`` is one boundary-value problem in
``(t0, p, s_j)`` with conditions ``eta(x*) = l``, ``rho(1/beta) = 1``, ``eta(1/beta) = 0``. A listed
pressure between two nodes is a side state with unknowns ``(t0, x*, s*)`` on a trial interval
``[x_J, x*]`` (:func:`set_trial` writes it into the map's arrays).

(About 480 lines: the map and the shooting through it share their compiled evaluation
``lock_eval`` and are one concept, the locked zone. The pieces of a shot, :func:`locked_pole`,
:func:`lock_march`, :func:`edge_state` and :func:`outer_zone`, are also those of the segments
of :mod:`~membrane_contact.ms_locked`.)
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from .jit import njit

from .integrator import rhs_u, store_row
from .physics import d2w_dlam1dlam1, dw_dlam1, strain_energy
from .types import BREAKDOWN, OK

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
def lock_eval(x, h, coef, R, xa, m):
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

    @classmethod
    def from_dataset(cls, ds):
        """The locked map stored in an adhesive run dataset (``lock_x``, ``lock_s``)."""
        return cls.from_nodes(float(ds.attrs["lock_h"]), list(ds["lock_x"].values),
                              list(ds["lock_s"].values), int(ds.attrs["lock_points"]))

    @property
    def x_end(self) -> float:
        return self.nodes_x[-1]

    def __call__(self, x):
        """``r(x)`` for an array of ``x`` in ``[0, x_end]``."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return np.array([lock_eval(xx, self.h, self.coef, self.R, self.xa, self.m)[0]
                         for xx in x])

    def slope(self, x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return np.array([lock_eval(xx, self.h, self.coef, self.R, self.xa, self.m)[1]
                         for xx in x])


# ----------------------------------------------------------------------------------------------
# compiled integration of a state with a locked zone


@njit(cache=True)
def theta_from_force(V_over_x, s_plus, lam2, alpha, th_guess):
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
def lock_angle(x, Y, s, lam2, alpha):
    """Slope angle ``th`` in the locked zone from ``V = x^2 Y``: ``W1(s/cos th, lam2) sin th = x Y``."""
    g = x * Y / dw_dlam1(s, lam2, alpha)
    if g > 1.4:
        g = 1.4
    if g < -1.4:
        g = -1.4
    return theta_from_force(x * Y, s, lam2, alpha, g)


@njit(cache=True)
def _rhs_lock_u(u, eta, Y, p, alpha, k, l, h, coef, R, xa, m):
    """``d(eta, Y, Pi)/du`` in the locked zone, ``Y = V/x^2`` (module docstring)."""
    x = math.sqrt(u)
    r, s, sp = lock_eval(x, h, coef, R, xa, m)
    lam2 = r / x
    th = lock_angle(x, Y, s, lam2, alpha)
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
def rk4_lock(u, H, eta, Y, p, alpha, k, l, h, coef, R, xa, m):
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
    """Free-zone ``dz/du`` (integrator.rhs_u, no spring) and ``dPi/du = w/2 + (p/4) rho lam2 eta'``."""
    d0, d1, d2, d3 = rhs_u(u, z0, z1, z2, z3, p, alpha, k, l, False)
    x = math.sqrt(u)
    deta_dx = 2.0 * x * d1
    dpi = 0.5 * strain_energy(z2, z0, alpha) + 0.25 * p * x * z0 * z0 * deta_dx
    return d0, d1, d2, d3, dpi


@njit(cache=True)
def rk4_free(u, H, z0, z1, z2, z3, p, alpha, k, l):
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
def locked_pole(t0, p, alpha, k, l, h, coef, R, xa, m, x0):
    """The locked zone's start at ``x0`` from the pole series of ``(t0, p)``: ``(eta, Y, Pi,
    lam0)`` (``Y = V/x^2``, ``Pi`` the energy of ``[0, x0]``, ``lam0 = r'(0)``)."""
    r0, s0, sp0 = lock_eval(0.0, h, coef, R, xa, m)
    lam0 = s0
    q0 = p - k * (t0 - l)
    w0 = dw_dlam1(lam0, lam0, alpha)
    th1 = -q0 * lam0 * lam0 / (2.0 * w0)
    eta = t0 + 0.5 * lam0 * th1 * x0 * x0
    Y = w0 * th1  # V/x^2 at the pole
    Pi = 0.5 * strain_energy(lam0, lam0, alpha) * x0 * x0
    return eta, Y, Pi, lam0


@njit(cache=True)
def lock_march(eta, Y, Pi, u, i, x_b, p, alpha, k, l, h, coef, R, xa, m, n, m_fine, m_coarse,
               x_fine, out):
    """RK4 in ``u`` through the locked zone from ``(u, eta, Y)`` in cell ``i`` (``[x_{i-1},
    x_i]``; the graded entry in the first) to ``x_b``, node to node, then to ``x_b``: ``m_coarse``
    sub-steps per cell in the cells that end at or below ``x_fine``, ``m_fine`` beyond (one each:
    :func:`shoot_locked`); with more than one, steps are at most ``h / m`` in ``x`` in the first
    cell too (uniform steps in ``u`` would be long in ``x`` near the pole). ``out`` receives
    ``(rho, eta, lam1, th)`` at the nodes ``1 .. n`` reached (contact side). ``Pi`` accumulates
    the energy. Returns ``(ok, eta, Y, Pi, u, i)``, ``i`` the first node past ``x_b``; ``ok``
    False for a non-finite state."""
    store = out.shape[0] > 0
    u_b = x_b * x_b
    while True:
        xi = i * h
        target = xi * xi if xi < x_b else u_b
        u_cell = xi * xi - ((i - 1) * h) ** 2
        ms = m_coarse if xi <= x_fine else m_fine
        dxm = h / ms
        while u < target:
            H = target - u
            if i == 1 and H > u:
                H = u
            if ms > 1:
                if H > u_cell / ms:
                    H = u_cell / ms
                if i == 1:
                    hx = (2.0 * math.sqrt(u) + dxm) * dxm
                    if H > hx:
                        H = hx
            eta, Y, dpi = rk4_lock(u, H, eta, Y, p, alpha, k, l, h, coef, R, xa, m)
            Pi += dpi
            u = u + H
            if abs(u - target) < 1e-14 * target:
                u = target
            if not (math.isfinite(eta) and math.isfinite(Y)):
                return False, eta, Y, Pi, u, i
        if xi <= x_b * (1.0 + 1e-14):
            if store and i <= n:
                r, s, sp = lock_eval(xi, h, coef, R, xa, m)
                th = lock_angle(xi, Y, s, r / xi, alpha)
                store_row(out, i, r, eta, s / math.cos(th), th)
            i += 1
            if xi >= x_b * (1.0 - 1e-14):
                break
        else:
            break
    return True, eta, Y, Pi, u, i


@njit(cache=True)
def edge_state(x_edge, Y, mode, s_plus, alpha, h, coef, R, xa, m):
    """The edge ``x*`` from the contact side's ``Y = V/x^2`` (mode 0: the outer slope is the
    map's, ``rho'`` continuous; 1: ``s_plus``, ``th+`` from ``V`` continuity). Returns ``(lam2,
    s_edge, lam1_minus, th_minus, th_plus, V, lam1_plus, T_plus)``, the last two (with ``lam2``)
    the outer zone's start ``(lam1, T = th/x)``."""
    r, s, sp = lock_eval(x_edge, h, coef, R, xa, m)
    lam2 = r / x_edge
    th_m = lock_angle(x_edge, Y, s, lam2, alpha)
    lam1_m = s / math.cos(th_m)
    V = x_edge * x_edge * Y
    if mode == 0:
        sp_out = s
        th_p = th_m
    else:
        sp_out = s_plus
        th_p = theta_from_force(V / x_edge, s_plus, lam2, alpha, th_m)
    return lam2, s, lam1_m, th_m, th_p, V, sp_out / math.cos(th_p), th_p / x_edge


@njit(cache=True)
def outer_zone(i, u, z0, z1, z2, z3, Pi, p, alpha, k, l, h, n, out):
    """The outer (free, no spring) zone from the edge ``(u, z)`` to the clamped edge ``x_n``,
    node ``i`` the first past the edge. A kink at the edge (``rho'`` jumps) excites the modes of
    the regular singular point, which vary on the scale ``x``: steps stay below 10 % of ``x``
    (several sub-steps per cell only when the edge is within ten cells of the pole). ``out``
    receives the nodes ``i .. n``; ``Pi`` accumulates the energy. Returns ``(ok, rho_f, eta_f,
    Pi)``; ``ok`` False for a non-physical state."""
    store = out.shape[0] > 0
    while i <= n:
        xi = i * h
        target = xi * xi
        while u < target:
            x_next = min(xi, 1.1 * math.sqrt(u))
            H = target - u if x_next >= xi else x_next * x_next - u
            z0, z1, z2, z3, dpi = rk4_free(u, H, z0, z1, z2, z3, p, alpha, k, l)
            Pi += dpi
            u = u + H
            if x_next >= xi:
                u = target
            if not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z1) and math.isfinite(z3)):
                return False, 0.0, 0.0, Pi
        if store:
            store_row(out, i, xi * z0, z1, z2, xi * z3)
        i += 1
    xf = math.sqrt(u)
    return True, xf * z0, z1, Pi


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
    eta, T, Pi, lam0 = locked_pole(t0, p, alpha, k, l, h, coef, R, xa, m, x0)
    if out.shape[0] > 0:
        store_row(out, 0, 0.0, t0, lam0, 0.0)
    # inner (locked) zone: graded entry into the first cell, then node to node, then to the edge
    ok, eta, T, Pi, u, i = lock_march(eta, T, Pi, x0 * x0, 1, x_edge, p, alpha, k, l, h, coef, R,
                                      xa, m, n, 1, 1, -1.0, out)
    if not ok:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p
    lam2, s, lam1_m, th_m, th_p, V, lam1_p, T_p = edge_state(x_edge, T, mode, s_plus, alpha, h,
                                                             coef, R, xa, m)
    eta_edge = eta
    if shift:
        p = p + k * (l - eta)
        eta = l
    # outer (free) zone from the edge to the clamped edge
    ok, rho_f, eta_f, Pi = outer_zone(i, u, lam2, eta, lam1_p, T_p, Pi, p, alpha, k, l, h, n, out)
    if not ok:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p
    return OK, rho_f, eta_f, eta_edge, Pi, lam1_m, s, th_m, th_p, V, p


@njit(cache=True)
def set_trial(coef, R, xa, mf, txs, tss, npts, s_new, x_new):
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


class LockedShot(NamedTuple):
    """Result of :func:`shoot_locked` by name (the compiled kernel returns the plain tuple)."""

    status: int  # OK or BREAKDOWN
    rho_f: float  # rho(1/beta)
    eta_f: float  # eta(1/beta)
    eta_edge: float  # eta(x*) (before the shift)
    Pi: float  # total potential energy / (2 pi C1 h Rf^2)
    lam1_minus: float  # lam1 on the contact side of the edge
    s_edge: float  # locked map's slope r'(x*)
    th_minus: float  # slope angle on the contact side
    th_plus: float  # slope angle on the free side
    V: float  # vertical membrane force x W1 sin th at the edge
    p_outer: float  # the outer zone's pressure (p, or p + k c with shift)


def shoot(lm: LockedMap, t0, p, x_edge, mode, s_plus, alpha, beta, k, l, n, x0, out=None,
          shift=False, m=None) -> LockedShot:
    """:func:`shoot_locked` through the first ``m`` (default all frozen) intervals of ``lm``,
    with its result by name; ``out`` as there (default: no fields stored)."""
    out = np.zeros((0, 4)) if out is None else out
    return LockedShot(*shoot_locked(t0, p, x_edge, mode, s_plus, alpha, beta, k, l, lm.h, lm.coef,
                                    lm.R, lm.xa, lm.m if m is None else m, n, x0, out, shift))
