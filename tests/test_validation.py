"""Closed-form limits beside the solver (membrane_contact.validation, results/validation.md).

Each closed form is asserted against states of the public API, each row of the table agrees, and
each verdict flips to ``differs`` when the values it judges are wrong (perturbed values, a wrong
constant, a wrong order). The states are solved once per module (a few seconds).
"""
import math

import numpy as np
import pytest

from membrane_contact import validation as v


@pytest.fixture(scope="module")
def values():
    return dict(hencky=v.hencky_values(), onset=v.onset_values(), linear=v.linear_values(),
                limit=v.limit_values(), peel=v.peel_values())


@pytest.fixture(scope="module")
def K_shot():
    return v.hencky_constant()


# ----------------------------------------------------------------------------------------------
# the measurement: orders and limits of synthetic sequences


def test_measured_order_and_richardson_on_known_series():
    s = 0.01 / 2.0 ** np.arange(4)
    X = 1.0 + 2.0 * s**1.5 + 3.0 * s**3
    assert v.measured_order(s, X) == pytest.approx(1.5, abs=0.02)
    assert v.richardson(s, X, 1.5) == pytest.approx(1.0, abs=1e-12)
    # a wrong expected order leaves an error of the size of the first term
    assert abs(v.richardson(s, X, 1.0) - 1.0) > 1e-5
    with pytest.raises(ValueError, match="3 or more"):
        v.measured_order(s[:2], X[:2])


def test_verdict_rule():
    assert v.verdict(2.01, 2.0, 0.1, 1e-7, 1e-6) == "agrees"
    assert v.verdict(2.2, 2.0, 0.1, 1e-7, 1e-6) == "differs"
    assert v.verdict(2.0, 2.0, 0.1, 2e-6, 1e-6) == "differs"
    assert v.verdict(float("nan"), 2.0, 0.1, 0.0, 1e-6) == "differs"


# ----------------------------------------------------------------------------------------------
# the closed forms themselves


def test_hencky_constant_by_shooting_is_the_literature_value(K_shot):
    """Our shooting of the Foppl-Hencky equations gives Hencky's printed constants: 0.5949 at
    nu = 1/2 (Fichter 1997) and Hencky's classical 0.653 at nu = 0.3."""
    assert abs(K_shot - v.HENCKY) < 5e-5
    assert abs(v.hencky_constant(0.3) - 0.653) < 1e-3


def test_rigid_edge_closed_form_reduces_at_a_smooth_edge():
    """At an adhesive-inflation edge (``th+ = 0``, ``lam1+ = lam1-``) G vanishes; a tilted outer
    side releases energy (G > 0)."""
    assert v.rigid_edge_G(1.2, 1.1, 1.2, 0.0, 0.1) == pytest.approx(0.0, abs=1e-15)
    assert v.rigid_edge_G(1.2, 1.1, 1.25, -0.3, 0.1) > 0.0


def test_outer_edge_inverts_slope_and_line_force():
    lam2, alpha, lp, th = 1.15, 0.1, 1.3, -0.4
    s = lp * math.cos(th)
    F = -v.mr_W1(lp, lam2, alpha) / lam2 * math.sin(th)
    assert v.outer_edge(s, F, lam2, alpha) == pytest.approx((lp, th), abs=1e-12)


# ----------------------------------------------------------------------------------------------
# each closed form against the solver


def test_free_unstretched_membrane_is_hencky(values, K_shot):
    """beta = 1: t0 / Hencky -> 1, the error falling as p^(2/3) (a decade in p: 10^(2/3))."""
    s, t0 = values["hencky"]
    err = t0 / v.hencky_t0(s, v.ALPHA, K_shot) - 1.0
    assert abs(err[-1]) < 3e-4 and np.all(err > 0)
    assert err[-3] / err[-1] == pytest.approx(10 ** (2 / 3), rel=0.05)


def test_small_gap_onset_is_hencky(values, K_shot):
    s, p_on = values["onset"]
    err = p_on / v.hencky_onset(s, v.ALPHA, K_shot) - 1.0
    assert abs(err[-1]) < 2e-3
    assert err[0] / err[1] == pytest.approx(4.0, rel=0.05)  # ~ l^2


def test_prestretched_membrane_is_linear(values):
    s, t0 = values["linear"]
    err = t0 / v.linear_membrane_t0(s, v.ALPHA, v.LINEAR_BETA) - 1.0
    assert abs(err[-1]) < 1e-5
    assert err[0] / err[1] == pytest.approx(4.0, rel=0.05)  # ~ p^2


def test_prestretched_membrane_other_parameters():
    """The linear limit for another material and pre-stretch (neo-Hookean, beta = 1.5)."""
    from membrane_contact import Case, Settings, datasets, inflate

    p = 0.01
    ds = inflate(Case(0.0, 1.5, 50.0, 10.0, "none", "lin"), Settings(), [p])
    t0 = float(datasets.at_pressure(ds, p).t0)
    assert t0 / float(v.linear_membrane_t0(p, 0.0, 1.5)) - 1.0 == pytest.approx(0.0, abs=1e-5)


def test_winkler_tends_to_the_rigid_model(values):
    lv = values["limit"]
    assert lv.t0_rigid == pytest.approx(v.LIMIT_L, abs=1e-14)
    np.testing.assert_allclose(lv.k * (lv.t0 - lv.t0_rigid), v.LIMIT_P, rtol=1e-8)
    gap = lv.rho_star - lv.rho_star_rigid
    assert np.all(gap > 0)
    np.testing.assert_allclose(gap[:-1] / gap[1:], math.sqrt(10.0), rtol=0.02)  # ~ k^(-1/2)


def test_rigid_edge_G_closed_form_equals_the_solvers(values):
    """Our closed form from the sweep's columns equals the solver's edge formula at every extent
    and the solver's energy differences to 1e-4."""
    pv = values["peel"]
    G = []
    for i in range(pv.x_star.size):
        lam2 = pv.rho_star[i] / pv.x_star[i]
        lp, th = v.outer_edge(pv.s_plus[i], pv.line_force[i], lam2, v.ALPHA)
        G.append(v.rigid_edge_G(pv.lam1_contact[i], lam2, lp, th, v.ALPHA))
    np.testing.assert_allclose(G, pv.G, rtol=1e-9)
    np.testing.assert_allclose(G, pv.G_fd, rtol=1e-4)


# ----------------------------------------------------------------------------------------------
# the rows: every one agrees, and each flips when its values are wrong


def test_every_row_agrees(values, K_shot):
    rows = [v.hencky_row(values["hencky"], K_shot=K_shot), v.onset_row(values["onset"]),
            v.linear_row(values["linear"]), *v.limit_rows(values["limit"]),
            v.peel_row(values["peel"])]
    assert len(rows) == 6
    for r in rows:
        assert r.verdict == "agrees", r
    from membrane_contact import Settings

    md = v.to_markdown(rows, Settings())
    assert md.count("**agrees**") == 6 and "6 agree, 0 differ." in md
    assert "n_grid=100" in md and "residual_tol=1e-12" in md
    assert "(0.667 +- 0.05)" in md and "(0.0001)" in md


def _scaled(series, f):
    return v.Series(series.s, series.X * f)


def test_hencky_row_flips(values):
    h = values["hencky"]
    assert v.hencky_row(_scaled(h, 1.0 + 1e-3)).verdict == "differs"  # value off
    assert v.hencky_row(h, K=0.5959).verdict == "differs"  # constant off
    # an error decaying as p^(1/3) instead of p^(2/3)
    wrong = v.Series(h.s, v.hencky_t0(h.s, v.ALPHA) * (1.0 + 0.1 * h.s ** (1 / 3)))
    r = v.hencky_row(wrong)
    assert r.verdict == "differs" and abs(r.order - 1 / 3) < 0.05


def test_onset_row_flips(values):
    o = values["onset"]
    assert v.onset_row(_scaled(o, 1.0 + 1e-3)).verdict == "differs"
    assert v.onset_row(o, K=0.5939).verdict == "differs"


def test_linear_row_flips(values):
    lin = values["linear"]
    assert v.linear_row(_scaled(lin, 1.0 + 1e-5)).verdict == "differs"
    assert v.linear_row(lin, beta=2.05).verdict == "differs"  # the closed form of another beta
    # values with a first-order error (a wrong order)
    wrong = v.Series(lin.s, v.linear_membrane_t0(lin.s, v.ALPHA, v.LINEAR_BETA) * (1 + lin.s))
    assert v.linear_row(wrong).verdict == "differs"


def test_limit_rows_flip(values):
    lv = values["limit"]
    off_t0 = lv._replace(t0=lv.t0_rigid + 1.01 * (lv.t0 - lv.t0_rigid))
    assert [r.verdict for r in v.limit_rows(off_t0)] == ["differs", "agrees"]
    off_rho = lv._replace(rho_star_rigid=lv.rho_star_rigid * (1.0 + 1e-4))
    assert [r.verdict for r in v.limit_rows(off_rho)] == ["agrees", "differs"]
    # a contact radius converging as 1/k (order 1, not 1/2)
    k_order = lv._replace(rho_star=lv.rho_star_rigid + 10.0 / lv.k)
    assert v.limit_rows(k_order)[1].verdict == "differs"


def test_peel_row_flips(values):
    pv = values["peel"]
    assert v.peel_row(pv._replace(s_plus=pv.s_plus * (1.0 + 1e-3))).verdict == "differs"
    assert v.peel_row(pv._replace(Pi=pv.Pi * (1.0 + 1e-4))).verdict == "differs"


def test_archive_takes_the_validation_table(tmp_path):
    from membrane_contact.archive import results_files

    res = tmp_path / "results"
    res.mkdir()
    assert "results/validation.md" not in results_files(res)
    (res / "validation.md").write_text("table\n")
    assert results_files(res)["results/validation.md"] == res / "validation.md"
