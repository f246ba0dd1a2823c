"""Independent solves by scipy collocation (``solve_bvp``): the third method.

Used by the work-precision benchmark and by the tests as an independent check of the shooting.

A different discretisation and root finder from the package's shooting: x-form equations (not the
u = x^2 form), vectorised numpy right-hand sides written here from docs/physics.md, 'The x-form'
(only the material law ``physics.dw_*`` is shared), 4th-order Lobatto collocation with mesh
adaptation to a residual tolerance ``tol``.

* :func:`free_state`  - free membrane or frictionless contact at a given pressure ``p``.
  Unknown parameters ``(lam0, t0)`` (+ the contact radius ``x*`` for frictionless contact: two
  zones, each mapped to ``s in [0, 1]``, split where ``eta = l``).
* :func:`locked_state` - adhesive inflation end state / deflation state with a given locked map
  Returns ``(t0, p or s+, mesh nodes)``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_bvp

from . import physics

X0 = 1e-4  # pole start of the collocation (series truncation O(x0^4) in eta)


def rhs_x(x, y, p, alpha, k, l, spring):
    """x-form dy/dx of y = (rho, eta, lam1, th), vectorised (docs/physics.md, 'The x-form')."""
    rho, eta, lam1, th = y
    lam2 = rho / x
    c, s = np.cos(th), np.sin(th)
    w1 = physics.dw_dlam1(lam1, lam2, alpha)
    w2 = physics.dw_dlam2(lam1, lam2, alpha)
    w11 = physics.d2w_dlam1dlam1(lam1, lam2, alpha)
    w12 = physics.d2w_dlam1dlam2(lam1, lam2, alpha)
    q = p - k * (eta - l) if spring else p + 0.0 * eta
    return np.vstack([lam1 * c, lam1 * s,
                      (w2 * c - w1 - w12 * (lam1 * c - lam2)) / (x * w11),
                      -(w2 * s + q * rho * lam1) / (x * w1)])


def free_state(case, p, guess_profile, tol=1e-8, mesh=41, max_nodes=200000):
    """Free / frictionless equilibrium at pressure ``p`` by collocation.

    ``guess_profile``: a (coarse) :class:`membrane_contact.solvers.Profile` used as the initial
    guess only. Returns ``dict(t0, lam0, rho_star, x_star, nodes, sol)``; raises RuntimeError if
    solve_bvp fails.
    """
    a, beta, k, l = case.alpha, case.beta, case.k, case.l
    X1 = 1.0 / beta
    gx = guess_profile.x
    G = np.vstack([guess_profile.rho, guess_profile.eta, guess_profile.lam1, guess_profile.th])
    lam0_g, t0_g = guess_profile.lam2[0], guess_profile.eta[0]

    def interp(xq):
        return np.vstack([np.interp(xq, gx, g) for g in G])

    contact = case.contact == "frictionless" and t0_g > l
    s = np.linspace(0.0, 1.0, mesh)
    if not contact:
        def rhs(s, y, prm):
            x = X0 + s * (X1 - X0)
            return rhs_x(x, y, p, a, k, l, False) * (X1 - X0)

        def bc(ya, yb, prm):
            lam0, t0 = prm
            y0 = physics.pole_series(X0, lam0, t0, p, a)
            return np.array([ya[0] - y0[0], ya[1] - y0[1], ya[2] - y0[2], ya[3] - y0[3],
                             yb[0] - 1.0, yb[1]])

        sol = solve_bvp(rhs, bc, s, interp(X0 + s * (X1 - X0)), p=[lam0_g, t0_g], tol=tol,
                        bc_tol=1e-13, max_nodes=max_nodes)
        if not sol.success:
            raise RuntimeError(f"solve_bvp (free, {case.describe()}): {sol.message}")
        return dict(lam0=sol.p[0], t0=sol.p[1], rho_star=0.0, x_star=0.0, nodes=sol.x.size,
                    sol=sol)

    xs_g = guess_profile.x_star

    def rhs(s, y, prm):
        xs = prm[2]
        xi = X0 + s * (xs - X0)
        xo = xs + s * (X1 - xs)
        return np.vstack([rhs_x(xi, y[:4], p, a, k, l, True) * (xs - X0),
                          rhs_x(xo, y[4:], p, a, k, l, False) * (X1 - xs)])

    def bc(ya, yb, prm):
        lam0, t0, xs = prm
        y0 = physics.pole_series(X0, lam0, t0, p - k * (t0 - l), a)
        return np.array([ya[0] - y0[0], ya[1] - y0[1], ya[2] - y0[2], ya[3] - y0[3],
                         yb[1] - l,
                         ya[4] - yb[0], ya[5] - yb[1], ya[6] - yb[2], ya[7] - yb[3],
                         yb[4] - 1.0, yb[5]])

    y = np.vstack([interp(X0 + s * (xs_g - X0)), interp(xs_g + s * (X1 - xs_g))])
    sol = solve_bvp(rhs, bc, s, y, p=[lam0_g, t0_g, xs_g], tol=tol, bc_tol=1e-13,
                    max_nodes=max_nodes)
    if not sol.success:
        raise RuntimeError(f"solve_bvp (frictionless, {case.describe()}): {sol.message}")
    lam0, t0, xs = sol.p
    return dict(lam0=lam0, t0=t0, x_star=xs, rho_star=float(sol.y[0, -1]), nodes=sol.x.size,
                sol=sol)


# ------------------------------------------------------------------------------------------------
# locked zone (adhesive): tests/test_adhesive.py::_bvp_state, with the tolerance exposed


def locked_angle(x, V, rp, lam2, alpha):
    """Meridian angle ``th`` of a locked point from its vertical force ``V = x W1 sin th`` with
    ``lam1 = r'/cos th`` (docs/physics.md, 'The locked zone'): vectorised Newton."""
    th = np.arcsin(np.clip(V / (x * physics.dw_dlam1(rp, lam2, alpha)), -0.99, 0.99))
    for _ in range(60):
        c, s = np.cos(th), np.sin(th)
        lam1 = rp / c
        w1 = physics.dw_dlam1(lam1, lam2, alpha)
        f = x * w1 * s - V
        df = x * (physics.d2w_dlam1dlam1(lam1, lam2, alpha) * lam1 * s * s / c + w1 * c)
        step = f / df
        th = th - step
        if np.max(np.abs(step)) < 1e-15:
            break
    return th


def locked_state(c, lm, x_edge, mode, p_or_guess, t0_guess, s_guess=None, tol=1e-9, mesh=61,
                 max_nodes=200000):
    """Locked-zone state by collocation. mode 0 (inflation): unknown (t0, p), eta(x*) = l;
    mode 1 (deflation): p given, unknown (t0, s+). Returns ``(t0, p or s+, nodes)``."""
    x0 = X0
    X1 = 1.0 / c.beta
    lam0 = float(lm.slope(0.0)[0])

    def pressure(prm):
        return prm[1] if mode == 0 else p_or_guess

    def rhs(s, y, prm):
        p = pressure(prm)
        xi = x0 + s * (x_edge - x0)
        xo = x_edge + s * (X1 - x_edge)
        r, rp = lm(xi), lm.slope(xi)
        th = locked_angle(xi, y[1], rp, r / xi, c.alpha)
        q = p - c.k * (y[0] - c.l)
        d_out = rhs_x(xo, y[2:], p, c.alpha, c.k, c.l, False)
        return np.vstack([rp * np.tan(th) * (x_edge - x0), -q * r * rp * (x_edge - x0),
                          d_out * (X1 - x_edge)])

    def bc(ya, yb, prm):
        p = pressure(prm)
        t0 = prm[0]
        rho0, eta0, lam10, th0 = physics.pole_series(x0, lam0, t0, p - c.k * (t0 - c.l), c.alpha)
        V0 = x0 * physics.dw_dlam1(lam10, rho0 / x0, c.alpha) * math.sin(th0)
        r = float(lm(x_edge)[0])
        lam2 = r / x_edge
        V_o = x_edge * physics.dw_dlam1(ya[4], lam2, c.alpha) * math.sin(ya[5])
        last = yb[0] - c.l if mode == 0 else ya[4] * math.cos(ya[5]) - prm[1]
        return np.array([ya[0] - eta0, ya[1] - V0, ya[2] - r, ya[3] - yb[0], V_o - yb[1], last,
                         yb[2] - 1.0, yb[3]])

    s = np.linspace(0.0, 1.0, mesh)
    r_e = float(lm(x_edge)[0])
    y = np.vstack([t0_guess + (c.l - t0_guess) * s, -0.3 * s * x_edge,
                   r_e + (1.0 - r_e) * s, c.l * (1.0 - s), np.full_like(s, 1.25),
                   np.full_like(s, -0.6)])
    prm = [t0_guess, p_or_guess] if mode == 0 else [t0_guess, s_guess]
    sol = solve_bvp(rhs, bc, s, y, p=prm, tol=tol, bc_tol=1e-13, max_nodes=max_nodes)
    if not sol.success:
        raise RuntimeError(f"solve_bvp (locked zone, {c.describe()}): {sol.message}")
    return sol.p[0], sol.p[1], sol.x.size
