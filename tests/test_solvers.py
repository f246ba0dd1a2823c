"""The two equilibrium methods agree; the path tracer passes the neo-Hookean pressure maximum and
fails loudly beyond it (brief items 3 and 8)."""
from __future__ import annotations

import numpy as np
import pytest
from conftest import FIG3_PRESSURES, case, state_near_t0, traced

from membrane_contact import Settings, SolveError
from membrane_contact.continuation import trace_inflation
from membrane_contact.solvers import MembraneSolver
from membrane_contact.types import Kind

METHOD_CASES = [(contact, beta, alpha) for contact in ("none", "frictionless")
                for beta in (1.0, 2.0) for alpha in (0.0, 0.1)]


@pytest.mark.parametrize("contact,beta,alpha", METHOD_CASES)
def test_fast_and_paper_agree_at_fixed_t0(contact, beta, alpha):
    c = case(alpha, beta, contact)
    fast = MembraneSolver(c, Settings(method="fast"))
    paper = MembraneSolver(c, Settings(method="paper"))
    for t0 in (0.3, 0.6):  # frictionless: before contact and in contact
        s = state_near_t0(alpha, beta, contact, t0)
        sf = fast.solve_at_t0(s.t0, (s.lam0, s.t0, s.p))
        # the paper method starts from a deliberately offset guess
        sp = paper.solve_at_t0(s.t0, (1.01 * s.lam0, s.t0, 1.02 * s.p))
        assert abs(sp.p - sf.p) <= 1e-8 * sf.p, (t0, sf, sp)
        assert abs(sp.lam0 - sf.lam0) <= 1e-8 * sf.lam0, (t0, sf, sp)
        # the paper's solution also satisfies the fast method's edge conditions
        r = fast.residual(sp.lam0, sp.t0, sp.p)
        assert max(map(abs, r)) < 1e-9, r
        if contact == "frictionless" and t0 > c.l:
            assert fast.profile(sf).rho_star > 0.1


@pytest.mark.parametrize("beta", [pytest.param(1.0, marks=pytest.mark.slow), 2.0])
def test_fast_and_paper_agree_at_listed_pressures(beta):
    """Fig 3 runs traced with both methods (n = 50 to keep the paper method's cost down)."""
    ps = FIG3_PRESSURES[beta]
    _, pf = traced(0.1, beta, "frictionless", max(ps), 50, "fast", ps)
    _, pp = traced(0.1, beta, "frictionless", max(ps), 50, "paper", ps)
    lf = [q.state for q in pf if q.kind == Kind.LISTED]
    lp = [q.state for q in pp if q.kind == Kind.LISTED]
    assert len(lf) == len(lp) == len(ps)
    for p, a, b in zip(ps, lf, lp):
        assert a.p == pytest.approx(p, rel=1e-12)
        assert abs(b.p - p) <= 1e-9 * p, (p, b)
        assert abs(b.t0 - a.t0) <= 1e-8 * a.t0, (p, a, b)
        assert abs(b.lam0 - a.lam0) <= 1e-8 * a.lam0, (p, a, b)


def test_paper_method_does_not_report_a_non_solution_as_converged():
    """Frictionless NH, beta 2, t0 ~ 0.599 (in contact), started from the exact solution.

    Known failure (see the report): bisection.paper_free returns status 0 with p ~ 6e-48, lam0 ~ 2.93,
    although gamma = 2.31 and delta = -0.47 there (edge residual (-0.82, 0.72))."""
    c = case(0.0, 2.0, "frictionless")
    s = state_near_t0(0.0, 2.0, "frictionless", 0.6)
    paper = MembraneSolver(c, Settings(method="paper"))
    fast = MembraneSolver(c)
    try:
        sp = paper.solve_at_t0(s.t0, (s.lam0, s.t0, s.p))
    except SolveError:
        pytest.fail("paper method failed to converge from the exact solution")
    r = fast.residual(sp.lam0, sp.t0, sp.p)
    assert max(map(abs, r)) < 1e-9, (sp, r)
    assert sp.p == pytest.approx(s.p, rel=1e-8)


def test_converged_state_satisfies_edge_conditions():
    c = case(0.1, 1.0, "frictionless")
    solver = MembraneSolver(c)
    _, pts = traced(0.1, 1.0, "frictionless", 8.0)
    s = min((pp.state for pp in pts), key=lambda st: abs(st.p - 5.0))  # nearest path state
    st = solver.solve_at_p(5.0, (s.lam0, s.t0, s.p))
    assert st.p == 5.0
    r = solver.residual(st.lam0, st.t0, st.p)
    assert max(map(abs, r)) <= solver.settings.residual_tol
    pr = solver.profile(st)
    assert pr.rho[-1] == pytest.approx(1.0, abs=1e-11)
    assert pr.eta[-1] == pytest.approx(0.0, abs=1e-11)
    assert pr.rho[0] == 0.0 and pr.th[0] == 0.0


# --------------------------------------------------------------------------------------------
# 8. error handling and the neo-Hookean pressure maximum


def _nh_trace(p_list, t0_limit):
    solver = MembraneSolver(case(0.0, 1.0, "none", name="nh-free"))
    states = []
    err = None
    try:
        trace_inflation(solver, p_list, progress=lambda n, st: states.append(st),
                        t0_limit=t0_limit)
    except SolveError as e:
        err = e
    return states, err


def test_pressure_beyond_neo_hookean_maximum_raises_naming_the_case():
    states, err = _nh_trace([10.0], t0_limit=1.6)
    assert err is not None, "p = 10 lies above the free NH maximum and must raise SolveError"
    msg = str(err)
    assert "nh-free" in msg and "contact=none" in msg and "alpha=0.0" in msg and "beta=1.0" in msg
    assert "p=10" in msg


def test_free_neo_hookean_path_passes_its_pressure_maximum():
    """Displacement control: t0 keeps increasing through the maximum while p rises then falls.

    trace_inflation stops at the first state with p >= p_end, so a path with p_end below the
    maximum never reaches it; the states beyond the maximum are observed through the progress
    callback of a trace that targets an unreachable pressure (and is cut at t0_limit)."""
    states, err = _nh_trace([10.0], t0_limit=1.6)
    assert err is not None
    t0 = np.array([s.t0 for s in states])
    p = np.array([s.p for s in states])
    assert np.all(np.diff(t0) > 0), "t0 must increase monotonically along the path"
    i = int(np.argmax(p))
    assert 0 < i < len(p) - 1, "the maximum must be interior to the traced path"
    assert np.all(np.diff(p[: i + 1]) > 0) and np.all(np.diff(p[i:]) < 0)
    assert p[-1] < p[i] * 0.99  # clearly past the maximum
    # the free NH maximum of a flat clamped membrane (beta = 1): p_max ~ 3.76 at t0 ~ 1.17
    assert 3.6 < p[i] < 3.9 and 1.0 < t0[i] < 1.35, (p[i], t0[i])


def test_listed_pressure_below_maximum_is_landed_on_rising_branch():
    solver = MembraneSolver(case(0.0, 1.0, "none"))
    pts = trace_inflation(solver, [3.5])
    listed = [pp.state for pp in pts if pp.kind == Kind.LISTED]
    assert len(listed) == 1 and listed[0].p == pytest.approx(3.5, rel=1e-12)
    assert listed[0].t0 < 1.17  # first crossing: before the maximum


def test_bad_method_and_contact_rejected():
    with pytest.raises(ValueError):
        MembraneSolver(case(), Settings(method="bisect"))
    with pytest.raises(ValueError):
        MembraneSolver(case(contact="glue"))
