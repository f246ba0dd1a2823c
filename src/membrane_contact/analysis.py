"""Post-processing of run datasets (no solving, no drawing): quantities the figures plot."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from . import datasets
from .types import Kind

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


def edge_height(state: xr.Dataset) -> float:
    """``eta(x*)`` of one state: the dataset's ``eta_star`` where it has one; otherwise ``l`` in
    inflation (the edge is where the membrane meets ``eta = l``) and, in deflation, the cubic
    through the last four contact-side nodes evaluated at ``x*`` (older datasets)."""
    if "eta_star" in state.variables:
        return float(state["eta_star"])
    l = float(state.attrs["l"])
    if state.attrs.get("stage") != "deflation":
        return l
    x, xs = state["x"].values, float(state["x_star"])
    idx = np.flatnonzero(x <= xs * (1.0 + 1e-12))[-4:]
    c = np.polyfit(x[idx] - xs, state["eta"].values[idx], min(3, idx.size - 1))
    return float(c[-1])


def contact_stress(state: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """``(X, sigma)`` over the contact zone of one state, ending at the contact edge
    ``X* = beta x*`` with the edge value ``sigma* = -k (eta(x*) - l)`` (0 where inflation meets
    the substrate; nonzero at a locked edge in deflation). Empty arrays before contact."""
    xs = float(state["x_star"])
    if xs <= 0.0:
        return np.zeros(0), np.zeros(0)
    x = state["x"].values
    inner = x < xs * (1.0 - 1e-12)  # the nodes strictly inside; the edge is appended
    k, l, beta = (float(state.attrs[a]) for a in ("k", "l", "beta"))
    sig_edge = -k * (edge_height(state) - l)
    return (np.append(state["X"].values[inner], beta * xs),
            np.append(state["sigma"].values[inner], sig_edge))


def at_material(state: xr.Dataset, xq) -> tuple[np.ndarray, np.ndarray]:
    """``(rho, eta)`` of one state at material radii ``xq`` (linear between grid nodes)."""
    x = state["x"].values
    return np.interp(xq, x, state["rho"].values), np.interp(xq, x, state["eta"].values)


def edge_point(state: xr.Dataset) -> tuple[float, float]:
    """``(rho*, eta(x*))``: where the contact edge of one state is (below ``l`` in deflation)."""
    return float(state["rho_star"]), edge_height(state)


def peeled_state(ds: xr.Dataset, p: float):
    """The peeled partner (``kind`` 4) of the listed state at ``p``, or None."""
    i = np.flatnonzero((ds["kind"].values == Kind.PEELED) & np.isclose(ds["p"].values, p, rtol=1e-9))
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


# ----------------------------------------------------------------------------------------------
# axis ranges: the printed ranges are the default; the data decide where they do not fit them

PRINTED_AXES = {
    "fig03": ((0, 1.2), (0, 1)), "fig04": ((0, 1.2), (0, 1)), "fig05": ((0, 1.2), (0, 1)),
    "fig06": ((0, 1.2), (0, 1)),
    ("fig07", "a"): ((0, 1), (0.8, 1.6)), ("fig07", "b"): ((0, 7), (0, 0.35)),
    ("fig08", "a"): ((0, 1), (1.0, 1.6)), ("fig08", "b"): ((0, 1), (1.0, 1.3)),
    ("fig09", "a"): ((0, 1), (0.6, 1.8)), ("fig09", "b"): ((0, 1), (1.0, 1.3)),
    ("fig10", "a"): ((0, 1), (-8, 0)), ("fig10", "b"): ((0, 1), (-6, 0)),
    ("fig10", "c"): ((0, 1), (-10, 15)),
    ("fig11", "a"): ((0, 0.6), (0, 0.4)), ("fig11", "b"): ((0, 0.6), (0, 0.4)),
    ("fig12", "a"): ((0, 0.6), (0, 0.5)), ("fig12", "b"): ((0, 0.6), (0, 0.4)),
}
"""``(xlim, ylim)`` as printed in the paper's figures, per figure or per (figure, panel)."""

FILL_MIN = 0.5       # the data must cover at least this fraction of a printed range
OUTSIDE_TOL = 0.02   # a point within this fraction of the span beyond a printed end is inside
OUTSIDE_MAX = 0.05   # a curve may have this fraction of its points outside (e.g. Fig 7b at p ~ 0)
MARGIN = 0.05        # a fitted range adds this fraction of the data span at each end


def printed_axes(fig: str, letter: str):
    """``(xlim, ylim)`` printed in the paper for a panel (``(None, None)`` if none)."""
    return PRINTED_AXES.get((fig, letter), PRINTED_AXES.get(fig, (None, None)))


@dataclass(frozen=True)
class View:
    """The range an axis shows and why: the printed range, or the data's (``fitted``)."""

    lo: float
    hi: float
    printed: tuple | None
    data: tuple            # (min, max) of the finite data
    fill: float            # fraction of the printed span the data cover
    outside: float         # largest fraction of one curve's points outside the printed range
    fitted: bool
    reason: str

    def describe(self, name: str = "") -> str:
        nm = f"{name} " if name else ""
        return (f"{nm}data {self.data[0]:.3g} .. {self.data[1]:.3g}; "
                + (f"shown {self.lo:.3g} .. {self.hi:.3g} ({self.reason})" if self.fitted
                   else "shown as printed"))


def view_range(printed, curves) -> View:
    """The rule for every axis of every figure. ``curves``: the values along this axis of each
    plotted curve (1-D arrays). The printed range ``(lo, hi)`` is shown unless our data fill less
    than :data:`FILL_MIN` of it or leave it (more than :data:`OUTSIDE_MAX` of a curve's points
    beyond it by more than :data:`OUTSIDE_TOL` of its span); then the data's range, with a
    :data:`MARGIN` that stops at a printed end the data do not pass, is shown. With no printed
    range the data's range (with the margin) is shown."""
    curves = [np.asarray(c, dtype=float).ravel() for c in curves]
    curves = [c[np.isfinite(c)] for c in curves]
    curves = [c for c in curves if c.size]
    if not curves:
        lo, hi = printed if printed is not None else (0.0, 1.0)
        return View(float(lo), float(hi), printed, (np.nan, np.nan), 0.0, 0.0, False, "no data")
    allv = np.concatenate(curves)
    dlo, dhi = float(allv.min()), float(allv.max())
    span = dhi - dlo if dhi > dlo else max(abs(dhi), 1.0) * 0.1
    fit = (dlo - MARGIN * span, dhi + MARGIN * span)
    if printed is None:
        return View(*fit, None, (dlo, dhi), 1.0, 0.0, True, "no printed range")
    lo, hi = float(printed[0]), float(printed[1])
    # the margin stops at a printed end the data do not pass (X >= 0, G >= 0, sigma <= 0, ...)
    width = hi - lo
    eps = 1e-6 * width  # round-off (sigma = 1e-11 at an edge where it vanishes) does not pass
    fit = (max(fit[0], min(lo, dlo)) if dlo >= lo - eps else fit[0],
           min(fit[1], max(hi, dhi)) if dhi <= hi + eps else fit[1])
    fill = max(0.0, min(hi, dhi) - max(lo, dlo)) / width
    tol = OUTSIDE_TOL * width
    outside = max(float(np.mean((c < lo - tol) | (c > hi + tol))) for c in curves)
    if outside > OUTSIDE_MAX:
        reason = (f"our data leave the printed range {lo:g} .. {hi:g} "
                  f"({100 * outside:.0f} % of a curve's points outside)")
    elif fill < FILL_MIN:
        pct = math.floor(1000 * fill) / 10  # floored: 49.99 % reads 49.9 %, not 50 %
        reason = f"our data fill {pct:g} % of the printed range {lo:g} .. {hi:g}"
    else:
        return View(lo, hi, (lo, hi), (dlo, dhi), fill, outside, False, "")
    return View(*fit, (lo, hi), (dlo, dhi), fill, outside, True, reason)
