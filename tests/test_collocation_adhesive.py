"""The adhesive collocation route (membrane_contact.collocation_adhesive) against the shooting.

Two methods sharing no code beyond the material law: scipy solve_bvp with its own locked map
(Hermite slope on an edge grid dx) against the package's RK4 shooting with its Adams-Moulton map
on the material grid (n). The case is the adhesive worked example of the fits
(config/fits/adhesive_beta1.csv: alpha = 0.1, beta = 1, k = K Rf^2/(C1 h) = 50, l = 0.5, inflation
0.8-4.0, deflation 3.6-1.4), whose noise sigma is 2e-3 in units of Rf.

``python tests/test_collocation_adhesive.py`` prints the refinement table of both routes.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from membrane_contact import Case
from membrane_contact import collocation_adhesive as ca

CASE = Case(0.1, 1.0, 50.0, 0.5, contact="adhesive", name="adhesive_beta1")
P_INF = np.linspace(0.8, 4.0, 20)
P_DEF = np.linspace(3.6, 1.4, 10)
SIGMA = 2e-3  # the example's sigma of pole height and contact radius over Rf (2e-5 m / 0.01 m)


def _collocation(dx, p_def=P_DEF, tol=1e-9):
    from membrane_contact.fits.synthetic import paraboloid_guess

    return ca.adhesive_path(CASE, P_INF, p_def, paraboloid_guess(CASE, P_INF[0]), dx=dx, tol=tol)


def _shooting(n):
    from membrane_contact import Settings, datasets, deflate, inflate

    s = Settings(n=n)
    ds = inflate(CASE, s, P_INF)
    L = datasets.listed(ds)
    d = datasets.listed(deflate(ds, s, P_DEF))
    return ds, s, (L["t0"].values, L["rho_star"].values, d["t0"].values, d["rho_star"].values)


def _max_diff(path, ref):
    ours = (path.t0_inflate, path.rho_inflate, path.t0_deflate, path.rho_deflate)
    return max(float(np.max(np.abs(a - b))) for a, b in zip(ours, ref))


# ------------------------------------------------------------------------------- the map

def _map_of(slope, xs):
    m = ca.SlopeMap.start(slope(0.0))
    for x in xs[1:]:
        m = m.with_node(float(x), slope(float(x)))
    return m


def test_slope_map_exact_for_quadratic_slopes_and_frozen():
    """Hermite slope with backward-quadratic node derivatives: exact for a linear slope
    everywhere and for a quadratic slope from the third interval on (the first is linear, the
    second starts from its derivative); adding a node never changes the map on the zone already
    locked."""
    xs = np.array([0.0, 0.1, 0.25, 0.3, 0.5])  # non-uniform on purpose
    lin = _map_of(lambda x: 1.2 + 0.3 * x, xs)
    xq = np.linspace(0.0, 0.5, 101)
    r, s = lin(xq)
    assert np.allclose(s, 1.2 + 0.3 * xq, atol=1e-14)
    assert np.allclose(r, 1.2 * xq + 0.15 * xq ** 2, atol=1e-14)
    quad = _map_of(lambda x: 1.0 - x * x, xs)
    late = xq >= 0.25
    assert np.allclose(quad(xq)[1][late], 1.0 - xq[late] ** 2, atol=1e-13)
    assert abs(quad(0.05)[1] - (1.0 - 0.0025)) > 1e-3  # the first interval is linear
    r0 = quad(0.25)[0]  # r carries the error of the first two intervals, then exact increments
    exact = lambda x: x - x ** 3 / 3  # noqa: E731
    assert np.allclose(quad(xq[late])[0] - r0, exact(xq[late]) - exact(0.25), atol=1e-13)
    longer = quad.with_node(0.62, 0.1)
    inside = xq < 0.5  # at the old end node r differs by round-off (two formulas)
    assert np.array_equal(longer(xq[inside])[0], quad(xq[inside])[0])
    assert np.array_equal(longer(xq[inside])[1], quad(xq[inside])[1])


def test_slope_map_order():
    """r(x_end) of a smooth slope (cos x) on halved grids: third order or better."""
    errs = []
    for n in (8, 16, 32, 64):
        xs = np.linspace(0.0, 0.8, n + 1)
        errs.append(abs(float(_map_of(math.cos, xs)(0.8)[0]) - math.sin(0.8)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 2.8), (errs, orders)


# ------------------------------------------------------------------ states against shooting

@pytest.fixture(scope="module")
def coarse():
    return _collocation(0.04, tol=1e-7)  # 2.3 s CPU; tol 1e-9 changes the states by 3e-12


def test_path_against_shooting_coarse(coarse):
    """dx = 0.04 (12 edge nodes, solve_bvp tol 1e-7) against the shooting n = 100: the listed
    pole heights and contact radii of inflation and deflation agree to 2e-6 (measured 1.24e-6,
    set by dx; the shooting's own error at n = 100 is 3.5e-8), 1000 times below the example's
    sigma; the onset (free collocation, Brent on t0 = l) agrees with the shooting's."""
    ds, _, ref = _shooting(100)
    assert coarse.p_onset == pytest.approx(float(ds.attrs["p_onset"]), abs=1e-9)  # 1.7e-10
    assert _max_diff(coarse, ref) < 2e-6
    assert _max_diff(coarse, ref) < 1e-3 * SIGMA
    touched = ref[1] > 0
    assert np.array_equal(coarse.rho_inflate > 0, touched)  # same listed states touch
    # the onset lies between the last free and the first touching listed pressure
    assert P_INF[~touched][-1] < coarse.p_onset < P_INF[touched][0]
    # deflation holds the end zone: rho* is the end state's, the pole comes down
    assert np.all(coarse.rho_deflate == coarse.rho_inflate[-1])
    assert np.all(np.diff(coarse.t0_deflate) < 0)


def test_inflation_edge_releases_nothing(coarse):
    """At the inflation's own edge the edge is smooth, so G (edge formula) is 0 (sec. 5.4), and
    a held state at the end pressure is the inflation end state itself."""
    end = coarse.end
    assert abs(ca.edge_G(CASE, end)) < 1e-9
    held = ca.held_state(CASE, end, end.p, end.x_edge)
    assert held.t0 == pytest.approx(end.t0, abs=1e-9)
    assert held.s_edge == pytest.approx(end.s_edge, abs=1e-8)


def test_bad_input():
    with pytest.raises(ValueError, match="contact = 'frictionless': must be 'adhesive'"):
        ca.adhesive_path(Case(0.1, 1.0, 50.0, 0.5, contact="frictionless"), P_INF)
    with pytest.raises(ValueError, match="increasing"):
        ca.adhesive_path(CASE, P_INF[::-1])


# ------------------------------------------------------------------------- refinement (slow)

def refinement_table(dxs=(0.04, 0.02, 0.01, 0.005), ns=(100, 200, 400), tol=1e-9):
    """max |difference| of the listed states, collocation dx against shooting n."""
    refs = {n: _shooting(n)[2] for n in ns}
    table = {}
    for dx in dxs:
        path = _collocation(dx, tol=tol)
        table[dx] = {n: _max_diff(path, refs[n]) for n in ns}
    return table


@pytest.mark.slow
def test_refinement_both_routes_converge_to_each_other():
    """The difference shrinks with each route's refinement: against the shooting n = 400,
    halving dx cuts it by > 8 (measured 14, 15: order ~4); against the collocation dx = 0.01,
    n = 100 -> 200 cuts it by > 4 (measured 7: the dx = 0.01 error of 6e-9 is then reached).
    Finest pair below 1e-8, six orders below the sigma."""
    tab = refinement_table(dxs=(0.04, 0.02, 0.01), ns=(100, 200, 400), tol=1e-8)
    d400 = [tab[dx][400] for dx in (0.04, 0.02, 0.01)]
    assert d400[0] / d400[1] > 8 and d400[1] / d400[2] > 8, tab
    assert tab[0.01][100] / tab[0.01][200] > 4, tab
    assert d400[2] < 1e-8 < SIGMA * 1e-5


@pytest.mark.slow
def test_pull_off_G_and_detachment_against_shooting():
    """The pull-off point at p = 1 (held zone of the p = 4 inflation) and the detachment
    pressure for w = W/(C1 h) = 0.125 against the shooting's peel sweep (n = 200). Measured:
    G_q 0.18102125 against 0.18102121, p_det 1.2254737 against 1.2254738 (n = 200; n = 400:
    1.22547376). ~25 CPU-s."""
    from membrane_contact import peel_sweep
    from membrane_contact.fits.synthetic import shooting_branches

    path = _collocation(0.01, p_def=[], tol=1e-8)
    held = ca.held_state(CASE, path.end, 1.0, path.end.x_edge, tol=1e-8)
    x_q, G_q = ca.pull_off(CASE, held, 0.02 * path.end.x_edge, n_extent=12, tol=1e-8)
    ds, s, _ = _shooting(200)
    pe = peel_sweep(ds, s, [1.0], 24)
    assert G_q == pytest.approx(float(pe["q_G"].values[0]), abs=1e-6)
    assert x_q == pytest.approx(float(pe["q_x_star"].values[0]), abs=1e-4)
    p_det = ca.detachment_pressure(CASE, path, 0.125, n_extent=12, tol=1e-8, grid=[1.5, 1.0])
    _, p_ref = shooting_branches(CASE, P_INF, [], 0.125, n=200)
    assert p_det == pytest.approx(p_ref, abs=1e-6)  # 2e-3 Pa against the example's sigma 15 Pa


if __name__ == "__main__":
    tab = refinement_table()
    print("max |collocation(dx) - shooting(n)| over the listed states (units of Rf)")
    print("dx      " + "".join(f"n = {n:<9d}" for n in (100, 200, 400)))
    for dx, row in tab.items():
        print(f"{dx:<8g}" + "".join(f"{v:<13.2e}" for v in row.values()))
