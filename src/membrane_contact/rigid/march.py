r"""Rigid adhesive inflation: the history ODE of the edge, its locked map, and the inflation run.

On the zone ``rho = r(x)`` (the locked map) and ``eta = l``; the advancing edge is smooth, so the
inflation state with the edge at ``x*`` depends on ``(x*, r(x*))`` alone, ``(s, p) = S(x*, r)``
(:func:`inflation_slope`, unknowns ``(s, p)``), and the history is the scalar ODE
``dr/dx* = s(x*, r)``, marched by RK4 in ``x*``; the locked map is the cubic Hermite
interpolant of the march nodes (docs/physics.md, 'Rigid adhesive contact'). A listed pressure is
found by the Illinois iteration on ``x*`` along the map (:func:`edge_at_pressure`).
:func:`inflation_run` is this substrate's contact march (:func:`membrane_contact.models.
contact_march`): the frictionless path or the adhesive march after the free path to the onset.

Imports: continuation, fixed_zone (the step floor, ``Step``), integrator (the root finder),
physics, types, and :mod:`.free_zone`, :mod:`.path`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .. import continuation
from ..continuation import adaptive_step
from ..fixed_zone import STEP_FLOOR, Step
from ..integrator import find_root
from ..physics import strain_energy
from ..types import AXIS, CLAMPED_EDGE, PRESSURE_MAXIMUM, ContactRun, Kind, State
from .free_zone import (PRESSURE, STRETCH, RigidError, clamp, clamp_residual, grid_profile,
                        low_tension_scales, onset_profile, pressure_tol, rigid_stop, shoot_from,
                        solve, stopped)
from .path import frictionless_path

SUBSTRATE = ("rigid (k = inf): flat zone eta = l; sigma = -p on the zone, the edge line force in "
             "edge_line_force (rigid.py)")  #: the ``substrate`` attribute of rigid datasets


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

    # the names the run datasets store (lock_x, lock_s, rho_lock, lock_h)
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

    def flat(self, x):
        """``(rho, lam1) = (r, r')`` on the zone (the flat part of a profile)."""
        x = np.asarray(x, dtype=float)
        return self(x), self.slope(x)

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
            raise rigid_stop(AXIS, f"{self.case.describe()}: locked zone",
                             f"r' = {ss[i]:.3g} <= 0 at x={xx[i]:.4g}")


class InflationState(NamedTuple):
    """An adhesive inflation state (no contact: ``x_star = 0``, ``t0 < l``)."""
    p: float
    x_star: float
    rho_star: float
    s: float            # rho'(x*) on both sides (= r'(x*)); lam0 for a free state
    t0: float
    kind: str           # "free", "onset", "contact"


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
    n = settings.n
    z = solve(lambda z: clamp(shoot_from(case, n, x_star, r_star, z[0], 0.0, z[1])), guess,
              settings, f"adhesive inflation state x*={x_star:.6g}", case,
              scales=low_tension_scales(case, guess, (STRETCH, PRESSURE), float(guess[1]))).z
    return float(z[0]), float(z[1])


def edge_at_pressure(lm: RigidLockedMap, p, x_path, p_path):
    """The adhesive-inflation edge where the path first reaches ``p``: ``(x*, s)``.

    ``x_path``, ``p_path``: the edge march in march order (increasing ``x*``; ``p_path`` need not
    be monotonic, the first bracketing interval is taken). The Illinois iteration on ``x*`` in
    that interval, each value ``p(x*)`` the state :func:`inflation_slope` at ``(x*, r(x*))`` on
    the locked map, to ``|p(x*) - p| <=`` :func:`~.free_zone.pressure_tol`.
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

    x, s = find_root(gap, float(x_path[j]), float(x_path[j + 1]), float(d[j]), float(d[j + 1]),
                     pressure_tol(lm.case, p))
    return float(x), float(s)


class _EdgeMarch:
    """The nodes ``(x*, r, s, p)`` of the edge march from the onset ``on`` (steps of ``hx``, RK4
    in ``x*`` on ``dr/dx* = s(x*, r)``, a failed step halved with the extra node kept) up to the
    first node with ``p >= p_end``; the stops of :func:`adhesive_inflation`."""

    def __init__(self, case, settings, on: State, p_end: float):
        self.case, self.settings, self.on, self.p_end = case, settings, on, p_end
        self.where = f"{case.describe()}: adhesive inflation"
        self.X, self.R, self.S, self.P = [0.0], [0.0], [on.lam0], [on.p]
        self.g = np.array([on.lam0, on.p])

    def slope(self, xs, rs):
        s, p = inflation_slope(self.case, self.settings, xs, rs, self.g)
        self.g = np.array([s, p])
        return s, p

    def rk4(self, x1, _guess):
        """One RK4 step of ``dr/dx* = s`` from the last node to ``x1``: ``(r1, s1, p1)``."""
        x, r, k1 = self.X[-1], self.R[-1], self.S[-1]
        h = x1 - x
        g_in = self.g.copy()
        try:
            k2, _ = self.slope(x + 0.5 * h, r + 0.5 * h * k1)
            k3, _ = self.slope(x + 0.5 * h, r + 0.5 * h * k2)
            k4, _ = self.slope(x + h, r + h * k3)
            r1 = r + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            s1, p1 = self.slope(x + h, r1)
        except RigidError:
            self.g = g_in
            raise
        return r1, s1, p1

    def take(self, x1, sol):
        self.X.append(x1)
        self.R.append(sol[0])
        self.S.append(sol[1])
        self.P.append(sol[2])

    def falling(self) -> bool:
        return self.p_end > max(self.P) and self.P[-1] < max(self.P)

    def maximum_stop(self, what):
        P = self.P
        return rigid_stop(PRESSURE_MAXIMUM, self.where,
                          f"p={self.p_end:.6g} is not reached on the adhesive inflation path "
                          f"(maximum p={max(P):.6g}; followed beyond it to {what}, p={P[-1]:.6g} "
                          f"at x*={self.X[-1]:.6g}); lower it below the maximum")

    def profile(self):
        case, settings, X = self.case, self.settings, self.X
        if len(X) == 1:
            return onset_profile(case, settings, self.on)
        lm = RigidLockedMap(case, settings, X, self.R, self.S)
        return grid_profile(case, settings, self.P[-1], X[-1], lm.flat,
                            (self.R[-1], self.S[-1], 0.0))

    def why(self, a, b, err):
        if self.falling():
            return self.maximum_stop("its last solvable edge step")
        X, P = self.X, self.P
        return stopped(f"{self.where} from x*={a:.6g} to x*={b:.6g}", self.profile,
                       f"edge step {len(X) - 1} (p={P[-1]:.6g}, x*={X[-1]:.6g})", err)

    def run(self, hx: float):
        xb = 1.0 / self.case.beta
        X, P = self.X, self.P
        while P[-1] < self.p_end:
            on_grid = abs(X[-1] / hx - round(X[-1] / hx)) < 1e-9
            x1 = X[-1] + hx if on_grid else math.ceil(X[-1] / hx) * hx
            if x1 >= xb * (1.0 - 1e-12):
                if self.falling():
                    raise self.maximum_stop("the clamp")
                raise rigid_stop(CLAMPED_EDGE, self.where, f"x*={X[-1]:.6g} at p={P[-1]:.6g}, "
                                                           f"before p={self.p_end:.6g}")
            self.take(x1, adaptive_step(self.rk4, lambda x: None, X[-1], x1, self.take,
                                        STEP_FLOOR * xb, self.why))
        return tuple(map(np.array, (X, self.R, self.S, P)))


def adhesive_inflation(case, settings, pressures=(), p_end=None, n_lock=None,
                       onset: State | None = None) -> AdhesiveInflation:
    """Rigid adhesive inflation through the listed ``pressures`` above the onset up to ``p_end``
    (``onset``: the contact onset, default :func:`membrane_contact.continuation.onset_state`;
    the listed pressures below it are states of the free path).

    The edge is marched by RK4 in ``x*`` (``n_lock`` steps per ``1/beta``, default
    ``settings.n``; a step whose stage solves fail is retried at half the length, the extra node
    kept in the locked map); the locked map ends exactly at the state of pressure ``p_end`` (its
    first crossing). Past a maximum of ``p(x*)`` the march goes on (the path may rise again); it
    stops with ``pressure_maximum`` where it cannot (the clamp, or no solvable step) and the
    pressure has fallen, ``contact_at_edge`` at the clamp otherwise, or the reason of the last
    state.
    """
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else p_end)
    if pressures and pressures[-1] > p_end:
        raise ValueError("listed pressures must be <= p_end")
    on = continuation.onset_state(case, settings) if onset is None else onset
    hx = (1.0 / case.beta) / int(n_lock or settings.n)
    states = []
    if p_end <= on.p:
        raise RigidError(f"{case.describe()}: adhesive inflation to p={p_end:.6g} ends before "
                         f"the contact onset (p_onset = {on.p:.6g}): no locked zone")
    X, R, S, P = _EdgeMarch(case, settings, on, p_end).run(hx)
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


def _adhesive_steps(case, settings, on, pressures, p_end):
    """The steps of a rigid adhesive inflation past the onset (the march nodes, the listed
    states, the end state) and its locked map."""
    inf = adhesive_inflation(case, settings, pressures, p_end, onset=on)
    lm = inf.locked_map
    rows = [(x, r, s, p, Kind.PATH, 0) for x, r, s, p in
            zip(lm.x[1:-1], lm.r[1:-1], lm.s[1:-1], inf.nodes_p[1:-1])]
    rows += [(st.x_star, st.rho_star, st.s, st.p, Kind.LISTED, 1) for st in inf.states
             if st.kind == "contact" and st.p < p_end]
    end_kind = Kind.LISTED if p_end in pressures else Kind.PATH
    rows.sort(key=lambda r: (r[0], r[5]))
    rows.append((lm.x_end, float(lm.r[-1]), float(lm.s[-1]), p_end, end_kind, 1))
    steps = [Step(kind, p, case.l, inf.lam0_onset, 0,
                  clamp_residual(case, settings, p, xs, rs, ss, 0.0),
                  grid_profile(case, settings, p, xs, lm.flat, (rs, ss, 0.0)))
             for xs, rs, ss, p, kind, _ in rows]
    return steps, lm


def inflation_run(case, settings, onset: State | None, steps, pressures, p_end,
                  log=None) -> ContactRun:
    """The contact part of a rigid inflation (``contact`` frictionless or adhesive) after the
    free path ``steps`` (:func:`membrane_contact.continuation.free_path`), which ends at the
    contact ``onset`` (None: at ``p_end`` before it): frictionless, :func:`.path.
    frictionless_path` from the onset; adhesive, the edge march of :func:`adhesive_inflation`,
    whose nodes are the path states. Stops with a reason code where the path does."""
    on = onset
    attrs = dict(p_onset=on.p if on else -1.0, listed_pressures=pressures, p_end=p_end,
                 substrate=SUBSTRATE)
    lm = None
    if case.contact == "adhesive":
        if on is None:
            raise RigidError(f"{case.describe()}: adhesive run ends at p={p_end} before contact "
                             f"onset")
        more, lm = _adhesive_steps(case, settings, on, pressures, p_end)
        steps.extend(more)
    elif on is not None:
        for fs, kind, prof in frictionless_path(case, settings, on, pressures, p_end,
                                                settings.path_step):
            steps.append(Step(kind, fs.p, case.l, fs.lam0, fs.iterations, fs.residual, prof))
    extra = {"edge_line_force": np.zeros(len(steps))}
    return ContactRun(steps, attrs, lm, extra)
