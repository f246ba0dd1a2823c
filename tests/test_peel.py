"""Peeling: G by two routes, admissibility, zero at the inflation radius, energy as an integral."""
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from membrane_contact import datasets, physics
from membrane_contact.adhesive import run_adhesive_inflation
from membrane_contact.peel import PeelSolver, run_peel
from membrane_contact.solvers import Case, Settings

CASE = Case(0.1, 1.0, 50.0, 0.5, "adhesive", "fig11b_inflation")


def quiet(*_):
    pass


@pytest.fixture(scope="module")
def inflation():
    return run_adhesive_inflation(CASE, Settings(), [3.477], log=quiet)


@pytest.fixture(scope="module")
def sweep(inflation):
    return run_peel(inflation, Settings(), [1.2, 2.4], n_extent=12, log=quiet)


def test_two_routes_agree(sweep):
    """Edge formula (dS -> 0 in closed form) and energy differences (Richardson in dS)."""
    G, G_fd = sweep["G"].values, sweep["G_fd"].values
    big = G > 0.01
    assert big.sum() > 10
    assert np.max(np.abs(G_fd[big] - G[big]) / G[big]) < 1e-4


def test_G_converges_in_dS(inflation):
    """The plain eq. 25 quotient tends to the edge value at first order in dS."""
    ps = PeelSolver(inflation, Settings())
    z = np.array([ps.t0_end, float(ps.lm.slope(ps.lm.x_end)[0])])
    for p in np.linspace(3.477, 1.2, 24)[1:]:
        z, e = ps.state(p, ps.lm.x_end, z)
    x_edge = 0.3 + 0.5 * ps.solver.h  # mid-cell
    z, e = ps.state(1.2, x_edge, z)
    _, raw = ps.G_difference(1.2, x_edge, z, e, fractions=(1 / 4, 1 / 8, 1 / 16, 1 / 32))
    err = np.abs(np.array(raw) - e["G"])
    ratios = err[:-1] / err[1:]
    assert np.all((ratios > 1.8) & (ratios < 2.2))  # first order in dS
    assert err[-1] < 2e-3 * e["G"]


def test_G_nonnegative_where_admissible(sweep):
    assert np.all(sweep["G"].values >= -1e-10)
    # no state below the radius the inflation reached at that pressure
    for j, p in enumerate(sweep["pressure"].values):
        m = sweep["p"].values == p
        assert np.all(sweep["rho_star"].values[m] >= sweep["rho_star_inflation"].values[j] - 1e-12)


def test_G_vanishes_at_the_inflation_contact_radius(sweep):
    above = sweep["above_onset"].values == 1
    assert above.any()
    assert np.all(np.abs(sweep["G_at_inflation"].values[above]) < 1e-10)
    # and it starts from zero on the curve: the smallest extent is the inflation radius
    for j in np.flatnonzero(above):
        p = sweep["pressure"].values[j]
        m = sweep["p"].values == p
        i = np.argmin(sweep["rho_star"].values[m])
        assert abs(sweep["rho_star"].values[m][i] - sweep["rho_star_inflation"].values[j]) < 1e-12
        assert sweep["G"].values[m][i] < 1e-10


def test_pulloff_point_is_the_minimum(sweep, inflation):
    j = int(np.flatnonzero(sweep["pressure"].values == 1.2)[0])
    assert sweep["has_pulloff"].values[j] == 1
    m = sweep["p"].values == 1.2
    assert sweep["q_G"].values[j] <= sweep["G"].values[m].min() + 1e-12
    # a finer local probe around q: G rises on both sides of q
    ps = PeelSolver(inflation, Settings())
    qx = float(sweep["q_x_star"].values[j])
    z = np.array([ps.t0_end, float(ps.lm.slope(ps.lm.x_end)[0])])
    for p in np.linspace(3.477, 1.2, 24)[1:]:
        z, e = ps.state(p, ps.lm.x_end, z)
    for xe in np.linspace(ps.lm.x_end, qx + 0.01, 20):
        z, e = ps.state(1.2, xe, z)
    g = [ps.state(1.2, xe, z)[1]["G"] for xe in (qx - 1e-3, qx, qx + 1e-3)]
    assert g[1] < g[0] and g[1] < g[2]


def test_energy_is_the_integral_of_eq10(inflation):
    """Pi of a peel state equals an independent quadrature of eq. 10 over the computed profile."""
    ps = PeelSolver(inflation, Settings())
    c = ps.case
    z = np.array([ps.t0_end, float(ps.lm.slope(ps.lm.x_end)[0])])
    p = 2.0
    for pp in np.linspace(3.477, p, 16)[1:]:
        z, e = ps.state(pp, ps.lm.x_end, z)
    x_edge = ps.lm.x_end
    out, res = ps.solver.profile(ps.lm.coef, ps.lm.R, ps.lm.xa, ps.lm.m, z[0], p, x_edge, 1, z[1])
    x = np.arange(out.shape[0]) * ps.solver.h
    rho, eta = out[:, 0], out[:, 1]
    inside = x < x_edge
    total = 0.0
    # each zone separately: a cubic spline of the nodal rho, eta (the kink at x* is not smoothed)
    for sel, xe0, xe1, rho_e, eta_e in (
            (inside, 0.0, x_edge, float(ps.lm(x_edge)[0]), res[3]),
            (~inside, x_edge, x[-1], float(ps.lm(x_edge)[0]), res[3])):
        if sel[0]:
            xs, rs, es = np.append(x[sel], x_edge), np.append(rho[sel], rho_e), np.append(eta[sel], eta_e)
        else:
            xs, rs, es = np.insert(x[sel], 0, x_edge), np.insert(rho[sel], 0, rho_e), \
                np.insert(eta[sel], 0, eta_e)
        R, E = CubicSpline(xs, rs), CubicSpline(xs, es)
        xq = np.linspace(max(xe0, 1e-9), xe1, 20001)
        r, rp, et, ep = R(xq), R(xq, 1), E(xq), E(xq, 1)
        lam1, lam2 = np.sqrt(rp ** 2 + ep ** 2), r / xq
        dens = physics.strain_energy(lam1, lam2, c.alpha) * xq + 0.5 * p * r ** 2 * ep
        if sel[0]:
            dens = dens + 0.5 * c.k * (et - c.l) ** 2 * r * rp
        total += np.sum(0.5 * (dens[1:] + dens[:-1]) * np.diff(xq))
    assert abs(total - res[4]) < 1e-5 * abs(res[4])


def test_peel_dataset_schema(sweep, tmp_path):
    path = datasets.write(sweep, tmp_path / "peel.nc")
    back = datasets.read(path)
    assert back.attrs["stage"] == "peel" and back.attrs["parent_run"] == "fig11b_inflation"
    for name in ("G", "rho_star", "Pi", "q_rho_star", "q_G", "has_pulloff"):
        assert "units" in back[name].attrs and "long_name" in back[name].attrs
