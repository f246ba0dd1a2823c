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
from .fixed_zone import Edge, FixedState
from .locked import shoot
from .physics import dw_dlam1, strain_energy, stress_resultants
from .types import NUM_INTEGRATION, OK, Settings, SolveError

FD_FRACTION = 0.125  #: first peel step of G by energy differences, in grid cells h


class WinklerLockedZone:
    """The Winkler locked-zone model (the interface of :mod:`membrane_contact.fixed_zone`):
    equilibria with the locked zone ``[0, x*]`` at a pressure, unknowns ``z = (t0, s+)``, and
    their edge quantities and energy."""

    line_force = False  #: the springs carry the edge load as a distributed tension

    def __init__(self, inflation, settings: Settings, stage: str = "peeling", name=None):
        self.case, self.locked_map = parent_of(inflation, settings, stage, name)
        self.settings = settings
        self.solver = AdhesiveSolver(self.case, settings)
        self.x_end = self.locked_map.x_end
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
        """Material contact extent the adhesive inflation reaches at ``p`` (0 below onset): the
        monotone cubic interpolant of the inflation path ``x*(p)``."""
        if p <= self.p_onset:
            return 0.0
        return float(self._x_of_p(min(p, self.p_inflate)))

    def start_guess(self) -> np.ndarray:
        return np.array([self.t0_end, float(self.locked_map.slope(self.x_end)[0])])

    def solve(self, p, x_edge, guess) -> FixedState:
        """The state ``(p, x*)``: unknowns ``(t0, s+)`` (``AdhesiveSolver.contact_state``)."""
        zz, it, res = self.solver.contact_state(self.locked_map, p, guess, x_edge=x_edge)
        return FixedState(p, x_edge, zz, float(zz[0]), it, res)

    def admissible(self, prev: FixedState, new: FixedState, where: str, label) -> None:
        """Every solved state is one (a fold shows as a failed solve, ``physical_stop``)."""

    def edge_slope(self, st: FixedState) -> float:
        return float(st.z[1])

    def profile(self, st: FixedState):
        return self.solver.profile(self.locked_map, st.z[0], st.p, st.x_star, 1, st.z[1],
                                   self.lam0)

    def energy_drop(self, a, edge_a, b, edge_b) -> float:
        return edge_a.Pi - edge_b.Pi

    def fd_step(self, x_edge: float) -> float:
        """``h/8``, shrunk where ``x*`` lies closer than that above a grid node: the discrete
        energy is smooth within a cell, not across its nodes, so a difference across a node
        would carry the ``O(h^3)`` kink of the grid error."""
        h = self.solver.h
        d = x_edge - math.floor(x_edge / h * (1.0 + 1e-12)) * h
        d = h if d < 1e-9 * h else d
        return FD_FRACTION * h * min(1.0, 0.9 * d / (FD_FRACTION * h))

    def attrs(self, stage: str) -> dict:
        a = {"shooting": self.solver.shooting}
        if stage == "peel":
            h = self.solver.h
            a = {"G_fd_dx": f"h/8, h/16, h/32 with Richardson (h = {h:.6g})", **a}
        return a

    def edge(self, st: FixedState) -> Edge:
        """The edge quantities of ``st``, ``G`` by the edge formula (module docstring)."""
        c, sv, p, x_edge, zz = self.case, self.solver, st.p, st.x_star, st.z
        lm = self.locked_map
        ms = stiff.locked_profile(sv, zz[0], p, x_edge, 1, zz[1])
        if ms is not None:  # solved by multiple shooting: its nodes and edge (no single shot)
            out, r = sv.integrate(lm, zz[0], p, x_edge, 1, zz[1])
        else:
            out = np.zeros((sv.n + 1, 4))  # the fields, for the smallest principal stress
            r = shoot(lm, zz[0], p, x_edge, 1, zz[1], c.alpha, c.beta, c.k, c.l, sv.n,
                      sv.x0, out)
        if r.status != OK:
            raise SolveError(f"{c.describe()}: peel state p={p:.6g} x*={x_edge:.6g}: profile "
                             f"integration failed", limit=NUM_INTEGRATION)
        lam2_all = np.empty(sv.n + 1)
        lam2_all[0] = self.lam0
        lam2_all[1:] = out[1:, 0] / sv.x[1:]
        t1, t2 = stress_resultants.py_func(out[:, 2], lam2_all, c.alpha)  # numpy, not compiled
        t_min = float(min(t1.min(), t2.min()))
        eta_e, Pi, lam1_m, s_lock, th_m, th_p, V = (r.eta_edge, r.Pi, r.lam1_minus, r.s_edge,
                                                    r.th_minus, r.th_plus, r.V)
        rho = float(lm(x_edge)[0])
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
        return Edge(rho, zz[0], s_plus, lam1_m, Pi, dPi / (rho * lam1_m), t_min)
