"""Robustness (issue 12): every run in the box converges or stops with a physical reason.

Box: alpha in [0, 1], beta in [1, 3], k in [1, 1e6] and k = inf, l in [0.1, 1]; stages:
frictionless inflation to 2 p_on, adhesive inflation to 1.5 p_on, deflation to 0.05 p_on, peel
sweeps in 0.3-0.95 p_on (benchmarks/robustness.py, which also draws the full map). A stopped run
raises a SolveError whose ``reason`` is one of the codes of ``types.REASONS``; the test checks the
codes, not the text. Also: the scale-aware acceptance of newton.py and the recorded smallest
principal stress ``t_min``.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from membrane_contact import Case, Settings, SolveError, datasets, deflate, inflate, peel_sweep
from membrane_contact import types
from membrane_contact.continuation import min_principal_stress

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import robustness  # noqa: E402

SETTINGS = Settings(n=40)  # a coarser grid than the map's default: the sample runs in ~1 min


def sample_cases(n=30, seed=12):
    """``n`` cases spread over the box (a Latin-hypercube sample, log-uniform in k) plus its
    corners and the rigid substrate."""
    rng = np.random.default_rng(seed)
    u = (np.argsort(rng.random((4, n)), axis=1) + rng.random((4, n))) / n
    cases = [(round(float(a), 3), round(1.0 + 2.0 * float(b), 3), float(10.0 ** (6.0 * c)),
              round(0.1 + 0.9 * float(d), 3)) for a, b, c, d in u.T]
    cases += [(0.0, 1.0, 1.0, 1.0), (1.0, 3.0, 1e6, 0.1), (0.0, 3.0, 1e6, 1.0),
              (0.1, 1.0, math.inf, 0.5)]
    return cases


# Every case of the sample, stiff and rigid ones included, must converge or stop for a physical
# reason. (Three adhesive marches at k ~ 4e5 ... 1e6 on this n = 40 grid, once known open, stalled
# because the plateau's RK4 sub-steps were longer than RK4's stability on the decaying mode:
# layouts.stable_substeps. The n = 100 robustness map is the full record, benchmarks/README.md.)
# The fast loop runs three extremes (soft and tall, stiff and low, k = inf); the 30 sampled
# interior cases and the stiff-and-tall corner (0, 3, 1e6, 1: ~12 s alone, the longest adhesive
# march of the box) are slow (a sweep, ~50 s on 2 cores).
_SAMPLE = sample_cases()
_FAST = {(0.0, 1.0, 1.0, 1.0), (1.0, 3.0, 1e6, 0.1), (0.1, 1.0, math.inf, 0.5)}
CASES = [pytest.param(c, id="a{}_b{}_k{:g}_l{}".format(*c),
                      marks=() if c in _FAST else pytest.mark.slow)
         for c in _SAMPLE]


def test_reason_codes_are_a_small_named_set():
    assert set(types.REASONS) == {types.PRESSURE_MAXIMUM, types.COMPRESSIVE, types.AXIS,
                                  types.CLAMPED_EDGE}
    err = types.stop(types.AXIS, "case", "detail")
    assert err.reason == types.AXIS and types.REASONS[types.AXIS] in str(err)
    assert SolveError("numerical").reason is None
    with pytest.raises(ValueError):
        SolveError("x", reason="did_not_converge")


@pytest.mark.parametrize("case", CASES)
def test_every_stage_converges_or_stops_for_a_physical_reason(case):
    out = robustness.run_case(*case, settings=SETTINGS)
    assert set(out) == set(robustness.BOX_STAGES)
    for stage, (outcome, reason, message, _t, _states) in out.items():
        assert outcome in ("ok", "stopped", "skipped"), (stage, message)
        if outcome == "stopped":
            assert reason in types.REASONS, (stage, message)
        if outcome == "skipped":  # only behind an adhesive inflation that stopped
            assert out["adhesive"][0] == "stopped"
        assert "did not converge" not in message


def test_pressure_beyond_the_maximum_names_it():
    # neo-Hookean, tall gap, soft substrate: the frictionless path has a pressure maximum
    c = Case(0.0, 1.0, 1.0, 1.0, "frictionless", "nh")
    with pytest.raises(SolveError) as ei:
        inflate(c, SETTINGS, [20.0])
    assert ei.value.reason == types.PRESSURE_MAXIMUM
    assert "maximum p=" in str(ei.value)


def test_stiff_state_at_the_roundoff_floor_is_accepted():
    # k = 1e3: |dr/dt0| ~ 5e4, so the residual floor lies near 1e-12: accepted by the round-off
    # test, not rejected by the absolute one; the state is the one a looser tolerance finds
    from membrane_contact.solvers import MembraneSolver

    c = Case(0.1, 1.0, 1000.0, 0.5, "frictionless")
    guess = (1.24221, 0.503582, 3.58263)
    st = MembraneSolver(c, Settings()).solve_at_p(3.58263, guess)
    loose = MembraneSolver(c, Settings(residual_tol=1e-10)).solve_at_p(3.58263, guess)
    assert st.residual < 1e3 * 1e-12
    assert abs(st.t0 - loose.t0) < 1e-9 and abs(st.lam0 - loose.lam0) < 1e-8


def test_smallest_principal_stress_is_recorded():
    s = Settings(n=40)
    p_on = 2.03  # about the onset of this case (contact_onset)
    adh = inflate(Case(0.1, 1.0, 50.0, 0.5, "adhesive", "adh"), s, [1.5 * p_on])
    dfl = deflate(adh, s, [0.3 * p_on])
    for ds in (adh, dfl):
        assert "t_min" in ds and ds["t_min"].attrs["long_name"] == datasets.VARIABLES["t_min"][2]
        expect = np.minimum(ds["t1"].values, ds["t2"].values).min(axis=1)
        np.testing.assert_allclose(ds["t_min"].values, expect, rtol=0, atol=1e-14)
    peel = peel_sweep(adh, s, [0.5 * p_on], n_extent=4)
    assert np.all(np.isfinite(peel["t_min"].values))
    assert peel["t_min"].dims == ("point",)


def test_min_principal_stress_names_the_stress():
    class P:
        t1 = np.array([1.0, 0.5, 2.0])
        t2 = np.array([1.0, 0.7, -0.1])

    assert min_principal_stress(P) == (-0.1, 2, "t2")
