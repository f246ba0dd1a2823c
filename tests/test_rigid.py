"""The rigid substrate (k = inf, membrane_contact.rigid), each state by an independent route.

Independent routes (no code shared with membrane_contact.rigid beyond the locked map's data):
- collocation (scipy solve_bvp) of the rigid equations in a different form: the force
  (Hamiltonian) state ``(rho, eta, H, V)`` with ``H = x W1 rho'/lam1``, ``V = x W1 eta'/lam1``,
  ``H' = W2 + p rho eta'``, ``V' = -p rho rho'``, ``lam1`` from inverting ``x W1 = |(H, V)|``, with
  the material law written here; the frictionless flat zone as its own ODE ``H' = W2`` (not the
  uniform-stretch result), the edge conditions as force conditions (``H`` continuous, ``V = 0``);
- global vertical force balance (pressure on the projected area = flat-zone reaction + edge line
  force + clamp force);
- G by energy differences (fixed_zone.G_by_energy on the rigid model, and collocation energies)
  against the closed form;
- the approach k -> inf of the Winkler solver (public API), orders measured.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp

from membrane_contact import fixed_zone, rigid
from membrane_contact.types import State

ALPHA, BETA, L = 0.1, 1.0, 0.5
P_FRIC, P_END, P_DEF = 4.0, 3.477, 1.4


# ----------------------------------------------------------------------------------------------
# the material law, written independently of physics.py


def W1(a, b):
    return 2 * a - 2 / (a**3 * b**2) + ALPHA * (-2 / a**3 + 2 * a * b**2)


def W2(a, b):
    return W1(b, a)


def W11(a, b):
    return 2 + 6 / (a**4 * b**2) + ALPHA * (6 / a**4 + 2 * b**2)


def wden(a, b):
    return (a**2 + b**2 + 1 / (a * a * b * b) - 3) + ALPHA * (1 / a**2 + 1 / b**2 + a * a * b * b - 3)


def inv_W1(target, lam2):
    """lam1 with W1(lam1, lam2) = target (W1 increases with lam1), vectorised Newton."""
    a = np.maximum(np.asarray(lam2, dtype=float) * 1.0, 0.3) + 0 * target
    for _ in range(100):
        da = (W1(a, lam2) - target) / W11(a, lam2)
        a = np.maximum(a - da, 0.2)
        if np.max(np.abs(da)) < 1e-14:
            break
    return a


def free_rhs(x, y, p):
    rho, eta, H, V = y
    lam2 = rho / x
    N = np.sqrt(H * H + V * V)
    lam1 = inv_W1(N / x, lam2)
    drho, deta = lam1 * H / N, lam1 * V / N
    return np.array([drho, deta, W2(lam1, lam2) + p * rho * deta, -p * rho * drho])


def free_zone_bvp(xa, bc_extra, guess_y, p_guess=None, n=80, tol=1e-9, beta=BETA, graded=False):
    """Free zone on [xa, 1/beta] mapped to s in [0, 1]; ``bc_extra(ya, yb, params)``.
    ``graded``: initial mesh geometric towards the edge ``xa`` (a small contact zone, where the
    free zone varies on the scale ``xa``)."""
    xb = 1 / beta
    s = np.concatenate([[0.0], np.geomspace(1e-4 * xa, 1.0, n - 1)]) if graded else \
        np.linspace(0, 1, n)

    def fun(s, y, *par):
        p = par[0][0] if par else P_FIXED[0]
        x = xa + (xb - xa) * s
        return (xb - xa) * free_rhs(x, y, p)

    kw = dict(p=[p_guess]) if p_guess is not None else {}
    sol = solve_bvp(fun, lambda ya, yb, *par: bc_extra(ya, yb, *par), s, guess_y(s), tol=tol,
                    max_nodes=20000, **kw)
    assert sol.success, sol.message
    return sol


P_FIXED = [0.0]  # the pressure of a fixed-p free-zone solve (solve_bvp's fun has no closure arg)


def crude_guess(xa, ra, th_guess=-0.8, beta=BETA, l=L):
    xb = 1 / beta

    def g(s):
        x = xa + (xb - xa) * s
        rho = ra + (1 - ra) * s
        eta = l * (1 - s)
        lam = 1.2
        th = th_guess
        return np.vstack([rho, eta, x * W1(lam, lam) * math.cos(th) + 0 * s,
                          x * W1(lam, lam) * math.sin(th) + 0 * s])
    return g


def arc_guess(xa, ra, beta=BETA, l=L, th0=0.0):
    """A circular meridian from ``(ra, l)`` (leaving at the angle ``th0``) to the clamp
    ``(1, 0)``, uniformly stretched: a geometric initial guess for tall shapes that bulge past
    the vertical (``l = 1``), where the straight-line guess above is too crude."""
    xb = 1 / beta
    # circle through (ra, l) with tangent angle th0 there and through (1, 0)
    tx, ty = math.cos(th0), math.sin(th0)  # tangent; normal (inwards, below) = (ty, -tx)
    dx, dy = 1 - ra, -l
    R = (dx * dx + dy * dy) / (2 * (dx * ty - dy * tx))
    cx, cy = ra + R * ty, l - R * tx
    a0 = math.atan2(l - cy, ra - cx)
    a1 = math.atan2(0 - cy, 1 - cx)
    while a1 > a0:
        a1 -= 2 * math.pi
    lam = R * (a0 - a1) / (xb - xa)

    def g(s):
        x = xa + (xb - xa) * s
        a = a0 + (a1 - a0) * s
        rho, eta, th = cx + R * np.cos(a), cy + R * np.sin(a), a - 0.5 * math.pi
        T = x * W1(lam, rho / x)
        return np.vstack([rho, eta, T * np.cos(th), T * np.sin(th)])
    return g


def edge_of(sol, xa):
    """(lam1+, th+) at the start of a free-zone collocation solution."""
    rho, _, H, V = sol.sol(0.0)
    return float(inv_W1(math.hypot(H, V) / xa, rho / xa)), math.atan2(V, H)


def free_energy(sol, xa, p, m=400):
    """int [w x + (p/2) rho^2 eta'] dx over the free zone of a collocation solution."""
    xb = 1 / BETA
    g, wg = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0, 1, m + 1)
    tot = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        s = 0.5 * (a + b) + 0.5 * (b - a) * g
        x = xa + (xb - xa) * s
        rho, eta, H, V = sol.sol(s)
        lam2 = rho / x
        N = np.hypot(H, V)
        lam1 = inv_W1(N / x, lam2)
        deta = lam1 * V / N
        f = wden(lam1, lam2) * x + 0.5 * p * rho**2 * deta
        tot += 0.5 * (b - a) * (xb - xa) * float(np.sum(wg * f))
    return tot


# ----------------------------------------------------------------------------------------------
# fixtures: rigid states


@pytest.fixture(scope="module")
def case():
    return _case(BETA, L, name="rigid-test")


@pytest.fixture(scope="module")
def settings():
    return _settings(120)


@pytest.fixture(scope="module")
def inflation(case, settings):
    return rigid.adhesive_inflation(case, settings, [P_END - 1.0, P_END], P_END)


def _deflate(inflation, pressures, dp_max=0.1):
    """The held-zone states of a rigid adhesive inflation deflated through ``pressures``
    (decreasing): the stage's step (fixed_zone.advance, secant predictor) on the rigid model,
    recording the FixedZoneState of each listed pressure."""
    model = rigid.RigidLockedZone.from_inflation(inflation)
    cur = model.solve(inflation.p_end, model.x_end, model.start_guess())
    hist, out = [(cur.p, cur.z)], []
    for p in sorted((float(q) for q in pressures), reverse=True):
        for pp in fixed_zone.substeps(cur.p, p, dp_max) if p < cur.p else [p]:
            cur = fixed_zone.advance(model, cur, p=pp,
                                     floor=fixed_zone.STEP_FLOOR * inflation.p_end,
                                     where="rigid-test: deflation",
                                     label=lambda q: f"p={q.p:.6g}", history=hist)
        out.append(cur.data)
    return out


@pytest.fixture(scope="module")
def deflated(inflation):
    return _deflate(inflation, [P_DEF])[-1]


# ----------------------------------------------------------------------------------------------
# frictionless


def _colloc_frictionless(p, lam_g, xs_g, beta=BETA, l=L, guess=None):
    """Rigid frictionless state at ``p`` by collocation: ``(lam0, x*, solution, eps)``.

    y = (rho_a, H_a, rho, eta, H, V): the flat zone [eps, x*] as its own ODE ``H' = W2`` (not the
    uniform-stretch result) and the free zone [x*, 1/beta], both on s in [0, 1]; the edge
    conditions as force conditions (``H`` continuous, ``V = 0``)."""
    eps = 1e-3
    xb = 1 / beta

    def fun(s, y, par):
        lam0, xs = par
        xa = eps + (xs - eps) * s
        lam2a = y[0] / xa
        la = inv_W1(y[1] / xa, lam2a)
        flat = (xs - eps) * np.array([la, W2(la, lam2a)])
        x = xs + (xb - xs) * s
        free = (xb - xs) * free_rhs(x, y[2:], p)
        return np.vstack([flat, free])

    def bc(ya, yb, par):
        lam0, xs = par
        return np.array([ya[0] - lam0 * eps, ya[1] - eps * W1(lam0, lam0),
                         ya[2] - yb[0], ya[4] - yb[1], ya[3] - l, ya[5],
                         yb[2] - 1.0, yb[3]])

    s = np.linspace(0, 1, 60)
    g = (guess or crude_guess(xs_g, lam_g * xs_g, -0.6, beta, l))(s)
    xa = eps + (xs_g - eps) * s
    y0 = np.vstack([lam_g * xa, xa * W1(lam_g, lam_g), g])
    sol = solve_bvp(fun, bc, s, y0, p=[lam_g, xs_g], tol=1e-9, max_nodes=20000)
    assert sol.success, sol.message
    return sol.p[0], sol.p[1], sol, eps


def test_frictionless_by_collocation(case, settings):
    st = rigid.frictionless_state(case, settings, P_FRIC)
    lam0_c, xs_c, sol, eps = _colloc_frictionless(P_FRIC, 1.2, 0.25)  # crude guesses
    assert abs(st.lam0 - lam0_c) < 1e-6
    assert abs(st.x_star - xs_c) < 1e-6
    # the flat zone came out uniformly stretched (derived, not imposed in the collocation)
    xs_grid = np.linspace(0, 1, 11)
    xa = eps + (xs_c - eps) * xs_grid
    assert np.max(np.abs(sol.sol(xs_grid)[0] / xa - lam0_c)) < 1e-6
    assert st.t0 == L and st.contact_stress == -P_FRIC


def test_frictionless_vertical_balance(case, settings):
    """p pi (1 - rho*^2) (pressure outside the zone) = - clamp force; no edge line force."""
    st = rigid.frictionless_state(case, settings, P_FRIC)
    prof = rigid.free_zone_profile(case, settings, st.x_star, st.rho_star, st.lam0, 0.0, P_FRIC)
    x, rho, eta, lam1, th = prof[-1]
    V_clamp = x * W1(lam1, rho / x) * math.sin(th)
    assert abs(0.5 * P_FRIC * (1 - st.rho_star**2) + V_clamp) < 1e-7
    # the projected area is fully accounted: zone reaction p rho*^2/2 + clamp = p/2
    assert abs(0.5 * P_FRIC * st.rho_star**2 + (-V_clamp) - 0.5 * P_FRIC) < 1e-7


def test_frictionless_below_onset_is_free(case, settings):
    on = rigid.onset_state(case, settings)
    fs = rigid.frictionless_state(case, settings, 0.5 * on.p)
    assert isinstance(fs, State) and fs.t0 < L and fs.p == 0.5 * on.p


# ----------------------------------------------------------------------------------------------
# adhesive inflation: the history by an independent march


def _colloc_slope(xs, r, guess_sol, p_guess, beta=BETA, l=L, guess=None):
    """S(x*, r) by collocation: (s, p, solution)."""
    def bc(ya, yb, par):
        return np.array([ya[0] - r, ya[1] - l, ya[3], yb[0] - 1.0, yb[1]])

    xb = 1 / beta

    def fun(s, y, par):
        x = xs + (xb - xs) * s
        return (xb - xs) * free_rhs(x, y, par[0])

    s = np.linspace(0, 1, 60) if guess_sol is None else guess_sol.x
    y0 = (guess or crude_guess(xs, r, -0.7, beta, l))(s) if guess_sol is None else guess_sol.y
    sol = solve_bvp(fun, bc, s, y0, p=[p_guess], tol=1e-9, max_nodes=20000)
    assert sol.success, sol.message
    rho, _, H, _ = sol.sol(0.0)
    return float(inv_W1(H / xs, rho / xs)), float(sol.p[0]), sol


def _colloc_onset(beta=BETA, l=L, guess=None, par=(1.2, 1.5), eps=1e-3):
    xb = 1 / beta

    def fun(s, y, par):
        x = eps + (xb - eps) * s
        return (xb - eps) * free_rhs(x, y, par[1])

    def bc(ya, yb, par):
        lam0, p = par
        w0 = W1(lam0, lam0)
        return np.array([ya[0] - lam0 * eps, ya[1] - (l - p * lam0**3 / (4 * w0) * eps**2),
                         ya[2] - eps * w0, ya[3] + 0.5 * p * lam0**2 * eps**2,
                         yb[0] - 1.0, yb[1]])

    s = np.linspace(0, 1, 60)
    g = (guess or crude_guess(eps, 1.2 * eps, -0.5, beta, l))(s)
    sol = solve_bvp(fun, bc, s, g, p=list(par), tol=1e-9, max_nodes=20000)
    assert sol.success, sol.message
    return sol.p


@pytest.mark.slow
def test_adhesive_inflation_by_independent_march(inflation):
    """dr/dx* = s(x*, r) marched by RK4 (6 steps) with s from collocation, to the rigid end x*."""
    lam0_on, p_on = _colloc_onset()
    assert abs(p_on - inflation.p_onset) < 1e-6 and abs(lam0_on - inflation.lam0_onset) < 1e-6
    x_end = inflation.x_end
    N = 6
    h = x_end / N
    x, r, s = 0.0, 0.0, lam0_on
    sol, pg = None, p_on
    for _ in range(N):
        k1 = s
        k2, pg, sol = _colloc_slope(x + h / 2, r + h / 2 * k1, sol, pg)
        k3, pg, sol = _colloc_slope(x + h / 2, r + h / 2 * k2, sol, pg)
        k4, pg, sol = _colloc_slope(x + h, r + h * k3, sol, pg)
        r += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x += h
        s, p, sol = _colloc_slope(x, r, sol, pg)
    end = inflation.end
    # RK4 with 6 steps: errors ~1e-6 (the rigid march: ~1e-9)
    assert abs(r - end.rho_star) < 2e-5
    assert abs(s - end.s) < 2e-5
    assert abs(p - P_END) < 2e-4
    # the listed state below the end lies on the same path: its x* is below x_end
    mid = [st for st in inflation.states if st.p == P_END - 1.0][0]
    assert 0 < mid.x_star < x_end and mid.kind == "contact"


def test_adhesive_inflation_history_converges(case, settings):
    """Self-convergence of the edge march (RK4 in x*): observed order >= 3."""
    xs = [rigid.adhesive_inflation(case, settings, [], P_END, n_lock=m).x_end
          for m in (8, 16, 32)]
    order = math.log2(abs(xs[1] - xs[0]) / abs(xs[2] - xs[1]))
    assert order > 3.0, (xs, order)


# ----------------------------------------------------------------------------------------------
# fixed locked zone: deflation and peeling


def _colloc_fixed(xe, re, p, th_guess=-0.6, beta=BETA, l=L, guess=None, graded=False):
    P_FIXED[0] = p

    def bc(ya, yb):
        return np.array([ya[0] - re, ya[1] - l, yb[0] - 1.0, yb[1]])

    return free_zone_bvp(xe, bc, guess or crude_guess(xe, re, th_guess, beta, l), beta=beta,
                         graded=graded)


def test_deflated_state_by_collocation_and_force_balance(case, settings, inflation, deflated):
    st = deflated
    sol = _colloc_fixed(st.x_star, st.rho_star, P_DEF)
    lam1p, thp = edge_of(sol, st.x_star)
    assert abs(lam1p - st.lam1_plus) < 1e-6 and abs(thp - st.th_plus) < 1e-6
    # the edge carries a tensile (adhesive) line force during deflation, rho' jumps
    assert st.edge.line_force > 0 and st.th_plus < 0
    assert abs(st.lam1_plus * math.cos(st.th_plus) - st.edge.lam1_minus) > 1e-2
    # vertical balance: p (1 - rho*^2)/2 = V+ - V_clamp  (rigid's own profile)
    prof = rigid.free_zone_profile(case, settings, st.x_star, st.rho_star, st.lam1_plus,
                                   st.th_plus, P_DEF)
    x, rho, eta, lam1, th = prof[-1]
    V_clamp = x * W1(lam1, rho / x) * math.sin(th)
    V_plus = st.x_star * W1(st.lam1_plus, st.rho_star / st.x_star) * math.sin(st.th_plus)
    assert abs(0.5 * P_DEF * (1 - st.rho_star**2) - (V_plus - V_clamp)) < 1e-7


def _G_energy(inflation, st):
    """G of the rigid fixed-zone state ``st`` by energy differences (the stage's route)."""
    model = rigid.RigidLockedZone.from_inflation(inflation)
    return fixed_zone.G_by_energy(model, model.solve(st.p, st.x_star,
                                                     (st.lam1_plus, st.th_plus)))


def test_G_closed_form_equals_energy_differences(inflation, deflated):
    lm = inflation.locked_map
    for st in (deflated, rigid.fixed_zone_state(lm, P_DEF, (deflated.lam1_plus,
                                                            deflated.th_plus),
                                                x_edge=0.8 * lm.x_end)):
        G_fd, raw = _G_energy(inflation, st)
        assert abs(G_fd - st.G) < 1e-6 * max(1.0, abs(st.G)), (G_fd, st.G, raw)
        # the closed form from the edge state written here
        lam2 = st.rho_star / st.x_star
        lm_ = float(lm.slope(st.x_star)[0])
        G_here = ((wden(lm_, lam2) - wden(st.lam1_plus, lam2)) / (lm_ * lam2)
                  + W1(st.lam1_plus, lam2) / lam2 * (st.lam1_plus / lm_ - math.cos(st.th_plus)))
        assert abs(G_here - st.G) < 1e-12
    assert deflated.G > 0


@pytest.mark.slow
def test_G_by_collocation_energies(inflation, deflated):
    """Central differences of collocation energies (plus the locked-zone energy by quad) at a
    peeled state x* = 0.8 x*_end, Richardson in d; against the closed form."""
    lm = inflation.locked_map
    xe = 0.8 * lm.x_end
    st = rigid.fixed_zone_state(lm, P_DEF, (deflated.lam1_plus, deflated.th_plus), x_edge=xe)

    def Pi(x):
        sol = _colloc_fixed(x, float(lm(x)[0]), P_DEF)
        locked = quad(lambda t: wden(float(lm.slope(t)[0]), float(lm(t)[0]) / t) * t, 1e-12, x,
                      limit=400, epsabs=1e-13, epsrel=1e-13)[0]
        return locked + free_energy(sol, x, P_DEF)

    d = 0.04 * lm.x_end
    D = []
    for dd in (d, d / 2):
        D.append((Pi(xe + dd) - Pi(xe - dd)) / (2 * dd))
    dPi = (4 * D[1] - D[0]) / 3
    G_coll = dPi / (st.rho_star * float(lm.slope(xe)[0]))
    assert abs(G_coll - st.G) < 2e-5 * max(1.0, abs(st.G)), (G_coll, st.G)


def test_G_vanishes_at_the_inflation_edge(inflation):
    """At the inflation's end pressure the fixed-zone state is the inflation state: smooth
    edge, G = 0 (the energy route, not the formula)."""
    lm = inflation.locked_map
    st = rigid.fixed_zone_state(lm, P_END, (float(lm.s[-1]) * 1.01, -0.05))
    assert abs(st.th_plus) < 1e-8 and abs(st.lam1_plus - lm.s[-1]) < 1e-8
    G_fd, _ = _G_energy(inflation, st)
    assert abs(G_fd) < 1e-6


def test_errors_name_the_physical_reason(case, settings):
    from membrane_contact import types

    with pytest.raises(rigid.RigidError, match="rigid-test") as ei:
        rigid.frictionless_state(case, settings, 1e4)
    assert ei.value.reason == types.PRESSURE_MAXIMUM and "maximum p=" in str(ei.value)
    with pytest.raises(rigid.RigidError, match="before the contact onset"):
        rigid.adhesive_inflation(case, settings, [], 0.5)


# ----------------------------------------------------------------------------------------------
# robustness over the box (issue 12): tall gaps, strong pre-stretch, small peeled zones, stops


def _case(beta, l, alpha=ALPHA, contact="adhesive", name="rigid-box"):
    from membrane_contact import Case

    return Case(alpha, beta, math.inf, l, contact, name)


def _settings(n=120, **kw):
    from membrane_contact import Settings

    return Settings(n=n, **kw)


def _vertical_balance(case, settings, xs, rs, lam1p, thp, p):
    """Vertical force balance of the free zone of a contact state (per radian):
    ``p (1 - rho*^2)/2 = V+ - V_clamp`` with ``V = x W1 sin th`` (the law written here)."""
    x, rho, eta, lam1, th = rigid.free_zone_profile(case, settings, xs, rs, lam1p, thp, p)[-1]
    V_clamp = x * W1(lam1, rho / x) * math.sin(th)
    V_plus = xs * W1(lam1p, rs / xs) * math.sin(thp)
    return 0.5 * p * (1 - rs**2) - (V_plus - V_clamp)


def test_tall_gap_onset_and_frictionless_by_collocation():
    """l = 1: the free membrane reaches the plane as a cap beyond the hemisphere (the meridian
    passes the vertical, rho' < 0 towards the clamp), which the rigid solver used to reject as
    a fold; onset and a frictionless state against collocation, and the force balance."""
    from membrane_contact import datasets, inflate

    c, s = _case(BETA, 1.0, contact="frictionless"), _settings()
    on = rigid.onset_state(c, s)
    eps = 1e-4  # the collocated pole conditions are truncated at O(eps^2)
    lam0_c, p_c = _colloc_onset(BETA, 1.0, arc_guess(eps, 1.2 * eps, BETA, 1.0), (1.6, 3.0), eps)
    assert abs(on.lam0 - lam0_c) < 1e-7 and abs(on.p - p_c) < 1e-7 * on.p
    p = 1.5 * on.p
    ds = inflate(c, s, [p])
    onset = ds.isel(step=int(np.flatnonzero(ds.kind.values == 2)[0]))
    # past the vertical (rho' < 0 towards the clamp, rho > 1 inside): a physical free state
    assert float(onset.rho.max()) > 1.0 and np.any(np.diff(onset.rho.values) < 0)
    st = datasets.at_pressure(ds, p)
    lam0, xs = float(st.lam0), float(st.x_star)
    lam0_c, xs_c, _, _ = _colloc_frictionless(p, 1.05 * lam0, 0.9 * xs, BETA, 1.0,
                                              arc_guess(0.9 * xs, lam0 * xs, BETA, 1.0))
    assert abs(lam0 - lam0_c) < 1e-6 and abs(xs - xs_c) < 1e-6
    assert float(st.rho.max()) > 1.0
    assert abs(_vertical_balance(c, s, xs, lam0 * xs, lam0, 0.0, p)) < 1e-7


@pytest.mark.parametrize("beta, l, factor", [(BETA, 1.0, 1.5), (3.0, 0.5, 2.0)])
def test_adhesive_inflation_tall_gap_and_strong_prestretch(beta, l, factor):
    """The adhesive march at l = 1 and at beta = 3 (the pull-off study's case, inflated to
    2 p_onset, which stalled where trial shots passed the vertical): the end state is an
    inflation state (S(x*, r(x*)) by collocation gives its slope and pressure) in vertical
    balance, and the public run ends there."""
    from membrane_contact import inflate

    c, s = _case(beta, l), _settings()
    p_end = factor * rigid.onset_state(c, s).p
    inf = rigid.adhesive_inflation(c, s, [], p_end)
    e = inf.end
    s_c, p_c, _ = _colloc_slope(e.x_star, e.rho_star, None, 1.02 * p_end, beta=beta, l=l,
                                guess=arc_guess(e.x_star, e.rho_star, beta, l))
    assert abs(s_c - e.s) < 1e-6 and abs(p_c - p_end) < 1e-7 * p_end
    assert abs(_vertical_balance(c, s, e.x_star, e.rho_star, e.s, 0.0, p_end)) < 1e-7
    th = rigid.free_zone_profile(c, s, e.x_star, e.rho_star, e.s, 0.0, p_end)[:, 4]
    assert th.min() < -1.5  # the free meridian at (or past) the vertical
    ds = inflate(c, s, [p_end])  # the public run, through the same march
    assert abs(float(ds.x_star[-1]) - e.x_star) < 1e-12
    assert float(ds.t_min[1:].min()) > 0  # tensile (the flat start at beta = 1 is stress-free)


def _colloc_chain(lm, p, xs_list, beta=BETA, l=L, guess=None):
    """Fixed-zone states by collocation, continued along ``xs_list`` (extents at pressure
    ``p``; or ``(x*, p)`` pairs), each solve from the previous solution on a mesh graded towards
    the edge (the first from ``guess`` or the crude guess): ``[(x*, lam1+, th+)]``."""
    sol, out = None, []
    xb = 1 / beta
    for item in xs_list:
        x, pp = item if isinstance(item, tuple) else (item, p)
        re_ = float(lm(x)[0])

        def fun(sv, y, x=x, pp=pp):
            return (xb - x) * free_rhs(x + (xb - x) * sv, y, pp)

        def bc(ya, yb, re_=re_):
            return np.array([ya[0] - re_, ya[1] - l, yb[0] - 1.0, yb[1]])

        if sol is None:
            sv = np.linspace(0, 1, 80)
            y0 = (guess or crude_guess(x, re_, -0.8, beta, l))(sv)
        else:
            sv = np.concatenate([[0.0], np.geomspace(1e-3 * x, 1, 120)])
            y0 = sol.sol(sv)
            y0[0, 0] = re_
        sol = solve_bvp(fun, bc, sv, y0, tol=1e-9, max_nodes=100000)
        assert sol.success, (x, pp, sol.message)
        out.append((x, *edge_of(sol, x)))
    return out


@pytest.fixture(scope="module")
def peel_cases():
    """Adhesive inflations to 1.5 p_onset at l = 0.3 and 0.5 (the box's stage)."""
    from membrane_contact import contact_onset, inflate

    s = _settings(100)
    out = {}
    for l in (0.3, 0.5):
        c = _case(BETA, l, name=f"peel-l{l}")
        p_on = contact_onset(c, s)
        out[l] = (c, s, p_on, inflate(c, s, [1.5 * p_on]))
    return out


def test_peel_refines_to_the_smallest_extent(peel_cases):
    """The box's peel sweep at 0.3 p_onset down to 0.02 x*_end (it failed there: the last extent
    step was too long for Newton from the previous state; extents are now halved where a solve
    fails). The smallest state (lam1+ ~ 2, a free zone varying on the scale x*) against
    collocation, and G against energy differences."""
    from membrane_contact import peel_sweep

    c, s, p_on, a = peel_cases[0.3]
    pk = peel_sweep(a, s, [0.3 * p_on], n_extent=10)
    lm = rigid.RigidLockedMap.from_dataset(a, c, s)
    i = int(np.argmin(pk.x_star.values))
    xs, rs = float(pk.x_star[i]), float(pk.rho_star[i])
    assert abs(xs - 0.02 * lm.x_end) < 1e-12
    chain = _colloc_chain(lm, 0.3 * p_on, np.geomspace(lm.x_end, xs, 10), l=0.3)
    _, l1, th = chain[-1]
    assert l1 > 1.8 and th < -1.0  # a steep, strongly stretched edge
    assert abs(l1 * math.cos(th) - float(pk.s_plus[i])) < 1e-5
    assert abs(-W1(l1, rs / xs) / (rs / xs) * math.sin(th) - float(pk.edge_line_force[i])) < 1e-4
    assert abs(float(pk.G_fd[i]) - float(pk.G[i])) < 1e-4 * float(pk.G[i])


def test_peel_stops_where_the_meridian_folds_at_the_edge(peel_cases):
    """l = 0.5 at 0.3 p_onset: peeled towards the pole, the free side of the held edge turns
    past the vertical (rho'(x*+) -> 0, th+ -> -pi/2; the hoop tension of the small, strongly
    stretched zone pulls it in). The sweep stops with meridian_axis at the fold, which
    collocation confirms: th+ = -pi/2 at the named extent, not above it; the extents before the
    fold are kept (sweep_stopped), every one of them above it."""
    import re

    from membrane_contact import peel_sweep, types

    c, s, p_on, a = peel_cases[0.5]
    ds = peel_sweep(a, s, [0.3 * p_on], n_extent=10)
    msg = ds.attrs["sweep_stops"]
    assert int(ds["sweep_stopped"].values[0]) == 1 and 0 < ds.sizes["point"] < 10
    assert msg.split(": ")[1] == types.AXIS and "folds back at the held contact edge" in msg
    m = re.search(r"edge, x\*=([0-9.e+-]+) at p=([0-9.e+-]+)", msg)
    x_f, p_f = float(m.group(1)), float(m.group(2))
    assert abs(p_f - 0.3 * p_on) < 1e-5 * p_on
    lm = rigid.RigidLockedMap.from_dataset(a, c, s)
    chain = _colloc_chain(lm, 0.3 * p_on, list(np.geomspace(0.1, 1.1 * x_f, 12)) + [x_f])
    assert chain[-2][2] + 0.5 * math.pi > 0.02  # at 1.1 x_f: still leaving outwards
    assert abs(chain[-1][2] + 0.5 * math.pi) < 1e-4  # at x_f: vertical
    assert float(ds["x_star"].min()) > x_f


def test_deflation_stops_at_the_fold_of_the_held_edge():
    """l = 1: deflating the held zone pulls the free side past the vertical at the edge. The
    run stops with meridian_axis at the pressure where rho'(x*+) = 0, which collocation of the
    fixed-zone state at that pressure confirms (th+ = -pi/2); the deflation down to just above
    it runs, and stores the tensile edge line force."""
    import re

    from membrane_contact import deflate, inflate, types

    c, s = _case(BETA, 1.0), _settings(100)
    p_on = rigid.onset_state(c, s).p
    a = inflate(c, s, [1.5 * p_on])
    with pytest.raises(rigid.RigidError) as ei:
        deflate(a, s, [0.05 * p_on])
    err = ei.value
    assert err.reason == types.AXIS and "after load step" in str(err)
    p_f = float(re.search(r"at p=([0-9.e+-]+) \(d rho", str(err)).group(1))
    assert 0.05 * p_on < p_f < 1.5 * p_on
    lm = rigid.RigidLockedMap.from_dataset(a, c, s)
    x_e, r_e = lm.x_end, float(lm.r[-1])
    ps = list(np.linspace(1.5 * p_on, 1.05 * p_f, 12)) + [p_f]
    chain = _colloc_chain(lm, None, [(x_e, q) for q in ps], l=1.0,
                          guess=arc_guess(x_e, r_e, BETA, 1.0))
    assert abs(chain[0][2]) < 1e-6  # the end of inflation: the free side leaves tangentially
    assert chain[-2][2] + 0.5 * math.pi > 1e-3  # at 1.05 p_f: still outwards
    assert abs(chain[-1][2] + 0.5 * math.pi) < 1e-5  # at p_f: vertical
    d = deflate(a, s, [1.01 * p_f])
    assert float(d.edge_line_force[-1]) > 0 and float(d.p[-1]) == 1.01 * p_f


def test_frictionless_path_passes_its_maximum_and_names_it():
    """Neo-Hookean, l = 1: the frictionless contact path has a pressure maximum (at a pole
    stretch ~2.9; both p and x* turn back there, lam0 grows), followed by pseudo-arclength. A
    pressure above it stops with pressure_maximum naming the maximum; just below it the run
    reaches the state."""
    import re

    from membrane_contact import inflate, types

    c, s = _case(BETA, 1.0, alpha=0.0, contact="frictionless", name="nh"), _settings(60)
    p_on = rigid.onset_state(c, s).p
    with pytest.raises(rigid.RigidError) as ei:
        inflate(c, s, [2.0 * p_on])
    err = ei.value
    assert err.reason == types.PRESSURE_MAXIMUM
    p_max = float(re.search(r"maximum p=([0-9.e+-]+)", str(err)).group(1))
    assert p_on < p_max < 2.0 * p_on
    ds = inflate(c, s, [0.999 * p_max])
    assert abs(float(ds.p[-1]) - 0.999 * p_max) < 1e-12 and float(ds.x_star[-1]) > 0
    with pytest.raises(rigid.RigidError) as ei:
        inflate(c, s, [1.001 * p_max])
    assert ei.value.reason == types.PRESSURE_MAXIMUM


def test_a_held_zone_shorter_than_the_inflation_edge_would_penetrate(inflation):
    """At the inflation's end pressure, a held zone shorter than the one the inflation reached
    leaves the free side rising (th+ > 0: above the plane, into the rigid substrate; collocation
    agrees). A run does not accept that state: it stops with meridian_axis where th+ crosses 0,
    which is the inflation edge itself."""
    from membrane_contact import types

    lm = inflation.locked_map
    end = rigid.fixed_zone_state(lm, P_END, (float(lm.s[-1]), 0.0))
    x_in = 0.98 * lm.x_end
    st = rigid.fixed_zone_state(lm, P_END, (end.lam1_plus, end.th_plus), x_edge=x_in)
    sol = _colloc_fixed(x_in, float(lm(x_in)[0]), P_END, th_guess=0.0)
    l1, th = edge_of(sol, x_in)
    assert th > 1e-3 and abs(th - st.th_plus) < 1e-6 and abs(l1 - st.lam1_plus) < 1e-6
    model = rigid.RigidLockedZone.from_inflation(inflation)
    start = model.solve(P_END, lm.x_end, (end.lam1_plus, end.th_plus))
    with pytest.raises(types.SolveError, match="crosses the substrate plane") as ei:
        fixed_zone.advance(model, start, x=x_in, floor=1e-9, where="rigid-test: peel",
                           label=lambda q: "the end state")
    assert ei.value.reason == types.AXIS
    x_c = float(str(ei.value).split("edge, x*=")[1].split(" ")[0])
    assert abs(x_c - lm.x_end) < 1e-6 * lm.x_end


def test_states_at_the_roundoff_floor_are_accepted(case):
    """A residual tolerance below the round-off floor (1e-16): states are accepted where the
    Newton update reaches round-off (newton.at_roundoff) and equal those at 1e-12."""
    tight, loose = _settings(120, residual_tol=1e-16), _settings(120)
    for st in (tight, loose):
        assert rigid.onset_state(case, st).residual < 1e-13
    a, b = rigid.onset_state(case, tight), rigid.onset_state(case, loose)
    assert abs(a.lam0 - b.lam0) < 1e-12 and abs(a.p - b.p) < 1e-12
    fa = rigid.frictionless_state(case, tight, P_FRIC, guess=(1.3, 0.3))
    fb = rigid.frictionless_state(case, loose, P_FRIC, guess=(1.3, 0.3))
    assert abs(fa.x_star - fb.x_star) < 1e-12 and abs(fa.lam0 - fb.lam0) < 1e-12


# ----------------------------------------------------------------------------------------------
# the approach k -> inf of the Winkler solver (public API; orders measured, not assumed)


def _winkler_settings(n, tol):
    from membrane_contact import Settings
    try:
        return Settings(n=n, residual_tol=tol)
    except TypeError:
        return Settings(n=n, tol=tol)


def _order(d1, d2, k1, k2):
    return math.log(abs(d1) / abs(d2)) / math.log(k2 / k1)


def test_winkler_approaches_rigid(case, settings, inflation, deflated):
    mc = pytest.importorskip("membrane_contact")
    Case = mc.Case
    inflate, peel_sweep = mc.inflate, mc.peel_sweep
    ks = (1e2, 1e3)
    st = _winkler_settings(200, 1e-10)
    fr = rigid.frictionless_state(case, settings, P_FRIC)
    th_m, lam1_layer, G_lim = rigid.winkler_edge_limit(ALPHA, deflated.edge, deflated.G)
    rows = []
    for k in ks:
        f = inflate(Case(alpha=ALPHA, beta=BETA, k=k, l=L, contact="frictionless"), st,
                    [P_FRIC]).isel(step=-1)
        a_ds = inflate(Case(alpha=ALPHA, beta=BETA, k=k, l=L, contact="adhesive"), st, [P_END])
        a = a_ds.isel(step=-1)
        pk = peel_sweep(a_ds, st, [P_DEF], n_extent=2, x_min_frac=0.98)
        i = int(np.argmax(pk.x_star.values))
        rows.append(dict(f_t0=float(f.t0) - L, f_rho=float(f.rho_star) - fr.rho_star,
                         a_t0=float(a.t0) - L, a_rho=float(a.rho_star) - inflation.end.rho_star,
                         d_t0=float(pk.t0[i]) - L,
                         dPi=float(pk.G[i] * pk.lam1_contact[i]) - deflated.G *
                         deflated.edge.lam1_minus,
                         lam1=float(pk.lam1_contact[i]) - lam1_layer,
                         G=float(pk.G[i]) - G_lim))
    orders = {q: _order(rows[0][q], rows[1][q], *ks) for q in rows[0]}
    print("k -> inf differences", rows, "orders", orders)
    for q in rows[0]:
        assert abs(rows[1][q]) < abs(rows[0][q]), q  # every quantity approaches the rigid one
    # pole heights: the penetration, ~ 1/k
    assert 0.8 < orders["f_t0"] < 1.2 and 0.8 < orders["a_t0"] < 1.2
    # contact radii and the edge (dPi/dx* per rho*, the layer stretch): ~ k^-1/2
    for q in ("f_rho", "a_rho", "dPi", "lam1"):
        assert 0.3 < orders[q] < 0.8, (q, orders[q])
    # G per deformed contact-side length tends to G_rigid cos(th^-), not G_rigid
    assert abs(rows[1]["G"]) < 0.5 * abs(deflated.G - G_lim)


# ----------------------------------------------------------------------------------------------
# k = inf through the public API and the configuration


API_N = 60


@pytest.fixture(scope="module")
def api():
    """Every stage through the public API at k = inf, and the rigid states to compare with."""
    from membrane_contact import Case, Settings, contact_onset, deflate, inflate, peel_sweep

    s = Settings(n=API_N)
    fric = Case(ALPHA, BETA, math.inf, L, "frictionless", "api-fric")
    adh = Case(ALPHA, BETA, math.inf, L, "adhesive", "api-adh")
    a = inflate(adh, s, [1.0, P_END - 1.0, P_END])
    return SimpleNamespace(
        settings=s, fric=fric, adh=adh, onset=contact_onset(fric, s),
        f=inflate(fric, s, [1.0, P_FRIC]), a=a,
        d=deflate(a, s, [2.0, P_DEF], peel_dx=0.02),
        pk=peel_sweep(a, s, [P_DEF, P_END - 0.5], n_extent=8, x_min_frac=0.3),
        inf=rigid.adhesive_inflation(adh, s, [1.0, P_END - 1.0, P_END], P_END))


def test_api_rigid_datasets_follow_the_schema(api):
    from membrane_contact import datasets

    for ds in (api.f, api.a, api.d, api.pk):
        datasets.check(ds)
        assert math.isinf(ds.attrs["k"])
    for ds in (api.f, api.a, api.d):
        assert set(datasets.VARIABLES) - {"x", "X", "step"} - set(ds.variables) <= (
            set() if ds.attrs["contact"] == "adhesive" else {"lock_x", "lock_s", "rho_lock"})
    assert {v for v in datasets.PEEL_VARIABLES} <= set(api.pk.variables)
    assert np.isclose(api.onset, api.f.attrs["p_onset"], rtol=1e-12, atol=0)
    assert np.isclose(api.onset, rigid.onset_state(api.fric, api.settings).p, rtol=1e-12)


def test_api_rigid_listed_states_are_the_rigid_states(api):
    from membrane_contact import datasets

    s = api.settings
    fr = rigid.frictionless_state(api.fric, s, P_FRIC)
    st = datasets.at_pressure(api.f, P_FRIC)
    assert abs(float(st.rho_star) - fr.rho_star) < 1e-9 and float(st.t0) == L
    assert abs(float(st.lam0) - fr.lam0) < 1e-9 and abs(float(st.x_star) - fr.x_star) < 1e-9
    # below the onset the free membrane, against collocation (its own equations and mesh)
    from dataclasses import replace

    from membrane_contact import collocation

    free = datasets.at_pressure(api.f, 1.0)
    sel = api.f.isel(step=int(free.step))
    prof = SimpleNamespace(x=api.f.x.values, **{v: sel[v].values for v in
                                                ("rho", "eta", "lam1", "lam2")},
                           th=np.arctan2(np.gradient(sel["eta"].values, api.f.x.values),
                                         np.gradient(sel["rho"].values, api.f.x.values)))
    col = collocation.free_state(replace(api.fric, contact="none"), 1.0, prof, tol=1e-10)
    assert abs(float(free.t0) - col["t0"]) < 1e-7 and float(free.x_star) == 0.0
    for p in (P_END - 1.0, P_END):
        st = datasets.at_pressure(api.a, p)
        ref = [q for q in api.inf.states if q.p == p][0]
        assert abs(float(st.x_star) - ref.x_star) < 1e-9
        assert abs(float(st.rho_star) - ref.rho_star) < 1e-9
    # the locked map round trip: the rebuilt map is the inflation's map
    lm = rigid.RigidLockedMap.from_dataset(api.a, api.adh, s)
    xx = np.linspace(0, api.inf.x_end, 37)
    assert np.max(np.abs(lm(xx) - api.inf.locked_map(xx))) < 1e-9
    ref_d = _deflate(api.inf, [2.0, P_DEF])
    for p, ref in zip((2.0, P_DEF), ref_d):
        sel = api.d.isel(step=np.flatnonzero((api.d.kind.values == 1)
                                             & np.isclose(api.d.p.values, p)))
        assert sel.sizes["step"] == 1
        st = sel.isel(step=0)
        assert abs(float(st.edge_line_force) - ref.edge.line_force) < 1e-8
        assert abs(float(st.rho_star) - ref.rho_star) < 1e-12
        # the next state is its partner peeled by peel_dx
        nxt = api.d.isel(step=int(sel.step.values[0]) + 1)
        assert int(nxt.kind) == 4 and abs(float(nxt.x_star) - (ref.x_star - 0.02)) < 1e-12


def test_api_rigid_profiles_are_equilibria(api):
    """The stored profiles: flat zone at eta = l with sigma = -p, the clamp conditions, the
    stress resultants of the law written here, and the vertical balance of the free zone (the
    line force the dataset declares carries the difference at the edge)."""
    from membrane_contact import datasets

    for ds, p in ((api.f, P_FRIC), (api.a, P_END), (api.d, P_DEF)):
        st = datasets.at_pressure(ds, p)
        x, rho, eta, lam1, lam2 = (st[v].values for v in ("x", "rho", "eta", "lam1", "lam2"))
        xs = float(st.x_star)
        on = x <= xs
        assert np.all(eta[on] == L) and np.all(st.sigma.values[on] == -p)
        assert np.all(st.sigma.values[~on] == 0.0)
        assert abs(rho[-1] - 1.0) < 1e-6 and abs(eta[-1]) < 1e-6
        assert np.allclose(st.t1.values, W1(lam1, lam2) / lam2, rtol=1e-12)
        assert np.allclose(st.t2.values, W2(lam1, lam2) / lam1, rtol=1e-12)
        # free zone: between two grid nodes above the edge, (x W1 sin th) changes by -p rho d rho
        i = np.flatnonzero(~on)[[0, -1]]
        th = np.arcsin(np.gradient(eta, x) / lam1)  # one-sided near the ends: not used there
        V = x * W1(lam1, lam2) * np.sin(th)
        j0, j1 = i[0] + 2, i[1] - 2
        assert abs((V[j1] - V[j0]) + 0.5 * p * (rho[j1]**2 - rho[j0]**2)) < 5e-3
    f = datasets.at_pressure(api.f, P_FRIC)
    assert np.allclose(f.lam1.values[f.x.values <= float(f.x_star)], float(f.lam0), rtol=0,
                       atol=1e-14)
    assert float(datasets.at_pressure(api.d, P_DEF).edge_line_force) > 0


def test_api_rigid_peel_G_is_the_closed_form(api):
    """peel_sweep at k = inf: G from the stored edge quantities by the closed form written here,
    G_fd (energy differences) agrees, G vanishes at the inflation extent above onset."""
    from scipy.optimize import brentq

    pk = api.pk
    for i in range(pk.sizes["point"]):
        xs, sp, F = float(pk.x_star[i]), float(pk.s_plus[i]), float(pk.edge_line_force[i])
        lam2 = float(pk.rho_star[i]) / xs
        lm_ = float(pk.lam1_contact[i])
        # the free-side edge state from the stored slope rho'+ = lam1+ cos th+ and line force
        # F = -t1+ sin th+, solved here
        f = lambda t: W1(sp / math.cos(t), lam2) / lam2 * math.sin(t) + F
        thp = 0.0 if F == 0.0 else brentq(f, *((-1.5, 0.0) if F > 0 else (0.0, 1.5)),
                                          xtol=1e-15)
        l1p = sp / math.cos(thp)
        G_here = ((wden(lm_, lam2) - wden(l1p, lam2)) / (lm_ * lam2)
                  + W1(l1p, lam2) / lam2 * (l1p / lm_ - math.cos(thp)))
        assert abs(float(pk.G[i]) - G_here) < 1e-9
        # the energy route carries the free-zone grid error of small zones (n = 60: ~1e-4 at
        # x* = 0.1; it falls as ~h^4, tests above at n = 120: 1e-6)
        assert abs(float(pk.G_fd[i]) - G_here) < 1e-3 * max(1.0, abs(G_here)), (i, xs)
    above = pk.above_onset.values == 1
    assert above.any() and np.all(np.abs(pk.G_at_inflation.values[above]) < 1e-7)
    assert np.all(pk.rho_star_inflation.values[above] > 0)
    assert "deformed contact" in pk.attrs["G_definition"]


def test_config_panel_with_k_inf_validates():
    """``k: .inf`` on a figure panel and in ``defaults`` passes the workflow's config validation,
    reaches the run specs as inf and survives the rules' JSON arguments; NaN does not."""
    import json
    from pathlib import Path

    import yaml

    from membrane_contact import config as C

    root = Path(__file__).resolve().parents[1]
    schema = root / "workflow" / "schemas" / "config.schema.yaml"
    cfg = yaml.safe_load((root / "config" / "config.yaml").read_text())
    cfg["figures"]["fig03"]["panels"]["a"]["k"] = yaml.safe_load("k: .inf")["k"]
    cfg["defaults"]["k"] = yaml.safe_load(".inf")
    out = C.validate(cfg, schema)
    runs = C.runs_for(out, ["fig03", "fig05"])
    assert math.isinf(runs["fig03a"]["case"]["k"]) and math.isinf(runs["fig05a"]["case"]["k"])
    spec = json.loads(json.dumps(C.canonical(C.stage_runs(out, "fig03", "inflation"))))
    assert math.isinf(spec["fig03a"]["case"]["k"])
    cfg["figures"]["fig03"]["panels"]["a"]["k"] = math.nan
    with pytest.raises(C.ConfigError, match="fig03.panels.a.k"):
        C.validate(cfg, schema)
