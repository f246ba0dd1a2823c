"""Figures of a fit (membrane_contact.fits): drawn from the fit dataset only, never solving.

* :func:`fit_figure`: the data with error bars against the best-fit curves and their 95 % band
  (2.5-97.5 % of the model over posterior draws), pole height and contact radius against the
  pressure, inflation and deflation, the detachment pressure as a marked line; the normalised
  residuals beneath.
* :func:`corner_figure`: the corner plot of the importance draws (weighted histograms on the
  diagonal with the profile interval and the truth of a synthetic file, weighted scatter below).
"""
from __future__ import annotations

import numpy as np

from .style import panels, plt, style

STAGE_STYLE = {0: ("inflation", "C0", "o"), 1: ("deflation", "C1", "s")}


def _branch(ax, ds, q, scale, unit):
    cs, P = ds["curve_stage"].values, ds["curve_pressure"].values / 1e3
    for st, (name, col, mk) in STAGE_STYLE.items():
        sel = cs == st
        if sel.any():
            ax.fill_between(P[sel], ds[f"curve_{q}_low"].values[sel] * scale,
                            ds[f"curve_{q}_high"].values[sel] * scale, color=col, alpha=0.25,
                            lw=0, label=f"95 % band ({name})")
            ax.plot(P[sel], ds[f"curve_{q}"].values[sel] * scale, color=col, lw=1.2,
                    label=f"best fit ({name})")
    qi = {"pole_height": 0, "contact_radius": 1}[q]
    o = ds["obs_quantity"].values == qi
    for st, (name, col, mk) in STAGE_STYLE.items():
        sel = o & (ds["obs_stage"].values == st)
        if sel.any():
            ax.errorbar(ds["obs_pressure"].values[sel] / 1e3, ds["obs_value"].values[sel] * scale,
                        yerr=ds["obs_sigma"].values[sel] * scale, fmt=mk, ms=3, color="k",
                        mfc="none", lw=0.6, label=f"data ({name})")
    det = ds["obs_quantity"].values == 2
    if det.any():
        Pd, sd = ds["obs_value"].values[det][0] / 1e3, ds["obs_sigma"].values[det][0] / 1e3
        ax.axvspan(Pd - 2 * sd, Pd + 2 * sd, color="0.8", lw=0)
        ax.axvline(Pd, color="k", ls=":", lw=0.8, label="detachment (data)")
        ax.axvline(ds["obs_model"].values[det][0] / 1e3, color="C3", ls="--", lw=0.8,
                   label="detachment (fit)")
    ax.set_xlabel("pressure [kPa]")
    ax.set_ylabel(f"{q.replace('_', ' ')} [{unit}]")


def fit_figure(ds):
    """Data against the fitted curves with the 95 % band, and the residuals."""
    with style():
        fig, axes = panels(3, ncols=3, width=3.3)
        _branch(axes[0], ds, "pole_height", 1e3, "mm")
        _branch(axes[1], ds, "contact_radius", 1e3, "mm")
        axes[0].legend(fontsize=6, loc="upper left")
        r = ds["obs_residual"].values
        for qi, (name, mk) in enumerate((("pole height", "o"), ("contact radius", "^"),
                                         ("detachment", "*"))):
            sel = ds["obs_quantity"].values == qi
            if sel.any():
                axes[2].plot(ds["obs_pressure"].values[sel] / 1e3, r[sel], mk, ms=3,
                             mfc="none", label=name)
        axes[2].axhline(0, color="k", lw=0.6)
        for y in (-2, 2):
            axes[2].axhline(y, color="0.6", lw=0.5, ls="--")
        axes[2].set_xlabel("pressure [kPa]")
        axes[2].set_ylabel("(model - data)/sigma")
        axes[2].legend(fontsize=6)
        fig.suptitle(f"fit {ds.attrs['run']}: " + ", ".join(
            f"{n} = {e:.4g}" for n, e in zip(ds["param"].values, ds["estimate"].values)),
            fontsize=8)
    return fig


def _diag(ax, ds, i, x, w):
    ax.hist(x, bins=20, weights=w, color="0.6", density=True)
    ax.axvspan(ds["ci95_low"].values[i], ds["ci95_high"].values[i], color="C0", alpha=0.2)
    ax.axvline(ds["estimate"].values[i], color="C0", lw=1)
    t = ds.attrs.get(f"true_{ds['param'].values[i]}")
    if t is not None:
        ax.axvline(float(t), color="C3", ls="--", lw=1)
    ax.set_yticks([])


def corner_figure(ds):
    """Corner plot of the weighted draws; profile intervals shaded, truth dashed."""
    names = list(ds["param"].values)
    P = len(names)
    with style():
        fig, axes = plt.subplots(P, P, figsize=(1.9 * P + 0.5, 1.9 * P + 0.5),
                                 squeeze=False, layout="constrained")
        if "samples" not in ds:
            for ax in axes.ravel():
                ax.set_axis_off()
            axes[0, 0].text(0, 0.5, "no samples (samples: 0)")
            return fig
        S, w = ds["samples"].values, ds["sample_weight"].values
        for i in range(P):
            for j in range(P):
                ax = axes[i, j]
                if j > i:
                    ax.set_axis_off()
                elif i == j:
                    _diag(ax, ds, i, S[:, i], w)
                else:
                    ax.scatter(S[:, j], S[:, i], s=40 * w / w.max(), c="0.3", lw=0)
                    ax.plot(ds["estimate"].values[j], ds["estimate"].values[i], "+", color="C0")
                    tj, ti = (ds.attrs.get(f"true_{names[k]}") for k in (j, i))
                    if tj is not None and ti is not None:
                        ax.plot(float(tj), float(ti), "x", color="C3")
                if i == P - 1:
                    ax.set_xlabel(f"{names[j]} [{ds['param_units'].values[j]}]")
                if j == 0 and i > 0:
                    ax.set_ylabel(f"{names[i]} [{ds['param_units'].values[i]}]")
        fig.suptitle(f"{ds.attrs['run']}: {len(w)} importance draws, effective "
                     f"{ds.attrs['effective_samples']:.0f}", fontsize=8)
    return fig
