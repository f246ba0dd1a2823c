"""Plotting functions return figures from small synthetic datasets (no solving)."""
from pathlib import Path

import matplotlib
import numpy as np
import pytest
import xarray as xr

from membrane_contact import analysis, plotting
from membrane_contact import config as C

ROOT = Path(__file__).resolve().parents[1]
CFG = C.load(ROOT / "config" / "config.yaml")


def _profile_ds(pressures, beta=1.0, l=0.5, contact="frictionless", stage="inflation", n=20,
                path_steps=6):
    """A synthetic run: spherical-cap-like profiles, one listed state per pressure."""
    x = np.linspace(0.0, 1.0 / beta, n + 1)
    X = beta * x
    ps = sorted(set(np.linspace(0, max(pressures), path_steps)) | set(pressures))
    if stage == "deflation":
        ps = ps[::-1]
    p = np.array(ps, dtype=float)
    h = 0.1 * p
    rho = X[None, :] * (1 + 0.05 * h[:, None] * (1 - X[None, :] ** 2))
    eta = h[:, None] * (1 - X[None, :] ** 2)
    lam2 = np.where(x[None, :] > 0, rho / np.where(x > 0, x, 1)[None, :], beta * (1 + 0.05 * h[:, None]))
    lam1 = lam2 + 0.01 * h[:, None] * X[None, :] ** 2
    sigma = -50 * np.clip(eta - l, 0, None)
    rs = np.where(h > l, np.sqrt(np.clip(1 - l / np.where(h > 0, h, 1), 0, 1)), 0.0)
    kind = np.array([1 if q in pressures else 0 for q in p], dtype=np.int8)
    dims = ("step", "x")
    return xr.Dataset(
        {"p": ("step", p), "t0": ("step", h), "lam0": ("step", lam2[:, 0]),
         "rho_star": ("step", rs), "x_star": ("step", rs / beta), "kind": ("step", kind),
         "rho": (dims, rho), "eta": (dims, eta), "lam1": (dims, lam1), "lam2": (dims, lam2),
         "t1": (dims, lam1), "t2": (dims, lam2), "sigma": (dims, sigma)},
        coords={"step": np.arange(p.size), "x": x, "X": ("x", X)},
        attrs={"alpha": 0.1, "beta": beta, "k": 50.0, "l": l, "contact": contact,
               "stage": stage, "p_onset": 5.0, "run": "synthetic"})


def _peel_ds(pressures, n=12):
    pts_p, rs, G = [], [], []
    for p in pressures:
        r = np.linspace(0.05, 0.5, n)
        pts_p += [p] * n
        rs += list(r)
        G += list(0.1 / p + (r - 0.25) ** 2)
    q_r = [0.25] * len(pressures)
    return xr.Dataset(
        {"p": ("point", np.array(pts_p)), "rho_star": ("point", np.array(rs)),
         "x_star": ("point", np.array(rs)), "G": ("point", np.array(G)),
         "Pi": ("point", np.zeros(len(G))),
         "q_rho_star": ("pressure", np.array(q_r)),
         "q_G": ("pressure", np.array([0.1 / p for p in pressures])),
         "has_pulloff": ("pressure", np.array([1, 0] * len(pressures), dtype=np.int8)[:len(pressures)])},
        coords={"pressure": np.array(pressures, dtype=float)},
        attrs={"alpha": 0.1, "beta": 1.0, "k": 50.0, "l": 0.5, "stage": "peel"})


def _synthetic_runs(fig):
    spec = C.figure_spec(CFG, fig)
    runs = {}
    for panel in spec["panels"].values():
        for item in panel.get("curves") or [panel]:
            pressures = panel["pressures"]
            if panel["stage"] == "peel":
                runs[item["run"]] = _peel_ds(pressures)
            else:
                ps = pressures or [panel.get("p_end", 1.0)]
                runs[item["run"]] = _profile_ds(ps, beta=item["beta"], stage=panel["stage"],
                                                contact=item["contact"])
    return spec, runs


@pytest.mark.parametrize("fig", [f"fig{i:02d}" for i in range(1, 13)])
def test_every_figure_draws(fig, tmp_path):
    spec, runs = _synthetic_runs(fig)
    f = plotting.make_figure(spec, runs)
    assert isinstance(f, matplotlib.figure.Figure)
    assert len(f.axes) >= 1
    plotting.save(f, [tmp_path / f"{fig}.pdf", tmp_path / f"{fig}.png"])
    assert (tmp_path / f"{fig}.png").stat().st_size > 1000


def test_style_is_package_data():
    assert plotting.STYLE.name == "paper.mplstyle" and plotting.STYLE.is_file()


def test_x_iso_interpolates():
    X = np.linspace(0, 1, 11)
    lam1 = 1 + 1e-3 * X ** 2
    lam2 = np.ones_like(X)
    # |lam1 - lam2| = 1e-3 X^2 reaches 1e-4 at X = sqrt(0.1) ~ 0.316; linear between 0.3 and 0.4
    xi = analysis.x_iso(X, lam1, lam2)
    assert 0.3 < xi < 0.4
    assert xi == pytest.approx(0.3 + (1e-4 - 0.9e-4) / (1.6e-4 - 0.9e-4) * 0.1)
    assert analysis.x_iso(X, lam2, lam2) == 1.0


def test_peel_curves_pulloff():
    curves = analysis.peel_curves(_peel_ds([1.2, 1.4]))
    assert [c["p"] for c in curves] == [1.2, 1.4]
    assert curves[0]["q"] is not None and curves[1]["q"] is None


def test_fig03_from_computed_frictionless_run():
    from membrane_contact import Case, Settings, inflate

    ds = inflate(Case(0.1, 1.0, 50.0, 0.5, "frictionless", "fig03a"), Settings(n=40),
                 [0.409, 4.83], log=lambda m: None)
    spec = C.figure_spec(CFG, "fig03")
    spec["panels"] = {"a": {**spec["panels"]["a"], "pressures": [0.409, 4.83]}}
    f = plotting.fig03({"fig03a": ds}, spec)
    assert isinstance(f, matplotlib.figure.Figure)
    matplotlib.pyplot.close(f)


# ----------------------------------------------------------------------------------------------
# the axis rule, the contact-stress edge, and the comparison rows drawn from them


def test_view_range_rule():
    printed = (-6.0, 0.0)
    # data filling most of the printed range: the printed range
    v = analysis.view_range(printed, [np.linspace(-5.0, 0.0, 50)])
    assert not v.fitted and (v.lo, v.hi) == printed
    # less than half of it (Fig 10b: -2.9 on -6 .. 0): our data whole, with a margin
    v = analysis.view_range(printed, [np.linspace(-2.9, 0.0, 50)])
    assert v.fitted and -3.5 < v.lo < -2.9 and "48.3 %" in v.reason
    assert v.hi == 0.0  # the margin stops at the printed end the data do not pass
    # data leaving it (Fig 12b: G 0.57 .. 3.9 on 0 .. 0.4): our data whole
    v = analysis.view_range((0.0, 0.4), [np.linspace(0.57, 3.9, 40)])
    assert v.fitted and 0.0 < v.lo < 0.57 and v.hi > 3.9 and "leave" in v.reason
    # a few points of one curve beyond the range (Fig 7b near p = 0) keep the printed range
    c = np.concatenate([np.linspace(0.05, 0.3, 98), [0.9, 1.0]])
    assert not analysis.view_range((0.0, 0.35), [c]).fitted
    # ... but not when they are more than a few per cent of it
    c = np.concatenate([np.linspace(0.05, 0.3, 80), np.linspace(0.5, 1.0, 20)])
    assert analysis.view_range((0.0, 0.35), [c]).fitted
    # points just past an end (within 2 % of the span) count as inside
    assert not analysis.view_range((0.0, 0.6), [np.linspace(0.0, 0.61, 40)]).fitted
    # no printed range: the data
    v = analysis.view_range(None, [np.array([1.0, 2.0])])
    assert v.fitted and v.lo < 1.0 < 2.0 < v.hi


def test_contact_stress_ends_at_the_edge_value():
    ds = _profile_ds([6.0, 8.0], stage="deflation", contact="adhesive")
    st = datasets_listed_last(ds)
    xs = float(st["x_star"])
    assert xs > 0
    # a locked edge below l: the edge value is -k (eta(x*) - l) > 0 (tensile)
    st = st.assign(eta_star=0.48)
    X, sg = analysis.contact_stress(st)
    assert X[-1] == pytest.approx(xs) and sg[-1] == pytest.approx(-50 * (0.48 - 0.5))
    assert np.all(X[:-1] < xs) and X.size == np.count_nonzero(st["x"].values < xs) + 1
    np.testing.assert_array_equal(sg[:-1], st["sigma"].values[st["x"].values < xs])
    # before contact: nothing
    free = st.assign(x_star=0.0)
    assert analysis.contact_stress(free)[0].size == 0


def datasets_listed_last(ds):
    from membrane_contact import datasets

    sel = datasets.listed(ds)
    return sel.isel(step=sel.sizes["step"] - 1)


def _peel_runs(g12_scale):
    runs = {}
    for run, alpha, beta, scale in (("fig11a", 0.0, 1.0, 1.0), ("fig11b", 0.1, 1.0, 1.5),
                                    ("fig12b", 0.1, 2.0, g12_scale)):
        ds = _peel_ds([1.2, 1.4, 1.6, 2.2, 2.4])
        ds["G"] = ds["G"] * scale
        ds["q_G"] = ds["q_G"] * scale
        zero = ("pressure", np.zeros(ds.sizes["pressure"]))
        runs[run] = ds.assign(above_onset=zero, G_at_inflation=zero).assign_attrs(alpha=alpha,
                                                                                   beta=beta)
    return runs


def test_fig12b_reading_row():
    from membrane_contact import claims

    # beta = 2 far above the printed G axis, beta = 1 inside it: only beta = 1 fits
    runs = _peel_runs(20.0)
    (row,) = [r for r in claims.paper_comparison(runs) if r.where == "Fig. 12b (reading)"]
    g = runs["fig12b"]["G"].values
    assert row.verdict == "differs" and "fits only beta = 1" in row.ours
    assert f"G {g.min():.3g} .. {g.max():.3g}" in row.ours and "outside 0 .. 0.4" in row.ours
    g11 = runs["fig11a"]["G"].values
    assert f"G {g11.min():.3g} .. {g11.max():.3g}, inside 0 .. 0.4" in row.ours
    assert "same pressures" in row.ours
    # the fitted G axis of Fig 12b gets its row with both ranges
    (ax_row,) = [r for r in claims.paper_comparison(runs) if r.where == "Fig. 12b (G axis)"]
    assert "printed 0 .. 0.4" in ax_row.paper and "the figure shows" in ax_row.ours
    # a beta = 2 run inside the printed axis: agrees, no such statement
    runs = _peel_runs(2.5)  # G 0.10 .. 0.37: fills the printed 0 .. 0.4
    (row,) = [r for r in claims.paper_comparison(runs) if r.where == "Fig. 12b (reading)"]
    assert row.verdict == "agrees" and "only" not in row.ours
    assert not [r for r in claims.paper_comparison(runs) if r.where == "Fig. 12b (G axis)"]
    # no run: n/a
    (row,) = [r for r in claims.paper_comparison({}) if r.where == "Fig. 12b (reading)"]
    assert row.verdict == "n/a"


def test_axis_rows_follow_the_rule():
    from membrane_contact import claims

    ds = _profile_ds([5.5, 6.5], contact="adhesive")
    ds["eta_star"] = ("step", np.where(ds["x_star"].values > 0, 0.5, 0.0))
    ds = ds.assign_attrs(k=50.0)
    sig = [analysis.contact_stress(st) for st in analysis.listed_states(ds)]
    vals = np.concatenate([s for _, s in sig if s.size])
    rows = [r for r in claims.paper_comparison({"fig10b": ds}) if r.where.startswith("Fig. 10b (")]
    v = analysis.view_range((-6, 0), [vals])
    assert v.fitted  # the synthetic stresses fill less than half of -6 .. 0
    (row,) = [r for r in rows if r.where == "Fig. 10b (sigma axis)"]
    assert "printed -6 .. 0" in row.paper and row.verdict == "differs"
    assert f"{vals.min():.3g} .. {vals.max():.3g}" in row.ours
    assert f"shows {v.lo:.3g} .. {v.hi:.3g}" in row.ours


def test_study_map_marks_a_flag_and_scales_a_value():
    """A yes/no study variable (has_pulloff) is drawn in two marked classes with a no/yes key;
    a value (G_q) on a colour scale over its range."""
    import xarray as xr

    from membrane_contact.plotting.studies import study_figure

    beta, k = [1.0, 2.0, 3.0], [10.0, 100.0, float("inf")]
    flag = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0]])
    G = np.array([[0.05, 0.1, np.nan], [0.2, np.nan, 0.3], [0.4, 0.5, 0.6]])
    ds = xr.Dataset({"has_pulloff": (("beta", "k"), flag), "G_q": (("beta", "k"), G),
                     "status": (("beta", "k"), np.where(np.isnan(G), 1, 0).astype(np.int8))},
                    coords={"beta": beta, "k": k})
    fig = study_figure(ds)
    keys = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    labels = [[t.get_text() for t in ax.get_yticklabels()] for ax in keys]
    assert ["no", "yes"] in labels
    value_key = [lb for lb in labels if lb != ["no", "yes"]]
    assert len(value_key) == 1 and "no" not in value_key[0]
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_study_map_cells_hold_the_dataset_values_in_place():
    """The colour of cell (k_i, beta_j) of a study map is the dataset's value at (beta_j, k_i),
    read back from the drawn mesh (asymmetric values on a square grid, so a transposed or
    flipped map fails); the failed point is crossed and the missing one hatched in their own
    cells, and the tick labels name the grid values (inf for the rigid column)."""
    import matplotlib.pyplot as plt
    import xarray as xr
    from matplotlib.collections import QuadMesh
    from matplotlib.patches import Rectangle

    from membrane_contact.plotting.studies import study_figure

    beta, k = [1.0, 2.0, 3.0], [10.0, 100.0, float("inf")]
    G = np.array([[0.1, 0.2, 0.3], [np.nan, 0.5, 0.6], [0.7, 0.8, np.nan]])
    status = np.array([[0, 0, 0], [2, 0, 0], [0, 0, 1]], dtype=np.int8)
    ds = xr.Dataset({"G_q": (("beta", "k"), G), "status": (("beta", "k"), status)},
                    coords={"beta": beta, "k": k})
    fig = study_figure(ds)
    (ax,) = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    drawn = np.ma.filled(np.ma.asarray(mesh.get_array()).reshape(3, 3).astype(float), np.nan)
    assert np.array_equal(drawn, G, equal_nan=True)  # row j = beta_j, column i = k_i
    crosses = [(float(ln.get_xdata()[0]), float(ln.get_ydata()[0])) for ln in ax.lines
               if ln.get_marker() == "x"]
    assert crosses == [(0.0, 1.0)]  # k = 10, beta = 2: failed
    hatched = [(p.get_x() + 0.5, p.get_y() + 0.5) for p in ax.patches
               if isinstance(p, Rectangle) and p.get_hatch()]
    assert hatched == [(2.0, 2.0)]  # k = inf, beta = 3: does not exist
    assert [t.get_text() for t in ax.get_xticklabels()] == ["10", "100", "inf"]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["1", "2", "3"]
    plt.close(fig)
