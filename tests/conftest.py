"""Shared helpers and fixtures for the physics / solver / dataset tests.

Everything here is independent of the code under test except where it is the object of a test:
the reference integrator below uses scipy's DOP853 on x-form equations written out here from
docs/physics.md, 'The x-form' (its own material law, right-hand side and pole start; nothing from
``membrane_contact.physics`` or the compiled u-form RK4), with its own event handling at the
contact edge.

The session fixture ``built_workflow`` at the end is one real run of the workflow (every figure),
shared by the end-to-end tests.
"""
from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from membrane_contact.continuation import trace_inflation
from membrane_contact.solvers import MembraneSolver
from membrane_contact.types import Case, Settings

K, L = 50.0, 0.5

# Fig 3 of the paper: frictionless inflation, MR alpha = 0.1
FIG3_PRESSURES = {1.0: (0.409, 1.659, 4.83, 7.10), 2.0: (2.66, 4.49, 6.81, 8.63)}


def case(alpha=0.1, beta=1.0, contact="frictionless", k=K, l=L, name="test"):
    return Case(alpha=alpha, beta=beta, k=k, l=l, contact=contact, name=name)


@functools.lru_cache(maxsize=None)
def traced(alpha, beta, contact, p_end, n=100, method="fast", pressures=()):
    """The inflation path of a case (cached for the session): list of PathPoint."""
    solver = MembraneSolver(case(alpha, beta, contact), Settings(method=method, n=n))
    return solver, trace_inflation(solver, list(pressures), p_end=p_end)


def state_near_t0(alpha, beta, contact, t0, p_end=8.0, n=100):
    """A converged path state with pole height close to ``t0`` (from a traced path)."""
    solver, pts = traced(alpha, beta, contact, p_end, n)
    return min((pp.state for pp in pts if pp.state.t0 > 0), key=lambda s: abs(s.t0 - t0))


def continue_to_t0(solver, state, t0, steps=8):
    """Walk ``solver`` from a converged ``state`` to pole height ``t0`` (secant in t0)."""
    prev = None
    cur = state
    for tt in np.linspace(state.t0, t0, steps + 1)[1:]:
        if prev is None:
            guess = (cur.lam0, tt, cur.p)
        else:
            f = (tt - cur.t0) / (cur.t0 - prev.t0)
            guess = (cur.lam0 + f * (cur.lam0 - prev.lam0), tt, cur.p + f * (cur.p - prev.p))
        prev, cur = cur, solver.solve_at_t0(tt, guess)
    return cur


def _w_derivs(l1, l2, a):
    """``W1, W2, W11, W12`` of the Mooney-Rivlin energy (docs/physics.md, 'Mooney-Rivlin energy and
    stress resultants'), written out here."""
    W1 = 2 * l1 - 2 / (l1**3 * l2**2) + a * (2 * l1 * l2**2 - 2 / l1**3)
    W2 = 2 * l2 - 2 / (l1**2 * l2**3) + a * (2 * l1**2 * l2 - 2 / l2**3)
    W11 = 2 + 6 / (l1**4 * l2**2) + a * (6 / l1**4 + 2 * l2**2)
    W12 = 4 / (l1**3 * l2**3) + 4 * a * l1 * l2
    return W1, W2, W11, W12


def ref_rhs(x, y, p, a, k, l, spring):
    """x-form d/dx of y = (rho, eta, lam1, th) with rho' = lam1 cos th, eta' = lam1 sin th:
    (x W1)' = W2 cos th (tangential balance, lam2' = (rho' - lam2)/x) and
    x W1 th' = -(W2 sin th + q rho lam1) (normal balance), q = p - k (eta - l) where the spring
    acts."""
    rho, eta, lam1, th = y
    lam2 = rho / x
    W1, W2, W11, W12 = _w_derivs(lam1, lam2, a)
    c, s = np.cos(th), np.sin(th)
    q = p - k * (eta - l) if spring else p
    dlam2 = (lam1 * c - lam2) / x
    return np.array([lam1 * c, lam1 * s, (W2 * c - W1 - W12 * x * dlam2) / (x * W11),
                     -(W2 * s + q * rho * lam1) / (x * W1)])


def reference_integration(lam0, t0, p, c: Case, x0=1e-7, rtol=1e-13, atol=1e-14,
                          dense=False):
    """Integrate the x-form state equations (:func:`ref_rhs`) from the pole with scipy DOP853.

    Pole start at ``x0`` from the leading terms only (the normal balance at O(1) gives
    ``th = th1 x``, ``th1 = -q0 lam0^2 / (2 W0)``, hence ``eta = t0 + lam0 th1 x^2 / 2``,
    ``rho = lam0 x``, ``lam1 = lam0``): truncation O(x0^2) in lam1, negligible at x0 = 1e-7.
    For frictionless contact the integration is split where ``eta = l`` (a terminal event) and
    restarted with the spring switched off, so no Heaviside switch lies inside a step.
    Returns ``(y_edge, x_star, solutions)``.
    """
    spring = c.contact == "frictionless" and t0 > c.l
    q0 = p - c.k * (t0 - c.l) if spring else p
    W0 = _w_derivs(lam0, lam0, c.alpha)[0]
    th1 = -q0 * lam0**2 / (2 * W0)
    y0 = np.array([lam0 * x0, t0 + 0.5 * lam0 * th1 * x0**2, lam0, th1 * x0])
    x_edge = 1.0 / c.beta

    def f(x, y, sp):
        return ref_rhs(x, y, p, c.alpha, c.k, c.l, sp)

    def contact_edge(x, y, sp):
        return y[1] - c.l

    contact_edge.terminal = True
    contact_edge.direction = -1

    xs, sols, x_star = x0, [], 0.0
    use_event = spring
    while True:
        sol = solve_ivp(f, (xs, x_edge), y0, method="DOP853", rtol=rtol, atol=atol,
                        args=(spring,), events=contact_edge if use_event else None,
                        dense_output=dense)
        if not sol.success:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        sols.append(sol)
        if sol.status == 1:  # contact edge reached: restart with the spring off
            xs = float(sol.t_events[0][0])
            y0 = np.array(sol.y_events[0][0], dtype=float)
            y0[1] = c.l
            x_star = xs
            spring, use_event = False, False
            continue
        return sol.y[:, -1], x_star, sols


@pytest.fixture(scope="session")
def fig3_paths():
    """Fig 3 frictionless runs (alpha 0.1, k 50, l 0.5), beta 1 and 2: (solver, points)."""
    return {beta: traced(0.1, beta, "frictionless", max(ps), 100, "fast", ps)
            for beta, ps in FIG3_PRESSURES.items()}


class PeelStates:
    """Fixed-zone states of a Winkler adhesive inflation dataset, through the locked-zone model
    (``peel.WinklerLockedZone``): ``state(p, x*, guess) -> (z, edge quantities as a dict)`` and
    ``G_difference`` (``fixed_zone.G_by_energy``, first step ``first`` cells, ``levels`` of it)."""

    def __init__(self, inflation, settings):
        from membrane_contact.peel import WinklerLockedZone

        self.model = WinklerLockedZone(inflation, settings)
        self.case, self.lm, self.solver = self.model.case, self.model.locked_map, self.model.solver
        self.t0_end = self.model.t0_end

    def state(self, p, x_edge, guess):
        st = self.model.solve(p, x_edge, np.asarray(guess, dtype=float))
        e = self.model.edge(st)._asdict()
        e.pop("line_force")
        return st.z, e

    def G_difference(self, p, x_edge, z, e, first=1 / 8, levels=3):
        from membrane_contact import fixed_zone

        m = self.model
        st = m.solve(p, x_edge, np.asarray(z, dtype=float))
        d = m.fd_step(x_edge) * first / 0.125
        return fixed_zone.G_by_energy(m, st, d=d, levels=levels)


# ----------------------------------------------------------------------------------------------
# one real workflow run, shared by the end-to-end tests

FIGS = [f"fig{i:02d}" for i in range(1, 13)]


@pytest.fixture(scope="session")
def built_workflow(tmp_path_factory):
    """A workflow copy (``test_workflow.copy_workflow``) in which every figure target was built
    by ``snakemake --cores 2`` (numba_cache, every run, every figure): the real datasets of
    tests/test_figures.py, the reference run of the interrupted-run test, and (copied with
    ``test_workflow.copy_built``) the starting point of the rerun, report and archive tests.
    Read it; a test that runs Snakemake or edits files works on a copy.

    Every test using it carries ``@pytest.mark.xdist_group("built_workflow")``: under
    ``pytest -n 2`` (``--dist loadgroup``, pyproject.toml) they all run on one worker, so this
    runs once, not once per worker."""
    from test_workflow import copy_workflow, smk

    wf = copy_workflow(tmp_path_factory.mktemp("figures_wf"))
    res = smk(wf, *[f"results/figures/{f}.png" for f in FIGS], timeout=1200)
    assert res.returncode == 0, res.stderr[-3000:]
    return wf
