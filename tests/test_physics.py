"""Physics checks that hold whatever the numerical method (docs/physics.md, 'Checks that hold
whatever the method').

1. material law: derivatives of ``w`` against finite differences, eq. 3 of the paper;
2. the state equations against the Euler-Lagrange equations of ``Pi`` (symbolic), and a computed
   equilibrium against the gradient of a discretised ``Pi`` (discrete, second order);
4. the integrator's order (4) against a scipy DOP853 reference, free and frictionless;
5. global vertical force balance;
6. independence of the pole start point.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from conftest import case, reference_integration, state_near_t0

from membrane_contact import integrator as itg
from membrane_contact import physics as ph
from membrane_contact import Settings
from membrane_contact.solvers import MembraneSolver

ALPHAS = (0.0, 0.1, 0.37)
rng = np.random.default_rng(20150601)
# (lam1, lam2) over compressive to strongly stretched states
STRETCHES = [(0.7, 0.8), (1.0, 1.0), (1.3, 1.1), (0.9, 1.6), (2.2, 1.4), (1.7, 2.6)] + [
    tuple(v) for v in rng.uniform(0.6, 2.5, size=(6, 2))]


# --------------------------------------------------------------------------------------------
# 1. material law


def w_ref(l1, l2, a):
    """Mooney-Rivlin energy, written out from docs/physics.md, 'Mooney-Rivlin energy and stress
    resultants' (works on complex arrays)."""
    return (l1**2 + l2**2 + 1 / (l1**2 * l2**2) - 3) + a * (1 / l1**2 + 1 / l2**2 + l1**2 * l2**2 - 3)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_strain_energy_formula(alpha):
    for l1, l2 in STRETCHES:
        assert ph.strain_energy(l1, l2, alpha) == pytest.approx(w_ref(l1, l2, alpha), rel=1e-14,
                                                                abs=1e-14)
    # undeformed: zero energy, zero stress
    assert ph.strain_energy(1.0, 1.0, alpha) == 0.0
    assert ph.dw_dlam1(1.0, 1.0, alpha) == 0.0


@pytest.mark.parametrize("alpha", ALPHAS)
def test_first_derivatives_vs_finite_differences(alpha):
    w = ph.strain_energy
    for l1, l2 in STRETCHES:
        h = 1e-5
        fd1 = (w(l1 + h, l2, alpha) - w(l1 - h, l2, alpha)) / (2 * h)
        fd2 = (w(l1, l2 + h, alpha) - w(l1, l2 - h, alpha)) / (2 * h)
        scale = 1.0 + abs(fd1) + abs(fd2)
        assert abs(ph.dw_dlam1(l1, l2, alpha) - fd1) < 1e-8 * scale, (l1, l2)
        assert abs(ph.dw_dlam2(l1, l2, alpha) - fd2) < 1e-8 * scale, (l1, l2)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_second_derivatives_vs_finite_differences(alpha):
    for l1, l2 in STRETCHES:
        h = 1e-6
        W1, W2 = ph.dw_dlam1, ph.dw_dlam2
        fd11 = (W1(l1 + h, l2, alpha) - W1(l1 - h, l2, alpha)) / (2 * h)
        fd12 = (W1(l1, l2 + h, alpha) - W1(l1, l2 - h, alpha)) / (2 * h)
        fd21 = (W2(l1 + h, l2, alpha) - W2(l1 - h, l2, alpha)) / (2 * h)
        fd22 = (W2(l1, l2 + h, alpha) - W2(l1, l2 - h, alpha)) / (2 * h)
        scale = 1.0 + abs(fd11) + abs(fd22)
        assert abs(ph.d2w_dlam1dlam1(l1, l2, alpha) - fd11) < 1e-7 * scale
        assert abs(ph.d2w_dlam1dlam2(l1, l2, alpha) - fd12) < 1e-7 * scale
        assert abs(ph.d2w_dlam1dlam2(l1, l2, alpha) - fd21) < 1e-7 * scale  # symmetry
        assert abs(ph.d2w_dlam2dlam2(l1, l2, alpha) - fd22) < 1e-7 * scale


@pytest.mark.parametrize("alpha", ALPHAS)
def test_stress_resultants_eq3(alpha):
    for l1, l2 in STRETCHES:
        t1, t2 = ph.stress_resultants(l1, l2, alpha)
        j = 1.0 / (l1**3 * l2**3)
        t1_paper = 2 * (l1 / l2 - j) * (1 + alpha * l2**2)
        t2_paper = 2 * (l2 / l1 - j) * (1 + alpha * l1**2)
        assert t1 == pytest.approx(t1_paper, rel=1e-13, abs=1e-13)
        assert t2 == pytest.approx(t2_paper, rel=1e-13, abs=1e-13)
    for lam in (0.8, 1.0, 1.23, 2.0):  # isotropic stretch: isotropic tension
        t1, t2 = ph.stress_resultants(lam, lam, alpha)
        assert t1 == pytest.approx(t2, rel=1e-14)


# --------------------------------------------------------------------------------------------
# 2a. state equations vs the Euler-Lagrange equations of Pi (symbolic, independent of the ODE)


@pytest.fixture(scope="module")
def euler_lagrange():
    """E-L residuals of L = w x + (p/2) rho^2 eta' + (k/2)(eta - l)^2 S rho rho' (S = H(eta-l))."""
    x, r, e, rp, ep, rpp, epp = sp.symbols("x rho eta rp ep rpp epp", real=True)
    p, k, l, a, S = sp.symbols("p k l alpha S", real=True)
    lam1 = sp.sqrt(rp**2 + ep**2)
    lam2 = r / x
    L = w_ref(lam1, lam2, a) * x + p / 2 * r**2 * ep + k / 2 * (e - l) ** 2 * S * r * rp

    def total_d(F):  # d/dx along a curve (rho(x), eta(x))
        return (sp.diff(F, x) + sp.diff(F, r) * rp + sp.diff(F, e) * ep + sp.diff(F, rp) * rpp
                + sp.diff(F, ep) * epp)

    el_r = total_d(sp.diff(L, rp)) - sp.diff(L, r)
    el_e = total_d(sp.diff(L, ep)) - sp.diff(L, e)
    args = (x, r, e, rp, ep, rpp, epp, p, k, l, a, S)
    # a scale to make the residual relative: the size of the largest term of each equation
    return sp.lambdify(args, [el_r, el_e], "math")


def _second_derivatives(x, rho, eta, lam1, th, p, alpha, k, l, spring, perturb=0.0):
    drho, deta, dlam1, dth = ph.rhs_free(x, rho, eta, lam1, th, p, alpha, k, l, spring)
    dlam1 += perturb
    rpp = dlam1 * math.cos(th) - lam1 * math.sin(th) * dth
    epp = dlam1 * math.sin(th) + lam1 * math.cos(th) * dth
    return drho, deta, rpp, epp


def test_state_equations_satisfy_euler_lagrange(euler_lagrange):
    rs = np.random.default_rng(7)
    k, l = 50.0, 0.5
    worst = 0.0
    for _ in range(200):
        x = rs.uniform(0.02, 1.0)
        lam2 = rs.uniform(0.8, 2.4)
        lam1 = rs.uniform(0.8, 2.4)
        th = rs.uniform(-1.3, 0.4)
        eta = rs.uniform(0.0, 1.0)
        p = rs.uniform(0.0, 9.0)
        alpha = rs.choice([0.0, 0.1, rs.uniform(0, 0.5)])
        spring = bool(rs.integers(2))
        rho = x * lam2
        rp, ep, rpp, epp = _second_derivatives(x, rho, eta, lam1, th, p, alpha, k, l, spring)
        assert math.hypot(rp, ep) == pytest.approx(lam1, rel=1e-14)
        res = euler_lagrange(x, rho, eta, rp, ep, rpp, epp, p, k, l, alpha, float(spring))
        # scale: the size of the membrane force terms
        scale = abs(ph.dw_dlam1(lam1, lam2, alpha)) + abs(ph.dw_dlam2(lam1, lam2, alpha)) \
            + abs(p) * rho + 1.0
        worst = max(worst, max(abs(v) for v in res) / scale)
    assert worst < 1e-10, worst


def test_euler_lagrange_check_detects_a_wrong_equation(euler_lagrange):
    """Negative control: an error of 1e-6 in lam1' shows up in the E-L residual."""
    x, lam2, lam1, th, eta, p, alpha = 0.4, 1.2, 1.35, -0.5, 0.3, 2.0, 0.1
    rho = x * lam2
    rp, ep, rpp, epp = _second_derivatives(x, rho, eta, lam1, th, p, alpha, 50.0, 0.5, False,
                                           perturb=1e-6)
    res = euler_lagrange(x, rho, eta, rp, ep, rpp, epp, p, 50.0, 0.5, alpha, 0.0)
    assert max(abs(v) for v in res) > 1e-8


# --------------------------------------------------------------------------------------------
# 2b. a computed equilibrium is a stationary point of the discretised energy


def discrete_energy(x, rho, eta, p, c):
    """Pi on the grid: linear elements; membrane and pressure terms by the midpoint rule, the
    substrate term exactly (Simpson on the part of each cell where the linear eta exceeds l)."""
    h = np.diff(x)
    xm = 0.5 * (x[1:] + x[:-1])
    rm = 0.5 * (rho[1:] + rho[:-1])
    rp = np.diff(rho) / h
    ep = np.diff(eta) / h
    lam1 = np.sqrt(rp * rp + ep * ep)
    energy = np.sum(h * (w_ref(lam1, rm / xm, c.alpha) * xm + 0.5 * p * rm**2 * ep))
    if c.contact == "frictionless":
        ea, eb, ra, rb = eta[:-1], eta[1:], rho[:-1], rho[1:]
        de = eb - ea
        ina, inb = ea.real > c.l, eb.real > c.l
        s = np.where(ina != inb, (c.l - ea) / np.where(de == 0, 1, de), 0)
        lo = np.where(ina, 0, np.where(inb, s, 0))
        hi = np.where(ina, np.where(inb, 1, s), 0)

        def g(xi):
            return 0.5 * c.k * (ea + xi * de - c.l) ** 2 * (ra + xi * (rb - ra)) * rp

        energy = energy + np.sum(h * (hi - lo) / 6 * (g(lo) + 4 * g(0.5 * (lo + hi)) + g(hi)))
    return energy


def discrete_gradient(x, rho, eta, p, c):
    """d Pi / d(interior nodal rho, eta) per unit cell length, by complex step."""
    n = len(x) - 1
    g = np.zeros((2, n - 1))
    hs = 1e-30
    for j, arr in enumerate((rho, eta)):
        for i in range(1, n):
            a = arr.astype(complex)
            a[i] += 1j * hs
            args = (a, eta) if j == 0 else (rho, a)
            g[j, i - 1] = discrete_energy(x, *args, p, c).imag / hs
    return g / (x[1] - x[0])


@pytest.mark.parametrize("contact,beta", [("none", 1.0), ("none", 2.0),
                                          ("frictionless", 1.0), ("frictionless", 2.0)])
def test_equilibrium_is_stationary_point_of_discrete_energy(contact, beta):
    c = case(0.1, beta, contact)
    st0 = state_near_t0(0.1, beta, contact, 0.6)
    ns = (50, 100, 200)
    g_eq, g_pert = [], []
    for n in ns:
        solver = MembraneSolver(c, Settings(n=n))
        st = solver.solve_at_t0(st0.t0, (st0.lam0, st0.t0, st0.p))
        pr = solver.profile(st)
        if contact == "frictionless":
            assert pr.rho_star > 0.1  # the state is in contact: the substrate term is tested
        g_eq.append(np.abs(discrete_gradient(pr.x, pr.rho, pr.eta, st.p, c)).max())
        bump = 1e-3 * np.sin(np.pi * beta * pr.x)
        g_pert.append(np.abs(discrete_gradient(pr.x, pr.rho + bump, pr.eta + bump, st.p,
                                               c)).max())
    orders = np.log2(np.array(g_eq[:-1]) / g_eq[1:])
    # a 1e-3 perturbation gives an O(1e-2) gradient; the equilibrium's is O(h^2)
    assert g_eq[-1] < 0.02 * g_pert[-1], (g_eq, g_pert)
    assert np.all(orders > 1.8) and np.all(orders < 2.3), orders


# --------------------------------------------------------------------------------------------
# 4. order of the integrator


def _edge_values(st, c, n, x0_frac=1e-2):
    nodes = itg.material_nodes(c.beta, n)
    out = np.zeros((n + 1, 4))
    contact = itg.CONTACT_FRICTIONLESS if c.contact == "frictionless" else itg.CONTACT_NONE
    status, *_ = itg.shoot(st.lam0, st.t0, st.p, c.alpha, c.beta, c.k, c.l, contact, nodes, n,
                           x0_frac / (c.beta * n), False, out)
    assert status == itg.OK
    return out[-1]


ORDER_CASES = [("none", 0.1, 1.0, 0.6), ("none", 0.0, 2.0, 0.6), ("frictionless", 0.1, 1.0, 0.6),
               ("frictionless", 0.1, 2.0, 0.6), ("frictionless", 0.0, 1.0, 0.7)]


@pytest.mark.parametrize("contact,alpha,beta,t0", ORDER_CASES)
def test_integrator_fourth_order_vs_scipy_reference(contact, alpha, beta, t0):
    """Edge values (rho, eta, lam1, th) at fixed (lam0, t0, p) against DOP853 (split at eta = l)."""
    c = case(alpha, beta, contact)
    st = state_near_t0(alpha, beta, contact, t0)
    ref, x_star, _ = reference_integration(st.lam0, st.t0, st.p, c)
    if contact == "frictionless":
        assert x_star > 0.2  # the contact edge lies inside the domain
    ns = (16, 32, 64, 128, 256)
    errs = np.array([np.abs(_edge_values(st, c, n) - ref).max() for n in ns])
    orders = np.log2(errs[:-1] / errs[1:])
    assert errs[-1] < 1e-7, errs
    # asymptotic order 4 (the coarsest pairs may be pre-asymptotic with contact)
    assert np.all(orders[-2:] > 3.7) and np.all(orders[-2:] < 4.4), orders
    assert np.all(orders > 3.0), orders


@pytest.mark.parametrize("contact,beta", [("none", 1.0), ("frictionless", 1.0),
                                          ("frictionless", 2.0)])
def test_pressure_at_fixed_t0_converges_fourth_order(contact, beta):
    """p at fixed t0 vs n against n = 2048. With contact the edge moves through the cells as n
    changes, so the error constant fluctuates and n = 16..32 is pre-asymptotic (measured order
    3.4 for beta 1 at 32 -> 64, 3.8 at 64 -> 128, 3.9 at 128 -> 256)."""
    c = case(0.1, beta, contact)
    st0 = state_near_t0(0.1, beta, contact, 0.6)
    ref = MembraneSolver(c, Settings(n=2048)).solve_at_t0(st0.t0, (st0.lam0, st0.t0, st0.p))
    ns = np.array([16, 32, 64, 128, 256])
    errs = []
    for n in ns:
        st = MembraneSolver(c, Settings(n=int(n))).solve_at_t0(st0.t0, (st0.lam0, st0.t0, st0.p))
        errs.append(abs(st.p - ref.p) / ref.p)
    errs = np.array(errs)
    orders = np.log2(errs[:-1] / errs[1:])
    fit = -np.polyfit(np.log(ns[1:]), np.log(errs[1:]), 1)[0]  # least squares over 32..256
    assert errs[3] < 5e-9, errs  # n = 128
    assert 3.6 < fit < 4.4, (errs, orders, fit)
    assert orders[-1] > 3.7, (errs, orders)


def test_pole_start_error_scales_as_x0_cubed():
    """The pole-series truncation (O(x0^3) in th, O(x0^4) in eta, lam1) is what makes p depend on
    x0: the dependence vanishes at third order or faster as x0 -> 0."""
    c = case(0.1, 1.0, "frictionless")
    st0 = state_near_t0(0.1, 1.0, "frictionless", 0.6)
    g = (st0.lam0, st0.t0, st0.p)
    base = MembraneSolver(c, Settings(x0_frac=1e-3)).solve_at_t0(st0.t0, g).p
    fr = np.array([0.5, 0.25, 0.125])
    d = np.array([abs(MembraneSolver(c, Settings(x0_frac=f)).solve_at_t0(st0.t0, g).p - base)
                  for f in fr])
    orders = np.log2(d[:-1] / d[1:])
    # measured 3.75, 3.78: the O(x0^3) th term and O(x0^4) terms of the truncated series
    assert np.all(orders > 2.7) and np.all(orders < 4.3), (d, orders)


# --------------------------------------------------------------------------------------------
# 5. global vertical force balance


def force_balance(solver, st):
    """(pressure force, substrate force, edge reaction), all per 2 pi.

    Integrating the vertical equation (x W1 eta'/lam1)' = -q rho rho' over [0, 1/beta] with
    rho(0) = 0, rho(1/beta) = 1:  p/2 = int k (eta - l) H rho rho' dx - [x W1 sin th]_{1/beta}.
    The substrate integral uses Simpson on the contact nodes plus the exact contact edge.
    """
    from scipy.integrate import simpson

    c = solver.case
    pr = solver.profile(st)
    xe = 1.0 / c.beta
    W1e = ph.dw_dlam1(pr.lam1[-1], pr.lam2[-1], c.alpha)
    edge = -xe * W1e * math.sin(pr.th[-1])
    sub = 0.0
    if c.contact == "frictionless" and pr.x_star > 0:
        inside = pr.x < pr.x_star
        xi = np.append(pr.x[inside], pr.x_star)
        g = c.k * (pr.eta - c.l) * pr.rho * pr.lam1 * np.cos(pr.th)
        gi = np.append(g[inside], 0.0)
        sub = simpson(gi, x=xi)
    return 0.5 * st.p * pr.rho[-1] ** 2, sub, edge


@pytest.mark.parametrize("contact,beta,t0", [("none", 1.0, 0.6), ("none", 2.0, 0.6),
                                             ("frictionless", 1.0, 0.6),
                                             ("frictionless", 2.0, 0.6),
                                             ("frictionless", 1.0, 0.4)])
def test_global_vertical_force_balance(contact, beta, t0):
    c = case(0.1, beta, contact)
    st0 = state_near_t0(0.1, beta, contact, t0)
    mism = []
    for n in (100, 200):
        solver = MembraneSolver(c, Settings(n=n))
        st = solver.solve_at_t0(st0.t0, (st0.lam0, st0.t0, st0.p))
        press, sub, edge = force_balance(solver, st)
        if contact == "frictionless" and t0 > c.l:
            assert sub > 0.1 * press  # the substrate carries a real part of the load
        assert edge > 0.0  # the clamp pulls the membrane down
        mism.append(abs(press - sub - edge) / press)
    # RK4 balances exactly up to O(h^4); the quadrature of the substrate force is O(h^3..4)
    assert mism[-1] < 1e-6, mism
    if mism[0] > 1e-11:  # decreases under refinement unless already at round-off
        assert mism[1] < mism[0] / 4, mism


# --------------------------------------------------------------------------------------------
# 6. independence of the pole start point


@pytest.mark.parametrize("x0_frac", [1e-6, 1e-4, 1e-3, 1e-1])  # 0.5: series truncation, see below
@pytest.mark.parametrize("contact,beta,t0", [("frictionless", 1.0, 0.25),
                                             ("frictionless", 1.0, 0.6),
                                             ("none", 2.0, 0.6)])
def test_result_independent_of_pole_start(x0_frac, contact, beta, t0):
    c = case(0.1, beta, contact)
    st0 = state_near_t0(0.1, beta, contact, t0)
    base = MembraneSolver(c, Settings(x0_frac=1e-2)).solve_at_t0(st0.t0, (st0.lam0, st0.t0,
                                                                          st0.p))
    st = MembraneSolver(c, Settings(x0_frac=x0_frac)).solve_at_t0(st0.t0, (st0.lam0, st0.t0,
                                                                           st0.p))
    assert abs(st.p - base.p) / base.p < 1e-9, (st.p, base.p, (st.p - base.p) / base.p)
    assert abs(st.lam0 - base.lam0) / base.lam0 < 1e-9


def test_pole_series_satisfies_state_equations():
    """d/dx of the series state equals rhs_free at the series state, to O(x^2)."""
    lam0, t0, p, alpha = 1.25, 0.4, 2.5, 0.1
    mism = []
    for x in (2e-2, 1e-2, 5e-3):
        h = 1e-3 * x
        yp = np.array(ph.pole_series(x + h, lam0, t0, p, alpha))
        ym = np.array(ph.pole_series(x - h, lam0, t0, p, alpha))
        y = ph.pole_series(x, lam0, t0, p, alpha)
        d_series = (yp - ym) / (2 * h)
        d_ode = np.array(ph.rhs_free(x, *y, p, alpha, 50.0, 0.5, False))
        mism.append(np.abs(d_series - d_ode).max())
    orders = np.log2(np.array(mism[:-1]) / mism[1:])
    assert np.all(orders > 1.8), (mism, orders)
