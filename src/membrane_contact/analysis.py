"""Post-processing of run datasets (no solving, no drawing): quantities the figures plot."""
from __future__ import annotations

import numpy as np
import xarray as xr

from . import datasets

ISO_TOL = 1e-4


def x_iso(X: np.ndarray, lam1: np.ndarray, lam2: np.ndarray, tol: float = ISO_TOL) -> float:
    """Edge of the isotropic zone from the pole: the first ``X`` where ``|lam1 - lam2|`` reaches
    ``tol``, linearly interpolated between grid points (``X[-1]`` if it never does)."""
    d = np.abs(np.asarray(lam1) - np.asarray(lam2))
    above = np.flatnonzero(d >= tol)
    if above.size == 0:
        return float(X[-1])
    i = int(above[0])
    if i == 0:
        return float(X[0])
    f = (tol - d[i - 1]) / (d[i] - d[i - 1])
    return float(X[i - 1] + f * (X[i] - X[i - 1]))


def x_iso_path(ds: xr.Dataset, tol: float = ISO_TOL) -> tuple[np.ndarray, np.ndarray]:
    """``(p, X_iso)`` at every step of a run (path order), the flat state excluded."""
    X = ds["X"].values
    keep = ds["p"].values > 0.0
    p = ds["p"].values[keep]
    xi = np.array([x_iso(X, l1, l2, tol) for l1, l2 in
                   zip(ds["lam1"].values[keep], ds["lam2"].values[keep])])
    return p, xi


def material_points(ds: xr.Dataset, count: int = 10) -> np.ndarray:
    """Indices into ``x`` of ``count`` material points evenly spaced from the pole to the edge."""
    n = ds.sizes["x"] - 1
    return np.unique(np.round(np.linspace(0, n, count + 1)[:-1]).astype(int))


def contact_zone(state: xr.Dataset) -> np.ndarray:
    """Boolean mask over ``x`` of the contact zone ``x <= x_star`` of one state (empty before
    contact)."""
    xs = float(state["x_star"])
    x = state["x"].values
    if xs <= 0.0:
        return np.zeros(x.shape, dtype=bool)
    return x <= xs * (1.0 + 1e-12)


def at_material(state: xr.Dataset, xq) -> tuple[np.ndarray, np.ndarray]:
    """``(rho, eta)`` of one state at material radii ``xq`` (linear between grid nodes)."""
    x = state["x"].values
    return np.interp(xq, x, state["rho"].values), np.interp(xq, x, state["eta"].values)


def edge_point(state: xr.Dataset) -> tuple[float, float]:
    """``(rho*, eta(x*))``: where the contact edge of one state is (below ``l`` in deflation)."""
    r, e = at_material(state, float(state["x_star"]))
    return float(state["rho_star"]), float(e)


def peeled_state(ds: xr.Dataset, p: float):
    """The peeled partner (``kind`` 4) of the listed state at ``p``, or None."""
    i = np.flatnonzero((ds["kind"].values == 4) & np.isclose(ds["p"].values, p, rtol=1e-9))
    return ds.isel(step=int(i[0])) if i.size else None


def listed_states(ds: xr.Dataset, pressures=None) -> list[xr.Dataset]:
    """The listed states of a run (in the order of ``pressures`` when given)."""
    if pressures is None:
        sel = datasets.listed(ds)
        return [sel.isel(step=i) for i in range(sel.sizes["step"])]
    return [datasets.at_pressure(ds, p) for p in pressures]


def peel_curves(ds: xr.Dataset) -> list[dict]:
    """Per pressure of a peel dataset: ``{p, rho_star, G, q}`` sorted by ``rho_star``;
    ``q = (rho*, G)`` of the pull-off point or None.

    Long format: ``p, rho_star, G`` over dim ``point``; ``q_rho_star, q_G, has_pulloff`` over dim
    ``pressure`` whose coordinate ``pressure`` holds the pressures (if it has no coordinate, the
    distinct point pressures in increasing order are used).
    """
    pts_p = ds["p"].values
    if "pressure" in ds.variables:
        pressures = np.asarray(ds["pressure"].values, dtype=float)
    else:
        pressures = np.unique(pts_p)
    out = []
    for j, pj in enumerate(pressures):
        m = np.isclose(pts_p, pj, rtol=1e-9, atol=0.0)
        order = np.argsort(ds["rho_star"].values[m])
        q = None
        if int(ds["has_pulloff"].values[j]):
            q = (float(ds["q_rho_star"].values[j]), float(ds["q_G"].values[j]))
        out.append({"p": float(pj), "rho_star": ds["rho_star"].values[m][order],
                    "G": ds["G"].values[m][order], "q": q})
    return out
