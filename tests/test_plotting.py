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
    from membrane_contact.runs import run_inflation
    from membrane_contact.solvers import Case, Settings

    ds = run_inflation(Case(0.1, 1.0, 50.0, 0.5, "frictionless", "fig03a"), Settings(n=40),
                       [0.409, 4.83], log=lambda m: None)
    spec = C.figure_spec(CFG, "fig03")
    spec["panels"] = {"a": {**spec["panels"]["a"], "pressures": [0.409, 4.83]}}
    f = plotting.fig03({"fig03a": ds}, spec)
    assert isinstance(f, matplotlib.figure.Figure)
    matplotlib.pyplot.close(f)
