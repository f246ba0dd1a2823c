"""Every SolveError leaving the public API carries a reason code (docs/physics.md, 'Physical stops
and reason codes'): physical ones (types.REASONS), numerical limits with their remedy
(types.LIMITS), requests the run cannot serve (types.REQUESTS). The API is called on cases known
to fail; inside the solver a numerical failure keeps ``reason = None`` (the continuation
retries it)."""
from __future__ import annotations

import pytest

from membrane_contact import Case, Settings, SolveError, inflate, types

S40 = Settings(n=40)


def test_the_code_sets_are_disjoint_and_named():
    assert not set(types.REASONS) & set(types.LIMITS)
    assert not (set(types.REASONS) | set(types.LIMITS)) & set(types.REQUESTS)
    assert all(c.startswith("numerical_") for c in types.LIMITS)
    assert all(m.startswith("numerical limit") for m in types.LIMITS.values())
    with pytest.raises(ValueError):
        SolveError("x", reason="did_not_converge")
    with pytest.raises(ValueError):
        SolveError("x", limit=types.AXIS)  # a limit is numerical


def test_coded_gives_an_internal_failure_its_code_and_remedy():
    inner = SolveError("case: pressure p=1: no state", limit=types.NUM_INTEGRATION)
    assert inner.reason is None and not inner.physical  # retried inside the solver
    out = types.coded(inner)
    assert out.reason == types.NUM_INTEGRATION and not out.physical
    assert str(out).startswith("case: pressure p=1: no state") and "solver.n" in str(out)
    plain = types.coded(SolveError("case: no state"))
    assert plain.reason == types.NUM_CONVERGENCE and "may go on" in str(plain)
    phys = types.stop(types.AXIS, "case", "x")
    assert types.coded(phys) is phys and phys.physical


def _error(case, settings, pressures):
    with pytest.raises(SolveError) as ei:
        inflate(case, settings, pressures)
    err = ei.value
    assert err.reason in types.CODES, str(err)
    return err


def test_very_stiff_frictionless_is_a_numerical_limit_with_its_remedy():
    err = _error(Case(0.1, 1.0, 1e8, 0.5, "frictionless", "k1e8"), S40, [3.0])
    assert err.reason == types.NUM_STIFF and not err.physical
    assert "k: .inf" in str(err) and "solver.n" in str(err)


def test_pressure_beyond_the_maximum_stays_physical():
    err = _error(Case(0.0, 1.0, 1.0, 1.0, "frictionless", "nh"), S40, [20.0])
    assert err.reason == types.PRESSURE_MAXIMUM and err.physical


def test_requests_the_run_cannot_serve():
    err = _error(Case(0.1, 1.0, 50.0, 0.5, "adhesive", "low"), S40, [0.5])  # onset 2.03
    assert err.reason == types.NO_CONTACT and "contact_onset" in str(err)
    err = _error(Case(0.1, 1.0, 50.0, 0.5, "none", "zero"), S40, [0.0])
    assert err.reason == types.NOTHING


def test_close_substrate_frictionless_names_its_numerical_limit():
    """The frictionless path at l = 1e-4, k = 50, beta = 1 (a substrate 4e8 times stiffer than
    the tiny tension; still open, docs/physics.md 'The low-tension regime') stops with the
    stiff-substrate code and the rigid remedy. (The adhesive march at l = 1e-3 that stood here
    finishes now: tests/test_low_tension_contact.py.)"""
    err = _error(Case(0.1, 1.0, 50.0, 1e-4, "frictionless", "close"), Settings(), [1.25e-10])
    assert err.reason == types.NUM_STIFF and "k: .inf" in str(err)
