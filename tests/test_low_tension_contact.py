"""Contact in the low-tension regime (docs/physics.md, 'The low-tension regime', its close
substrates): the unstretched membrane (beta = 1) against a close substrate, l = 1e-4 ... 1e-2,
where the multiple-shooting and the rigid Newtons run on the unknowns' own scales.

Independent routes: Föppl's similarity (at beta = 1 and small l the states at p / p_on are those
of a membrane of one shape, the corrections O(l^2): its convergence order), the rigid substrate
(another model: flat zone in closed form, its own Newton) as the limit of the Winkler one with
the stiffness relative to the tension, a finer grid, and the free path's pressure maximum from
the paper's nested bisection (no Newton) where the onset lies beyond it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from membrane_contact import Case, Settings, contact_onset, inflate
from membrane_contact.ms_free import low_tension_steps as free_steps
from membrane_contact.ms_locked import FIXED, NODE, low_tension_steps as locked_steps
from membrane_contact.rigid.free_zone import (PRESSURE, STRETCH, low_tension_scales,
                                              pressure_tol)
from membrane_contact.types import PRESSURE_MAXIMUM, SolveError

S = Settings()
ALPHA = 0.1
E = 6.0 * (1.0 + ALPHA)  # small-strain modulus
A_HENCKY = 0.594879  # tests/test_low_tension.py solves Föppl's equations for it


def _rho_star(k, l, contact, settings=S, alpha=ALPHA):
    """``(p_on, rho*)`` at ``2 p_on`` and ``4 p_on``."""
    p_on = contact_onset(Case(alpha, 1.0, k, l, "frictionless"), settings)
    ds = inflate(Case(alpha, 1.0, k, l, contact, "lowc"), settings, [2 * p_on, 4 * p_on])
    m = ds["kind"].values == 1
    assert np.allclose(ds["p"].values[m], [2 * p_on, 4 * p_on], rtol=1e-12)
    return p_on, ds["rho_star"].values[m]


def test_rigid_frictionless_contact_is_self_similar():
    """Föppl's scaling (t0 ~ l, strains ~ l^2, p ~ E l^3): on the rigid plane rho*(p / p_on) is
    one function as l -> 0, its l-dependence O(l^2) (strains beside 1). l = 1e-4 failed before
    (difference steps 1e-7 on a strain 1e-8 and a pressure 3e-11)."""
    p4, r4 = _rho_star(math.inf, 1e-4, "frictionless")
    p2, r2 = _rho_star(math.inf, 1e-2, "frictionless")
    assert p4 / (E * (1e-4 / A_HENCKY) ** 3) - 1.0 == pytest.approx(0.0, abs=1e-6)
    assert np.all(0.2 < r4) and np.all(r4 < 0.6)
    dev = np.abs(r2 / r4 - 1.0)
    assert np.all(dev < 3.0 * 1e-2 ** 2) and np.all(dev > 1e-6)  # O(l^2): measured 1.6e-4


@pytest.mark.slow
def test_rigid_adhesive_self_similarity_has_order_two():
    """The O(l^2) of the similarity as an order, adhesive (its l <= 1e-3 stopped as a false
    pressure maximum before, and l = 1e-4 landed 2.4e-4 off the listed pressure): l = 1e-2,
    1e-3, 1e-4 differ by 4.7e-5 and 4.5e-7 (order 2.02)."""
    r = [_rho_star(math.inf, l, "adhesive")[1] for l in (1e-2, 1e-3, 1e-4)]
    order = np.log10(np.abs(r[0] - r[1]) / np.abs(r[1] - r[2]))
    assert np.all(np.abs(order - 2.0) < 0.2), (r, order)


def test_close_winkler_adhesive_finishes_and_tends_to_rigid():
    """Adhesive inflation at k = 50, l = 1e-3 (it stalled at residuals 1e-9 before: the
    multiple-shooting steps 1e-7 were 3 times the pressure 3e-8). The stiffness relative to the
    tension, k / (12 (1 + alpha) l^2) ~ 4e6, makes it nearly rigid: rho* within 2e-3 of the
    rigid substrate's (measured 1.4e-3 and 1.1e-3), above it (a Winkler zone is larger). The
    rigid one here at l = 1e-2 (cheap; by the similarity 1.6e-4 from l = 1e-3's), the same l in
    the slow test below."""
    _, rw = _rho_star(50.0, 1e-3, "adhesive")
    _, rr = _rho_star(math.inf, 1e-2, "adhesive")
    assert np.all(rw > rr) and np.all(rw / rr - 1.0 < 2e-3)


@pytest.mark.slow
def test_close_winkler_adhesive_at_the_same_gap_as_rigid():
    """As above, the rigid substrate at the same gap l = 1e-3 (4e-4 at l = 1e-4, where the
    relative stiffness is 100 times larger: benchmarks/low_tension_matrix.py)."""
    _, rw = _rho_star(50.0, 1e-3, "adhesive")
    _, rr = _rho_star(math.inf, 1e-3, "adhesive")
    assert np.all(rw > rr) and np.all(rw / rr - 1.0 < 2e-3)


@pytest.mark.slow
def test_relative_stiffness_sets_the_approach_to_rigid():
    """Frictionless, k = 50: rho*(k) - rho*(inf) ~ (k / T)^(-1/2), the tension T ~ l^2 at
    beta = 1: from l = 1e-2 to 1e-3 the relative stiffness grows 100 times, the difference
    shrinks 10 times."""
    d = []
    for l in (1e-2, 1e-3):
        d.append(_rho_star(50.0, l, "frictionless")[1] - _rho_star(math.inf, l,
                                                                   "frictionless")[1])
    ratio = d[0] / d[1]
    assert np.all(d[1] > 0.0) and np.allclose(ratio, 10.0, rtol=0.1), ratio


@pytest.mark.slow
@pytest.mark.parametrize("k,contact,l", [(math.inf, "frictionless", 1e-4),
                                         (50.0, "adhesive", 1e-3)])
def test_close_gaps_agree_with_a_finer_grid(k, contact, l):
    """rho* at n and 2n as elsewhere (3e-9 ... 4e-8 at l = 0.5; here 2e-7 at l = 1e-4, the
    round-off of strains 1e-8, docs/physics.md, 'The low-tension regime'; the whole matrix in
    benchmarks/low_tension_matrix.py --refine)."""
    _, a = _rho_star(k, l, contact)
    _, b = _rho_star(k, l, contact, Settings(n=200))
    assert np.all(np.abs(a / b - 1.0) < 2e-6), (a, b)


def test_onset_beyond_the_pressure_maximum_is_physical():
    """Neo-Hookean, beta = 5, l = 2: the free path's pressure has a maximum near t0 = 1 and
    passes lam0 = 25 before t0 = 2; under pressure control the substrate is never reached:
    ``pressure_maximum`` (it was ``numerical_onset_search``). The maximum from the paper's
    nested bisection at fixed t0 (no Newton): p(t0 = 1) above p at t0 = 0.5 and 1.6."""
    from membrane_contact.continuation import cap_guess
    from membrane_contact.solvers import MembraneSolver

    c = Case(0.0, 5.0, 1e-2, 2.0, "frictionless", "snap")
    with pytest.raises(SolveError) as err:
        contact_onset(c, S)
    assert err.value.reason == PRESSURE_MAXIMUM
    paper = MembraneSolver(Case(0.0, 5.0, 0.0, 2.0, "none", "snap"), Settings(method="paper"))
    guess, ps = cap_guess(5.0, 0.0, 0.25), []
    for t0 in (0.25, 0.5, 0.75, 1.0, 1.3, 1.6):
        st = paper.solve_at_t0(t0, (guess[0], t0, guess[2]))
        guess = (st.lam0, t0, st.p)
        ps.append(st.p)
    assert ps[3] > ps[1] and ps[3] > ps[5] and ps[5] < ps[4], ps


def test_scales_are_plain_outside_the_low_tension_regime():
    """The paper's datasets keep their arithmetic: the scales are off (the same object, an
    empty array, None) at ordinary states, on at near-flat ones."""
    hs = np.ones(8)
    y = np.array([0.5, 0.3, 1.2, 0.49, 0.1, 0.5, 0.3, 1.2])  # NODE: (t0, p, s), joint, copies
    assert locked_steps(NODE, y, hs, 3, 2, 0.0, 1.0, 50.0, 0.5) is hs
    yf, hf = np.array([0.05, 1.0004, 0.049, 0.01, 0.05, 1.0004]), np.ones(6)  # FIXED (t0, s+)
    assert locked_steps(FIXED, yf, hf, 2, 2, 1e-3, 1.0, 50.0, 0.05) is hf  # e = t0^2 = 2.5e-3
    low = locked_steps(NODE, np.array([1e-3 + 1e-9, 3e-8, 1.0 + 6e-7, 1e-3, 1e-8, 1e-3 + 1e-9,
                                       3e-8, 1.0 + 6e-7]), hs, 3, 2, 0.0, 1.0, 50.0, 1e-3)
    # e = t0^2 = 1e-6, rel = 1e-8 / sqrt(e) = 1e-5: the pressure's step 1e-5 p (plain: 1e-7)
    assert low is not hs and low[1] * 1e-7 == pytest.approx(1e-5 * 3e-8, rel=1e-6)
    assert free_steps(2, (1.2, 0.5, 2.0), np.zeros(8), 2, 1.0).size == 0
    assert free_steps(2, (1.0003, 0.02, 2.5e-4), np.zeros(8), 2, 1.0).size == 0
    assert free_steps(2, (1.0 + 1e-8, 1e-4, 3e-11), np.zeros(8), 2, 1.0).size == 8
    ordinary = Case(0.1, 1.0, math.inf, 0.1, "adhesive")
    assert low_tension_scales(ordinary, (1.003, 0.05), (STRETCH, PRESSURE), 0.05) == (None, None)
    assert pressure_tol(ordinary, 0.03) == 1e-13
    close = Case(0.1, 1.0, math.inf, 1e-4, "adhesive")
    steps, w = low_tension_scales(close, (1.0 + 1e-8, 3e-11), (STRETCH, PRESSURE), 3e-11)
    assert w[0] == pytest.approx(1e8, rel=1e-6) and steps[1] == pytest.approx(3e-15, rel=1e-6)
    assert pressure_tol(close, 3e-11) == pytest.approx(3e-24)
