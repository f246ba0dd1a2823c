"""Every figure, drawn from REAL run datasets (the workflow run once in a copy), shows its data.

One session fixture (conftest ``built_workflow``) runs the figure targets of the workflow in a
temporary copy of the repository (``test_workflow.copy_workflow``); the tests then redraw each
figure from those datasets with the copy's config and read the drawn lines back:

- every axes carries data, and nearly all finite points of every curve lie inside the view (an
  empty panel - a curve above a fixed axis, or an edited ``ylim`` - fails);
- the drawn data are the datasets' values (rebuilt here from the dataset arrays);
- the paper comparison's axis rows come from the same rule and the same data as the figures.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from membrane_contact import analysis, claims, datasets, plotting
from membrane_contact import config as C

FIGS = [f"fig{i:02d}" for i in range(1, 13)]
INSIDE_MIN = 0.9  # "nearly all" of a curve's finite points inside the view

# every test here reads the session's built workflow: one xdist worker for all of them
pytestmark = pytest.mark.xdist_group("built_workflow")


@pytest.fixture(scope="session")
def real(built_workflow):
    """``(cfg, runs)``: the copy's config and every run dataset of the figure targets."""
    wf = built_workflow
    runs = {p.stem: datasets.read(p) for p in sorted((wf / "results" / "runs").glob("*/*/*.nc"))}
    cfg = C.load(wf / "config" / "config.yaml")
    return cfg, runs


def _draw(real, fig):
    cfg, runs = real
    spec = C.figure_spec(cfg, fig)
    return spec, plotting.make_figure(spec, runs)


def _panel_letters(spec, f):
    """Panel letter of each axes (fig01 draws four schematic axes from two panels)."""
    letters = list(spec["panels"])
    return letters if len(letters) == len(f.axes) else list("abcdefgh"[:len(f.axes)])


def _data_lines(ax):
    """Lines in data coordinates (not the reference lines of axhline / axvline)."""
    return [ln for ln in ax.lines if ln.get_transform() == ax.transData]


def _finite_xy(ln):
    x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
    m = np.isfinite(x) & np.isfinite(y)
    return x[m], y[m]


@pytest.mark.slow
@pytest.mark.parametrize("fig", FIGS)
def test_every_panel_shows_its_data(real, fig):
    spec, f = _draw(real, fig)
    try:
        for ax, letter in zip(f.axes, _panel_letters(spec, f)):
            lines = [ln for ln in _data_lines(ax) if _finite_xy(ln)[0].size]
            assert lines, f"{fig} panel ({letter}) has no data"
            (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
            ex, ey = 1e-9 * (x1 - x0), 1e-9 * (y1 - y0)
            for ln in lines:
                x, y = _finite_xy(ln)
                inside = (x >= x0 - ex) & (x <= x1 + ex) & (y >= y0 - ey) & (y <= y1 + ey)
                assert inside.mean() >= INSIDE_MIN, (
                    f"{fig} panel ({letter}): curve {ln.get_label()!r} has {inside.sum()} of "
                    f"{x.size} points inside the view x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g} "
                    f"(its data: x {x.min():.3g} .. {x.max():.3g}, y {y.min():.3g} .. "
                    f"{y.max():.3g})")
    finally:
        plt.close(f)


# ----------------------------------------------------------------------------------------------
# the drawn data are the datasets' values


def _listed(ds, pressures):
    sel = ds.isel(step=np.flatnonzero(ds["kind"].values == 1))
    return [sel.isel(step=int(np.flatnonzero(np.isclose(sel["p"].values, p, rtol=1e-4))[0]))
            for p in pressures]


def _sigma_expected(st, ds):
    """The contact stress from the dataset: nodes inside the zone, then the edge value."""
    x, xs = st["x"].values, float(st["x_star"])
    k, l, beta = (float(ds.attrs[a]) for a in ("k", "l", "beta"))
    inner = x < xs * (1 - 1e-12)
    return (np.append(beta * x[inner], beta * xs),
            np.append(-k * (st["eta"].values[inner] - l), -k * (float(st["eta_star"]) - l)))


def _expected(fig, spec, runs):
    """``{letter: [(x, y), ...]}`` of the curves each panel must draw, from the datasets."""
    out = {}
    for letter, panel in spec["panels"].items():
        cur = out.setdefault(letter, [])
        if fig == "fig06":
            for cv in panel["curves"]:
                st = _listed(runs[cv["run"]], panel["pressures"])[0]
                cur.append((st["rho"].values, st["eta"].values))
            continue
        ds = runs[panel["run"]]
        if fig in ("fig03", "fig04", "fig05"):
            for i in analysis.material_points(ds):
                cur.append((ds["rho"].values[:, i], ds["eta"].values[:, i]))
            for st in _listed(ds, panel["pressures"]):
                cur.append((st["rho"].values, st["eta"].values))
                if fig == "fig05":
                    cur.append((np.array([float(st["rho_star"])]),
                                np.array([float(st["eta_star"])])))
        elif (fig, letter) == ("fig07", "b"):
            keep = ds["p"].values > 0
            cur.append((ds["p"].values[keep], None))  # X_iso: a derived quantity, x only
        elif fig in ("fig07", "fig08", "fig09"):
            names = {"fig07": ("lam1", "lam2")}.get(fig, ("lam1",) if letter == "a" else ("lam2",))
            for st in _listed(ds, panel["pressures"]):
                cur += [(ds["X"].values, st[nm].values) for nm in names]
        elif fig == "fig10":
            for st in _listed(ds, panel["pressures"]):
                if float(st["x_star"]) > 0:
                    cur.append(_sigma_expected(st, ds))
        elif fig in ("fig11", "fig12"):
            for p in ds["pressure"].values:
                m = ds["p"].values == p
                o = np.argsort(ds["rho_star"].values[m])
                cur.append((ds["rho_star"].values[m][o], ds["G"].values[m][o]))
            for j in np.flatnonzero(ds["has_pulloff"].values == 1):
                cur.append((np.array([ds["q_rho_star"].values[j]]),
                            np.array([ds["q_G"].values[j]])))
    return out


def _matches(ln, x, y):
    lx, ly = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
    return lx.shape == x.shape and np.allclose(lx, x, rtol=1e-12, atol=1e-14) and (
        y is None or np.allclose(ly, y, rtol=1e-12, atol=1e-14))


@pytest.mark.slow
@pytest.mark.parametrize("fig", [f for f in FIGS if f not in ("fig01", "fig02")])
def test_drawn_data_are_the_datasets(real, fig):
    cfg, runs = real
    spec, f = _draw(real, fig)
    try:
        expected = _expected(fig, spec, runs)
        for ax, letter in zip(f.axes, spec["panels"]):
            lines = _data_lines(ax)
            for k, (x, y) in enumerate(expected[letter]):
                assert any(_matches(ln, x, y) for ln in lines), \
                    f"{fig} panel ({letter}): expected curve {k} (x {x.min():.3g} .. " \
                    f"{x.max():.3g}) is not drawn"
            for ln in lines:  # and nothing else is drawn as data
                assert any(_matches(ln, x, y) for x, y in expected[letter]) or \
                    (fig, letter) == ("fig07", "b"), \
                    f"{fig} panel ({letter}): drawn line {ln.get_label()!r} is no dataset curve"
    finally:
        plt.close(f)


# ----------------------------------------------------------------------------------------------
# the contact-stress curves end at the contact edge; the paper comparison uses the same rule


@pytest.mark.slow
def test_contact_stress_ends_at_the_edge(real):
    cfg, runs = real
    for run in ("fig10a", "fig10b", "fig10c"):
        ds = runs[run]
        sel = datasets.listed(ds)
        for i in range(sel.sizes["step"]):
            st = sel.isel(step=i)
            X, sg = analysis.contact_stress(st)
            xs = float(st["x_star"])
            assert X[-1] == pytest.approx(float(ds.attrs["beta"]) * xs, rel=1e-12)
            if ds.attrs["stage"] == "inflation":  # the membrane meets the substrate at eta = l
                assert abs(sg[-1]) < 1e-8, (run, float(st["p"]), sg[-1])
            else:  # a locked edge: eta(x*) from the solve agrees with the contact-side nodes
                x = st["x"].values
                idx = np.flatnonzero(x <= xs)[-5:]
                c = np.polyfit(x[idx] - xs, st["eta"].values[idx], 4)
                assert float(st["eta_star"]) == pytest.approx(c[-1], abs=1e-6)
        if ds.attrs["stage"] == "deflation":  # deflated far enough, the edge is tensile
            assert analysis.contact_stress(sel.isel(step=-1))[1][-1] > 0


@pytest.mark.slow
@pytest.mark.parametrize("fig", [f"fig{i:02d}" for i in range(3, 13)])
def test_comparison_views_are_the_figure_views(real, fig):
    cfg, runs = real
    spec, f = _draw(real, fig)
    try:
        for ax, letter in zip(f.axes, spec["panels"]):
            vx, vy = claims.panel_views(runs, fig, letter)
            panel = spec["panels"][letter]
            if "xlim" not in panel:
                assert ax.get_xlim() == pytest.approx((vx.lo, vx.hi)), (fig, letter)
            if "ylim" not in panel:
                assert ax.get_ylim() == pytest.approx((vy.lo, vy.hi)), (fig, letter)
    finally:
        plt.close(f)


@pytest.mark.slow
def test_comparison_rows_of_fitted_axes_and_fig12b(real):
    cfg, runs = real
    rows = claims.paper_comparison(runs)
    axis_rows = {r.where for r in rows if " axis)" in r.where}
    fitted = set()
    for fig, letter in claims.PANEL_CURVES:
        names = claims.AXIS_NAMES.get((fig, letter), claims.AXIS_NAMES[fig])
        for nm, v in zip(names, claims.panel_views(runs, fig, letter)):
            if v.fitted:
                fitted.add(f"Fig. {int(fig[3:])}{letter} ({nm} axis)")
    assert axis_rows == fitted
    # Fig 12b as drawn (MR, beta = 2) leaves the printed G axis; Fig 11a (NH, beta = 1) fits it
    assert "Fig. 12b (G axis)" in axis_rows
    (row,) = [r for r in rows if r.where == "Fig. 12b (reading)"]
    g12 = runs["fig12b"]["G"].values
    g11 = runs["fig11a"]["G"].values[runs["fig11a"]["rho_star"].values <= 0.6]
    assert g12.min() > 0.4 and g11.max() <= 0.4
    assert "fits only beta = 1" in row.ours and f"{g12.min():.3g}" in row.ours
    assert f"{g11.max():.3g}" in row.ours and row.verdict == "differs"


@pytest.mark.slow
def test_peel_curves_span_the_printed_rho_axis(real):
    """Figs 11, 12: the sweeps start from inflations whose contact radius passes rho* = 0.6."""
    cfg, runs = real
    for run in ("fig11a", "fig11b", "fig12a", "fig12b"):
        ds = runs[run]
        for p in ds["pressure"].values:
            assert ds["rho_star"].values[ds["p"].values == p].max() >= 0.6, (run, p)
