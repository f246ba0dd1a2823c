"""Adhesive inflation and deflation by collocation, with a locked map of its own.

An independent route to the adhesive states of the shooting (``locked.py``, ``adhesive.py``):
scipy ``solve_bvp`` on the x-form equations of :mod:`membrane_contact.collocation` (only
``collocation.rhs_x``, ``collocation.locked_angle``, ``collocation.free_state`` and the material
law of ``physics`` are shared), and its own discretisation of the contact history.

The history (docs/physics.md, 'The history as an ODE in x*'): every point locks at the deformed
radius it has when the edge passes it, and during inflation the outer slope at the edge equals
the slope of the locked map at its growing end, ``dr/dx*(x*) = s(x*)``. The route marches the
edge over a uniform grid ``x_j = j dx`` (not the material grid of the shooting):

* **The map** (:class:`SlopeMap`) stores at each node the slope ``s_j`` and a node derivative
  ``d_j``. On ``[x_{j-1}, x_j]`` the slope is the cubic Hermite interpolant of ``(s, d)`` at the
  two ends, and ``r`` its exact integral. ``d_j`` is the derivative at ``x_j`` of the quadratic
  through the last three nodes (a backward difference), so an interval never changes once its
  right node is known (the zone is frozen) and the slope is C1 across nodes. The first interval
  is linear. ``r`` of a smooth slope is third order in ``dx`` (measured 2.97-2.99 on
  ``s = cos x``); the listed states of the adhesive fit example converge to the shooting's at
  about fourth order (tests/test_collocation_adhesive.py). The shooting's map is the
  Adams-Moulton polynomial of ``Settings.lock_points`` nodes on the material grid.
* **A node state** (edge at ``x_j``): two zones, the locked zone ``[x0, x_j]`` with state
  ``(eta, V)`` and ``rho = r`` prescribed, the free outer zone ``[x_j, 1/beta]`` with
  ``(rho, eta, lam1, th)``, each mapped to ``s in [0, 1]``. Unknown parameters ``(t0, p, s_j)``;
  conditions: the pole series (``lam0 = s_0``), ``rho``, ``eta`` and ``V`` continuous at the
  edge, ``eta(x_j) = l``, the inflation edge condition ``rho'(x_j+) = s_j`` (the new node's slope
  is the state's own outer slope), and the clamp. The node's ``s_j`` enters the locked zone
  through the map's last interval, so the scheme is implicit.
* **A pressure state** at a listed ``p`` between nodes ``J`` and ``J + 1``: the same with the
  trial interval ``[x_J, x*]``, unknowns ``(t0, x*, s*)``.
* **A held state** (deflation, docs/physics.md, 'Edge conditions of a locked zone'): the map of
  the inflation's end state (its nodes plus the end state's trial node) fixed, ``p`` given,
  unknowns ``(t0, s+)`` with ``rho'(x*+) = s+``; ``eta(x*)`` free.
* **The onset** (``t0 = l``) from the free collocation path (``collocation.free_state`` at
  pressures found by Brent's method on ``t0(p) - l``); the first node state starts from it, with
  ``s_0`` the onset's pole stretch ``lam0``.

Each state starts from the previous one's solution, re-evaluated at the same material points
(:func:`_guess`), and its parameters extrapolated along the nodes.

* **Peeling** (:func:`edge_G`, :func:`pull_off`, :func:`detachment_pressure`): held states with
  the edge moved inwards over the same map, ``G`` by the edge formula (docs/physics.md, 'G by
  the edge formula') from both sides of the collocation solution, the interior minimum of
  ``G`` over the admissible extents, and the pressure where it equals ``w``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq

from . import physics
from .collocation import X0, free_state, locked_angle, rhs_x

MESH = 81  # nodes of the initial collocation mesh of a state (solve_bvp refines it to tol)


class AdhesivePath(NamedTuple):
    """Result of :func:`adhesive_path`: listed states and the marched history."""

    t0_inflate: np.ndarray      # pole height at pressures_inflate
    rho_inflate: np.ndarray     # contact radius rho* (0 where free)
    x_inflate: np.ndarray       # material edge x* (0 where free)
    t0_deflate: np.ndarray      # pole height at pressures_deflate (held zone)
    rho_deflate: np.ndarray     # contact radius (the end state's, held)
    p_onset: float              # first touching, t0 = l
    nodes: SimpleNamespace      # x, s, p, t0 of the node states
    end: object                 # LockedSolution at the highest pressure (its map is held)


@dataclass(frozen=True)
class SlopeMap:
    """Locked map ``r(x)`` on ``[0, x[-1]]`` from node slopes ``s`` and node derivatives ``d``:
    cubic Hermite slope per interval, ``r`` its integral (``R`` at the nodes)."""

    x: np.ndarray
    s: np.ndarray
    d: np.ndarray
    R: np.ndarray

    @classmethod
    def start(cls, lam0: float) -> "SlopeMap":
        return cls(np.zeros(1), np.array([lam0]), np.zeros(1), np.zeros(1))

    def with_node(self, xn: float, sn: float) -> "SlopeMap":
        """The map with a new right node ``(xn, sn)``: its derivative by the backward quadratic
        (a linear first interval), ``R`` by the exact integral of the new interval."""
        x, s, d = self.x, self.s, self.d
        if x.size == 1:
            dn = (sn - s[0]) / xn
            d = np.array([dn])  # the first interval is linear: d_0 = d_1
        else:
            x0, x1, x2, s0, s1 = x[-2], x[-1], xn, s[-2], s[-1]
            dn = (s0 * (x2 - x1) / ((x0 - x1) * (x0 - x2))
                  + s1 * (x2 - x0) / ((x1 - x0) * (x1 - x2))
                  + sn * (1.0 / (x2 - x0) + 1.0 / (x2 - x1)))
        h = xn - x[-1]
        Rn = self.R[-1] + h * (s[-1] + sn) / 2 + h * h * (d[-1] - dn) / 12
        return SlopeMap(np.append(x, xn), np.append(s, sn), np.append(d, dn), np.append(self.R, Rn))

    def __call__(self, xq):
        """``(r, r')`` at ``xq`` (inside ``[0, x[-1]]``)."""
        xq = np.asarray(xq, float)
        i = np.clip(np.searchsorted(self.x, xq, side="right") - 1, 0, self.x.size - 2)
        a, h = self.x[i], self.x[i + 1] - self.x[i]
        t = (xq - a) / h
        sa, sb, da, db = self.s[i], self.s[i + 1], h * self.d[i], h * self.d[i + 1]
        t2, t3, t4 = t * t, t ** 3, t ** 4
        slope = ((2 * t3 - 3 * t2 + 1) * sa + (t3 - 2 * t2 + t) * da + (3 * t2 - 2 * t3) * sb
                 + (t3 - t2) * db)
        r = self.R[i] + h * ((t4 / 2 - t3 + t) * sa + (t4 / 4 - 2 * t3 / 3 + t2 / 2) * da
                             + (t3 - t4 / 2) * sb + (t4 / 4 - t3 / 3) * db)
        return r, slope


class LockedSolution(NamedTuple):
    """One converged state with a locked zone."""

    t0: float
    p: float
    x_edge: float
    s_edge: float   # node slope (inflation) or outer slope s+ (held)
    sol: object     # solve_bvp result on s in [0, 1], y = (eta, V | rho, eta, lam1, th)
    smap: SlopeMap  # the map the state was solved with (including its own node)


def locked_bvp(case, smap, kind, fixed, prm, y_guess, mesh, tol=1e-9, max_nodes=100000):
    """One locked state by collocation (module docstring). ``kind``: ``"node"`` (``fixed`` = the
    edge, ``prm = (t0, p, s)``), ``"pressure"`` (``fixed = p``, ``prm = (t0, x*, s)``) or
    ``"held"`` (``fixed = (p, x*)``, ``prm = (t0, s+)``, the zone ``[0, x*]`` of ``smap``)."""
    a, k, l = case.alpha, case.k, case.l
    X1 = 1.0 / case.beta
    lam0 = float(smap.s[0])

    def resolve(q):
        if kind == "node":
            return q[1], fixed, smap.with_node(fixed, q[2])
        if kind == "pressure":
            return fixed, q[1], smap.with_node(q[1], q[2])
        return fixed[0], fixed[1], smap

    def rhs(s, y, q):
        p, xe, m = resolve(q)
        xi = X0 + s * (xe - X0)
        xo = xe + s * (X1 - xe)
        r, rp = m(xi)
        th = locked_angle(xi, y[1], rp, r / xi, a)
        load = p - k * (y[0] - l)
        return np.vstack([rp * np.tan(th) * (xe - X0), -load * r * rp * (xe - X0),
                          rhs_x(xo, y[2:], p, a, k, l, False) * (X1 - xe)])

    def bc(ya, yb, q):
        p, xe, m = resolve(q)
        t0 = q[0]
        rho0, eta0, lam10, th0 = physics.pole_series(X0, lam0, t0, p - k * (t0 - l), a)
        V0 = X0 * physics.dw_dlam1(lam10, rho0 / X0, a) * math.sin(th0)
        re = float(m(xe)[0])
        V_out = xe * physics.dw_dlam1(ya[4], re / xe, a) * math.sin(ya[5])
        slope = q[2] if kind != "held" else q[1]
        res = [ya[0] - eta0, ya[1] - V0, ya[2] - re, ya[3] - yb[0], V_out - yb[1],
               ya[4] * math.cos(ya[5]) - slope, yb[2] - 1.0, yb[3]]
        if kind != "held":
            res.append(yb[0] - l)
        return np.array(res)

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # rejected trial steps
        sol = solve_bvp(rhs, bc, mesh, y_guess, p=list(prm), tol=tol, bc_tol=1e-12,
                        max_nodes=max_nodes)
    if not sol.success:
        raise RuntimeError(f"solve_bvp (adhesive {kind} state, {case.describe()}, "
                           f"prm = {prm}): {sol.message}")
    q = sol.p
    p, xe, m = resolve(q)
    return LockedSolution(float(q[0]), float(p), float(xe), float(q[-1]), sol, m)


# ------------------------------------------------------------------------------- the free part

def _free_profile(case, out):
    """A free collocation result as the guess profile of ``collocation.free_state``."""
    X1 = 1.0 / case.beta
    s = np.linspace(0.0, 1.0, 161)
    rho, eta, lam1, th = out["sol"].sol(s)
    x = X0 + s * (X1 - X0)
    return SimpleNamespace(x=x, rho=rho, eta=eta, lam1=lam1, th=th, lam2=rho / x, x_star=0.0)


def _onset(case, free_case, p_lo, out_lo, p_hi, tol):
    """The free state with ``t0 = l`` between ``p_lo`` (below) and ``p_hi`` (above)."""
    state = {"out": out_lo}

    def f(p):
        state["out"] = free_state(free_case, p, _free_profile(case, state["out"]), tol=tol)
        return state["out"]["t0"] - case.l

    p_on = brentq(f, p_lo, p_hi, xtol=1e-14, rtol=1e-14)
    out = free_state(free_case, p_on, _free_profile(case, state["out"]), tol=tol)
    return p_on, out


def _guess(case, prev, xe, mesh):
    """Two-zone guess ``y`` on ``mesh`` for an edge at ``xe`` from a state whose edge is at or
    inside ``xe``: the onset's free solution (a dict of ``collocation.free_state``) or a
    :class:`LockedSolution`, evaluated at the same material points (x, not s)."""
    X1 = 1.0 / case.beta
    if isinstance(prev, dict):
        xp, outer, inner = X0, prev["sol"].sol, None
    else:
        xp, inner = prev.x_edge, prev.sol.sol
        outer = lambda s: prev.sol.sol(s)[2:]  # noqa: E731
    xi = X0 + mesh * (xe - X0)
    xo = xe + mesh * (X1 - xe)
    ya = np.asarray(outer((np.maximum(xi, xp) - xp) / (X1 - xp)))
    y_in = np.vstack([ya[1], xi * physics.dw_dlam1(ya[2], ya[0] / xi, case.alpha) * np.sin(ya[3])])
    y_out = np.asarray(outer((np.maximum(xo, xp) - xp) / (X1 - xp)))
    if inner is not None:
        stuck = xi <= xp
        y_in[:, stuck] = inner((xi[stuck] - X0) / (xp - X0))[:2]
        peeled = xo < xp  # a held zone shortened: its outer zone was locked before
        if np.any(peeled):
            xq = xo[peeled]
            eta, V = inner((xq - X0) / (xp - X0))[:2]
            r, rp = prev.smap(xq)
            th = locked_angle(xq, V, rp, r / xq, case.alpha)
            y_out[:, peeled] = np.vstack([r, eta, rp / np.cos(th), th])
    return np.vstack([y_in, y_out])


def held_state(case, prev, p, xe, tol=1e-9, depth=4):
    """The zone ``[0, xe]`` of ``prev``'s locked map held at pressure ``p`` (unknowns
    ``(t0, s+)``), started from the state ``prev``; a failed solve is retried through the
    midpoint of ``(p, xe)`` and ``prev``'s (at most ``depth`` halvings)."""
    mesh = np.linspace(0.0, 1.0, MESH)
    y = _warm(prev)[0] if xe == prev.x_edge else _guess(case, prev, xe, mesh)
    try:
        return locked_bvp(case, prev.smap, "held", (p, xe), (prev.t0, prev.s_edge), y, mesh, tol)
    except RuntimeError:
        if depth == 0:
            raise
    mid = held_state(case, prev, 0.5 * (p + prev.p), 0.5 * (xe + prev.x_edge), tol, depth - 1)
    return held_state(case, mid, p, xe, tol, depth - 1)


# ------------------------------------------------------------------------------------ the path

def _warm(st, n=MESH):
    """The guess ``(y, mesh)`` from a neighbouring state: its solution on a uniform mesh (its own
    refined mesh, fitted to the old edge, makes solve_bvp over-refine)."""
    mesh = np.linspace(0.0, 1.0, n)
    return st.sol.sol(mesh), mesh


def _extrapolated(hist, xe):
    """(t0, p, s) at edge ``xe`` linearly extrapolated from the last two node states."""
    a, b = hist[-2], hist[-1]
    f = (xe - a.x_edge) / (b.x_edge - a.x_edge)
    return [a.t0 + f * (b.t0 - a.t0), a.p + f * (b.p - a.p), a.s_edge + f * (b.s_edge - a.s_edge)]


def _march(case, out_on, p_on, p_top, dx, tol):
    """Node states ``x_j = j dx`` from the onset until the pressure passes ``p_top``."""
    mesh = np.linspace(0.0, 1.0, MESH)
    lam0 = float(out_on["lam0"])
    xe = dx
    st = locked_bvp(case, SlopeMap.start(lam0), "node", xe, (case.l, p_on, lam0),
                    _guess(case, out_on, xe, mesh), mesh, tol)
    hist = [st]
    while st.p <= p_top:
        if st.x_edge + dx >= 1.0 / case.beta:
            raise RuntimeError(f"adhesive collocation: the edge reached the clamp below "
                               f"p = {p_top} ({case.describe()})")
        xe = st.x_edge + dx
        guess = _extrapolated(hist, xe) if len(hist) > 1 else (st.t0, st.p, st.s_edge)
        st = locked_bvp(case, st.smap, "node", xe, guess, _guess(case, st, xe, mesh), mesh, tol)
        hist.append(st)
    return hist


def _pressure_state(case, hist, p, p_on, out_on, tol):
    """The state at a listed pressure above the onset: the trial interval after the last node
    whose pressure is below ``p``."""
    ps = np.array([h.p for h in hist])
    J = int(np.searchsorted(ps, p, side="right"))  # hist[J - 1].p <= p < hist[J].p
    b = hist[J]
    if J == 0:
        base, src = SlopeMap.start(float(out_on["lam0"])), out_on
        a = SimpleNamespace(t0=case.l, p=p_on, x_edge=0.0, s_edge=float(out_on["lam0"]))
    else:
        a = src = hist[J - 1]
        base = a.smap
    f = (p - a.p) / (b.p - a.p)
    guess = [a.t0 + f * (b.t0 - a.t0), a.x_edge + f * (b.x_edge - a.x_edge),
             a.s_edge + f * (b.s_edge - a.s_edge)]
    mesh = np.linspace(0.0, 1.0, MESH)
    return locked_bvp(case, base, "pressure", p, guess, _guess(case, src, guess[1], mesh), mesh,
                      tol)


def adhesive_path(case, pressures_inflate, pressures_deflate=(), free_guess=None, dx=0.01,
                  tol=1e-9) -> AdhesivePath:
    """Adhesive inflation through increasing ``pressures_inflate`` and deflation from the last
    of them through decreasing ``pressures_deflate`` (zone held), by collocation only.

    ``free_guess``: a profile (``x, rho, eta, lam1, th, lam2``) guessing the free state at the
    first pressure (e.g. ``fits.synthetic.paraboloid_guess``); ``dx``: the edge grid of the
    locked map; ``tol``: solve_bvp's residual tolerance. Raises RuntimeError if a solve fails.
    """
    if case.contact != "adhesive":
        raise ValueError(f"adhesive_path: case.contact = {case.contact!r}: must be 'adhesive'")
    p_inf = np.asarray(pressures_inflate, float)
    if p_inf.size == 0 or np.any(np.diff(p_inf) <= 0):
        raise ValueError("adhesive_path: pressures_inflate must be increasing and non-empty")
    free_case = replace(case, contact="none")
    out = free_state(free_case, p_inf[0], free_guess, tol=tol)
    if out["t0"] >= case.l:
        raise ValueError(f"adhesive_path: the first pressure {p_inf[0]} is above the onset")
    n_inf = p_inf.size
    t0 = np.zeros(n_inf)
    rho, xs = np.zeros(n_inf), np.zeros(n_inf)
    i, p_prev = 0, p_inf[0]
    while i < n_inf:
        nxt = free_state(free_case, p_inf[i], _free_profile(case, out), tol=tol)
        if nxt["t0"] >= case.l:
            break
        out, p_prev, t0[i] = nxt, p_inf[i], nxt["t0"]
        i += 1
    if i == n_inf:  # never touches: no deflation of a contact zone
        return AdhesivePath(t0, rho, xs, np.full(len(pressures_deflate), np.nan),
                            np.zeros(len(pressures_deflate)), math.nan, None, None)
    p_on, out_on = _onset(case, free_case, p_prev, out, p_inf[i], tol)
    hist = _march(case, out_on, p_on, p_inf[-1], dx, tol)
    end = None
    for j in range(i, n_inf):
        end = _pressure_state(case, hist, p_inf[j], p_on, out_on, tol)
        t0[j], xs[j], rho[j] = end.t0, end.x_edge, float(end.smap(end.x_edge)[0])
    t0_d = np.empty(len(pressures_deflate))
    prev = end
    for j, p in enumerate(pressures_deflate):
        prev = held_state(case, prev, float(p), end.x_edge, tol)
        t0_d[j] = prev.t0
    nodes = SimpleNamespace(x=np.array([h.x_edge for h in hist]),
                            s=np.array([h.s_edge for h in hist]),
                            p=np.array([h.p for h in hist]), t0=np.array([h.t0 for h in hist]))
    return AdhesivePath(t0, rho, xs, t0_d, np.full(t0_d.size, rho[-1]), p_on, nodes, end)


# --------------------------------------------------------------------------- peeling and G

def edge_G(case, st: LockedSolution) -> float:
    """Energy release rate of a held state by the edge formula (docs/physics.md, 'G by the edge
    formula'), from the collocation solution on both sides of the edge."""
    a, k, l, p, xe = case.alpha, case.k, case.l, st.p, st.x_edge
    eta, V = st.sol.sol(1.0)[:2]
    _, _, lam1_p, th_p = st.sol.sol(0.0)[2:]
    r, rp = (float(v) for v in st.smap(xe))
    lam2 = r / xe
    th_m = float(locked_angle(np.array([xe]), np.array([V]), rp, lam2, a)[0])
    lam1_m, deta_m = rp / math.cos(th_m), rp * math.tan(th_m)
    s_p, deta_p = lam1_p * math.cos(th_p), lam1_p * math.sin(th_p)
    L_m = (physics.strain_energy(lam1_m, lam2, a) * xe + 0.5 * p * r * r * deta_m
           + 0.5 * k * (eta - l) ** 2 * r * rp)
    L_p = physics.strain_energy(lam1_p, lam2, a) * xe + 0.5 * p * r * r * deta_p
    P = V + 0.5 * p * r * r
    H_p = xe * physics.dw_dlam1(lam1_p, lam2, a) * math.cos(th_p)
    dPi = L_m - L_p + P * (deta_p - deta_m) - H_p * (rp - s_p)
    return float(dPi / (r * lam1_m))


def pull_off(case, full: LockedSolution, x_lo: float, n_extent=24, tol=1e-9):
    """Interior minimum of ``G`` over held extents ``x_lo <= x* <= full.x_edge`` at ``full.p``:
    ``n_extent`` extents from the full zone inwards, then a bounded scalar minimisation between
    the neighbours of the discrete minimum (each trial from the nearest state). ``(x*, G)`` or
    None where the minimum is at an end."""
    from scipy.optimize import minimize_scalar

    xs = np.linspace(full.x_edge, x_lo, n_extent)
    states, G = [full], [edge_G(case, full)]
    for xe in xs[1:]:
        states.append(held_state(case, states[-1], full.p, float(xe), tol))
        G.append(edge_G(case, states[-1]))
    i = int(np.argmin(G))
    if not 0 < i < n_extent - 1:
        return None

    def g_of(xe):
        near = min(states, key=lambda q: abs(q.x_edge - xe))
        states.append(held_state(case, near, full.p, float(xe), tol))
        return edge_G(case, states[-1])

    opt = minimize_scalar(g_of, bounds=(xs[i + 1], xs[i - 1]), method="bounded",
                          options={"xatol": 1e-8})
    return float(opt.x), float(opt.fun)


def detachment_pressure(case, path: AdhesivePath, w: float, n_grid=8, n_extent=24, tol=1e-9,
                        x_min_frac=0.02, grid=None):
    """The deflation pressure at which the pull-off ``G`` equals ``w`` (the zone of ``path.end``
    held, peeled from its edge): ``G_min(p)`` on a grid of ``n_grid`` pressures from
    ``0.98 p_end`` to ``0.1 p_end`` (or the decreasing pressures ``grid``), then Brent's method
    in the first bracket. Raises ValueError where ``w`` is not reached."""
    end = path.end
    x_end = end.x_edge
    held = {"st": end}

    def x_inflation(p):
        if p <= path.p_onset:
            return 0.0
        return float(np.interp(p, np.r_[path.p_onset, path.nodes.p], np.r_[0.0, path.nodes.x]))

    def gmin(p):
        near = held["st"]
        held["st"] = held_state(case, near, p, x_end, tol)
        q = pull_off(case, held["st"], max(x_inflation(p), x_min_frac * x_end), n_extent, tol)
        return math.nan if q is None else q[1]

    grid = np.linspace(0.98 * end.p, 0.1 * end.p, n_grid) if grid is None else np.asarray(grid)
    g = [gmin(float(grid[0]))]
    for i in range(1, grid.size):  # downwards, until the first bracket
        g.append(gmin(float(grid[i])))
        if np.isfinite(g[-2]) and np.isfinite(g[-1]) and (g[-2] - w) * (g[-1] - w) <= 0:
            return brentq(lambda p: gmin(p) - w, grid[i], grid[i - 1], xtol=1e-10)
    raise ValueError(f"w = {w:g} is not reached by the pull-off G on the deflation ({g})")
