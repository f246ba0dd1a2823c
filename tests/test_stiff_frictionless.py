"""Frictionless inflation on stiff Winkler substrates, k = 1e3 ... 1e6 (issue 12, items 1-3, 6).

What is checked, each by a route that shares no code with the shooting solvers:
- at k = 1e6 a state solved by multiple shooting agrees with scipy collocation
  (``collocation.free_state``: x-form equations, its own mesh and root finder) to <= 1e-6;
- on a tall gap (neo-Hookean, l = 1, k = 1e3) the path turns into the pole-stretch direction at
  fixed t0 and p (the continuation's third natural parameter, ``solve_at_lam0``); the states it
  finds there are equilibria (collocation again) and the run stops at the path's pressure
  maximum with that reason and its value;
- the contact onset is the free membrane of pole height l (solved without the spring);
- the pole height's difference step follows the penetration at k = 1e6 and is the old
  ``1e-7 max(1, |t0|)`` for the paper's substrates (k <= 100), whose numbers do not change.
"""
from __future__ import annotations

import numpy as np
import pytest

from membrane_contact import Case, Settings, SolveError, collocation, contact_onset
from membrane_contact import types
from membrane_contact.continuation import trace_inflation
from membrane_contact.integrator import CONTACT_FRICTIONLESS
from membrane_contact.newton import fd_step
from membrane_contact.solvers import MembraneSolver
from membrane_contact.types import Kind


def _listed(solver, p):
    pts = trace_inflation(solver, [p], profiles=True)
    return next(pp for pp in pts if pp.kind == Kind.LISTED)


def test_k_1e6_state_agrees_with_collocation():
    c = Case(0.3, 3.0, 1e6, 0.3, "frictionless", "k1e6")
    s = Settings()
    p = 2.0 * contact_onset(c, s)
    sv = MembraneSolver(c, s)
    pp = _listed(sv, p)
    st, pr = pp.state, pp.profile
    assert sv.stiff_state.max_segments > 1  # multiple shooting was chosen
    # penetration of the order p/k, contact zone of many decay lengths sqrt(T/k) ~ 1e-3
    assert 0.0 < st.t0 - c.l < 2.0 * p / c.k and pr.x_star > 0.1
    col = collocation.free_state(c, p, pr, tol=1e-9)
    assert abs(col["t0"] - st.t0) <= 1e-6 * st.t0
    assert abs(col["lam0"] - st.lam0) <= 1e-6 * st.lam0
    assert abs(col["x_star"] - pr.x_star) <= 1e-6 * pr.x_star


def test_tall_gap_path_turns_into_the_pole_stretch_and_stops_at_its_maximum():
    c = Case(0.0, 1.0, 1e3, 1.0, "frictionless", "tall")
    s = Settings()
    sv = MembraneSolver(c, s)
    states = []
    with pytest.raises(SolveError) as ei:
        trace_inflation(sv, [7.0], progress=lambda n, st: states.append(st))
    assert ei.value.reason == types.PRESSURE_MAXIMUM
    p_max = max(st.p for st in states)
    assert f"maximum p={p_max:.6g}" in str(ei.value)
    # beyond the onset the pole stretch runs from ~2 to the path's end while t0 stays within
    # 1e-2 of l: t0 and p are both stationary there, only lam0 parametrises the path
    contact = [st for st in states if st.t0 > c.l]
    lam = np.array([st.lam0 for st in contact])
    assert lam.max() > 10.0 and np.ptp([st.t0 for st in contact]) < 1e-2
    # a state of that branch is an equilibrium: collocation from its profile lands on it
    st = min(contact, key=lambda q: abs(q.lam0 - 5.0))
    pr = sv.profile(st)
    col = collocation.free_state(c, st.p, pr, tol=1e-9)
    assert abs(col["lam0"] - st.lam0) <= 1e-6 * st.lam0
    assert abs(col["t0"] - st.t0) <= 1e-8


def test_onset_is_the_free_membrane_at_t0_equal_l():
    c = Case(0.1, 1.0, 1e6, 0.5, "frictionless", "onset")
    s = Settings(n=60)
    pts = trace_inflation(MembraneSolver(c, s), [], p_end=contact_onset(c, s) * 1.001,
                          stop_at_onset=True)
    on = pts[-1].state
    assert pts[-1].kind == Kind.ONSET and on.t0 == c.l
    free = MembraneSolver(Case(0.1, 1.0, 1e6, 0.5, "none"), s)
    ref = free.solve_at_t0(c.l, (on.lam0, c.l, on.p))
    assert abs(ref.p - on.p) <= 1e-12 * on.p and abs(ref.lam0 - on.lam0) <= 1e-12


@pytest.mark.parametrize("k,p,t0,expect", [
    (50.0, 5.0, 0.55, 1e-7),           # paper substrate: unchanged
    (1e3, 5.0, 1.0, 1e-7),             # delta = p/k = 5e-3: unchanged
    (1e6, 0.8, 0.1 + 8e-7, 1e-7 * 1e4 * 8e-7),  # scaled to the penetration
])
def test_pole_height_difference_step(k, p, t0, expect):
    l = 0.5 if k == 50.0 else (1.0 if k == 1e3 else 0.1)
    z = np.array([1.2, t0, p])
    h = fd_step(1, z, k, l, CONTACT_FRICTIONLESS)
    assert h == pytest.approx(expect, rel=1e-12)
    assert fd_step(1, z, k, l, 0) == pytest.approx(1e-7 * max(1.0, t0))  # no contact: unchanged
    assert fd_step(2, z, k, l, CONTACT_FRICTIONLESS) == pytest.approx(1e-7 * max(1.0, p))



# ------------------------------------------------------------------------------------------------
# k = 1e6 at beta = 1: cells of ~10-40 decay lengths, split at sub-step points (free_layout)


def test_split_segments_take_the_steps_of_one_integration():
    """A joint at a sub-step point inside a cell does not change the steps: integrating
    [0, g] in one segment or in two, the second started from the first one's end, gives the
    same state bit for bit (so the discrete solution does not depend on the layout)."""
    from membrane_contact import layouts, ms_free
    c = Case(1.0, 1.0, 1e6, 0.3, "frictionless", "split")
    sv = MembraneSolver(c, Settings())
    lam0, p = 1.0585, 1.2
    t0 = c.l + p / c.k
    none = np.zeros((0, 4))
    # 7 sub-steps on every cell, and on the cells below x = 0.1 only (one on the others)
    for gs in (layouts.cell_grid(100, 7), layouts.cell_grid(100, 7, 0.1, sv.nodes)):
        args = (lam0, t0, p, c.alpha, c.k, c.l, CONTACT_FRICTIONLESS, sv.nodes, sv.x0, gs, none)
        for g_mid, g_end in ((3, 11), (9, 40), (14, 15), (60, 100)):
            one = ms_free.free_segment(0.0, 0.0, 0.0, 0.0, 0, g_end, *args)
            a = ms_free.free_segment(0.0, 0.0, 0.0, 0.0, 0, g_mid, *args)
            b = ms_free.free_segment(a[1], a[2], a[3], a[4], g_mid, g_end, *args)
            assert one[0] == a[0] == b[0] == 0
            assert one[1:5] == b[1:5]


def test_cell_grid_puts_sub_steps_on_the_contact_zone_only():
    """cell_grid: msub equal parts (in u = x^2) of each cell starting below x_sub, the node
    itself elsewhere; every node is a grid point (x_{i-1} at gs[i])."""
    from membrane_contact import layouts
    sv = MembraneSolver(Case(1.0, 1.0, 1e6, 0.3, "frictionless", "grid"), Settings())
    n = 100
    gs = layouts.cell_grid(n, 5, 0.2, sv.nodes)
    per = np.diff(gs)
    lo = np.concatenate([[0.0], sv.nodes[:n - 1]])
    assert np.all(per[lo < 0.2] == 5) and np.all(per[lo >= 0.2] == 1)
    u = np.array([layouts.grid_u(sv.nodes, g, gs) for g in range(gs[-1] + 1)])
    assert np.all(np.diff(u) > 0)
    assert np.allclose(u[gs[1:]], sv.nodes[:n] ** 2, rtol=0, atol=1e-15)
    i = 3  # a split cell: equal parts in u
    du = (sv.nodes[i] ** 2 - sv.nodes[i - 1] ** 2) / 5
    assert np.allclose(np.diff(u[gs[i]:gs[i + 1] + 1]), du)


def test_layout_bounds_every_contact_segment():
    """Split cells: no segment on the contact zone spans more than SEGMENT_DECAYS decay
    lengths at its cell's rate (but the pole's first sub-step, x = h / sqrt(msub), where the
    growth is I0(lam x), not exponential); outside it the joints are the nodes."""
    from membrane_contact import layouts
    c = Case(1.0, 1.0, 1e6, 0.3, "frictionless", "layout")
    sv = MembraneSolver(c, Settings())
    n, msub, h = 100, 40, float(sv.nodes[0])
    rates = np.full(n, 3000.0)  # lam h = 30 per cell
    x_split = 0.2
    gs = layouts.cell_grid(n, msub, x_split, sv.nodes)
    g = layouts.free_layout(sv.nodes, n, gs, 1, rates, x_split)
    x = np.sqrt([layouts.grid_u(sv.nodes, int(q), gs) for q in np.append(g, gs[n])])
    inside = x[:-1] < x_split - h
    one_step = np.diff(np.append(g, gs[n])) == 1  # a single sub-step cannot be split
    assert np.all((np.diff(x) * 3000.0 <= layouts.SEGMENT_DECAYS + 1e-9)[inside & ~one_step])
    assert np.count_nonzero(inside & one_step & (np.diff(x) * 3000.0 > layouts.SEGMENT_DECAYS)) <= 1
    assert np.all(np.isin(g[x[:-1] >= x_split + h], gs))  # nodes only beyond the zone
    assert np.all(np.diff(g) > 0)


@pytest.mark.parametrize("alpha,l", [(1.0, 0.3)])
def test_k_1e6_unstretched_sheet_agrees_with_collocation(alpha, l):
    """beta = 1 (no pre-stretch, a slack sheet near onset: lam h ~ 10-30 decay lengths per cell
    at k = 1e6). These runs failed before the cells were split (the whole beta = 1 row of the
    robustness map at k = 1e6)."""
    c = Case(alpha, 1.0, 1e6, l, "frictionless", "k1e6b1")
    s = Settings()
    p = 1.5 * contact_onset(c, s)
    sv = MembraneSolver(c, s)
    pp = _listed(sv, p)
    st, pr = pp.state, pp.profile
    assert sv.stiff_state.max_segments > s.n  # cells were split
    assert 0.0 < st.t0 - c.l < 2.0 * p / c.k
    col = collocation.free_state(c, p, pr, tol=1e-9)
    assert abs(col["t0"] - st.t0) <= 1e-6 * st.t0
    assert abs(col["lam0"] - st.lam0) <= 1e-6 * st.lam0
    assert abs(col["x_star"] - pr.x_star) <= 1e-6 * pr.x_star


def test_a_single_shot_after_a_failed_multiple_one_is_the_next_neighbour():
    """k = 1e4, (0.3, 2, 0.1): early in contact the multiple shot fails and a single shot
    solves the state. That state must become the neighbour of the next multiple shot (joint
    guesses); kept from before it, the path crawled through 1003 states to 2 p_on (28 s)."""
    from membrane_contact import inflate
    c = Case(0.3, 2.0, 1e4, 0.1, "frictionless", "fallback")
    s = Settings()
    ds = inflate(c, s, [2.0 * contact_onset(c, s)])
    assert ds.sizes["step"] < 200
    assert str(ds.attrs["shooting"]).startswith("multiple")


def test_a_rejected_state_is_not_the_next_neighbour():
    """StiffState.undo (the continuation saw a branch jump): the record is the accepted one."""
    from membrane_contact.stiff import StiffState
    rec = StiffState()
    a, b = np.zeros((3, 4)), np.ones((3, 4))
    rec.push(a, 0.1, [1.0, 0.2, 0.3])
    rec.push(b, 0.4, [1.1, 0.3, 0.5])
    rec.undo()
    assert rec.last_out is a and rec.last_x == 0.1 and rec.older is None
    rec.undo()  # one step only
    assert rec.last_out is a


def test_a_state_at_its_round_off_floor_is_accepted_on_the_scale_of_its_unknowns():
    """newton_banded on a system whose residual has a noise floor of 4e-9 (its unknowns are
    ~25, as a neo-Hookean path past its pressure maximum at lam0 ~ 25): accepted once fresh
    Newton steps stop halving it (floor_cap = 1e3 tol max|y| = 2.5e-8), not rejected against an
    absolute 1e-9; a floor above the cap is not accepted."""
    from membrane_contact import banded
    d, m = 4, 2
    kl, ku = banded.bands(d, m)
    M = 2 + 6 * 3
    y_star = 25.0 * np.linspace(0.2, 1.0, M)
    rng = np.random.default_rng(1)

    def run(noise):
        def F(y):
            return 0, (y - y_star) + noise * rng.uniform(-1.0, 1.0, M)

        def J(y, r, kl_, ku_):
            ab = np.zeros((kl_ + ku_ + 1, M))
            ab[ku_, :] = 1.0
            return True, ab, 1
        return banded.newton_banded(F, J, y_star + 1e-3, d, m, 1e-12, 40)
    st, y, *_ = run(4e-9)
    assert st == 0 and np.max(np.abs(y - y_star)) < 1e-8
    assert banded.floor_cap(y_star, 1e-12) == pytest.approx(2.5e-8)
    st, *_ = run(1e-7)  # above the cap: not a converged state
    assert st != 0


def test_a_stiff_path_in_contact_is_not_stepped_in_the_pole_height():
    """k = 1e6 in contact: t0 - l ~ p/k pins the pole height (a step in t0 is a step in p
    magnified k times), so the continuation tries p and lam0 as natural parameters, never t0;
    before, every failed trial at the onset corner was retried at fixed t0 with residuals ~1e4
    (the max per state of benchmarks/stiff_path.py: 0.8 s -> 0.39 s)."""
    c = Case(1.0, 1.0, 1e6, 0.3, "frictionless", "no-t0")
    s = Settings()
    sv = MembraneSolver(c, s)
    at_t0, in_contact = [], []
    orig = sv.solve_at_t0

    def solve_at_t0(t0, guess):
        if in_contact:  # trials from an accepted state in contact
            at_t0.append(t0)
        return orig(t0, guess)

    def progress(_i, st):
        if st.t0 > c.l:
            in_contact.append(st.p)
    sv.solve_at_t0 = solve_at_t0
    pts = trace_inflation(sv, [1.3 * contact_onset(c, s)], progress=progress)
    assert pts[-1].state.t0 > c.l and len(in_contact) > 10
    assert at_t0 == []


@pytest.mark.parametrize("alpha,beta,l", [(1.0, 1.0, 0.3), (0.0, 1.0, 0.1)])
def test_a_failed_landing_in_contact_is_halved_not_retried_in_other_parameters(alpha, beta, l):
    """k = 1e6: the step from the free path into contact lands just past the onset at fixed p.
    Where that fails, the other natural parameters' predictors are the free path's secant deep
    into the substrate (their trials failed with residuals ~1e3: 0.13 s of the 0.18 s the first
    state in contact of (1, 1, 0.3) cost); the landing is halved instead. From the landing, the
    secant is still the free path's: no turn into the pole stretch (lam0 trials there cost 0.2
    s of (0, 1, 0.1)'s first steps). So no trial at fixed t0 or lam0 is made towards contact
    from a state out of it, and none at fixed lam0 from the landing."""
    c = Case(alpha, beta, 1e6, l, "frictionless", "landing")
    s = Settings()
    sv = MembraneSolver(c, s)
    last, other = [], []
    for name in ("solve_at_t0", "solve_at_lam0"):
        orig = getattr(sv, name)

        def trial(value, guess, orig=orig, name=name):
            into = last and last[-1] < c.l < guess[1]  # from out of contact into it
            landed = len(last) > 1 and last[-2] < c.l < last[-1]  # from the landing
            if into or (landed and name == "solve_at_lam0"):
                other.append((name, value))
            return orig(value, guess)
        setattr(sv, name, trial)
    pts = trace_inflation(sv, [1.1 * contact_onset(c, s)],
                          progress=lambda _i, st: last.append(st.t0))
    assert pts[-1].state.t0 > c.l and any(t < c.l for t in last)
    assert other == []


def _floor_newton(jac_scale):
    """newton_banded on F(y) = (y - y*) + sign(y - y*) c, whose max-norm is never below c
    (a noise floor of c = 2e-10, under floor_cap = 1e-9), from y* + c/100: no fraction of a
    Newton step lowers the residual. The Jacobian is jac_scale times the true one."""
    from membrane_contact import banded
    d, m = 4, 2
    kl, ku = banded.bands(d, m)
    M = 2 + 6 * 3
    y_star = np.linspace(0.2, 1.0, M)
    c = 2e-10

    def F(y):
        return 0, (y - y_star) + np.sign(y - y_star) * c

    def J(y, r, kl_, ku_):
        ab = np.zeros((kl_ + ku_ + 1, M))
        ab[ku_, :] = jac_scale
        return True, ab, 1
    return banded.newton_banded(F, J, y_star + c / 100.0, d, m, 1e-12, 40), y_star


def test_a_floor_state_whose_newton_update_is_negligible_is_accepted():
    """At the noise floor a fresh Newton step that no line-search fraction shortens, with an
    update below FLOOR_UPDATE of the unknowns (here 2e-10), is a converged state (the row test
    of at_roundoff alone rejected such k = 1e6 states about half the time: 11 % of the solves
    along (1, 1, 0.3) were then repeated from the start)."""
    (st, y, *_), y_star = _floor_newton(1.0)
    assert st == 0 and np.max(np.abs(y - y_star)) < 1e-9


def test_a_floor_residual_with_a_large_newton_update_is_not_accepted():
    """The same floor, but a Jacobian 100 times too small (an update of 2e-8, above
    FLOOR_UPDATE): a residual below floor_cap alone does not make a converged state."""
    (st, *_), _ = _floor_newton(0.01)
    assert st != 0


def test_plateau_sub_steps_stay_within_rk4_stability():
    """cell_grid with a plateau: the cells that end below x_plateau (but the pole's) take fewer
    sub-steps than the edge layer's msub, and none of their steps (equal in u, longest at the
    cell's start) spans more than SUBSTEP_COARSE decay lengths 1/lam, where RK4 still damps the
    decaying mode; the cells beyond keep msub. At n = 40 (cells of 13.5 decay lengths) the
    count is set by that bound, not by msub / 4."""
    from membrane_contact import layouts
    from membrane_contact.integrator import material_nodes
    for n, lam in ((100, 1500.0), (40, 1242.0)):
        nodes = material_nodes(1.0, n)
        h = float(nodes[0])
        msub = max(layouts.substeps(lam, 1.0), layouts.stable_substeps(lam, h))
        x_flat = 0.3
        gs = layouts.cell_grid(n, msub, 0.5, nodes, x_flat, lam)
        per = np.diff(gs)
        x = np.sqrt([layouts.grid_u(nodes, g, gs) for g in range(gs[-1] + 1)])
        flat = np.nonzero(nodes[:n] <= x_flat)[0][1:]  # cells 1 .. (cell 0: the pole's)
        assert per[0] == msub and np.all(per[flat] < msub)
        for i in flat:
            assert np.max(np.diff(x[gs[i]:gs[i + 1] + 1])) * lam <= layouts.SUBSTEP_COARSE + 1e-9
        edge = (nodes[:n] > x_flat) & (np.concatenate([[0.0], nodes[:n - 1]]) < 0.5)
        assert np.all(per[edge] == msub)
    assert layouts.stable_substeps(1242.0, 1.0 / 40) == 16  # ceil(31.05 / 2); msub / 4 would be 3


def test_the_joint_guess_predicts_the_edge_to_second_order():
    """secant_guess through three states (scalars on a line, x* quadratic in the path
    parameter, unequal steps): the predicted edge is the quadratic's, where the secant of the
    last two would be off by (x*'' / 2) f (f + 1) dt^2 (along a k = 1e6 path, (1, 1, 0.3), the
    edge moves ~4e-3 per step; predicted to 1.4e-4 by the secant, 1.2e-5 by the quadratic)."""
    from membrane_contact.ms_free import secant_guess
    from membrane_contact.stiff import StiffState
    rec = StiffState()
    a, dz = np.array([1.05, 0.3, 1.0]), np.array([1e-3, 1e-7, 2e-2])

    def x_of(t):
        return 0.1 + 0.02 * t + 0.05 * t * t

    u = np.linspace(0.0, 1.0, 11)
    for t in (0.0, 0.7, 1.5):  # steps 0.7, 0.8
        samples = (u, np.column_stack([u, u, u, u]) * (1.0 + t))
        rec.push(np.zeros((3, 4)), x_of(t), a + t * dz, samples)
    t_new = 2.4
    guess = secant_guess(rec, rec.last_samples, a + t_new * dz)
    assert guess.x_star == pytest.approx(x_of(t_new), rel=1e-12)
    secant = x_of(1.5) + (t_new - 1.5) / 0.8 * (x_of(1.5) - x_of(0.7))
    assert abs(secant - x_of(t_new)) > 1e-2


def test_a_cell_grid_beyond_memory_is_a_numerical_limit_not_an_allocation():
    """A contact zone whose decay length needs more sub-step points than one grid may hold
    (layouts.MAX_GRID_POINTS) stops with numerical_stiff_substrate before anything is allocated;
    just below the bound the grid is built. Found on the edges grid: alpha 5, beta 1, k 1e9,
    l 1e-4 (membrane tension ~1e-8 against k = 1e9: ~1e6 sub-steps a cell) asked for an 18-24 GB
    state array and was killed by the kernel's out-of-memory killer."""
    from membrane_contact.layouts import MAX_GRID_POINTS, cell_grid

    n = 100
    assert cell_grid(n, MAX_GRID_POINTS // n)[-1] == MAX_GRID_POINTS
    with pytest.raises(SolveError) as exc:
        cell_grid(n, MAX_GRID_POINTS // n + 1)
    assert exc.value.limit == types.NUM_STIFF and not exc.value.physical


def test_a_stiff_substrate_at_vanishing_tension_stops_within_memory():
    """The edges-grid case that exhausted the memory (alpha 5, beta 1, k 1e9, l 1e-4): its
    frictionless inflation now stops with the numerical code and its remedy, within 4 GB more
    address space than the process has (a regression fails with MemoryError, not the machine)."""
    import os
    import resource

    case = Case(5.0, 1.0, 1e9, 1e-4, "frictionless", "oom")
    p_on = contact_onset(case, Settings())
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as f:  # the address space in use, in pages
        used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    cap = used + (4 << 30)
    resource.setrlimit(resource.RLIMIT_AS, (cap if hard < 0 else min(cap, hard), hard))
    try:
        from membrane_contact import inflate

        with pytest.raises(SolveError) as exc:
            inflate(case, Settings(), [2 * p_on])
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    assert exc.value.reason == types.NUM_STIFF and "k: .inf" in str(exc.value)
