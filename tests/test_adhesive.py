"""Adhesive contact: locking, equilibrium in the locked zone, edge continuity, independent check,
convergence order of the history (docs/physics.md, 'Winkler contact: adhesive' and 'The locked
map')."""
import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from membrane_contact import datasets, physics
from membrane_contact.collocation import locked_state
from membrane_contact import Case, Settings, deflate, inflate
from membrane_contact.adhesive import AdhesiveSolver
from membrane_contact.locked import LockedMap, shoot

CASE = Case(0.1, 1.0, 50.0, 0.5, "adhesive", "fig04a")
P_END = 3.477


def quiet(*_):
    pass


@pytest.fixture(scope="module")
def inflation():
    return inflate(CASE, Settings(), [0.408, 2.094, 2.833, P_END], log=quiet)


@pytest.fixture(scope="module")
def deflation(inflation):
    return deflate(inflation, Settings(), [3.2, 2.4, 1.4, 0.6], P_END, log=quiet)


def test_locked_zone_keeps_its_rho_exactly(inflation):
    """Once a node is inside the contact zone its deformed radius never changes."""
    rho = inflation["rho"].values
    x = inflation["x"].values
    xs = inflation["x_star"].values
    lm = LockedMap.from_dataset(inflation)
    checked = 0
    for step in range(rho.shape[0]):
        inside = (x <= xs[step]) & (xs[step] > 0)
        if inside.any():
            np.testing.assert_allclose(rho[step, inside], lm(x[inside]), rtol=0, atol=2e-16)
            checked += inside.sum()
    assert checked > 500
    # the pole stretch is locked at its onset value
    adh = xs > 0
    assert np.ptp(inflation["lam0"].values[adh]) == 0.0


def test_deflation_keeps_contact_extent_and_lowers_pressure(inflation, deflation):
    assert np.all(deflation["rho_star"].values == deflation["rho_star"].values[0])
    np.testing.assert_allclose(deflation["rho_star"].values[0],
                               inflation["rho_star"].values[-1], rtol=0, atol=1e-15)
    assert np.all(np.diff(deflation["p"].values) < 0)
    assert deflation.attrs["parent_run"] == "fig04a"
    assert deflation.attrs["stage"] == "deflation" and deflation.attrs["contact"] == "adhesive"
    # the first deflation state is the inflation end state (continuity of rho' at the start)
    np.testing.assert_allclose(deflation["t0"].values[0], inflation["t0"].values[-1], rtol=1e-10)


def _vertical_force_balance(solver, lm, t0, p, x_edge, mode, s_plus):
    """V(1/beta) = -p/2 + int_0^{x*} k (eta - l) r r' dx  (integrated vertical equation)."""
    out, res = solver.integrate(lm, t0, p, x_edge, mode, s_plus)
    c = solver.case
    x = np.arange(solver.n + 1) * solver.h
    rho, eta, lam1, th = out.T
    lam2_edge = rho[-1] / x[-1]
    V_edge = x[-1] * physics.dw_dlam1(lam1[-1], lam2_edge, c.alpha) * math.sin(th[-1])
    # substrate force: dense quadrature of the locked-zone integrand through the locked map
    inside = x < x_edge * (1 - 1e-12)
    spline = CubicSpline(np.append(x[inside], x_edge), np.append(eta[inside], res.eta_edge))
    xq = np.linspace(0.0, x_edge, 4001)
    eta_q = spline(xq)
    r, rp = lm(xq), lm.slope(xq)
    f = c.k * (eta_q - c.l) * r * rp
    force = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(xq))
    return V_edge, -0.5 * p + force


@pytest.mark.parametrize("stage", ["inflation", "deflation"])
def test_global_vertical_force_balance(inflation, deflation, stage):
    ds = inflation if stage == "inflation" else deflation
    st = ds.isel(step=-1)
    lm = LockedMap.from_dataset(inflation)
    solver = AdhesiveSolver(Case.from_attrs(inflation.attrs), Settings())
    if stage == "inflation":
        V, rhs = _vertical_force_balance(solver, lm, float(st.t0), float(st.p), lm.x_end, 0, 0.0)
    else:
        zz, _, _ = solver.contact_state(lm, float(st.p), (float(st.t0), 1.0))
        V, rhs = _vertical_force_balance(solver, lm, zz[0], float(st.p), lm.x_end, 1, zz[1])
    assert abs(V - rhs) < 1e-6 * abs(rhs)


def test_vertical_equilibrium_residual_in_locked_zone(inflation):
    """(x W1 eta'/lam1)' + q r r' = 0 on the locked zone, by finite differences of the profile."""
    c = Case.from_attrs(inflation.attrs)
    resid = {}
    for n in (200, 400):
        ds = inflate(c, Settings(n=n), [2.833], log=quiet)
        st = ds.isel(step=-1)
        x = ds["x"].values
        rho, eta = st["rho"].values, st["eta"].values
        lam1, lam2 = st["lam1"].values, st["lam2"].values
        inside = np.flatnonzero((x > 0) & (x < float(st.x_star)))
        i = inside[2:-2]
        h = x[1] - x[0]
        deta = np.gradient(eta, h)
        drho = np.gradient(rho, h)
        V = x * physics.dw_dlam1(lam1, lam2, c.alpha) * deta / lam1
        dV = np.gradient(V, h)
        q = float(st.p) - c.k * (eta - c.l)
        r = dV[i] + q[i] * rho[i] * drho[i]
        resid[n] = np.max(np.abs(r)) / np.max(np.abs(q[i] * rho[i] * drho[i]))
    assert resid[400] < 1e-4
    assert resid[200] / resid[400] > 3.0  # the residual is the O(h^2) differencing error


def test_edge_force_continuity_in_deflation(inflation, deflation):
    """V is continuous at x*, rho' jumps, eta continuous."""
    lm = LockedMap.from_dataset(inflation)
    solver = AdhesiveSolver(Case.from_attrs(inflation.attrs), Settings())
    st = deflation.isel(step=-1)
    zz, _, _ = solver.contact_state(lm, float(st.p), (float(st.t0), 1.0))
    out, res = solver.integrate(lm, zz[0], float(st.p), lm.x_end, 1, zz[1])
    lam1_m, s_lock, th_p, V = res.lam1_minus, res.s_edge, res.th_plus, res.V
    x = lm.x_end
    lam2 = float(lm(x)[0]) / x
    lam1_p = zz[1] / math.cos(th_p)
    V_p = x * physics.dw_dlam1(lam1_p, lam2, CASE.alpha) * math.sin(th_p)
    assert abs(V_p - V) < 1e-13
    assert abs(zz[1] - s_lock) > 1e-2  # rho' jumps
    assert abs(lam1_p - lam1_m) > 1e-2  # lam1 jumps (the paper's claim for deflation)


@pytest.mark.parametrize("stage", ["inflation", "deflation"])
def test_state_against_collocation(inflation, stage):
    """Shooting (n = 200) and scipy collocation agree to <= 1e-6 on an adhesive inflation state
    (the end state, with its locked map) and a deflation state (p = 1.4)."""
    c = Case.from_attrs(inflation.attrs)
    ds = inflate(c, Settings(n=200), [P_END], log=quiet)
    lm = LockedMap.from_dataset(ds)
    solver = AdhesiveSolver(c, Settings(n=200))
    end = ds.isel(step=-1)
    if stage == "inflation":
        t0, p = float(end.t0), float(end.p)
        t0_c, p_c, _ = locked_state(c, lm, lm.x_end, 0, p * 1.02, t0 + 0.005)
        assert abs(t0_c - t0) <= 1e-6 * t0
        assert abs(p_c - p) <= 1e-6 * p
    else:
        dd = deflate(ds, Settings(n=200), [1.4], P_END, log=quiet)
        st = datasets.at_pressure(dd, 1.4)
        zz, _, _ = solver.contact_state(lm, 1.4, (float(st.t0), 1.0))
        t0_c, s_c, _ = locked_state(c, lm, lm.x_end, 1, 1.4, zz[0] + 0.005, zz[1] + 0.02)
        assert abs(t0_c - zz[0]) <= 1e-6 * zz[0]
        assert abs(s_c - zz[1]) <= 1e-6 * abs(zz[1])


def test_history_convergence_order():
    """The locked-map history with 4-point stencils converges at (about) fourth order in h."""
    vals = {}
    for n in (50, 100, 200, 400):
        ds = inflate(CASE, Settings(n=n), [P_END], log=quiet)
        vals[n] = float(ds["rho_star"].values[-1]), float(ds["t0"].values[-1])
    for j in (0, 1):
        e1 = abs(vals[50][j] - vals[100][j])
        e2 = abs(vals[100][j] - vals[200][j])
        e3 = abs(vals[200][j] - vals[400][j])
        order = math.log2(e2 / e3)
        assert order > 3.3, (j, e1, e2, e3)
    assert abs(vals[100][0] - vals[400][0]) < 1e-6
    assert abs(vals[100][1] - vals[400][1]) < 1e-6


def test_first_order_history_is_first_order():
    """lock_points = 1 (a strip locked per step, the plain load stepping) is first order."""
    vals = [float(inflate(CASE, Settings(n=n, lock_points=1), [P_END],
                                         log=quiet)["rho_star"].values[-1]) for n in (50, 100, 200)]
    ratio = abs(vals[0] - vals[1]) / abs(vals[1] - vals[2])
    assert 1.6 < ratio < 2.6


@pytest.mark.slow
def test_paper_bisection_solves_the_same_locked_zone_equations():
    """The paper's nested bisection (bisection.py) and Newton-Broyden reach the same discrete
    states: adhesive inflation end state (a listed-pressure side state), a deflation state with
    its outer slope, and the peel energy release rate from it. Same grid, so only the root
    finders differ; they agree to round-off times the conditioning, far below the 1e-8
    discretisation error at this n."""
    from conftest import PeelStates

    def run(method):
        s = Settings(method, n=16)
        inf = inflate(CASE, s, [P_END], log=quiet)
        dfl = deflate(inf, s, [1.4], P_END, log=quiet)
        ps = PeelStates(inf, s)
        zz, e = ps.state(1.4, 0.9 * ps.lm.x_end, (float(dfl["t0"].values[-1]),
                                                  float(ps.lm.slope(ps.lm.x_end)[0])))
        return (inf["t0"].values[-1], inf["x_star"].values[-1], inf["rho_star"].values[-1],
                dfl["t0"].values[-1], zz[1], e["G"]), inf

    fast, inf_fast = run("fast")
    paper, inf_paper = run("paper")
    assert inf_paper.attrs["method"] == "paper"
    # a bisection to tol = 1e-12 from a bracket of ~1e-3: >= 30 halvings of its outer level
    locked = inf_paper["x_star"].values > 0
    assert inf_paper["iterations"].values[locked].min() >= 30
    np.testing.assert_allclose(paper, fast, rtol=1e-9, atol=0)
    assert fast[-1] > 0.01  # a real peel G, not a trivial zero


def test_locked_zone_sees_t0_and_p_only_through_the_contact_pressure(inflation):
    """The identity the paper method's inflation trials rest on (bisection.py): the state
    (t0 - c, p - k c) has the locked zone of (t0, p) lowered by c, so shifting it back onto
    eta(x*) = l (shoot_locked(shift=True)) reproduces the outer zone and the edge residuals."""
    lm = LockedMap.from_dataset(inflation)
    end = inflation.isel(step=-1)
    t0, p = float(end["t0"]), float(end["p"])
    sv = AdhesiveSolver(CASE, Settings())
    common = (lm.x_end, 0, 0.0, CASE.alpha, CASE.beta, CASE.k, CASE.l, sv.n, sv.x0)
    ref = shoot(lm, t0, p, *common)
    assert ref.status == 0 and abs(ref.eta_edge - CASE.l) < 1e-10  # the end state's edge: eta = l
    edge = ("lam1_minus", "s_edge", "th_minus", "th_plus", "V")
    for c in (0.02, -0.01):
        sh = shoot(lm, t0 - c, p - CASE.k * c, *common, shift=True)
        assert sh.status == 0
        assert sh.eta_edge == pytest.approx(ref.eta_edge - c, abs=1e-13)  # before the shift
        assert sh.p_outer == pytest.approx(p, rel=1e-13)  # the outer zone's pressure after it
        np.testing.assert_allclose((sh.rho_f, sh.eta_f), (ref.rho_f, ref.eta_f), rtol=0,
                                   atol=1e-12)
        np.testing.assert_allclose([getattr(sh, f) for f in edge], [getattr(ref, f) for f in edge],
                                   rtol=1e-12, atol=1e-13)
