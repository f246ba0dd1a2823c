"""The low-tension regime (docs/physics.md, 'The low-tension regime'): the unstretched membrane
(beta = 1) near the flat state, where the tension vanishes with p.

Independent routes: Hencky's constant from Foppl's membrane equations solved here with scipy
(no solver code), the linear membrane under uniform pre-tension (closed form), the strain energy
against exact rational arithmetic, and a finer grid for the accuracy per variable.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from membrane_contact import Case, Settings, contact_onset, deflate, inflate, peel_sweep
from membrane_contact.physics import strain_energy
from membrane_contact.solvers import PLAIN_SCALES, low_tension_scales

S = Settings()
PRESSURES = [10.0 ** e for e in range(-12, -1)]  # 1e-12 ... 1e-2


def hencky_constant(nu: float = 0.5) -> float:
    """``A`` of ``t0 = A (p/E)^(1/3)``: Foppl's radial stress ``n(xi)`` of a clamped membrane,
    ``n'' + 3 n'/xi = -1/(8 n^2)``, ``n'(0) = 0``, ``n'(1) + (1 - nu) n(1) = 0``, and
    ``A = (1/2) int_0^1 xi/n dxi`` (the slope is ``w' = -xi/(2 n)``)."""
    x0 = 1e-6

    def rhs(x, y):
        n, dn, _ = y
        return [dn, -1.0 / (8.0 * n * n) - 3.0 * dn / x, x / n]

    def end(n0, what):
        n2 = -1.0 / (64.0 * n0 * n0)  # n = n0 + n2 xi^2 near the centre
        y0 = [n0 + n2 * x0 * x0, 2.0 * n2 * x0, x0 * x0 / (2.0 * n0)]
        n, dn, integral = solve_ivp(rhs, [x0, 1.0], y0, rtol=1e-12, atol=1e-14).y[:, -1]
        return dn + (1.0 - nu) * n if what == "edge" else 0.5 * integral

    n0 = brentq(lambda v: end(v, "edge"), 0.05, 5.0, xtol=1e-14)
    return end(n0, "integral")


A_HENCKY = hencky_constant()


def hencky_t0(p, alpha):
    return A_HENCKY * (np.asarray(p) / (6.0 * (1.0 + alpha))) ** (1.0 / 3.0)


def test_hencky_constant_is_the_quoted_one():
    assert A_HENCKY == pytest.approx(0.5949, abs=1e-4)


def free_listed(alpha, beta=1.0, pressures=PRESSURES, settings=S):
    ds = inflate(Case(alpha, beta, 0.0, 1.0, "none", "lowt"), settings, pressures)
    m = ds["kind"].values == 1
    return ds.isel(step=np.flatnonzero(m))


@pytest.mark.parametrize("alpha", [0.1, pytest.param(0.0, marks=pytest.mark.slow),
                                   pytest.param(1.0, marks=pytest.mark.slow)])
def test_free_inflation_tends_to_hencky_with_order_two_thirds(alpha):
    ds = free_listed(alpha)
    p = ds["p"].values
    assert np.allclose(p, PRESSURES, rtol=1e-12, atol=0.0)
    dev = ds["t0"].values / hencky_t0(p, alpha) - 1.0
    # the order: the deviation ~ p^(2/3) where it stands above the grid's floor (~1e-7)
    big = p >= 1e-6
    slope = np.polyfit(np.log(p[big]), np.log(dev[big]), 1)[0]
    assert slope == pytest.approx(2.0 / 3.0, abs=0.03)
    # ... and the limit itself: below p = 1e-8 the p^(2/3) term (5e-7 at 1e-8), the grid's floor
    # and the round-off of strains ~1e-9 (docs/physics.md, 'The low-tension regime') together
    assert np.all(np.abs(dev[p <= 1e-8]) < 1e-6)
    assert np.all(np.abs(dev[p <= 1e-10]) < 3e-7)
    # the pole stretch follows Hencky's scaling too: (lam0 - 1) / p^(2/3) tends to a constant
    c = (ds["lam0"].values - 1.0) / p ** (2.0 / 3.0)
    assert np.all(c > 0.0) and np.ptp(c[p <= 1e-8]) < 1e-3 * c[0]


def test_small_pressures_agree_with_a_finer_grid():
    """Accuracy per variable at small p (beta = 1) against n = 200, beside the same measure at an
    ordinary state (p = 1, 1e-11 .. 3e-10): down to p = 1e-6 (strain ~1e-4) as there; below, the
    round-off of stretches stored near 1 (docs/physics.md, 'The low-tension regime'), relative
    ~1e-16 / e: 4e-9 at p = 1e-8, 1e-6 at p = 1e-12 (measured)."""
    ps = [1e-12, 1e-8, 1e-6, 1.0]
    coarse, fine = free_listed(0.1, pressures=ps), free_listed(0.1, pressures=ps,
                                                               settings=Settings(n=200))
    strain = coarse["lam0"].values - 1.0
    for v in ("t0", "lam0", "t1", "t2", "eta"):
        a, b = coarse[v].values, fine[v].values
        if v == "lam0":
            a, b = a - 1.0, b - 1.0
        if a.ndim == 2:  # the pole's meridional tension, the edge's hoop tension, mid-height
            j = {"t1": 0, "t2": -1, "eta": 50}[v]
            a, b = a[:, j], b[:, 2 * j if j >= 0 else j]
        e = np.abs(a / b - 1.0)
        ordinary = max(10.0 * e[-1], 1e-9)
        assert e[2] < ordinary, (v, e)  # p = 1e-6
        assert np.all(e[:2] < np.maximum(ordinary, 1e-13 / strain[:2])), (v, e, strain)


def test_linear_membrane_limit_with_prestretch():
    """beta > 1: the tension stays finite and t0 -> p / (4 T_pre), T_pre = 2 (1 - beta^-6)
    (1 + alpha beta^2) (uniform tension, parabolic cap); the deviation ~ p^2."""
    alpha, beta = 0.1, 1.05
    ps = [1e-10, 1e-8, 1e-6]
    ds = free_listed(alpha, beta, ps)
    t_pre = 2.0 * (1.0 - beta ** -6) * (1.0 + alpha * beta * beta)
    ratio = ds["t0"].values * 4.0 * t_pre / np.array(ps)
    assert np.all(np.abs(ratio - 1.0) < 1e-6)


def test_close_substrate_onset_is_hencky():
    """The onset with a close substrate (it failed at l = 0.05 and 0.01 before): the free
    membrane whose pole reaches l, p_on = E (l/A)^3 (1 + O(l^2))."""
    alpha, ls = 0.1, np.array([1e-4, 1e-3, 1e-2, 0.05])
    p_on = np.array([contact_onset(Case(alpha, 1.0, 50.0, l, "frictionless"), S) for l in ls])
    dev = p_on / (6.0 * (1.0 + alpha) * (ls / A_HENCKY) ** 3) - 1.0
    assert np.all(np.abs(dev) < 4.0 * ls * ls + 2e-7)
    assert dev[3] / dev[2] == pytest.approx(25.0, rel=0.1)  # the O(l^2) correction


def _contact_runs(alpha, l, k=50.0, stages=("frictionless", "adhesive", "deflation", "peel")):
    out = {}
    p_on = contact_onset(Case(alpha, 1.0, k, l, "frictionless"), S)
    pe = 4.0 * p_on
    if "frictionless" in stages:
        out["frictionless"] = inflate(Case(alpha, 1.0, k, l, "frictionless"), S, [2 * p_on, pe])
    adh = inflate(Case(alpha, 1.0, k, l, "adhesive"), S, [2 * p_on, pe])
    out["adhesive"] = adh
    if "deflation" in stages:
        out["deflation"] = deflate(adh, S, [0.5 * pe, 0.2 * pe])
    if "peel" in stages:
        out["peel"] = peel_sweep(adh, S, [0.5 * pe], n_extent=8)
    return p_on, out


@pytest.mark.parametrize("alpha,l", [
    (0.1, 0.05),
    pytest.param(0.1, 0.01, marks=pytest.mark.slow),
    *[pytest.param(a, l, marks=pytest.mark.slow) for a in (0.0, 1.0) for l in (0.01, 0.05)]])
def test_close_substrate_runs_finish(alpha, l):
    p_on, out = _contact_runs(alpha, l)
    for name in ("frictionless", "adhesive"):
        ds = out[name]
        rho = ds["rho_star"].values[ds["kind"].values == 1]
        assert np.all(np.diff(rho) > 0.0) and 0.0 < rho[-1] < 1.0, name
    d = out["deflation"]
    assert np.allclose(d["p"].values[d["kind"].values == 1], [2.0 * p_on, 0.8 * p_on],
                       rtol=1e-9)
    pe = out["peel"]
    g, g_fd = pe["G"].values, pe["G_fd"].values
    assert g[0] == pytest.approx(0.0, abs=1e-9 * g.max())  # G = 0 at the inflation's radius
    big = g > 1e-2 * g.max()
    assert big.sum() >= 4 and np.allclose(g_fd[big], g[big], rtol=1e-2)  # two routes to G
    assert np.allclose(g_fd[g > 0.1 * g.max()], g[g > 0.1 * g.max()], rtol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.0, 1.0])
def test_frictionless_inflation_at_l_1e3(alpha):
    p_on = contact_onset(Case(alpha, 1.0, 50.0, 1e-3, "frictionless"), S)
    ds = inflate(Case(alpha, 1.0, 50.0, 1e-3, "frictionless"), S, [2 * p_on, 4 * p_on])
    rho = ds["rho_star"].values[ds["kind"].values == 1]
    assert np.all(np.diff(rho) > 0.0) and 0.0 < rho[-1] < 1.0


def _exact_energy(l1, l2, alpha):
    l1, l2, a = Fraction(l1), Fraction(l2), Fraction(alpha)
    i1 = l1 ** 2 + l2 ** 2 + 1 / (l1 ** 2 * l2 ** 2)
    i2 = 1 / l1 ** 2 + 1 / l2 ** 2 + l1 ** 2 * l2 ** 2
    return float((i1 - 3) + a * (i2 - 3))


@pytest.mark.parametrize("strain", [5e-4, 1e-6, 1e-9, 1e-12])
def test_strain_energy_is_cancellation_free_at_small_strains(strain):
    rng = np.random.default_rng(1)
    for _ in range(20):
        l1, l2 = 1.0 + strain * rng.uniform(-1, 1, 2)
        w, ref = strain_energy(l1, l2, 0.3), _exact_energy(l1, l2, 0.3)
        assert abs(w / ref - 1.0) < 1e-14


def test_strain_energy_branches_meet():
    """Just above the small-strain bound the invariants' form: both forms agree there to its
    round-off (~1e-16 / e^2 relative)."""
    for l1, l2 in [(1.001001, 1.0005), (1.0011, 0.9995), (1.3, 1.0)]:
        assert strain_energy(l1, l2, 0.1) == pytest.approx(_exact_energy(l1, l2, 0.1), rel=1e-9)


def test_plain_scales_at_the_papers_states():
    """The scaling is off (the same object, so the arithmetic is the plain one) at ordinary
    states and at every path's first cap of the paper (t0 = 0.02), on at a near-flat one."""
    for beta, z in [(1.0, (1.0003, 0.02, 2.5e-4)), (1.0, (1.2, 0.5, 2.0)), (2.0, (2.0, 0.01, 0.1)),
                    (1.05, (1.05, 0.002, 1e-3))]:
        assert low_tension_scales(beta, z) is PLAIN_SCALES
    assert low_tension_scales(2.0, (2.0, 1e-9, 1e-8)) is not PLAIN_SCALES  # t0 ~ p: linear
    sc = low_tension_scales(1.0, (1.0 + 1e-10, 3e-5, 1e-12))  # e = t0^2 = 9e-10
    assert sc is not PLAIN_SCALES and sc[3] == pytest.approx(1.0 / (3e-5) ** 2, rel=1e-12)
    assert sc[4] == pytest.approx(1.0 / 3e-5, rel=1e-12)
