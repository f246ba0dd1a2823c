"""The figure of a parameter study (:mod:`membrane_contact.studies`), drawn from its dataset.

One panel per quantity-of-interest variable:

- one swept parameter: the variable against it (lines with markers);
- two: a map over the grid (cells coloured by value, the grid's values as tick labels, so that
  log-spaced values and a rigid ``k = inf`` column sit side by side); a yes/no variable
  (``has_pulloff``) in two marked classes, not on a colour scale;
- more: the maps faceted over the values of the third parameter (rows), the rest held at their
  first value (named in the panel title).

Failed values are always visible: a red cross (lines) or a crossed grey cell (maps) where a
quantity failed (status 2 and no value); where a quantity does not exist (status 1, e.g. no
pull-off point) the marker is hollow / the cell hatched.
"""
from __future__ import annotations

import math

import numpy as np

from .style import label, panels, style

FAILED_COLOR = "#c0392b"
SKIP = ("status", "reason", "wall_time", "p_indentation", "p_pulloff")


def _fmt(v: float) -> str:
    return "inf" if math.isinf(v) else f"{v:g}"


def _variables(ds):
    return [n for n in ds.data_vars if n not in SKIP and ds[n].dims == ds["status"].dims]


def _positions(vals):
    """Plot positions of a swept axis: the values, with inf placed one step past the largest
    finite value (log step if the finite values are log-spaced)."""
    vals = np.asarray(vals, dtype=float)
    fin = vals[np.isfinite(vals)]
    logx = fin.size > 2 and fin.min() > 0 and fin.max() / fin.min() > 20
    pos = vals.copy()
    if (~np.isfinite(vals)).any():
        top = fin.max() if fin.size else 1.0
        pos[~np.isfinite(vals)] = top * 3.0 if logx else top + (
            (fin.max() - fin.min()) / max(fin.size - 1, 1) if fin.size > 1 else 1.0)
    return pos, logx


def _lines(ax, ds, var, dim):
    x, logx = _positions(ds[dim].values)
    y = ds[var].values
    st = ds["status"].values
    ax.plot(x, y, "o-", ms=3.5, color="k")
    missing = ~np.isfinite(y)
    bad = (st == 2) & missing
    if bad.any():
        lo = np.nanmin(y) if np.isfinite(y).any() else 0.0
        ax.plot(x[bad], np.full(bad.sum(), lo), "x", color=FAILED_COLOR, ms=7, mew=1.5,
                label="failed")
        ax.legend(loc="best")
    note = (st == 1) & missing
    if note.any():
        lo = np.nanmin(y) if np.isfinite(y).any() else 0.0
        ax.plot(x[note], np.full(note.sum(), lo), "o", mfc="none", color="0.4", ms=6,
                label="does not exist")
        ax.legend(loc="best")
    if logx:
        ax.set_xscale("log")
    ax.set_xticks(x, [_fmt(v) for v in ds[dim].values], rotation=45 if x.size > 6 else 0)
    ax.set_xlabel(dim)
    ax.set_ylabel(var)


def _is_flag(da) -> bool:
    """A yes/no variable (``has_*``, values 0 and 1): drawn as two marked classes, not as a
    colour scale."""
    v = da.values[np.isfinite(da.values)]
    return da.name.startswith("has_") and bool(np.isin(v, (0.0, 1.0)).all())


def _map(fig, ax, da, status, xdim, ydim):
    xs, ys = da[xdim].values, da[ydim].values
    z = da.transpose(ydim, xdim).values
    st = status.transpose(ydim, xdim).values
    x_edges, y_edges = np.arange(xs.size + 1) - 0.5, np.arange(ys.size + 1) - 0.5
    if _is_flag(da):
        from matplotlib.colors import BoundaryNorm, ListedColormap

        mesh = ax.pcolormesh(x_edges, y_edges, np.ma.masked_invalid(z), shading="flat",
                             cmap=ListedColormap(["0.85", "#2e86c1"]),
                             norm=BoundaryNorm([-0.5, 0.5, 1.5], 2))
        cb = fig.colorbar(mesh, ax=ax, shrink=0.85, ticks=[0, 1])
        cb.ax.set_yticklabels(["no", "yes"])
    else:
        mesh = ax.pcolormesh(x_edges, y_edges, np.ma.masked_invalid(z), cmap="viridis",
                             shading="flat")
        fig.colorbar(mesh, ax=ax, shrink=0.85)
    for (j, i), s in np.ndenumerate(st):
        if np.isfinite(z[j, i]):
            continue  # computed (another quantity of the point may have failed)
        if s == 2:
            ax.add_patch(_cell(i, j, "0.75"))
            ax.plot([i], [j], "x", color=FAILED_COLOR, ms=6, mew=1.5)
        elif s == 1:
            ax.add_patch(_cell(i, j, "none", hatch="///"))
    ax.set_xticks(np.arange(xs.size), [_fmt(v) for v in xs], rotation=45 if xs.size > 6 else 0)
    ax.set_yticks(np.arange(ys.size), [_fmt(v) for v in ys])
    ax.set_xlim(-0.5, xs.size - 0.5)
    ax.set_ylim(-0.5, ys.size - 0.5)
    ax.set_xlabel(xdim)
    ax.set_ylabel(ydim)


def _cell(i, j, color, hatch=None):
    from matplotlib.patches import Rectangle

    return Rectangle((i - 0.5, j - 0.5), 1, 1, facecolor=color, edgecolor="0.3", lw=0.4,
                     hatch=hatch)


def study_figure(ds):
    """Figure of a study dataset (module docstring). Returns the matplotlib figure."""
    names = _variables(ds)
    dims = list(ds["status"].dims)
    n_fail = int((ds["status"].values == 2).sum())
    title = f"study {ds.attrs.get('study', '')}: {ds['status'].size} points, {n_fail} failed"
    letters = "abcdefghijklmnopqrstuvwxyz"
    with style():
        if len(dims) == 1:
            fig, axes = panels(len(names), ncols=min(3, len(names)))
            for ax, var, letter in zip(axes, names, letters):
                _lines(ax, ds, var, dims[0])
                label(ax, letter, ds[var].attrs.get("long_name", var)[:48])
        else:
            xdim, ydim = dims[-1], dims[-2]
            facet = dims[0] if len(dims) > 2 else None
            rows = list(ds[facet].values) if facet else [None]
            ncols = len(names) if facet else min(4, len(names))
            fig, axes = panels(len(names) * len(rows), ncols=ncols, width=3.4, height=2.9)
            it = iter(axes)
            for r in rows:
                sub = ds if facet is None else ds.sel({facet: r})
                rest = [d for d in sub["status"].dims if d not in (xdim, ydim)]
                sub = sub.isel({d: 0 for d in rest})
                for var in names:
                    ax = next(it)
                    _map(fig, ax, sub[var], sub["status"], xdim, ydim)
                    extra = ", ".join(f"{d} = {_fmt(float(sub[d]))}" for d in rest)
                    label(ax, letters[(axes.index(ax)) % 26],
                          f"{var}" + (f" ({extra})" if extra else ""))
        fig.suptitle(title, fontsize=8)
    return fig
