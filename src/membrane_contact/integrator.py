r"""Compiled fixed-step Runge-Kutta integration of the membrane equations (numba).

Why ``u = x^2``
---------------
Near the pole the equations carry ``1/x`` coefficients. Classical RK4 in ``x`` integrates the
``x^0`` and ``x^1`` parts of the regular solution exactly but makes an error of order
``(h/x)^5 x^2`` on its ``x^2`` part: the first few cells alone give a global error ``O(h^2)``.
The regular solution is even in ``x`` once written as

    z = (lam2 = rho/x,  eta,  lam1,  T = th/x),

so ``z`` is a power series in ``u = x^2``. RK4 in ``u`` integrates the ``u^0`` and ``u^1`` parts
exactly and the scheme is fourth order globally (test ``test_convergence_order``). With
``x = sqrt(u)``, ``c = cos(x T)``, ``s = sin(x T)`` the state equations of ``physics.py`` become::

    dlam2/du = (lam1 c - lam2) / (2 u)
    deta/du  = lam1 s / (2 x)
    dlam1/du = [W2 c - W1 - W12 (lam1 c - lam2)] / (2 u W11)
    dT/du    = [-(W2 s/x + q lam2 lam1)/W1 - T] / (2 u)

Steps run between the nodes of the material grid (uniform in ``x``); the first cell is entered from
the pole series at ``x0`` through geometrically graded substeps (ratio 2 in ``u``).

Segments and events
-------------------
The integration is split where an event function changes sign inside a step: the contact edge
``eta = l`` (the Winkler spring switches off there, frictionless contact) and, for the paper's
method, the point where ``lam2 = beta``. The crossing is found by regula falsi (Illinois) on the
size of the sub-step, so no Heaviside switch ever falls inside an RK step. The same iteration
(:class:`Bracket`, :func:`falsi_point`, :func:`illinois_update`) finds the roots of Python
functions whose every value is a solve (:func:`find_root`: on the rigid substrate, a listed
pressure between two path states, the edge of a listed pressure, the fold of a held edge).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from .jit import njit

from .physics import (
    d2w_dlam1dlam1,
    d2w_dlam1dlam2,
    dw_dlam1,
    dw_dlam2,
    pole_series,
)
from .types import BREAKDOWN, NO_STOP, OK  # the status codes shoot returns

CONTACT_NONE = 0
CONTACT_FRICTIONLESS = 1


@njit(cache=True)
def rhs_u(u, lam2, eta, lam1, T, p, alpha, k, l, spring):
    """``dz/du`` of the regular state in ``u = x^2`` (module docstring)."""
    x = math.sqrt(u)
    xt = x * T
    c = math.cos(xt)
    if abs(xt) < 1e-4:
        s_over_x = T * (1.0 - xt * xt / 6.0)
    else:
        s_over_x = math.sin(xt) / x
    w1 = dw_dlam1(lam1, lam2, alpha)
    w2 = dw_dlam2(lam1, lam2, alpha)
    w11 = d2w_dlam1dlam1(lam1, lam2, alpha)
    w12 = d2w_dlam1dlam2(lam1, lam2, alpha)
    q = p - k * (eta - l) if spring else p
    two_u = 2.0 * u
    dlam2 = (lam1 * c - lam2) / two_u
    deta = 0.5 * lam1 * s_over_x
    dlam1 = (w2 * c - w1 - w12 * (lam1 * c - lam2)) / (two_u * w11)
    dT = (-(w2 * s_over_x + q * lam2 * lam1) / w1 - T) / two_u
    return dlam2, deta, dlam1, dT


@njit(cache=True)
def rk4_step(u, H, z0, z1, z2, z3, p, alpha, k, l, spring):
    """One classical RK4 step of size ``H`` in ``u``."""
    a0, a1, a2, a3 = rhs_u(u, z0, z1, z2, z3, p, alpha, k, l, spring)
    h2 = 0.5 * H
    b0, b1, b2, b3 = rhs_u(u + h2, z0 + h2 * a0, z1 + h2 * a1, z2 + h2 * a2, z3 + h2 * a3,
                            p, alpha, k, l, spring)
    c0, c1, c2, c3 = rhs_u(u + h2, z0 + h2 * b0, z1 + h2 * b1, z2 + h2 * b2, z3 + h2 * b3,
                            p, alpha, k, l, spring)
    d0, d1, d2, d3 = rhs_u(u + H, z0 + H * c0, z1 + H * c1, z2 + H * c2, z3 + H * c3,
                            p, alpha, k, l, spring)
    f = H / 6.0
    return (z0 + f * (a0 + 2.0 * b0 + 2.0 * c0 + d0),
            z1 + f * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            z2 + f * (a2 + 2.0 * b2 + 2.0 * c2 + d2),
            z3 + f * (a3 + 2.0 * b3 + 2.0 * c3 + d3))


@njit(cache=True)
def edge_event(kind, z0, z1, l, beta):
    """Event function: ``eta - l`` (kind 0, contact edge) or ``lam2 - beta`` (kind 1, paper stop)."""
    if kind == 0:
        return z1 - l
    return z0 - beta


class Bracket(NamedTuple):
    """A sign-change bracket of the Illinois iteration: the ends ``lo``, ``hi`` and their values
    ``glo``, ``ghi`` (of opposite signs), and the end that moved last (``side``: -1 ``lo``, 1
    ``hi``, 0 neither)."""

    lo: float
    hi: float
    glo: float
    ghi: float
    side: int


@njit(cache=True)
def falsi_point(b):
    """The regula-falsi point of the :class:`Bracket` ``b`` (its midpoint where round-off puts
    the point on or outside an end)."""
    if b.ghi == b.glo:
        return 0.5 * (b.lo + b.hi)
    hs = (b.lo * b.ghi - b.hi * b.glo) / (b.ghi - b.glo)
    if hs <= min(b.lo, b.hi) or hs >= max(b.lo, b.hi):
        hs = 0.5 * (b.lo + b.hi)
    return hs


@njit(cache=True)
def illinois_update(b, x, g):
    """The :class:`Bracket` after the value ``g`` at ``x``: ``x`` replaces the end of the same
    sign; an end kept twice in a row has its value halved (the Illinois rule, which keeps regula
    falsi superlinear)."""
    lo, hi, glo, ghi, side = b.lo, b.hi, b.glo, b.ghi, b.side
    if (g > 0.0) == (glo > 0.0):
        lo, glo = x, g
        if side == -1:
            ghi *= 0.5
        side = -1
    else:
        hi, ghi = x, g
        if side == 1:
            glo *= 0.5
        side = 1
    return Bracket(lo, hi, glo, ghi, side)


@njit(cache=True)
def locate_event(kind, u, H, z0, z1, z2, z3, g_a, g_b, p, alpha, k, l, beta, spring):
    """Sub-step ``H*`` in ``(0, H]`` at which the event changes sign, by the Illinois iteration
    (:func:`falsi_point`, :func:`illinois_update`) on the size of the sub-step."""
    b = Bracket(0.0, H, g_a, g_b, 0)
    hs = H
    g = g_b
    for _ in range(60):
        hs = falsi_point(b)
        y0, y1, y2, y3 = rk4_step(u, hs, z0, z1, z2, z3, p, alpha, k, l, spring)
        g = edge_event(kind, y0, y1, l, beta)
        if g == 0.0 or (b.hi - b.lo) < 1e-15 * H:
            break
        b = illinois_update(b, hs, g)
        if abs(g) < 1e-15:
            break
    # return a sub-step on the far side of the sign change (or on it) so the march advances
    return hs if g == 0.0 or abs(g) < 1e-15 else b.hi


def find_root(f, a, b, fa, fb, tol, max_iter=80):
    """Root of ``f`` in the bracket ``[a, b]`` (``fa fb <= 0``) by the Illinois iteration of
    :func:`locate_event`, for a Python ``f(x) -> (value, payload)`` (each value a solve of its
    own); stops at ``|value| <= tol``. Returns ``(x, payload)``: the last iterate and its payload
    after ``max_iter`` iterations (``(b, None)`` for none)."""
    br = Bracket(float(a), float(b), float(fa), float(fb), 0)
    x, pay = b, None
    for _ in range(max_iter):
        x = falsi_point(br)
        fx, pay = f(x)
        if abs(fx) <= tol:
            return x, pay
        br = illinois_update(br, x, float(fx))
    return x, pay


@njit(cache=True)
def bad_state(z0, z1, z2, z3):
    return not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z1) and math.isfinite(z3))


@njit(cache=True, inline="always")
def free_step(i, u, u_end, z0, z1, z2, z3, p, alpha, k, l, contact, spring, x_star, rho_star):
    """One RK4 step from ``(u, z)`` towards ``u_end`` in cell ``i`` (in the first cell at most
    ``u`` long: the graded entry), split at a contact-edge crossing inside it (frictionless:
    ``eta = l``, where the spring switches). Returns ``(ok, y0, y1, y2, y3, H, spring, x_star,
    rho_star)``: the state after the step ``H`` taken, with the crossing recorded; ``ok`` False
    for a non-physical state (:func:`bad_state`)."""
    H = u_end - u
    if i == 0 and H > u:
        H = u
    y0, y1, y2, y3 = rk4_step(u, H, z0, z1, z2, z3, p, alpha, k, l, spring)
    if bad_state(y0, y1, y2, y3):
        return False, y0, y1, y2, y3, H, spring, x_star, rho_star
    if contact == CONTACT_FRICTIONLESS:
        ga = edge_event(0, z0, z1, l, 1.0)
        gb = edge_event(0, y0, y1, l, 1.0)
        if (ga > 0.0) != (gb > 0.0):
            hs = locate_event(0, u, H, z0, z1, z2, z3, ga, gb, p, alpha, k, l, 1.0, spring)
            y0, y1, y2, y3 = rk4_step(u, hs, z0, z1, z2, z3, p, alpha, k, l, spring)
            x_star = math.sqrt(u + hs)
            return True, y0, l, y2, y3, hs, not spring, x_star, x_star * y0
    return True, y0, y1, y2, y3, H, spring, x_star, rho_star


@njit(cache=True)
def store_row(out, i, rho, eta, lam1, th):
    """Row ``i`` of a stored profile ``out``: ``(rho, eta, lam1, th)``."""
    out[i, 0] = rho
    out[i, 1] = eta
    out[i, 2] = lam1
    out[i, 3] = th


@njit(cache=True)
def shoot(lam0, t0, p, alpha, beta, k, l, contact, nodes, n_grid, x0, stop_at_beta, out):
    """Integrate from the pole series at ``x0`` over ``nodes`` (material radii, increasing).

    Parameters
    ----------
    lam0, t0, p : pole stretch, pole height, pressure.
    alpha, beta, k, l : material, pre-stretch, substrate stiffness and height.
    contact : ``CONTACT_NONE`` or ``CONTACT_FRICTIONLESS`` (spring where ``eta > l``).
    nodes : (m,) float array; ``nodes[0] > x0``; the material grid nodes ``x_1 ... x_m``.
        ``nodes[n_grid - 1] == 1/beta`` is the clamped edge.
    n_grid : number of nodes up to the edge (integration stops there unless ``stop_at_beta``).
    stop_at_beta : if True (paper's method) integrate past nodes until ``lam2 = beta``.
    out : (m + 1, 4) float array or (0, 4); filled with ``(rho, eta, lam1, th)`` at the pole and at
        each node reached when it has rows.

    Returns
    -------
    status, rho_f, eta_f, x_f, x_star, rho_star
        ``x_f`` is where integration ended (``1/beta``, or where ``lam2 = beta``); ``x_star``,
        ``rho_star`` the last contact-edge crossing (0 if none).
    """
    spring = contact == CONTACT_FRICTIONLESS and t0 > l
    q0 = p - k * (t0 - l) if spring else p
    rho, eta, lam1, th = pole_series(x0, lam0, t0, q0, alpha)
    z0, z1, z2, z3 = rho / x0, eta, lam1, th / x0
    store = out.shape[0] > 0
    if store:
        store_row(out, 0, 0.0, t0, lam0, 0.0)
    x_star = 0.0
    rho_star = 0.0
    u = x0 * x0
    m = nodes.shape[0] if stop_at_beta else n_grid
    budget = 4 * m + 200  # substeps: graded entry + one per cell + event splits
    for i in range(m):
        u_end = nodes[i] * nodes[i]
        # graded entry into the first cell (ratio 2 in u), then one step per cell
        while u < u_end:
            budget -= 1
            if budget < 0:
                return BREAKDOWN, 0.0, 0.0, math.sqrt(u), x_star, rho_star
            # (a contact edge inside the step: split there)
            ok, y0, y1, y2, y3, H, spring, x_star, rho_star = free_step(
                i, u, u_end, z0, z1, z2, z3, p, alpha, k, l, contact, spring, x_star, rho_star)
            if not ok:
                return BREAKDOWN, 0.0, 0.0, math.sqrt(u), x_star, rho_star
            if stop_at_beta:
                ga = edge_event(1, z0, z1, l, beta)
                gb = edge_event(1, y0, y1, l, beta)
                if (ga > 0.0) != (gb > 0.0):
                    hs = locate_event(1, u, H, z0, z1, z2, z3, ga, gb, p, alpha, k, l, beta, spring)
                    y0, y1, y2, y3 = rk4_step(u, hs, z0, z1, z2, z3, p, alpha, k, l, spring)
                    xf = math.sqrt(u + hs)
                    return OK, xf * y0, y1, xf, x_star, rho_star
            z0, z1, z2, z3 = y0, y1, y2, y3
            u = u + H
            if abs(u - u_end) < 1e-14 * u_end:
                u = u_end
        if store:
            x = nodes[i]
            store_row(out, i + 1, x * z0, z1, z2, x * z3)
    if stop_at_beta:
        xf = math.sqrt(u)
        return NO_STOP, xf * z0, z1, xf, x_star, rho_star
    xf = math.sqrt(u)
    return OK, xf * z0, z1, xf, x_star, rho_star


def material_nodes(beta: float, n: int, extend: float = 1.0) -> np.ndarray:
    """Uniform material grid nodes ``x_i = i / (beta n)``, ``i = 1 .. round(extend n)``."""
    m = int(round(extend * n))
    return np.arange(1, m + 1, dtype=float) / (beta * n)
