"""The verdict rules of the paper comparison (membrane_contact.claims), on small synthetic data.

Each rule gets a case inside (agrees), one outside (differs) and one on its boundary (just inside
and just outside the threshold); the axis, contact-stress and G rows are also built end to end by
the row builders of ``paper_comparison`` from synthetic datasets, so a rule that is inverted or mis-wired in the row code
shows up as a wrong verdict.
"""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from membrane_contact import claims as cl

EPS = 1e-9  # claims.AXIS_SLACK, written out: the test does not read the threshold from the code


# --------------------------------------------------------------------------------------------
# the rules one by one


def test_verdict_words():
    assert cl.verdict(True) == "agrees" and cl.verdict(False) == "differs"
    assert cl.verdict(np.bool_(True)) == "agrees" and cl.verdict(np.bool_(False)) == "differs"


@pytest.mark.parametrize("vmin,vmax,ok", [
    (1.0, 1.5, True),               # inside
    (0.8, 1.6, True),               # exactly the axis
    (0.8 - 0.5 * EPS, 1.6 + 0.5 * EPS, True),  # within the slack
    (0.7, 1.5, False),              # below only
    (1.0, 1.7, False),              # above only
    (0.7, 1.7, False),              # both sides
    (0.8 - 3 * EPS, 1.2, False),    # just below, beyond the slack
    (1.2, 1.6 + 3 * EPS, False),    # just above, beyond the slack
])
def test_range_within_axis(vmin, vmax, ok):
    assert cl.range_within_axis(vmin, vmax, 0.8, 1.6) is ok


@pytest.mark.parametrize("t0,rho_star,ok", [
    (0.255, 0.0, True),                       # free, near 0.25
    (0.25 + 0.01 * (1 - 1e-6), 0.0, True),    # boundary, inside
    (0.25 - 0.01 * (1 - 1e-6), 0.0, True),
    (0.25 + 0.01 * (1 + 1e-6), 0.0, False),   # boundary, outside
    (0.25 - 0.01 * (1 + 1e-6), 0.0, False),
    (0.30, 0.0, False),                       # free but far from 0.25
    (0.255, 0.01, False),                     # in contact
])
def test_free_profile_agrees(t0, rho_star, ok):
    assert cl.free_profile_agrees(t0, rho_star, 0.5) is ok


def test_free_profile_needs_the_pole_below_the_substrate():
    # a pole height of 0.25 is near the paper's but at or above l = 0.25 it is not free
    assert cl.free_profile_agrees(0.25, 0.0, 0.3)
    assert not cl.free_profile_agrees(0.25, 0.0, 0.25)
    assert not cl.free_profile_agrees(0.25, 0.0, 0.2)


@pytest.mark.parametrize("gmin,gmax,ok", [
    (0.0, 0.2, True),
    (-1e-10, 0.4, True),            # both boundaries, inside
    (-2e-10, 0.2, False),           # negative G
    (0.0, 0.4 * (1 + 1e-9), False),  # just above the axis
    (0.0, 0.6, False),
    (-0.1, 0.6, False),
])
def test_G_within_axis(gmin, gmax, ok):
    assert cl.G_within_axis(gmin, gmax, 0.4) is ok


@pytest.mark.parametrize("d,ok", [(0.0, True), (0.99e-12, True), (1e-12, False), (1e-3, False)])
def test_stretch_locked(d, ok):
    assert cl.stretch_locked(d) is ok


def jumps(l1=(0.0, 0.0), l2=(0.0, 0.0)):
    """An edge_jumps-shaped dict: name -> (value jump, slope jump, |slopes|)."""
    return {"lam1": (l1[0], l1[1], 1.0), "lam2": (l2[0], l2[1], 1.0)}


@pytest.mark.parametrize("j,ok", [
    (jumps(l1=(1e-6, 0.5), l2=(1e-9, 1e-5)), True),          # C0 lam1, C1 lam2, lam1' jumps
    (jumps(l1=(0.99e-4, 0.5), l2=(0.0, 0.99e-3)), True),     # boundaries, inside
    (jumps(l1=(1e-4, 0.5), l2=(0.0, 1e-5)), False),          # lam1 jump at the threshold
    (jumps(l1=(1e-6, 0.5), l2=(0.0, 1e-3)), False),          # lam2' jump at the threshold
    (jumps(l1=(0.1, 0.5), l2=(0.0, 1e-5)), False),           # lam1 jumps
    (jumps(l1=(1e-6, 0.5), l2=(0.0, 0.1)), False),           # lam2 not C1
    (jumps(l1=(1e-6, 1e-4), l2=(0.0, 1e-5)), False),         # lam1' jump only 10 x lam2'
    (jumps(l1=(1e-6, 1.01e-4), l2=(0.0, 1e-5)), True),
])
def test_inflation_edge_smoothness(j, ok):
    assert cl.inflation_edge_smoothness(j) is ok


@pytest.mark.parametrize("j,ok", [
    (jumps(l1=(0.2, 0.0), l2=(1e-8, 0.3)), True),            # lam1 jumps, lam2 C0 not C1
    (jumps(l1=(1.01e-2, 0.0), l2=(0.99e-4, 1.01e-2)), True),  # boundaries, inside
    (jumps(l1=(1e-2, 0.0), l2=(1e-8, 0.3)), False),          # lam1 jump at the threshold
    (jumps(l1=(0.2, 0.0), l2=(1e-4, 0.3)), False),           # lam2 jump at the threshold
    (jumps(l1=(0.2, 0.0), l2=(1e-8, 1e-2)), False),          # lam2' jump at the threshold
    (jumps(l1=(1e-5, 0.0), l2=(1e-8, 0.3)), False),          # lam1 continuous
    (jumps(l1=(0.2, 0.0), l2=(0.05, 0.3)), False),           # lam2 jumps
])
def test_deflation_edge_smoothness(j, ok):
    assert cl.deflation_edge_smoothness(j) is ok


@pytest.mark.parametrize("a1,f1,a2,f2,ok", [
    (0.52, 0.51, 0.53, 0.52, True),
    (0.52, 0.52, 0.53, 0.52, False),    # equal at beta = 1: not higher
    (0.52, 0.51, 0.51, 0.52, False),    # lower at beta = 2
    (0.50, 0.51, 0.51, 0.52, False),
])
def test_adhesive_indents_more(a1, f1, a2, f2, ok):
    vals = {(1, "adhesive"): a1, (1, "frictionless"): f1, (2, "adhesive"): a2,
            (2, "frictionless"): f2}
    assert cl.adhesive_indents_more(vals) is ok


@pytest.mark.parametrize("sigma,ok", [
    ([-3.0, -2.0, -1.0], True),             # compressive everywhere
    ([-3.0, -1.0, 0.5, 2.0], True),         # tensile from the edge inwards
    ([-3.0, -1.0, 0.0, 0.0], True),         # zero is not tensile (boundary)
    ([-3.0, -1.0, 0.0, 1e-12], True),       # the smallest tension, at the edge
    ([-3.0, 1e-12, -1.0, -0.5], False),     # tensile inside, compressive at the edge
    ([-3.0, 1.0, -1.0, 2.0], False),        # two tensile runs
    ([1.0, 2.0, 3.0], True),                # tensile over the whole zone
])
def test_tensile_from_edge(sigma, ok):
    assert cl.tensile_from_edge(np.array(sigma)) is ok


@pytest.mark.parametrize("g,ok", [(0.0, True), (0.99e-8, True), (1e-8, False), (1e-3, False)])
def test_G_vanishes(g, ok):
    assert cl.G_vanishes(g) is ok


def test_edge_jumps_measure_constructed_jumps():
    """lam1, lam2 cubic on each side of x* = 0.5 with prescribed jumps of value and slope."""
    x = np.linspace(0.0, 1.0, 41)
    xe = 0.5
    d = x - xe
    inside = x <= xe
    lam1 = np.where(inside, 1.2 + 0.3 * d + 0.2 * d**3, 1.25 + 0.7 * d - 0.1 * d**2)
    lam2 = np.where(inside, 1.1 + 0.4 * d + d**2, 1.1 + 0.9 * d)
    st = xr.Dataset({"lam1": ("x", lam1), "lam2": ("x", lam2), "x_star": xe}, coords={"x": x})
    j = cl.edge_jumps(st)
    assert j["lam1"][0] == pytest.approx(0.05, abs=1e-12)
    assert j["lam1"][1] == pytest.approx(0.4, abs=1e-10)
    assert j["lam2"][0] == pytest.approx(0.0, abs=1e-12)
    assert j["lam2"][1] == pytest.approx(0.5, abs=1e-10)
    assert cl.deflation_edge_smoothness(j) and not cl.inflation_edge_smoothness(j)


# --------------------------------------------------------------------------------------------
# rows end to end: synthetic run datasets through the row builders of paper_comparison


def rows_of(builder, runs):
    """The rows one builder of ``paper_comparison`` makes from ``runs`` (other builders need full
    run datasets)."""
    rows = []
    builder(runs, rows)
    return rows


def stretch_run(lam1_range, lam2_range, n_x=6):
    """A run with two listed states whose lam1, lam2 span the given ranges (kind 1 = listed)."""
    x = np.linspace(0.0, 1.0, n_x)
    l1 = np.linspace(*lam1_range, 2 * n_x).reshape(2, n_x)
    l2 = np.linspace(*lam2_range, 2 * n_x).reshape(2, n_x)
    return xr.Dataset({"lam1": (("step", "x"), l1), "lam2": (("step", "x"), l2),
                       "p": ("step", [1.0, 2.0]), "kind": ("step", [1, 1]),
                       "x_star": ("step", [0.0, 0.3]),
                       "sigma": (("step", "x"), np.zeros((2, n_x)))},
                      coords={"x": x, "step": [0, 1]})


def row(rows, where, paper=""):
    (r,) = [r for r in rows if r.where == where and paper in r.paper]
    return r


@pytest.mark.parametrize("lam1,lam2,verdict", [
    ((0.9, 1.5), (1.0, 1.2), "agrees"),
    ((0.8, 1.6), (0.8, 1.6), "agrees"),   # on the axis limits
    ((0.9, 1.7), (1.0, 1.2), "differs"),  # lam1 above the axis, lam2 inside
    ((0.9, 1.5), (0.7, 1.2), "differs"),  # lam2 below the axis
    ((0.7, 1.7), (1.0, 1.2), "differs"),
])
def test_stretch_axis_row(lam1, lam2, verdict):
    rows = rows_of(cl._rows_axes, {"fig07a": stretch_run(lam1, lam2)})
    assert row(rows, "Fig. 7a").verdict == verdict
    assert row(rows, "Fig. 8a").verdict == "n/a"  # missing runs are n/a, not agrees


def sigma_run(values, x_star=0.6):
    """Listed states with sigma on the contact zone x <= x_star set to ``values`` (and an outlier
    outside the zone, which must be ignored)."""
    x = np.linspace(0.0, 1.0, 11)
    inside = x <= x_star * (1 + 1e-12)
    sig = np.where(inside, np.interp(x, [0.0, x_star], values), 100.0)
    return xr.Dataset({"sigma": (("step", "x"), sig[None, :]), "p": ("step", [1.0]),
                       "kind": ("step", [1]), "x_star": ("step", [x_star]),
                       "X": ("x", x)}, coords={"x": x, "step": [0]},
                      attrs={"beta": 1.0})


@pytest.mark.parametrize("vals,verdict", [((-7.0, -1.0), "agrees"), ((-8.0, 0.0), "agrees"),
                                          ((-9.0, -1.0), "differs"), ((-7.0, 0.5), "differs")])
def test_contact_stress_axis_row(vals, verdict):
    rows = rows_of(cl._rows_axes, {"fig10a": sigma_run(vals)})
    assert row(rows, "Fig. 10a").verdict == verdict


@pytest.mark.parametrize("vals,verdict", [((-5.0, -1.0), "agrees"), ((-5.0, 3.0), "agrees"),
                                          ((2.0, -3.0), "differs")])
def test_tensile_contact_stress_row(vals, verdict):
    rows = rows_of(cl._rows_adhesive, {"fig10c": sigma_run(vals)})
    assert row(rows, "Fig. 10c", "turns tensile").verdict == verdict


def peel_run(G, rho, G_inf=0.0):
    """A peel sweep (long format) at one pressure above onset."""
    n = len(G)
    return xr.Dataset({"G": ("point", np.asarray(G, float)),
                       "rho_star": ("point", np.asarray(rho, float)),
                       "pressure": ("pressure", [1.2]), "q_rho_star": ("pressure", [0.3]),
                       "q_G": ("pressure", [min(G)]), "has_pulloff": ("pressure", [1]),
                       "above_onset": ("pressure", [1]), "G_at_inflation": ("pressure", [G_inf])},
                      coords={"point": np.arange(n)})


@pytest.mark.parametrize("G,verdict", [
    ([0.0, 0.1, 0.3], "agrees"),
    ([-1e-10, 0.2, 0.4], "agrees"),     # on both limits
    ([0.0, 0.2, 0.41], "differs"),      # above the axis
    ([-1e-3, 0.1, 0.3], "differs"),     # negative
])
def test_G_axis_row(G, verdict):
    rows = rows_of(cl._rows_axes, {"fig11a": peel_run(G, [0.1, 0.3, 0.5])})
    assert row(rows, "Fig. 11a").verdict == verdict


def test_G_axis_row_only_looks_at_rho_star_up_to_0_6():
    rows = rows_of(cl._rows_axes, {"fig11a": peel_run([0.0, 0.3, 5.0], [0.1, 0.5, 0.7])})
    assert row(rows, "Fig. 11a").verdict == "agrees"


@pytest.mark.parametrize("G_inf,verdict", [(0.0, "agrees"), (-0.99e-8, "agrees"),
                                           (1e-8, "differs"), (-1e-3, "differs")])
def test_G_zero_at_inflation_row(G_inf, verdict):
    rows = rows_of(cl._rows_peel, {"fig11a": peel_run([0.0, 0.1, 0.3], [0.1, 0.3, 0.5], G_inf)})
    assert row(rows, "Sec. 5.4 (fig11a)").verdict == verdict


def test_markdown_counts_the_verdicts():
    rows = [cl.Row("a", "p", "o", "agrees"), cl.Row("b", "p", "o", "differs"),
            cl.Row("c", "p", "o", "n/a"), cl.Row("d", "p", "o", "differs")]
    md = cl.to_markdown(rows)
    assert "1 agree, 2 differ, 1 not available." in md
    assert md.count("**differs**") == 2


# --------------------------------------------------------------------------------------------
# Fig. 6: the row from the runs (synthetic, then the real states by direct inflation)


def t0_run(t0_listed, p_listed, t0_other):
    """An inflation run whose state listed at ``p_listed`` has pole height ``t0_listed``; a path
    state at the same pressure and the end state carry ``t0_other`` (the row must pick the
    listed state, not the last one nor any state at that pressure)."""
    return xr.Dataset({"t0": ("step", [t0_other, t0_listed, t0_other]),
                       "p": ("step", [p_listed, p_listed, p_listed + 1.0]),
                       "kind": ("step", [0, 1, 0])}, coords={"step": [0, 1, 2]})


@pytest.mark.parametrize("adh, fric, verdict", [
    ((0.61, 0.62), (0.60, 0.61), "agrees"),   # adhesive higher at both beta
    ((0.60, 0.62), (0.61, 0.61), "differs"),  # lower at beta = 1
    ((0.61, 0.61), (0.60, 0.61), "differs"),  # equal at beta = 2
])
def test_fig6_row_compares_the_listed_pole_heights(adh, fric, verdict):
    """Panel b (p = 6): the verdict and the printed t0 - l come from the states listed at p = 6
    of the four runs; the other states (0.9, reversing every comparison) are ignored; panel a's
    runs are missing: n/a."""
    runs = {}
    for j, beta in enumerate((1, 2)):
        runs[f"fig06b_b{beta}_adhesive"] = t0_run(adh[j], 6.0, 0.5)
        runs[f"fig06b_b{beta}_frictionless"] = t0_run(fric[j], 6.0, 0.9)
    rows = rows_of(cl._rows_adhesive, runs)
    r = row(rows, "Fig. 6b (p = 6)")
    assert r.verdict == verdict
    assert r.ours == (f"beta=1: t0 - l adhesive {adh[0] - 0.5:.5f}, frictionless {fric[0] - 0.5:.5f}; "
                      f"beta=2: t0 - l adhesive {adh[1] - 0.5:.5f}, frictionless {fric[1] - 0.5:.5f}")
    assert row(rows, "Fig. 6a").verdict == "n/a"


def test_fig6b_verdict_from_direct_inflations():
    """The row built from real inflations at the Fig. 6b states (MR alpha = 0.1, k = 50,
    l = 0.5, p = 6): the verdict follows the sign of adhesive minus frictionless t0, taken here
    from the listed states (README: 0.10712 vs 0.10834 at beta = 1: differs)."""
    from dataclasses import replace

    from membrane_contact import Case, Settings, inflate

    settings = replace(Settings(), path_step=0.1)
    runs, t0 = {}, {}
    for beta in (1, 2):
        for c in ("frictionless", "adhesive"):
            ds = inflate(Case(0.1, beta, 50.0, 0.5, c, f"fig06b_b{beta}_{c}"), settings, [6.0])
            i = np.flatnonzero((ds["kind"].values == 1) & np.isclose(ds["p"].values, 6.0))
            t0[(beta, c)] = float(ds["t0"].values[i[0]])
            runs[f"fig06b_b{beta}_{c}"] = ds
    higher = all(t0[(b, "adhesive")] > t0[(b, "frictionless")] for b in (1, 2))
    assert not higher and t0[(1, "adhesive")] == pytest.approx(0.60712, abs=2e-5)
    r = row(rows_of(cl._rows_adhesive, runs), "Fig. 6b (p = 6)")
    assert r.verdict == "differs"
    assert f"adhesive {t0[(1, 'adhesive')] - 0.5:.5f}, frictionless " \
           f"{t0[(1, 'frictionless')] - 0.5:.5f}" in r.ours


# --------------------------------------------------------------------------------------------
# Figs. 3/4: the free first profile


def profile_run(t0_listed, rho_listed, p_first=0.409):
    """A run whose state listed at ``p_first`` has pole height ``t0_listed``; the flat start,
    a path state at the same pressure and the later listed state are far from eta = 0.25 or in
    contact (the row must pick the listed state at the first pressure)."""
    return xr.Dataset({"t0": ("step", [0.0, 0.30, t0_listed, 0.55]),
                       "rho_star": ("step", [0.0, 0.0, rho_listed, 0.4]),
                       "p": ("step", [0.0, p_first, p_first, 1.659]),
                       "kind": ("step", [3, 0, 1, 1])}, coords={"step": [0, 1, 2, 3]},
                      attrs={"p_onset": 1.2})


@pytest.mark.parametrize("t0, rho, verdict", [
    (0.252, 0.0, "agrees"),
    (0.235, 0.0, "differs"),  # 0.015 from the paper's 0.25
    (0.252, 0.1, "differs"),  # in contact
])
def test_free_profile_row_reads_the_listed_first_pressure(t0, rho, verdict):
    rows = rows_of(cl._rows_profiles, {"fig03a": profile_run(t0, rho)})
    r = row(rows, "Fig. 3a")
    assert r.verdict == verdict and r.ours.startswith(f"t0 = {t0:.4f}, no contact; onset at p = 1.2000")
    assert row(rows, "fig04b").verdict == "n/a"


def test_fig3a_first_profile_by_direct_inflation():
    """Fig. 3a's first pressure 0.409 (MR alpha = 0.1, beta = 1, k = 50, l = 0.5): a direct
    frictionless inflation has its pole within 0.01 of the paper's eta = 0.25 and below l, no
    contact; the row built from that run agrees, with the pole height printed."""
    from dataclasses import replace

    from membrane_contact import Case, Settings, inflate

    ds = inflate(Case(0.1, 1.0, 50.0, 0.5, "frictionless", "fig03a"),
                 replace(Settings(), path_step=0.1), [0.409, 1.659])
    i = np.flatnonzero((ds["kind"].values == 1) & np.isclose(ds["p"].values, 0.409))
    t0, rho = float(ds["t0"].values[i[0]]), float(ds["rho_star"].values[i[0]])
    assert abs(t0 - 0.25) < 0.01 and t0 < 0.5 and rho == 0.0
    r = row(rows_of(cl._rows_profiles, {"fig03a": ds}), "Fig. 3a")
    assert r.verdict == "agrees" and r.ours.startswith(f"t0 = {t0:.4f}, no contact")
