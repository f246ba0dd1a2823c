r"""Rigid deflation and peeling: the held zone, its edge, ``G`` in closed form, the model.

After an adhesive inflation the zone ``[0, x*]`` is held at its locked positions; the edge cannot
move, ``rho'`` may jump there and the outer slope ``th^+`` is free: a state at ``(p, x*)`` has the
unknowns ``(lam1^+, th^+)`` (:func:`fixed_zone_state`), the edge ring carries the line force
``-t1^+ sin th^+`` (tensile > 0), and ``G`` has the closed form of :func:`edge_G`
(docs/physics.md, 'Rigid edge conditions', 'G on a rigid substrate'; its ``k -> inf`` relation to
the Winkler edge, :func:`winkler_edge_limit`: 'The Winkler edge layer and the limit of G').
:class:`RigidLockedZone` is this substrate's locked-zone model of
:mod:`membrane_contact.fixed_zone` (deflation, peel sweep, G by energy differences, pull-off).

Imports: fixed_zone (the model interface's records), integrator (the root finder), physics,
types, and :mod:`.free_zone`, :mod:`.march`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..fixed_zone import Edge, FixedState
from ..integrator import find_root
from ..physics import dw_dlam1, strain_energy
from ..types import AXIS, Case
from .free_zone import (ANGLE, STRETCH, RigidError, clamp, grid_profile, low_tension_scales,
                        rigid_stop, shoot_from, solve)
from .march import SUBSTRATE, AdhesiveInflation, RigidLockedMap, edge_at_pressure

TH_CROSS = 1e-8  #: th+ above this at a held edge: the free part rises above the plane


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


def edge_G(alpha, x_star, rho_star, lam1_minus, lam1_plus, th_plus):
    """Closed-form energy release rate at a rigid no-slip edge (docs/physics.md, 'G on a rigid
    substrate'), and the edge quantities: returns ``(G, EdgeState)``."""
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
    """The ``k -> inf`` limit of the Winkler edge of a fixed-zone state (docs/physics.md, 'The
    Winkler edge layer and the limit of G'): ``(th_minus, lam1_minus, G_winkler)``, from ``V``
    continuity ``x W1(r'/cos th^-, lam2) sin th^- = V^+`` and ``G_winkler = G cos th^-``."""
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


def fixed_zone_state(locked_map: RigidLockedMap, p, guess, x_edge=None) -> FixedZoneState:
    """Equilibrium at pressure ``p`` with the locked zone ``[0, x_edge]`` (default: all of it).

    ``guess = (lam1^+, th^+)`` (the end of inflation: ``(s_end, 0)``). ``th^+`` is free in
    ``[-pi, pi]``: a solution may be folded (``rho'(x*+) = lam1^+ cos th^+ <= 0``) or rise above
    the plane (``th^+ > 0``); the runs stop there (:meth:`RigidLockedZone.admissible`).
    """
    lm = locked_map
    case, n = lm.case, lm.settings.n
    xe = lm.x_end if x_edge is None else float(x_edge)
    if not 0.0 < xe <= lm.x_end * (1 + 1e-12):
        raise ValueError(f"x_edge={xe} outside the locked zone (0, {lm.x_end}]")
    re, sm = float(lm(xe)[0]), float(lm.slope(xe)[0])
    r = solve(lambda z: clamp(shoot_from(case, n, xe, re, z[0], z[1], p)), guess, lm.settings,
              f"fixed-zone state p={p:.6g} x*={xe:.6g}", case,
              lower=np.array([1e-6, -math.pi]), upper=np.array([np.inf, math.pi]),
              scales=low_tension_scales(case, guess, (STRETCH, ANGLE), float(p)))
    lam1p, thp = float(r.z[0]), float(r.z[1])
    Pi = lm.energy(0.0, xe) + shoot_from(case, n, xe, re, lam1p, thp, p)[3]
    G, edge = edge_G(case.alpha, xe, re, sm, lam1p, thp)
    return FixedZoneState(float(p), xe, re, lam1p, thp, float(case.l), float(Pi), G, edge,
                          r.iterations, r.residual)


def edge_slope(st: FixedZoneState) -> float:
    """``rho'(x*+) = lam1^+ cos th^+``: the outer slope at a held edge (``<= 0``: folded)."""
    return st.lam1_plus * math.cos(st.th_plus)


def parent_of(inflation, settings, stage, name=None):
    """``(case, locked map)`` of the rigid adhesive ``inflation`` dataset a deflation or peel
    run starts from (its stored nodes, :meth:`RigidLockedMap.from_dataset`)."""
    if inflation.attrs.get("contact") != "adhesive" or inflation.attrs.get("stage") != "inflation":
        raise ValueError(f"{stage} needs an adhesive inflation dataset")
    if settings.n != int(inflation.attrs["n_grid"]):
        raise ValueError(f"{stage} must use the inflation's grid (solver.n)")
    case = Case.from_attrs(inflation.attrs, name)
    return case, RigidLockedMap.from_dataset(inflation, case, settings)


class RigidLockedZone:
    """The rigid locked-zone model (the interface of :mod:`membrane_contact.fixed_zone`): the
    locked zone ``[0, x*]`` flat on the plane at a pressure, unknowns ``z = (lam1^+, th^+)``
    (:func:`fixed_zone_state`), the closed-form edge ``G`` (:func:`edge_G`) and the edge line
    force. A state whose free side folds back at the held edge (``rho'(x*+) <= 0``) or rises above
    the plane (``th^+ > TH_CROSS``) is not admissible: the run stops there with
    ``meridian_axis`` at the parameter of the crossing (the Illinois iteration between the last
    good and the new state)."""

    line_force = True  #: the edge ring carries a line force (docs/physics.md, 'Rigid edge conditions')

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
    def from_inflation(cls, inf: AdhesiveInflation) -> "RigidLockedZone":
        lm = inf.locked_map
        return cls(inf.case, inf.settings, lm, inf.p_end, inf.p_onset,
                   np.concatenate([[0.0], lm.x]), np.concatenate([[inf.p_onset], inf.nodes_p]))

    def x_inflation(self, p: float) -> float:
        """Material contact extent ``x*`` the adhesive inflation reaches at ``p`` (0 below onset,
        ``x_end`` above the path's end): its first crossing of ``p`` along the march
        (:func:`~.march.edge_at_pressure`)."""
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
        d, lm = st.data, self.locked_map
        return grid_profile(lm.case, lm.settings, d.p, d.x_star, lm.flat,
                            (d.rho_star, d.lam1_plus, d.th_plus))

    def edge(self, st: FixedState) -> Edge:
        d = st.data
        prof = self.profile(st)
        return Edge(d.rho_star, d.t0, edge_slope(d), d.edge.lam1_minus, d.Pi, d.G,
                    float(min(prof.t1.min(), prof.t2.min())), d.edge.line_force)

    def energy_drop(self, a, edge_a, b, edge_b) -> float:
        """``Pi(a) - Pi(b)``: the locked-zone energy of ``[x*_b, x*_a]`` plus the difference of
        the free zones (no cancellation of the whole locked-zone energy)."""
        n, p, case = self.settings.n, a.p, self.case
        free_a = shoot_from(case, n, a.x_star, a.data.rho_star, a.data.lam1_plus,
                            a.data.th_plus, p)[3]
        free_b = shoot_from(case, n, b.x_star, b.data.rho_star, b.data.lam1_plus,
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
        a = {"substrate": SUBSTRATE}
        if stage == "peel":
            a["G_fd_dx"] = "rigid.RigidLockedZone.fd_step: dx* = min(h/4, 0.45 room, x*/10), /2, " \
                           "/4 with Richardson"
            a["G_definition"] = ("eq. 25 per deformed contact area: dPi/dx* / (rho* lam1^- ); "
                                 "rigid closed form rigid.edge_G (a stiff Winkler G tends to "
                                 "G cos(th^-), README 'The rigid substrate (k = inf)')")
        return a

    def admissible(self, prev: FixedState, new: FixedState, where: str, label) -> None:
        """Raises ``meridian_axis`` where ``new`` folds at the held edge or rises above the plane,
        at the pressure or extent of the crossing between ``prev`` and ``new``."""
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
            s_c, _ = find_root(f, sa, sb, value(prev.data), value(st), 1e-10, max_iter=40)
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
            raise rigid_stop(AXIS, where,
                             f"the meridian folds back at the held contact edge, {at} (d rho/dx "
                             f"at x*+ = lam1+ cos th+ -> 0: th+ -> -pi/2), after {after}")
        raise rigid_stop(AXIS, where,
                         f"the free part crosses the substrate plane at the held contact edge, "
                         f"{at} (th+ -> 0+: it would penetrate the rigid substrate), after {after}")
