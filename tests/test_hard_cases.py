"""Hard cases (issue 5): each converges to an asserted tolerance, or fails with a SolveError /
ValueError that names the case. Never NaN output, never a silently wrong answer.

Tolerances are against a refined solution (n doubled twice) or an independent method (the
DOP853 reference integration of conftest, the energy-difference G). RK4 in u = x^2 is fourth
order, so the n -> 4n difference is ~ the error at n (to 1/256).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import continue_to_t0, reference_integration

from membrane_contact import datasets
from membrane_contact import Case, Settings, SolveError, deflate, inflate
from membrane_contact.adhesive import AdhesiveSolver
from membrane_contact.continuation import cap_guess, trace_inflation
from membrane_contact.locked import LockedMap
from conftest import PeelStates
from membrane_contact.solvers import MembraneSolver
from membrane_contact.types import Kind


def quiet(*_):
    pass


def finite(*arrays):
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


def listed(solver, pressures, **kw):
    pts = trace_inflation(solver, pressures, **kw)
    return [pp.state for pp in pts if pp.kind == Kind.LISTED]


def refined(case, pressures, n=100, **kw):
    """Listed states at n and 4n (fast method)."""
    a = listed(MembraneSolver(case, Settings(n=n)), pressures, **kw)
    b = listed(MembraneSolver(case, Settings(n=4 * n)), pressures, **kw)
    return a, b


def rel(a, b):
    return abs(a - b) / abs(b)


ADH = Case(0.1, 1.0, 50.0, 0.5, "adhesive", "hard-adhesive")


@pytest.fixture(scope="module")
def adh_inflation():
    return {n: inflate(ADH, Settings(n=n), [3.477], log=quiet) for n in (100, 400)}


# ------------------------------------------------------------------------------------------------
# free neo-Hookean membrane past its pressure maximum (continuation in t0)


def test_free_neo_hookean_beyond_pressure_maximum():
    c = Case(0.0, 1.0, 50.0, 0.5, "none", "hard-nh-max")
    res = {}
    for n in (100, 400):
        solver = MembraneSolver(c, Settings(n=n))
        start = solver.solve_at_t0(0.9, (1.3, 0.9, 3.5))
        s12 = continue_to_t0(solver, start, 1.17, steps=6)   # near the maximum
        s16 = continue_to_t0(solver, s12, 1.6, steps=10)     # well beyond it
        res[n] = (start, s12, s16)
        assert s16.p < s12.p < 3.9 and s16.p < 0.97 * s12.p  # past the maximum, p falls
        r = solver.residual(s16.lam0, s16.t0, s16.p)
        assert max(map(abs, r)) < 1e-10
    for a, b in zip(res[100], res[400]):
        assert rel(a.p, b.p) < 1e-7 and rel(a.lam0, b.lam0) < 1e-7
    # independent integrator: the n = 400 state meets the edge conditions under DOP853
    s = res[400][2]
    y, _, _ = reference_integration(s.lam0, s.t0, s.p, c)
    assert abs(y[0] - 1.0) < 1e-7 and abs(y[1]) < 1e-7


def test_unreachable_pressure_names_the_case():
    c = Case(0.0, 1.0, 50.0, 0.5, "none", "hard-nh-p10")
    with pytest.raises(SolveError) as ei:
        trace_inflation(MembraneSolver(c), [10.0], t0_limit=1.6)
    msg = str(ei.value)
    assert "hard-nh-p10" in msg and "p=10" in msg and "not reached" in msg


# ------------------------------------------------------------------------------------------------
# parameters at the edge of the figures' range


@pytest.mark.parametrize("alpha,beta,contact,pressures,tol", [
    (0.1, 3.0, "frictionless", (4.0, 12.0), 1e-7),   # pre-stretch 3
    (1.0, 1.0, "frictionless", (2.0, 6.0), 1e-7),    # alpha = 1
    (0.1, 3.0, "none", (6.0,), 1e-8),
])
def test_extreme_parameters_converge(alpha, beta, contact, pressures, tol):
    c = Case(alpha, beta, 50.0, 0.5, contact, f"hard-a{alpha}-b{beta}")
    a, b = refined(c, pressures)
    assert len(a) == len(b) == len(pressures)
    for sa, sb, p in zip(a, b, pressures):
        assert sa.p == pytest.approx(p, rel=1e-12)
        assert rel(sa.t0, sb.t0) < tol and rel(sa.lam0, sb.lam0) < tol, (p, sa, sb)
    solver = MembraneSolver(c, Settings(n=100))
    pr = solver.profile(a[-1])
    assert finite(pr.rho, pr.eta, pr.lam1, pr.lam2, pr.sigma)


def test_near_rigid_substrate_frictionless():
    """k = 1e4, a small contact zone (single shooting): converges and refines. Larger zones are
    solved by multiple shooting (test_stiff_frictionless_agrees_with_collocation)."""
    c = Case(0.1, 1.0, 1e4, 0.5, "frictionless", "hard-k1e4")
    out = {}
    for n in (100, 400):
        solver = MembraneSolver(c, Settings(n=n))
        s = listed(solver, [2.1])[0]
        pr = solver.profile(s)
        assert finite(pr.rho, pr.eta, pr.sigma) and pr.sigma.min() < 0.0
        out[n] = s.t0, pr.rho_star
    assert 0.5 < out[400][0] < 0.5 + 1e-3  # the pole barely indents a near-rigid substrate
    # the indentation t0 - l ~ 2e-4 converges to 4e-5 of itself
    assert abs(out[100][0] - out[400][0]) < 1e-8 and abs(out[100][1] - out[400][1]) < 1e-5


def test_near_rigid_substrate_adhesive():
    """k = 1e4 adhesive just above onset: the march converges and refines (larger zones:
    test_stiff_adhesive_agrees_with_collocation)."""
    c = replace(ADH, k=1e4, name="hard-adh-k1e4")
    vals = {}
    for n in (100, 400):
        ds = inflate(c, Settings(n=n), [2.1], log=quiet)
        assert finite(ds["t0"], ds["rho"], ds["eta"], ds["sigma"])
        vals[n] = float(ds["t0"][-1]), float(ds["rho_star"][-1])
    assert 0.5 < vals[400][0] < 0.5 + 1e-3 and vals[400][1] > 0.05
    assert abs(vals[100][0] - vals[400][0]) < 1e-8
    assert abs(vals[100][1] - vals[400][1]) < 1e-5


# ------------------------------------------------------------------------------------------------
# contact onset and tiny contact zones


def test_frictionless_within_1e_6_of_onset():
    c = Case(0.1, 1.0, 50.0, 0.5, "frictionless", "hard-onset")
    res = {}
    for n in (100, 400):
        solver = MembraneSolver(c, Settings(n=n))
        onset = solver.solve_at_t0(0.5, cap_guess(1.0, 0.1, 0.5))
        for dt in (-1e-6, 1e-6):
            s = solver.solve_at_t0(0.5 + dt, (onset.lam0, 0.5 + dt, onset.p))
            pr = solver.profile(s)
            res[n, dt] = (s, pr.rho_star)
            assert finite(pr.rho, pr.eta, pr.sigma)
            assert (pr.rho_star > 0.0) == (dt > 0)
    for dt in (-1e-6, 1e-6):
        a, b = res[100, dt][0], res[400, dt][0]
        assert rel(a.p, b.p) < 1e-8
    # contact radius of a 1e-6 indentation: a tiny cap, rho* ~ sqrt(2 dt R) ~ 1e-3
    rs = res[400, 1e-6][1]
    assert 1e-4 < rs < 1e-2
    assert abs(res[100, 1e-6][1] - rs) < 1e-3 * rs
    # pressure continuous through onset
    assert rel(res[400, 1e-6][0].p, res[400, -1e-6][0].p) < 1e-4


def _onset(c, n):
    free = MembraneSolver(replace(c, contact="none"), Settings(n=n))
    pts = trace_inflation(free, [4.0], stop_at_onset=True)
    assert pts[-1].kind == Kind.ONSET
    return pts[-1].state


@pytest.mark.parametrize("x_edge", ["tiny", "one cell"])
def test_adhesive_tiny_contact_zone(x_edge):
    """Adhesive state with the edge at x* = 1e-6 (one tiny step from onset) or x* = h (a contact
    zone of one grid cell): converges, pressure just above onset, refines."""
    out = {}
    for n in (100, 400):
        onset = _onset(ADH, n)
        solver = AdhesiveSolver(ADH, Settings(n=n))
        lm = LockedMap(solver.h, onset.lam0, 4)
        xe = 1e-6 if x_edge == "tiny" else 1.0 / 100  # h of the n = 100 grid
        zz, it, res = solver.inflation_state(lm, (onset.t0, onset.p, onset.lam0), x_edge=xe)
        t0, p, s = zz
        assert res < 1e-11 and finite(zz)
        assert p > onset.p and abs(t0 - onset.t0) < 1e-3
        out[n] = (t0, p, s, onset.p)
    # the pressure rise above onset converges
    # (the x* -> 0 limit of the locked-zone integrator meets the free onset state at 4th order in
    # h: at x* = 1e-6 the rise is 3.7e-8 at n = 100 and 2.3e-9 at n = 400)
    dp100, dp400 = out[100][1] - out[100][3], out[400][1] - out[400][3]
    assert dp400 > 0.0
    assert abs(dp100 - dp400) < (1e-6 if x_edge == "one cell" else 1e-7)
    assert rel(out[100][0], out[400][0]) < 1e-8


def test_deflation_of_a_one_cell_contact_zone():
    n = 100
    onset = _onset(ADH, n)
    solver = AdhesiveSolver(ADH, Settings(n=n))
    lm = LockedMap(solver.h, onset.lam0, 4)
    zz, _, _ = solver.inflation_state(lm, (onset.t0, onset.p, onset.lam0), x_edge=solver.h)
    lm.freeze(solver.h, zz[2])
    z = np.array([zz[0], zz[2]])
    for p in np.linspace(zz[1], 0.5 * zz[1], 11)[1:]:
        z, it, res = solver.contact_state(lm, p, z)
        assert res < 1e-11 and finite(z)
    out, r = solver.integrate(lm, z[0], p, lm.x_end, 1, z[1])
    assert finite(out) and r.status == 0
    # a contact zone of one cell held down at half the pressure: the pole is pulled below eta = l
    assert z[0] < ADH.l


# ------------------------------------------------------------------------------------------------
# deep deflation, peeling at a small contact radius


def test_deep_deflation_tensile_contact_stress(adh_inflation):
    vals = {}
    for n, ds in adh_inflation.items():
        dd = deflate(ds, Settings(n=n), [1.4, 0.05], 3.477, log=quiet)
        st = datasets.at_pressure(dd, 0.05)
        sig = st["sigma"].values
        assert finite(sig, st["rho"], st["eta"], st["lam1"])
        assert sig.max() > 0.0  # tensile: the adhesive holds the membrane down
        vals[n] = float(st["t0"]), sig[:: n // 100]  # sigma at the n = 100 nodes
    assert rel(vals[100][0], vals[400][0]) < 1e-6
    assert np.max(np.abs(vals[100][1] - vals[400][1])) < 1e-5 * np.max(np.abs(vals[400][1]))


def _peel_at(ds, n, rho_target, p=1.2):
    ps = PeelStates(ds, Settings(n=n))
    lm = ps.lm
    z = np.array([ps.t0_end, float(lm.slope(lm.x_end)[0])])
    for pp in np.linspace(3.477, p, 24)[1:]:
        z, e = ps.state(pp, lm.x_end, z)
    xe = rho_target / float(lm.slope(0.0)[0])
    for _ in range(3):  # x* with rho*(x*) = rho_target (Newton on the locked map)
        xe -= (float(lm(xe)[0]) - rho_target) / float(lm.slope(xe)[0])
    for x in np.geomspace(lm.x_end, xe, 30)[1:]:
        z, e = ps.state(p, x, z)
    return ps, xe, z, e


def test_peeling_at_small_contact_radius(adh_inflation):
    res = {}
    for n, ds in adh_inflation.items():
        ps, xe, z, e = _peel_at(ds, n, 0.02)
        assert abs(e["rho_star"] - 0.02) < 1e-12 and finite(list(e.values()))
        G_fd, _ = ps.G_difference(1.2, xe, z, e)
        res[n] = e["G"], G_fd
    G, G_fd = res[400]
    assert G > 0.0
    assert rel(res[100][0], G) < 1e-4
    assert rel(G_fd, G) < 1e-4


# ------------------------------------------------------------------------------------------------
# the pole start point


@pytest.mark.parametrize("contact", ["none", "frictionless", "adhesive"])
def test_pole_start_point_over_decades(contact):
    c = Case(0.1, 1.0, 50.0, 0.5, contact, f"hard-x0-{contact}")
    vals = {}
    for x0f in (1e-6, 1e-4, 1e-2, 0.1, 0.5):
        s = Settings(n=100, x0_frac=x0f)
        if contact == "adhesive":
            ds = inflate(c, s, [3.0], log=quiet)
            vals[x0f] = float(ds["t0"][-1]), float(ds["rho_star"][-1])
        else:
            st = listed(MembraneSolver(c, s), [0.409 if contact == "none" else 4.83])[0]
            vals[x0f] = st.t0, st.lam0
    ref = vals[1e-2]
    for x0f, v in vals.items():
        assert finite(v)
        # the pole series is O(x0^4) in eta: x0 <= h/10 moves t0 by < 1e-8 relative; at h/2
        # the adhesive locked-zone start (a shorter series) moves it by 1.2e-8
        tol = 1e-8 if x0f <= 0.1 else 5e-8
        assert rel(v[0], ref[0]) < tol and rel(v[1], ref[1]) < tol, (x0f, v, ref)


def test_bad_start_point_rejected():
    with pytest.raises(ValueError):
        MembraneSolver(Case(0.1, 1.0, 50.0, 0.5, "none"), Settings(x0_frac=0.0))


# ------------------------------------------------------------------------------------------------
# stiff contact zones: multiple shooting (ms_free.py, ms_locked.py) against collocation
# (issue 12 items 3, 6)


def test_one_segment_is_the_single_shot():
    """The segment kernels with one segment and one sub-step per cell take the single shot's
    steps: bitwise the same nodes (frictionless and locked zone)."""
    from membrane_contact import integrator as itg
    from membrane_contact import layouts, ms_free, ms_locked
    from membrane_contact.locked import shoot
    c = Case(0.1, 1.0, 50.0, 0.5, "frictionless", "ms-one")
    sv = MembraneSolver(c, Settings(n=100))
    st = listed(sv, [4.83])[0]
    a, b = np.zeros((101, 4)), np.zeros((101, 4))
    r = itg.shoot(st.lam0, st.t0, st.p, *sv.case_args, sv.nodes, 100, sv.x0, False, a)
    q = ms_free.free_segment(0.0, 0.0, 0.0, 0.0, 0, 100, st.lam0, st.t0, st.p, c.alpha, c.k,
                             c.l, itg.CONTACT_FRICTIONLESS, sv.nodes, sv.x0,
                             layouts.cell_grid(100, 1), b)
    assert r[0] == q[0] == 0 and np.array_equal(a, b) and r[4] == q[5]
    ds = inflate(ADH, Settings(n=100), [3.477], log=quiet)
    lm = LockedMap.from_dataset(ds)
    solver = AdhesiveSolver(ADH, Settings(n=100))
    t0, p = float(ds["t0"][-1]), 2.0
    z = np.array([t0, float(lm.slope(lm.x_end)[0])])
    out = np.zeros((101, 4))
    sh = shoot(lm, t0, p, lm.x_end, 1, z[1], ADH.alpha, ADH.beta, ADH.k, ADH.l, 100, solver.x0,
               out)
    res = ms_locked.solve_locked(ms_locked.FIXED, z, p, lm.x_end, ms_locked.locked_arrays(lm),
                          (ADH.alpha, ADH.beta, ADH.k, ADH.l), solver.h, 100, solver.x0, 1 << 30,
                          1, np.zeros((101, 2)), 1e-12, 0)
    assert res[5] == 1 and np.array_equal(res[6], out)
    assert res[7] == pytest.approx(sh.Pi, rel=1e-14)  # the same terms, summed per zone


STIFF = [(0.1, 1.0, 0.5), (0.1, 1.0, 1.0), (0.1, 3.0, 0.5), (1.0, 1.0, 0.5)]


@pytest.mark.parametrize("alpha,beta,l", STIFF)
def test_stiff_frictionless_agrees_with_collocation(alpha, beta, l):
    """k = 1e4, inflated to 2 p_onset (lam x* >> 10, where single shooting cannot converge):
    multiple shooting is chosen and agrees with scipy collocation (x-form equations, own
    discretisation and root finder) to 1e-6 in t0, lam0 and x*."""
    from membrane_contact import collocation, contact_onset
    c = Case(alpha, beta, 1e4, l, "frictionless", f"stiff-a{alpha}-b{beta}-l{l}")
    s = Settings(n=100)
    p = 2.0 * contact_onset(c, s)
    sv = MembraneSolver(c, s)
    st = listed(sv, [p])[0]
    assert sv.stiff_state.max_segments > 1
    pr = sv.profile(st)
    assert finite(pr.rho, pr.eta, pr.sigma)
    col = collocation.free_state(c, p, pr, tol=1e-9)
    assert abs(col["t0"] - st.t0) < 1e-6 * abs(st.t0)
    assert abs(col["lam0"] - st.lam0) < 1e-6 * st.lam0
    assert abs(col["x_star"] - pr.x_star) < 1e-6 * pr.x_star


def test_stiff_frictionless_converges_at_fourth_order():
    """k = 1e4: the sub-stepped segments refine with the grid; the n -> 2n differences of lam0
    fall by more than 8 (observed order > 3) from n = 200 on: 1.3e-10 -> 6.5e-12 (order 4.3)
    for 200 -> 400 -> 800. From n = 100 the first ratio is 7.1: sub-steps on the contact zone
    only, the free zone's error (one step per cell) and the contact zone's partly cancel at
    n = 100 (lam0 is off by 9e-10 there, against 4e-9 with sub-steps on every cell)."""
    c = Case(0.1, 1.0, 1e4, 0.5, "frictionless", "stiff-order")
    lam = [listed(MembraneSolver(c, Settings(n=n)), [6.0])[0].lam0 for n in (100, 200, 400, 800)]
    d = np.abs(np.diff(lam))
    assert d[2] < d[1] / 8.0 and d[0] < 1e-8 and d[1] < d[0]


def test_stiff_adhesive_agrees_with_collocation():
    """k = 1e4 adhesive inflation to p = 3 (a locked zone of lam x* ~ 26) and deflation to 1.5,
    both by multiple shooting: the end states agree with collocation of the same locked map to
    1e-6 (p of the inflation edge state, t0 and the outer slope of the deflated state)."""
    from membrane_contact import collocation
    c = replace(ADH, k=1e4, name="stiff-adh")
    s = Settings(n=200)
    ds = inflate(c, s, [3.0], log=quiet)
    assert str(ds.attrs["shooting"]).startswith("multiple")
    lm = LockedMap.from_dataset(ds)
    t0 = float(ds["t0"][-1])
    t0c, pc, _ = collocation.locked_state(c, lm, lm.x_end, 0, 3.0, t0, tol=1e-9)
    assert abs(pc - 3.0) < 1e-6 * 3.0 and abs(t0c - t0) < 1e-6 * t0
    dd = deflate(ds, s, [1.5], log=quiet)
    assert str(dd.attrs["shooting"]).startswith("multiple")
    st = dd.isel(step=-1)
    assert finite(st["rho"], st["eta"], st["sigma"])
    s_edge = float(lm.slope(lm.x_end)[0])
    t0c, spc, _ = collocation.locked_state(c, lm, lm.x_end, 1, 1.5, float(st["t0"]),
                                           s_guess=s_edge, tol=1e-9)
    solver = AdhesiveSolver(c, s)
    z, _, _ = solver.contact_state(lm, 1.5, np.array([float(st["t0"]), s_edge]))
    assert abs(t0c - z[0]) < 1e-6 * z[0] and abs(spc - z[1]) < 1e-6 * abs(z[1])


def _stiff_peel(k, n, p=2.0, path=(0.25, 0.24, 0.23, 0.22, 0.21, 0.2, 0.19, 0.18, 0.17, 0.16),
                at=(0.2, 0.16)):
    """Adhesive inflation to p = 3, the full zone deflated to ``p``, then peeled along ``path``:
    ``{x*: (edge quantities, G_fd)}`` at the extents ``at`` and the solver's shooting record."""
    c = replace(ADH, k=k, name=f"stiff-peel-k{k:g}")
    s = Settings(n=n)
    ps = PeelStates(inflate(c, s, [3.0], log=quiet), s)
    lm = ps.lm
    z = np.array([ps.t0_end, float(lm.slope(lm.x_end)[0])])
    for pp in np.linspace(3.0, p, 11)[1:]:
        z, e = ps.state(pp, lm.x_end, z)
    res = {}
    for x in path:
        z, e = ps.state(p, x, z)
        assert finite(list(e.values()))
        if x in at:
            res[x] = e, ps.G_difference(p, x, z, e)[0]
    return res, dict(ps.solver.stiff_state.solves)


def test_stiff_peel_G_by_multiple_shooting():
    """k = 1e4 peeling (locked zones of lam x* ~ 20, beyond single shooting): the edge states
    are multiply shot, their edge fields finite, and the edge-formula G agrees with the energy
    differences of eq. 25; the gap is discretisation error: it shrinks under refinement, and G
    itself refines."""
    r100, rec = _stiff_peel(1e4, 100)
    r200, _ = _stiff_peel(1e4, 200)
    assert rec["multiple"] > 0
    for x in r100:
        (e1, g1), (e2, g2) = r100[x], r200[x]
        d1, d2 = rel(g1, e1["G"]), rel(g2, e2["G"])
        assert e1["G"] > 0.0 and d1 < 3e-3 and d2 < 5e-4 and d2 < d1 / 4.0, (x, d1, d2)
        assert rel(e1["G"], e2["G"]) < 1e-3


def test_stiff_peel_G_approaches_rigid_limit():
    """k = 1e3 -> 1e4 (the 1e4 edge by multiple shooting): G of the full zone deflated to
    p = 1.4 approaches the Winkler layer limit G_rigid cos th- of the rigid model (membrane_contact.rigid, its
    own equations) at the order k^-1/2 of the edge layer."""
    from membrane_contact import peel_sweep, rigid
    s = Settings(n=100, residual_tol=1e-10)  # as benchmarks/rigid_limit.py
    G = {}
    for k in (1e3, math.inf, 1e4):
        a = inflate(replace(ADH, k=k, name=f"rigid-trend-k{k:g}"), s, [3.477], log=quiet)
        pk = peel_sweep(a, s, [1.4], n_extent=2, x_min_frac=0.98)
        i = int(np.argmax(pk.x_star.values))
        G[k] = float(pk.G[i]), float(pk.G_fd[i])
        if k == math.inf:
            lm = rigid.RigidLockedMap.from_dataset(a, replace(ADH, k=k), s)
            fz = rigid.fixed_zone_state(lm, 1.4, (float(pk.s_plus[i]) / math.cos(-0.5), -0.5))
            G_lim = rigid.winkler_edge_limit(ADH.alpha, fz.edge, fz.G)[2]
    d3, d4 = G[1e3][0] - G_lim, G[1e4][0] - G_lim
    order = math.log(abs(d3) / abs(d4)) / math.log(10.0)
    assert abs(d4) < abs(d3) and 0.35 < order < 0.7, (G, G_lim, order)
    assert rel(G[1e4][1], G[1e4][0]) < 1e-3  # energy differences at k = 1e4 too


# ------------------------------------------------------------------------------------------------
# k = 1e6: one grid cell is ~10 decay lengths (layouts.locked_layout splits the cells)

# the fast loop keeps the low case (0.3, 3, 0.1: ~4 s); the two tall ones take ~11-12 s each
STIFF6 = [pytest.param(1.0, 1.0, 1.0, marks=pytest.mark.slow), (0.3, 3.0, 0.1),
          pytest.param(1.0, 3.0, 1.0, marks=pytest.mark.slow)]


@pytest.mark.parametrize("alpha,beta,l", STIFF6)
def test_k1e6_adhesive_agrees_with_collocation(alpha, beta, l):
    """k = 1e6 (decay length sqrt(T/k) ~ 1e-3 below the cell h = 0.01/beta): the adhesive
    inflation to 1.5 p_onset marches from the first edge step (it failed there before the cells
    were split), and its end state and the deflated state at 0.75 p_onset agree with scipy
    collocation of the same locked map (own mesh adaptation, which clusters its nodes in the edge
    layer) to 1e-6: p of the inflation edge state, t0 and s+ of the deflated one."""
    from membrane_contact import collocation, contact_onset
    c = Case(alpha, beta, 1e6, l, "adhesive", f"k1e6-a{alpha}-b{beta}-l{l}")
    s = Settings(n=100)
    p1 = 1.5 * contact_onset(c, s)
    ds = inflate(c, s, [p1], log=quiet)
    assert str(ds.attrs["shooting"]).startswith("multiple")
    lm = LockedMap.from_dataset(ds)
    t0 = float(ds["t0"][-1])
    t0c, pc, _ = collocation.locked_state(c, lm, lm.x_end, 0, p1, t0, tol=1e-9)
    assert abs(pc - p1) < 1e-6 * p1 and abs(t0c - t0) < 1e-6 * t0
    pd = 0.5 * p1
    dd = deflate(ds, s, [pd], log=quiet)
    st = dd.isel(step=-1)
    assert finite(st["rho"], st["eta"], st["sigma"])
    z, _, _ = AdhesiveSolver(c, s).contact_state(
        lm, pd, np.array([float(st["t0"]), float(lm.slope(lm.x_end)[0])]))
    t0c, spc, _ = collocation.locked_state(c, lm, lm.x_end, 1, pd, float(st["t0"]),
                                           s_guess=z[1], tol=1e-9)
    assert abs(t0c - z[0]) < 1e-6 * z[0] and abs(spc - z[1]) < 1e-6 * abs(z[1])


def test_k1e6_deep_deflation_agrees_with_collocation():
    """k = 1e6, alpha = 0.3, beta = 3, l = 0.1: the deflation from 1.5 p_onset down to 0.05
    p_onset (it broke down before: cells of 7 decay lengths, then a residual floor the acceptance
    cap rejected) reaches its last pressure, and that state agrees with collocation of the same locked map to 1e-6 in t0 and s+."""
    from membrane_contact import collocation, contact_onset
    c = Case(0.3, 3.0, 1e6, 0.1, "adhesive", "k1e6-deflate")
    s = Settings(n=100)
    pon = contact_onset(c, s)
    ds = inflate(c, s, [1.5 * pon], log=quiet)
    dd = deflate(ds, s, [0.05 * pon], log=quiet)
    st = dd.isel(step=-1)
    p = float(st["p"])
    assert p == pytest.approx(0.05 * pon, rel=1e-12)
    lm = LockedMap.from_dataset(ds)
    z, _, _ = AdhesiveSolver(c, s).contact_state(
        lm, p, np.array([float(st["t0"]), float(lm.slope(lm.x_end)[0])]))
    t0c, spc, _ = collocation.locked_state(c, lm, lm.x_end, 1, p, z[0], s_guess=z[1], tol=1e-9)
    assert abs(t0c - z[0]) < 1e-6 * z[0] and abs(spc - z[1]) < 1e-6 * abs(z[1])


def test_k1e6_deflation_steps_start_from_the_extrapolated_zone():
    """k = 1e6, (0.3, 2, 0.3): a deflation step's Newton vector (joints and scalars) is the
    quadratic extrapolation in p of the last states of the same zone (ms_locked
    fixed_zone_guess). The chord iterations per step stay at about 6 (median of the path; 10
    from the joint guess of the nodal profile, which left the clamped-edge rows at ~4e-3)."""
    from membrane_contact import contact_onset
    c = Case(0.3, 2.0, 1e6, 0.3, "adhesive", "k1e6-deflate-guess")
    s = Settings(n=100)
    pon = contact_onset(c, s)
    dd = deflate(inflate(c, s, [1.2 * pon], log=quiet), s, [0.6 * pon], log=quiet)
    assert np.median(dd["iterations"].values[2:]) <= 7.5


def test_fixed_zone_guess_extrapolates_the_same_layout_only():
    """fixed_zone_guess: through three states of one layout whose vectors are quadratic in p,
    the guess at the next p is that quadratic (scalars included); beyond two spacings of the
    last, the last state's joints with the caller's scalars in every segment's copy; another
    layout (edge) gives None (the joint guess of the nodal profile)."""
    from membrane_contact.ms_locked import fixed_zone_guess
    m, nseg = 2, 4
    size = m + (2 + m) * (nseg - 1)
    a, b, q = (np.linspace(1.0, 2.0, size), np.linspace(-1.0, 1.0, size),
               np.linspace(0.5, 0.1, size))

    def y_of(p):
        return a + b * p + q * p * p
    lay = (0.2, nseg, 5, 900.0, 20)
    hist = [(lay, p, y_of(p)) for p in (1.0, 0.9, 0.8)]
    assert np.allclose(fixed_zone_guess(hist, lay, 0.7, np.zeros(m), m, nseg), y_of(0.7),
                       rtol=0.0, atol=1e-13)
    S = np.array([7.0, 8.0])
    far = fixed_zone_guess(hist, lay, 0.3, S, m, nseg)
    scal = [0, 1] + [m + (2 + m) * (j - 1) + 2 + i for j in range(1, nseg) for i in range(m)]
    joints = np.setdiff1d(np.arange(size), scal)
    assert np.all(far[scal] == np.tile(S, nseg)) and np.all(far[joints] == y_of(0.8)[joints])
    assert fixed_zone_guess(hist, (0.19,) + lay[1:], 0.7, S, m, nseg) is None


@pytest.mark.slow
def test_k1e6_peel_G_refines():
    """k = 1e6 peel sweep at 0.95 p_onset (alpha = 0, beta = 2, l = 0.1; it broke down before):
    every extent is solved by multiple shooting, G > 0, the edge-formula G refines (n = 100 vs
    200 within 2e-4 away from the smallest extent) and agrees with the energy differences of
    eq. 25 to 1e-3 there (dx = h/8 spans a few decay lengths, so the differences are the
    coarser of the two)."""
    from membrane_contact import contact_onset, peel_sweep
    c = Case(0.0, 2.0, 1e6, 0.1, "adhesive", "k1e6-peel")
    G = {}
    for n in (100, 200):
        s = Settings(n=n)
        pon = contact_onset(c, s)
        pk = peel_sweep(inflate(c, s, [1.5 * pon], log=quiet), s, [0.95 * pon], 6)
        assert str(pk.attrs["shooting"]).startswith("multiple")
        G[n] = pk["G"].values, pk["G_fd"].values
        assert np.all(G[n][0] > 0.0) and finite(*G[n])
    g1, gf = G[100]
    g2 = G[200][0]
    assert np.all(np.abs(g1[1:] - g2[1:]) < 2e-4 * g2[1:])
    assert np.all(np.abs(g1[1:] - gf[1:]) < 1e-3 * g1[1:])


def test_k1e4_peel_sweep_returns_to_far_states():
    """k = 1e4, alpha = 0, beta = 2, l = 0.3: the sweeps at 0.95 and 0.3 p_onset (the full zone
    deflated between them, the pull-off search returning to extents far from the last state
    solved) complete; before, the joints were guessed from the last state solved and the first
    integration broke down. The edge-formula G agrees with the energy differences of eq. 25."""
    from membrane_contact import contact_onset, peel_sweep
    c = Case(0.0, 2.0, 1e4, 0.3, "adhesive", "k1e4-peel")
    s = Settings(n=100)
    pon = contact_onset(c, s)
    pk = peel_sweep(inflate(c, s, [1.5 * pon], log=quiet), s, [0.3 * pon, 0.95 * pon], 10)
    G, Gf = pk["G"].values, pk["G_fd"].values
    assert finite(G, Gf) and np.all(G > 0.0)
    assert np.all(np.abs(G - Gf) < 1e-2 * G)
