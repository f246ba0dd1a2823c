"""The fixed-zone stage drivers (membrane_contact.fixed_zone) on a synthetic locked-zone model.

The model's energy is a closed form, ``Pi(x*) = x^4/4 - 2 x0 x^3/3 + (x0^2 + g0) x^2/2`` with
``rho* = x*`` and ``lam1^- = 1``, so that the energy release rate ``G = dPi/dx* / (rho* lam1^-) =
(x* - x0)^2 + g0`` is known exactly: the driver's energy differences, pull-off search and stop
handling are checked against it, independently of any membrane solve. Below ``x_fold`` the model
raises a physical stop (as a held edge that folds back).
"""
from __future__ import annotations

import numpy as np
import pytest

from membrane_contact import fixed_zone
from membrane_contact.fixed_zone import Edge, FixedState
from membrane_contact.types import AXIS, Case, SolveError, stop


class Synthetic:
    line_force = False

    def __init__(self, x0=0.5, g0=0.1, x_fold=0.0):
        self.case = Case(0.1, 1.0, 50.0, 0.5, "adhesive", "synthetic")
        self.x0, self.g0, self.x_fold = x0, g0, x_fold
        self.locked_map = lambda x: np.atleast_1d(np.asarray(x, dtype=float))
        self.x_end, self.p_inflate, self.p_onset, self.lam0 = 1.0, 1.0, 0.5, 1.0
        self.solves = 0

    def Pi(self, x):
        x0, g0 = self.x0, self.g0
        return x**4 / 4 - 2 * x0 * x**3 / 3 + (x0**2 + g0) * x**2 / 2

    def start_guess(self):
        return np.array([self.x_end, self.p_inflate])

    def solve(self, p, x_edge, guess):
        self.solves += 1
        if x_edge < self.x_fold:
            raise stop(AXIS, "synthetic", f"the held edge folds at x*={self.x_fold}")
        return FixedState(p, x_edge, np.array([x_edge, p]), 0.0, 1, 0.0)

    def admissible(self, prev, new, where, label):
        pass

    def edge(self, st):
        x = st.x_star
        return Edge(x, 0.0, 1.0, 1.0, self.Pi(x), (x - self.x0) ** 2 + self.g0, 1.0)

    def edge_slope(self, st):
        return 1.0

    def profile(self, st):
        raise SolveError("no profile")

    def energy_drop(self, a, edge_a, b, edge_b):
        return edge_a.Pi - edge_b.Pi

    def fd_step(self, x_edge):
        return 1e-3

    def x_inflation(self, p):
        return 0.1

    def attrs(self, stage):
        return {}


def _sweep(model, n_extent=12):
    rows, prow, stops = [], [], []
    fixed_zone.peel_pressures(model, [0.8], n_extent, 0.02, 0.1, rows, prow, lambda *_: None,
                              stops)
    return rows, prow[0], stops


def test_G_by_energy_differences_is_the_closed_form():
    """Three levels of Richardson on the one-sided quotients leave an O(d^3) error: it falls 8x
    when the first step d is halved, and is 1e-10 at d = 1e-3 (the raw quotients' is O(d))."""
    m = Synthetic()
    for x in (0.3, 0.5, 0.9):
        st = m.solve(0.8, x, None)
        exact = (x - m.x0) ** 2 + m.g0
        errs = [abs(fixed_zone.G_by_energy(m, st, d=d)[0] - exact) for d in (4e-3, 2e-3)]
        assert 6.0 < errs[0] / errs[1] < 10.0 and errs[1] < 1e-8
        G_fd, raw = fixed_zone.G_by_energy(m, st)
        assert abs(G_fd - exact) < 2e-10 < abs(raw[0] - exact)


def test_pull_off_is_the_interior_minimum():
    rows, (p, qx, qrho, qG, has_q, above, rho_inf, G_inf, stopped), stops = _sweep(Synthetic())
    assert has_q == 1 and stopped == 0 and not stops
    assert abs(qx - 0.5) < 1e-6 and abs(qG - 0.1) < 1e-12 and qrho == qx
    assert len(rows) == 12 and above == 1
    assert abs(G_inf - ((0.1 - 0.5) ** 2 + 0.1)) < 1e-12  # G at the inflation's extent 0.1


def test_a_stop_towards_the_pole_keeps_the_extents_passed():
    """The fold at x* = 0.3 lies below the minimum at 0.5: the pull-off point is still found
    from the extents before the fold, the sweep is marked stopped with its reason."""
    rows, prow, stops = _sweep(Synthetic(x_fold=0.3))
    p, qx, qrho, qG, has_q, above, rho_inf, G_inf, stopped = prow
    assert stopped == 1 and has_q == 1 and abs(qx - 0.5) < 1e-6
    assert len(stops) == 1 and "meridian_axis" in stops[0] and "folds" in stops[0]
    xs = [r[1] for r in rows]
    assert min(xs) >= 0.3 and len(rows) < 12 and G_inf == 0.0 and rho_inf == 0.0


def test_a_minimum_at_the_last_extent_before_the_stop_is_not_a_pull_off_point():
    """With the minimum at 0.2, below the fold at 0.3, G falls to the last extent passed: that
    is no pull-off point."""
    rows, prow, stops = _sweep(Synthetic(x0=0.2, x_fold=0.3))
    assert prow[4] == 0 and prow[8] == 1 and prow[1] == 0.0
    G = [r[7] for r in rows]
    assert min(G) == G[0]  # rows run from the smallest extent up


def test_a_stop_at_the_first_extent_ends_the_sweep():
    with pytest.raises(SolveError) as ei:
        _sweep(Synthetic(x_fold=1.5))
    assert ei.value.reason == AXIS
