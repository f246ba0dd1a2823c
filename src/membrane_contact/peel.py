r"""Peeling on deflation: the energy release rate ``G`` (sec. 4, eq. 25) and pull-off points.

At a deflated pressure ``p`` a contact zone of material extent ``x*`` is locked at the positions
``r(x)`` of the adhesive inflation (its stored locked map). Each ``(p, x*)`` is one equilibrium
with unknowns ``(t0, s+)`` (:func:`membrane_contact.newton.newton_contact`) and total potential
energy ``Pi(x*)`` (eq. 10, with the eq. 9 substrate term over the whole contact zone).

Two routes to ``G``
-------------------
Peeling a segment ``dx*`` of deformed length ``dS = lam1^- dx*`` (``lam1`` on the contact side) at
fixed ``p`` gives, per ``2 pi C1 h Rf^2`` and per unit deformed area (eq. 25)::

    G = (Pi(x*) - Pi(x* - dx*)) / (rho* dS).

*Energy differences* (``G_fd``): the quotient at ``dx* = h/8, h/16, h/32``, Richardson-extrapolated
to ``dS -> 0``. *Edge formula* (``G``): the limit in closed form. Differentiating ``Pi`` with respect
to ``x*`` at equilibrium, with ``rho(x*+) = r(x*)`` and ``eta`` continuous, leaves only edge terms::

    dPi/dx* = L^- - L^+ + P (eta'^+ - eta'^-) - H^+ (r' - rho'^+)

with the energy densities ``L^- = w x + (p/2) r^2 eta' + (k/2) (eta - l)^2 r r'`` (contact side)
and ``L^+ = w x + (p/2) rho^2 eta'`` (free side), ``P = x W1 eta'/lam1 + (p/2) rho^2`` (continuous:
the vertical force ``V`` is) and ``H^+ = x W1 rho'/lam1`` on the free side. ``G = dPi/dx* /
(rho* lam1^-)``. At the state the adhesive inflation reaches at ``p`` the edge is smooth
(``rho'``, ``eta'`` continuous, ``eta = l``) and every term vanishes: ``G = 0`` there (sec. 5.4).

Admissible states
-----------------
A contact extent ``x*`` exists at ``p`` only if the inflation reached it at a pressure ``>= p``:
``x*_inf(p) <= x* <= x*_end``. Curves start at ``x*_inf(p)`` (or near the pole below onset).
"""
from __future__ import annotations

import math

import numpy as np

from . import stiff
from .adhesive import AdhesiveSolver, parent_of
from .continuation import physical_stop
from .locked import shoot
from .physics import dw_dlam1, strain_energy, stress_resultants
from .types import OK, Settings, SolveError

X_FLOOR = 1e-6  #: smallest contact-extent step of state_from, relative to its start extent


class PeelSolver:
    """Equilibria with the locked zone ``[0, x*]`` at fixed pressure, and their ``G``."""

    def __init__(self, inflation, settings: Settings, name=None):
        self.case, self.lm = parent_of(inflation, settings, "peeling", name)
        self.settings = settings
        self.solver = AdhesiveSolver(self.case, settings)
        self.p_onset = float(inflation.attrs["p_onset"])
        self.p_inflate = float(inflation.attrs["p_end"])
        adh = inflation["x_star"].values > 0.0
        # inflation path in the contact regime: x*(p), increasing; onset is x* = 0
        p_path = np.concatenate([[self.p_onset], inflation["p"].values[adh]])
        x_path = np.concatenate([[0.0], inflation["x_star"].values[adh]])
        order = np.argsort(p_path)
        p_path, x_path = p_path[order], x_path[order]
        keep = np.concatenate([[True], np.diff(p_path) > 0])
        from scipy.interpolate import PchipInterpolator  # here: costs every job ~0.3 s

        self._x_of_p = PchipInterpolator(p_path[keep], x_path[keep])
        self.t0_end = float(inflation["t0"].values[-1])
        self.lam0 = float(inflation["lam0"].values[-1])  # the locked pole stretch

    def x_inflation(self, p: float) -> float:
        """Material contact extent the adhesive inflation reaches at ``p`` (0 below onset)."""
        if p <= self.p_onset:
            return 0.0
        return float(self._x_of_p(min(p, self.p_inflate)))

    def state(self, p, x_edge, guess):
        """``(t0, s+)``, iterations, residual and the edge quantities of the state ``(p, x*)``."""
        zz, it, res = self.solver.contact_state(self.lm, p, guess, x_edge=x_edge)
        return zz, self.edge(p, x_edge, zz)

    def state_from(self, p, x_edge, x_from, z_from):
        """:meth:`state` at ``x_edge`` from the converged state ``z_from`` at ``x_from``. A failed
        solve is retried at half the distance from the last converged extent, down to
        ``X_FLOOR * x_from``; there the sweep stops with the physical reason of the last converged
        state (:func:`membrane_contact.continuation.physical_stop`), or the numerical error."""
        pending, last_x, last_z = [x_edge], x_from, z_from
        while True:
            xt = pending[-1]
            try:
                z, e = self.state(p, xt, last_z)
            except SolveError as err:
                if abs(xt - last_x) > X_FLOOR * x_from:
                    pending.append(0.5 * (last_x + xt))
                    continue
                prof = self.solver.profile(self.lm, last_z[0], p, last_x, 1, last_z[1], self.lam0)
                raise (physical_stop(f"{self.case.describe()}: peel at p={p:.6g} from x*={last_x:.6g}"
                                     f" to x*={xt:.6g}", prof, f"the state p={p:.6g}, "
                                     f"x*={last_x:.6g}", err, float(last_z[1])) or err) from err
            pending.pop()
            last_x, last_z = xt, z
            if not pending:
                return z, e

    def edge(self, p, x_edge, zz):
        c, sv = self.case, self.solver
        ms = stiff.locked_profile(sv, zz[0], p, x_edge, 1, zz[1])
        if ms is not None:  # solved by multiple shooting: its nodes and edge (no single shot)
            out, r = sv.integrate(self.lm, zz[0], p, x_edge, 1, zz[1])
        else:
            out = np.zeros((sv.n + 1, 4))  # the fields, for the smallest principal stress
            r = shoot(self.lm, zz[0], p, x_edge, 1, zz[1], c.alpha, c.beta, c.k, c.l, sv.n,
                      sv.x0, out)
        if r.status != OK:
            raise SolveError(f"{c.describe()}: peel state p={p:.6g} x*={x_edge:.6g}: profile "
                             f"integration failed")
        lam2_all = np.empty(sv.n + 1)
        lam2_all[0] = self.lam0
        lam2_all[1:] = out[1:, 0] / sv.x[1:]
        t1, t2 = stress_resultants.py_func(out[:, 2], lam2_all, c.alpha)  # numpy, not compiled
        t_min = float(min(t1.min(), t2.min()))
        eta_e, Pi, lam1_m, s_lock, th_m, th_p, V = (r.eta_edge, r.Pi, r.lam1_minus, r.s_edge,
                                                    r.th_minus, r.th_plus, r.V)
        rho = float(self.lm(x_edge)[0])
        lam2 = rho / x_edge
        s_plus = zz[1]
        lam1_p = s_plus / math.cos(th_p)
        deta_m = s_lock * math.tan(th_m)
        deta_p = s_plus * math.tan(th_p)
        L_m = (strain_energy(lam1_m, lam2, c.alpha) * x_edge + 0.5 * p * rho * rho * deta_m
               + 0.5 * c.k * (eta_e - c.l) ** 2 * rho * s_lock)
        L_p = strain_energy(lam1_p, lam2, c.alpha) * x_edge + 0.5 * p * rho * rho * deta_p
        P = V + 0.5 * p * rho * rho
        H_p = x_edge * dw_dlam1(lam1_p, lam2, c.alpha) * math.cos(th_p)
        dPi = L_m - L_p + P * (deta_p - deta_m) - H_p * (s_lock - s_plus)
        return dict(Pi=Pi, G=dPi / (rho * lam1_m), rho_star=rho, lam1_contact=lam1_m,
                    s_plus=s_plus, t0=zz[0], t_min=t_min)

    def G_difference(self, p, x_edge, zz, e, fractions=(1 / 8, 1 / 16, 1 / 32)):
        """Eq. 25 by energy differences at ``dx* = f h`` (halving ``f``), Richardson-extrapolated.

        ``dx*`` shrinks further where ``x*`` lies closer than ``h/8`` above a grid node.

        The one-sided quotient has an error series in powers of ``dx*``; a Richardson table over
        the halving sequence removes the first ``len(fractions) - 1`` of them. Returns the
        extrapolated value and the raw quotients.
        """
        # keep x* - dx in the cell of x*: the discrete energy is smooth within a cell, not across
        # its nodes, so a difference across a node would carry the O(h^3) kink of the grid error
        h = self.solver.h
        d = x_edge - math.floor(x_edge / h * (1.0 + 1e-12)) * h
        d = h if d < 1e-9 * h else d
        scale = min(1.0, 0.9 * d / (fractions[0] * h))
        raw = []
        for f in fractions:
            dx = f * h * scale
            z2, e2 = self.state_from(p, x_edge - dx, x_edge, zz)
            raw.append((e["Pi"] - e2["Pi"]) / (e["rho_star"] * e["lam1_contact"] * dx))
        table = list(raw)
        for order in range(1, len(table)):
            fac = 2.0 ** order
            table = [(fac * table[i + 1] - table[i]) / (fac - 1.0) for i in range(len(table) - 1)]
        return table[0], raw

    def pull_off(self, p, xs, zs, G):
        """The pull-off point at ``p``: the interior minimum of ``G`` over the extents ``xs``
        (states ``zs``, values ``G``), refined by a bounded scalar minimisation between the
        neighbours of the discrete minimum. Returns ``(x*, G)``, or None at an end point."""
        i = int(np.argmin(G))
        if not 0 < i < len(xs) - 1:
            return None
        known = [(float(x), np.asarray(z, dtype=float)) for x, z in zip(xs, zs)]

        def g_of(xe):
            # from the nearest converged extent (the bounded search jumps between its ends),
            # with the sweep's step halving on the way (state_from)
            xn, zn = min(known, key=lambda kz: abs(kz[0] - xe))
            zq, eq = self.state_from(p, xe, xn, zn)
            known.append((float(xe), zq))
            return eq["G"]

        lo, hi = sorted((xs[i - 1], xs[i + 1]))
        from scipy.optimize import minimize_scalar

        opt = minimize_scalar(g_of, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
        return float(opt.x), float(opt.fun)
