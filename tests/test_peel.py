"""Peeling: G by two routes, admissibility, zero at the inflation radius, energy as an integral.

Absolute checks that share no code with what they check: G from two computed energies and the
deformed length of the peeled strip measured on the stored profile (not the code's ``lam1``), the
global vertical force balance of peel states by quadrature of their profiles, and the
independence of the locked zone's pole start.
"""
import math

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline

from membrane_contact import datasets, physics, types
from membrane_contact import Case, Settings, SolveError, contact_onset, inflate, peel_sweep
from membrane_contact.adhesive import AdhesiveSolver
from conftest import PeelStates

CASE = Case(0.1, 1.0, 50.0, 0.5, "adhesive", "fig11b_inflation")


def quiet(*_):
    pass


@pytest.fixture(scope="module")
def inflation():
    return inflate(CASE, Settings(), [3.477], log=quiet)


@pytest.fixture(scope="module")
def sweep(inflation):
    return peel_sweep(inflation, Settings(), [1.2, 2.4], n_extent=12, log=quiet)


def test_two_routes_agree(sweep):
    """Edge formula (dS -> 0 in closed form) and energy differences (Richardson in dS)."""
    G, G_fd = sweep["G"].values, sweep["G_fd"].values
    big = G > 0.01
    assert big.sum() > 10
    assert np.max(np.abs(G_fd[big] - G[big]) / G[big]) < 1e-4


def test_G_converges_in_dS(inflation):
    """The plain eq. 25 quotient tends to the edge value at first order in dS."""
    ps = PeelStates(inflation, Settings())
    z = np.array([ps.t0_end, float(ps.lm.slope(ps.lm.x_end)[0])])
    for p in np.linspace(3.477, 1.2, 24)[1:]:
        z, e = ps.state(p, ps.lm.x_end, z)
    x_edge = 0.3 + 0.5 * ps.solver.h  # mid-cell
    z, e = ps.state(1.2, x_edge, z)
    _, raw = ps.G_difference(1.2, x_edge, z, e, first=1 / 4, levels=4)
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
    ps = PeelStates(inflation, Settings())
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
    ps = PeelStates(inflation, Settings())
    c = ps.case
    z = np.array([ps.t0_end, float(ps.lm.slope(ps.lm.x_end)[0])])
    p = 2.0
    for pp in np.linspace(3.477, p, 16)[1:]:
        z, e = ps.state(pp, ps.lm.x_end, z)
    x_edge = ps.lm.x_end
    out, res = ps.solver.integrate(ps.lm, z[0], p, x_edge, 1, z[1])
    x = np.arange(out.shape[0]) * ps.solver.h
    rho, eta = out[:, 0], out[:, 1]
    inside = x < x_edge
    total = 0.0
    # each zone separately: a cubic spline of the nodal rho, eta (the kink at x* is not smoothed)
    for sel, xe0, xe1, rho_e, eta_e in (
            (inside, 0.0, x_edge, float(ps.lm(x_edge)[0]), res.eta_edge),
            (~inside, x_edge, x[-1], float(ps.lm(x_edge)[0]), res.eta_edge)):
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
    assert abs(total - res.Pi) < 1e-5 * abs(res.Pi)


def test_peel_dataset_schema(sweep, tmp_path):
    path = datasets.write(sweep, tmp_path / "peel.nc")
    back = datasets.read(path)
    assert back.attrs["stage"] == "peel" and back.attrs["parent_run"] == "fig11b_inflation"
    for name in ("G", "rho_star", "Pi", "q_rho_star", "q_G", "has_pulloff"):
        assert "units" in back[name].attrs and "long_name" in back[name].attrs


# --------------------------------------------------------------------------------------------
# absolute checks


@pytest.fixture(scope="module")
def peel_states(inflation):
    """Converged peel states ``(p, x*) -> (t0, s+)``: the full zone deflated to p = 1.2 and to
    p = 0.3 (deep: the zone in tension), and a peeled zone at p = 1.2 with x* mid-cell."""
    ps = PeelStates(inflation, Settings())
    lm = ps.lm
    z = np.array([ps.t0_end, float(lm.slope(lm.x_end)[0])])
    for p in np.linspace(3.477, 1.2, 24)[1:]:
        z, _ = ps.state(p, lm.x_end, z)
    out = {(1.2, lm.x_end): z}
    zd = z
    for p in np.linspace(1.2, 0.3, 10)[1:]:
        zd, _ = ps.state(p, lm.x_end, zd)
    out[(0.3, lm.x_end)] = zd
    x_mid = 0.3 + 0.5 * ps.solver.h
    for xe in np.linspace(lm.x_end, x_mid, 8)[1:]:
        z, _ = ps.state(1.2, xe, z)
    out[(1.2, x_mid)] = z
    return ps, out


def W1_ref(l1, l2, a):
    """dw/dlam1 of the Mooney-Rivlin energy, written out here (docs/physics.md, 'Mooney-Rivlin
    energy and stress resultants')."""
    return 2 * l1 - 2 / (l1**3 * l2**2) + a * (-2 / l1**3 + 2 * l1 * l2**2)


def contact_side_splines(solver, lm, p, x_edge, z):
    """Cubic splines of the stored nodal rho, eta over the locked zone [0, x*] of a state (the edge
    values appended), and the raw profile."""
    out, res = solver.integrate(lm, z[0], p, x_edge, 1, z[1])
    x = np.arange(out.shape[0]) * solver.h
    inside = x < x_edge * (1 - 1e-12)
    xs = np.append(x[inside], x_edge)
    R = CubicSpline(xs, np.append(out[inside, 0], float(lm(x_edge)[0])))
    E = CubicSpline(xs, np.append(out[inside, 1], res.eta_edge))
    return R, E, x, out, res


def test_G_from_energies_and_the_measured_peeled_length(peel_states):
    """Eq. 25 from scratch: G = (Pi(x*) - Pi(x* - d)) / (rho* dS), with dS the deformed length of
    the peeled strip [x* - d, x*] measured as the arc length of the stored contact-side profile
    (splines of rho, eta; no lam1 of the code), Richardson-extrapolated to d -> 0. Agrees with the
    code's G (edge formula) to 1e-5 (measured 7e-7); a G without the stretch in dS would be off by
    lam1 ~ 1.27."""
    ps, states = peel_states
    p, x_edge = 1.2, 0.3 + 0.5 * ps.solver.h
    z1, e1 = ps.state(p, x_edge, states[(p, x_edge)])
    R, E, *_ = contact_side_splines(ps.solver, ps.lm, p, x_edge, z1)
    G = []
    for f in (1 / 4, 1 / 8, 1 / 16):  # the peeled strip stays inside the last cell
        d = f * ps.solver.h
        _, e2 = ps.state(p, x_edge - d, z1)
        xq = np.linspace(x_edge - d, x_edge, 201)
        dS = simpson(np.hypot(R(xq, 1), E(xq, 1)), x=xq)
        assert dS > 1.1 * d  # the contact side is stretched: dS is not dx*
        G.append((e1["Pi"] - e2["Pi"]) / (float(R(x_edge)) * dS))
    G1 = [2 * G[i + 1] - G[i] for i in range(2)]  # first-order error in d removed
    G2 = (4 * G1[1] - G1[0]) / 3
    assert G2 > 0.1
    assert abs(G2 - e1["G"]) < 1e-5 * G2, (G, G2, e1["G"])


@pytest.mark.parametrize("x0_frac", [1e-2, 0.5])
def test_peel_states_satisfy_global_vertical_balance(peel_states, x0_frac):
    """Integrating V' = -q r r' (locked zone, spring in tension and compression) and
    V' = -p rho rho' (free zone) with V(0) = 0: p/2 = int_0^{x*} k (eta - l) r r' dx - V(1/beta),
    V = x W1 sin th. The substrate force is a Simpson quadrature of splines of the stored profile,
    independent of the integrator; also at a pole start of half a cell (the force the spring
    exerts on the disc [0, x0] must be in the start). Measured mismatch <= 5e-8."""
    ps, states = peel_states
    c = ps.case
    solver = AdhesiveSolver(c, Settings(x0_frac=x0_frac))
    for (p, x_edge), guess in states.items():
        z, _, _ = solver.contact_state(ps.lm, p, guess, x_edge=x_edge)
        R, E, x, out, _ = contact_side_splines(solver, ps.lm, p, x_edge, z)
        rho, lam1, th = out[-1, 0], out[-1, 2], out[-1, 3]
        V = x[-1] * W1_ref(lam1, rho / x[-1], c.alpha) * math.sin(th)
        xq = np.linspace(0.0, x_edge, 4001)
        S = simpson(c.k * (E(xq) - c.l) * R(xq) * R(xq, 1), x=xq)
        scale = 0.5 * p + abs(S) + abs(V)
        if p < 1.0:
            assert S < -0.1 * scale  # deep deflation: the spring holds the zone down (tension)
        assert abs(0.5 * p - S + V) < 2e-7 * scale, (p, x_edge, 0.5 * p, S, V)


def test_locked_zone_pole_start_independence(peel_states):
    """The locked zone's pole series is truncated at O(x0^4) in eta and V: t0 of a peel state at a
    start x0 = f h differs from x0 = 1e-3 h by < 5e-8 relative at f = 1/2 (measured 2.4e-8), and
    the difference falls at (about) fourth order in x0 (measured 3.7). An error in a second-order
    series term (the x^2 coefficient of eta, or th1 without the spring) shows as order 2."""
    ps, states = peel_states
    for (p, x_edge), guess in states.items():
        t0 = {}
        for f in (1e-3, 0.125, 0.25, 0.5):
            sv = AdhesiveSolver(ps.case, Settings(x0_frac=f))
            t0[f] = sv.contact_state(ps.lm, p, guess, x_edge=x_edge)[0][0]
        d = np.array([abs(t0[f] - t0[1e-3]) / t0[1e-3] for f in (0.125, 0.25, 0.5)])
        orders = np.log2(d[1:] / d[:-1])
        assert d[-1] < 5e-8, (p, x_edge, d)
        assert np.all(orders > 3.3), (p, x_edge, d, orders)


def test_pulloff_search_on_a_stiff_substrate():
    """k = 1e4 (alpha 1, l 0.1), peeled at 0.3 p_onset: the bounded search for the pull-off
    point jumps between the ends of its bracket; each trial extent is solved from the nearest
    converged one (PeelSolver.pull_off). Before, a trial from the far end found no state and the
    sweep failed. The point found is the interior minimum of G: no sampled extent is lower, it
    lies between the neighbours of the discrete minimum, and the energy-difference G agrees with
    the edge formula along the sweep."""
    from membrane_contact import contact_onset

    c = Case(1.0, 1.0, 1e4, 0.1, "frictionless", "stiff-pulloff")
    s = Settings()
    p_on = contact_onset(c, s)
    adh = inflate(Case(1.0, 1.0, 1e4, 0.1, "adhesive", "stiff-pulloff-adh"), s, [1.5 * p_on])
    ds = peel_sweep(adh, s, [0.3 * p_on], n_extent=10)
    assert int(ds["has_pulloff"].values[0]) == 1
    qG, G = float(ds["q_G"].values[0]), ds["G"].values
    assert qG <= G.min() + 1e-12 and qG > 0.0
    # q lies between the neighbours of the discrete minimum, and the two routes to G (edge
    # formula, energy differences) agree on the sweep
    x, qx = ds["x_star"].values, float(ds["q_x_star"].values[0])
    i = int(np.argmin(G))
    assert 0 < i < len(G) - 1 and min(x[i - 1], x[i + 1]) <= qx <= max(x[i - 1], x[i + 1])
    # (to 5 %: at this stiff, small-G sweep, G ~ 0.007, the two differ by up to 2.6 %; at the
    # paper's substrates by <= 1e-4, test_two_routes_agree)
    big = G > 0.01 * G.max()
    np.testing.assert_allclose(ds["G_fd"].values[big], G[big], rtol=5e-2)


@pytest.mark.parametrize("alpha,beta,k", [(0.0, 1.0, 1.0),
                                          pytest.param(1.0, 3.0, math.inf, marks=pytest.mark.slow)])
def test_a_sweep_that_stops_keeps_the_pressures_it_completed(alpha, beta, k):
    """A tall gap (l = 1): the sweep at 0.95 p_on completes, then the full zone folds at the
    held edge on its way down to 0.3 p_on (meridian_axis). The error carries the completed
    pressure as a dataset (err.partial, attribute 'stopped'), equal to a sweep of that pressure
    alone; Winkler (peel.py) and rigid (membrane_contact.rigid) sweeps alike."""
    s = Settings(n=40)
    fr = Case(alpha, beta, k, 1.0, "frictionless", "fold-f")
    p_on = contact_onset(fr, s)
    parent = inflate(Case(alpha, beta, k, 1.0, "adhesive", "fold"), s, [1.5 * p_on], log=quiet)
    with pytest.raises(SolveError) as info:
        peel_sweep(parent, s, [0.3 * p_on, 0.95 * p_on], 5, log=quiet)
    err = info.value
    assert err.reason == types.AXIS and err.partial is not None
    part = err.partial
    assert part.sizes["pressure"] == 1 and abs(float(part["pressure"][0]) - 0.95 * p_on) < 1e-12
    assert part.attrs["stopped"].startswith(types.AXIS)
    alone = peel_sweep(parent, s, [0.95 * p_on], 5, log=quiet)
    assert np.array_equal(alone["G"].values, part["G"].values)
    assert np.array_equal(alone["x_star"].values, part["x_star"].values)
