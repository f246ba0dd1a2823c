"""The study quantities (membrane_contact.quantities) against the public API called directly.

Every expected value here is computed by a route that shares no code with ``quantities.py``:
``contact_onset``, ``inflate`` of each contact model at the stated pressure and ``peel_sweep``
with the minimum of its ``G`` column, the state selected and the sign taken in the test itself
(``listed_at``, ``G_curve``). The definitions written out:

- ``p_onset``: the pressure at which the free membrane's pole reaches ``eta = l``;
- ``indentation_c = t0 - l`` of the listed state at ``p`` of an inflation with contact ``c``
  (the free membrane below the onset), ``indentation_excess = indentation_adhesive -
  indentation_frictionless``, ``rho_star_c`` its contact radius, ``sigma_peak_c`` the most
  compressive Winkler contact stress ``-k (eta - l)`` over the contact zone (eq. 26);
- ``relative_to: onset``: every pressure of the quantity is ``value * p_onset``;
- pull-off: the interior minimum of ``G(rho*)`` of one peel sweep at ``p`` after an adhesive
  inflation to ``p_inflate``;
- ``p_detach``: the deflation pressure at which ``min over rho* of G = w`` (for a curve with no
  interior minimum, the smallest ``G`` of the sweep, at one of its ends).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from membrane_contact import Case, Settings, contact_onset, inflate, peel_sweep
from membrane_contact.quantities import evaluate

SETTINGS = replace(Settings(), path_step=0.1)  # a study's path step (studies.task default)
FIG6 = dict(alpha=0.1, k=50.0, l=0.5)  # the paper's Fig. 6b states (MR), p = 6, beta = 1 and 2


def _quiet(*_):
    pass


def listed_at(ds, p):
    """The one state of an inflation dataset listed (kind 1) at pressure ``p``."""
    i = np.flatnonzero((ds["kind"].values == 1) & np.isclose(ds["p"].values, p, rtol=1e-9,
                                                             atol=0.0))
    assert i.size == 1, (p, ds["p"].values[ds["kind"].values == 1])
    return ds.isel(step=int(i[0]))


def G_curve(peel, p):
    """``(rho*, G)`` of the sweep at pressure ``p`` of a peel dataset, from its point columns."""
    sel = np.isclose(peel["p"].values, p, rtol=1e-12, atol=0.0)
    assert sel.any()
    return peel["rho_star"].values[sel], peel["G"].values[sel]


def direct_min_G(peel, p):
    """``(min G, interior)`` at ``p``: the smallest ``G`` of the sweep's extents, or the peel
    dataset's refined pull-off ``q_G`` where that smallest value is interior (``q_G`` then lies
    at most the grid's resolution below it)."""
    _, G = G_curve(peel, p)
    j = int(np.argmin(G))
    interior = 0 < j < G.size - 1
    i = int(np.argmin(np.abs(peel["pressure"].values - p)))
    assert bool(peel["has_pulloff"].values[i]) == interior
    if not interior:
        return float(G[j]), False
    qG = float(peel["q_G"].values[i])
    assert qG <= G[j] + 1e-12 and G[j] - qG < 0.02 * G[j]
    return qG, True


def point(**kw):
    return {**FIG6, "beta": 1.0, **kw}


def case(pt, contact):
    return Case(pt["alpha"], pt["beta"], pt["k"], pt["l"], contact, f"direct {contact}")


# ----------------------------------------------------------------------------------------------
# onset


def test_onset_is_where_the_free_pole_reaches_the_substrate():
    """``p_onset`` equals ``contact_onset`` of the point (at l = 0.4, not the default 0.5), and a
    free inflation listed there has its pole at ``eta = l``, below ``l`` 5 % earlier."""
    pt = point(beta=1.5, l=0.4)
    got = evaluate(pt, [{"name": "onset"}], SETTINGS, log=_quiet)
    p_on = contact_onset(case(pt, "none"), SETTINGS)
    assert got["p_onset"] == pytest.approx(p_on, rel=1e-12)
    free = inflate(case(pt, "none"), SETTINGS, [0.95 * p_on, p_on])
    assert float(listed_at(free, p_on)["t0"]) == pytest.approx(0.4, abs=1e-8)
    assert float(listed_at(free, 0.95 * p_on)["t0"]) < 0.4 - 1e-3


# ----------------------------------------------------------------------------------------------
# indentation


def _direct_indentation(pt, p, contact, p_on):
    """``(t0 - l, rho*, peak contact stress)`` at ``p`` from ``inflate`` of ``contact`` (the free
    membrane below the onset: no contact model applies there)."""
    ds = inflate(case(pt, contact if p > p_on else "none"), SETTINGS, [p])
    st = listed_at(ds, p)
    x, eta = st["x"].values, st["eta"].values
    zone = x <= float(st["x_star"]) * (1 + 1e-12) if float(st["rho_star"]) > 0 else x < 0
    # Winkler contact stress -k (eta - l) on the zone (eq. 26); 0 where nothing touches
    sigma_peak = float(np.min(-pt["k"] * (eta[zone] - pt["l"]), initial=0.0))
    return float(st["t0"]) - pt["l"], float(st["rho_star"]), sigma_peak


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_indentation_at_the_fig6_states_by_direct_inflation(beta):
    """At the paper's Fig. 6b states (MR, k = 50, l = 0.5, p = 6; both models in contact) the
    indentations, contact radii and peak stresses are those of direct inflations, and the excess
    is adhesive MINUS frictionless: negative (the adhesive pole indents less; README, 'The
    paper beside this reproduction': 0.10712 vs 0.10834 at beta = 1)."""
    pt = point(beta=beta)
    got = evaluate(pt, [{"name": "onset"}, {"name": "indentation", "p": 6.0}], SETTINGS,
                   log=_quiet)
    assert got["failures"] == [] and got["notes"] == []
    p_on = contact_onset(case(pt, "none"), SETTINGS)
    assert p_on < 6.0  # both in contact
    want = {c: _direct_indentation(pt, 6.0, c, p_on) for c in ("frictionless", "adhesive")}
    for c, (ind, rho, sig) in want.items():
        assert ind > 0 and rho > 0
        assert got[f"indentation_{c}"] == pytest.approx(ind, rel=1e-10)
        assert got[f"rho_star_{c}"] == pytest.approx(rho, rel=1e-10)
        assert got[f"sigma_peak_{c}"] == pytest.approx(sig, rel=1e-9)
    excess = want["adhesive"][0] - want["frictionless"][0]
    assert excess < -1e-4
    assert got["indentation_excess"] == pytest.approx(excess, rel=1e-9)
    if beta == 1.0:
        assert want["adhesive"][0] == pytest.approx(0.10712, abs=2e-5)
        assert want["frictionless"][0] == pytest.approx(0.10834, abs=2e-5)


def test_indentation_below_the_onset_is_the_free_pole():
    """Below the onset (beta = 2: onset ~4.9 > p = 3) both entries are the free membrane's
    ``t0 - l < 0``, no contact radius and no contact stress; the excess is 0."""
    pt = point(beta=2.0)
    got = evaluate(pt, [{"name": "indentation", "p": 3.0}, {"name": "onset"}], SETTINGS,
                   log=_quiet)
    free = listed_at(inflate(case(pt, "none"), SETTINGS, [3.0]), 3.0)
    assert got["p_onset"] > 3.0
    for c in ("frictionless", "adhesive"):
        assert got[f"indentation_{c}"] == pytest.approx(float(free["t0"]) - 0.5, rel=1e-10)
        assert got[f"indentation_{c}"] < -0.01
        assert got[f"rho_star_{c}"] == 0.0 and got[f"sigma_peak_{c}"] == 0.0
    assert got["indentation_excess"] == 0.0


# ----------------------------------------------------------------------------------------------
# relative_to: onset


def test_relative_pressures_are_multiples_of_the_onset():
    """With ``relative_to: onset`` every pressure is ``value * p_onset`` (factors 1.5, 2 and 0.7
    at a point whose onset is 2.03, not 1): the indentation state at 1.5 p_onset and the pull-off
    point at 0.7 p_onset after inflating to 2 p_onset, both by direct calls."""
    pt = point()
    qs = [{"name": "indentation", "relative_to": "onset", "p": 1.5},
          {"name": "pulloff", "relative_to": "onset", "p_inflate": 2.0, "p": 0.7,
           "n_extent": 12}]
    got = evaluate(pt, qs, SETTINGS, log=_quiet)
    assert got["failures"] == []
    p_on = contact_onset(case(pt, "none"), SETTINGS)
    assert abs(p_on - 1.0) > 0.5
    assert got["p_indentation"] == pytest.approx(1.5 * p_on, rel=1e-12)
    for c in ("frictionless", "adhesive"):
        ind = _direct_indentation(pt, 1.5 * p_on, c, p_on)[0]
        assert got[f"indentation_{c}"] == pytest.approx(ind, rel=1e-10)
    assert got["p_pulloff"] == pytest.approx(0.7 * p_on, rel=1e-12)
    parent = inflate(case(pt, "adhesive"), SETTINGS, [2.0 * p_on])
    assert float(parent.attrs["p_end"]) == pytest.approx(2.0 * p_on, rel=1e-12)
    peel = peel_sweep(parent, SETTINGS, [0.7 * p_on], 12)
    G, interior = direct_min_G(peel, 0.7 * p_on)
    assert interior and got["has_pulloff"] == 1.0
    assert got["G_q"] == pytest.approx(G, rel=1e-9)


# ----------------------------------------------------------------------------------------------
# pull-off


def test_pulloff_is_the_interior_minimum_of_a_direct_sweep_or_a_note():
    """Below the onset the quantity is the interior minimum of ``G`` of a direct sweep (its
    rho* between the neighbours of the smallest grid value); above it the curve starts at
    ``G = 0`` (the inflation's own extent): no interior minimum, NaN and a note."""
    pt = point()
    p_on = contact_onset(case(pt, "none"), SETTINGS)
    parent = inflate(case(pt, "adhesive"), SETTINGS, [2.0 * p_on])
    lo, hi = 0.5 * p_on, 1.3 * p_on
    peel = peel_sweep(parent, SETTINGS, [lo, hi], 12)
    for p, want_interior in ((lo, True), (hi, False)):
        got = evaluate(pt, [{"name": "pulloff", "p_inflate": 2.0 * p_on, "p": p,
                             "n_extent": 12}], SETTINGS, log=_quiet)
        G, interior = direct_min_G(peel, p)
        assert interior is want_interior and got["has_pulloff"] == float(interior)
        if interior:
            rho, Gc = G_curve(peel, p)
            j = int(np.argmin(Gc))
            assert got["G_q"] == pytest.approx(G, rel=1e-9) and got["notes"] == []
            i = int(np.argmin(np.abs(peel["pressure"].values - p)))
            assert got["rho_star_q"] == pytest.approx(float(peel["q_rho_star"].values[i]),
                                                      rel=1e-9)
            assert min(rho[j - 1], rho[j + 1]) < got["rho_star_q"] < max(rho[j - 1], rho[j + 1])
        else:
            assert G == pytest.approx(0.0, abs=1e-8)  # the end at the inflation's extent
            assert math.isnan(got["G_q"]) and math.isnan(got["rho_star_q"])
            assert got["notes"] and "no interior minimum" in got["notes"][0]


# ----------------------------------------------------------------------------------------------
# detachment


@pytest.fixture(scope="module")
def fig6_parent():
    """The adhesive inflation to 2 p_onset (beta = 1) every detachment test starts from."""
    pt = point()
    p_on = contact_onset(case(pt, "none"), SETTINGS)
    return pt, p_on, inflate(case(pt, "adhesive"), SETTINGS, [2.0 * p_on])


def _detachment(pt, w, pressures, n_extent=12):
    return evaluate(pt, [{"name": "detachment", "relative_to": "onset", "w": w,
                          "p_inflate": 2.0, "pressures": pressures, "n_extent": n_extent}],
                    SETTINGS, log=_quiet)


def test_detachment_pressure_is_where_a_direct_sweep_has_min_G_equal_w(fig6_parent):
    """w = 0.1 on pressures 0.5-1.9 p_onset, a grid whose upper part (above the onset) has
    curves with their minimum at an end (G = 0): at the reported p_detach a direct sweep has
    min G = w (Brent's tolerance 1e-6 in p), 3 % below it min G > w (spontaneous detachment)
    and 3 % above it min G < w."""
    pt, p_on, parent = fig6_parent
    w = 0.1
    got = _detachment(pt, w, {"start": 0.5, "stop": 1.9, "num": 8})
    assert got["failures"] == [] and got["notes"] == []
    pc = got["p_detach"]
    assert 0.5 * p_on < pc < p_on
    peel = peel_sweep(parent, SETTINGS, [0.97 * pc, pc, 1.03 * pc], 12)
    G, interior = direct_min_G(peel, pc)
    assert interior and G == pytest.approx(w, abs=1e-5)
    assert direct_min_G(peel, 0.97 * pc)[0] > w > direct_min_G(peel, 1.03 * pc)[0]
    rho, Gc = G_curve(peel, pc)
    j = int(np.argmin(Gc))
    assert min(rho[j - 1], rho[j + 1]) < got["rho_star_detach"] < max(rho[j - 1], rho[j + 1])
    i = int(np.argmin(np.abs(peel["pressure"].values - pc)))
    assert got["rho_star_detach"] == pytest.approx(float(peel["q_rho_star"].values[i]), rel=1e-6)


def test_detachment_on_curves_with_their_minimum_at_an_end(fig6_parent):
    """Above the onset every curve has its minimum at its first extent (G = 0 at the inflation's
    own contact radius) and its maximum at the held end, which here crosses w = 0.05: min G
    stays below w, so there is no p_detach and the note says so."""
    pt, p_on, parent = fig6_parent
    rel = [1.1, 1.3, 1.5, 1.7]
    peel = peel_sweep(parent, SETTINGS, [r * p_on for r in rel], 12)
    maxima = []
    for r in rel:
        _, Gc = G_curve(peel, r * p_on)
        assert int(np.argmin(Gc)) in (0, Gc.size - 1)
        assert direct_min_G(peel, r * p_on)[0] < 1e-8
        maxima.append(Gc.max())
    assert max(maxima) > 0.05 > min(maxima)  # the maxima would cross w
    got = _detachment(pt, 0.05, rel)
    assert math.isnan(got["p_detach"]) and math.isnan(got["rho_star_detach"])
    assert got["notes"] == [f"min G stays below w=0.05 for p in [{1.1 * p_on:.4g}, "
                            f"{1.7 * p_on:.4g}]"]


@pytest.mark.parametrize("w, side", [(1.0, "below"), (0.01, "above")])
def test_detachment_note_names_the_side_of_w(fig6_parent, w, side):
    """No crossing on 0.3-0.8 p_onset (interior minima 0.13-0.38): w = 1 lies above every
    min G (the note: 'stays below'), w = 0.01 below every one ('stays above')."""
    pt, p_on, parent = fig6_parent
    rel = [0.3, 0.55, 0.8]
    peel = peel_sweep(parent, SETTINGS, [r * p_on for r in rel], 12)
    mins = [direct_min_G(peel, r * p_on)[0] for r in rel]
    assert all((g < w) == (side == "below") for g in mins), mins
    got = _detachment(pt, w, rel)
    assert math.isnan(got["p_detach"])
    assert got["notes"] == [f"min G stays {side} w={w:g} for p in [{0.3 * p_on:.4g}, "
                            f"{0.8 * p_on:.4g}]"]
