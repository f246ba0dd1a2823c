"""The fit dataset (every variable declared once in :data:`FIT_VARIABLES`) and its markdown
table. Written by :func:`membrane_contact.datasets.write` (the one netCDF writer).

Dimensions: ``param`` (the free parameters, in units.PARAM_ORDER), ``param_b`` (its copy for
the correlation matrix), ``obs`` (each measured value), ``curve`` (the fitted curves on a fine
pressure list), ``sample`` (importance draws), ``profile_point`` (evaluated profile points).
Values are in SI (``param_units`` per parameter). Fixed parameters, the generating constants of
a synthetic file (``true_<param>``), the estimated sigmas, the interval threshold, the grid
check, the timing and the spec are attributes.
"""
from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from .. import datasets
from . import units

MIXED = "SI, per parameter: param_units"
FIT_VARIABLES = {
    "param": (("param",), "1", "free parameter name"),
    "param_b": (("param_b",), "1", "free parameter name (second axis of correlation)"),
    "param_units": (("param",), "1", "SI unit of the parameter"),
    "estimate": (("param",), MIXED, "maximum-likelihood estimate"),
    "ci95_low": (("param",), MIXED, "lower end of the 95 % profile-likelihood interval"),
    "ci95_high": (("param",), MIXED, "upper end of the 95 % profile-likelihood interval"),
    "laplace_low": (("param",), MIXED, "lower end of the 95 % Laplace (linearised) interval"),
    "laplace_high": (("param",), MIXED, "upper end of the 95 % Laplace (linearised) interval"),
    "bound_low": (("param",), MIXED, "lower search bound"),
    "bound_high": (("param",), MIXED, "upper search bound"),
    "start": (("param",), MIXED, "start of the search"),
    "interval_threshold": (("param",), "1", "profile deviance rise that ends the 95 % interval "
                                            "(fits.profile: 3.84, more for estimated sigmas)"),
    "flag": (("param",), "1", "identifiability: 0 determined, 1 only in combination with "
                              "another parameter (|correlation| > 0.98), 2 not determined"),
    "flag_reason": (("param",), "1", "identifiability in words"),
    "correlation": (("param", "param_b"), "1", "correlation of the Laplace covariance in the "
                                               "internal coordinates (log C1, log K, log w); 0 "
                                               "for a parameter the data do not touch"),
    "obs_row": (("obs",), "1", "line of the data file"),
    "obs_stage": (("obs",), "1", "stage: 0 inflation, 1 deflation, 2 detachment"),
    "obs_quantity": (("obs",), "1", "0 pole height [m], 1 contact radius [m], 2 detachment "
                                    "pressure [Pa]"),
    "obs_pressure": (("obs",), "Pa", "applied pressure"),
    "obs_value": (("obs",), "m or Pa (obs_quantity)", "measured value"),
    "obs_sigma": (("obs",), "m or Pa (obs_quantity)", "its standard deviation (given, or the "
                                                       "maximum-likelihood estimate)"),
    "obs_model": (("obs",), "m or Pa (obs_quantity)", "best-fit model value"),
    "obs_residual": (("obs",), "1", "normalised residual (model - data)/sigma"),
    "curve_stage": (("curve",), "1", "0 inflation, 1 deflation"),
    "curve_pressure": (("curve",), "Pa", "pressure of the fitted curves"),
    "curve_pole_height": (("curve",), "m", "best-fit pole height"),
    "curve_pole_height_low": (("curve",), "m", "2.5 % of the pole height over posterior draws"),
    "curve_pole_height_high": (("curve",), "m", "97.5 % of the pole height over posterior draws"),
    "curve_contact_radius": (("curve",), "m", "best-fit contact radius"),
    "curve_contact_radius_low": (("curve",), "m", "2.5 % of the contact radius over draws"),
    "curve_contact_radius_high": (("curve",), "m", "97.5 % of the contact radius over draws"),
    "samples": (("sample", "param"), MIXED, "importance draws of the posterior"),
    "sample_weight": (("sample",), "1", "normalised importance weight of a draw"),
    "profile_param": (("profile_point",), "1", "index of the profiled parameter in param"),
    "profile_value": (("profile_point",), MIXED, "value of the profiled parameter"),
    "profile_ddev": (("profile_point",), "1", "profile deviance minus its minimum"),
}


def _phys(spec, name, z):
    return float(spec.params[name].to_physical(z))


def _param_vars(r) -> dict:
    spec, names = r.spec, r.spec.free
    est = [_phys(spec, n, r.best.z[j]) for j, n in enumerate(names)]
    lo, hi, llo, lhi = [], [], [], []
    for j, n in enumerate(names):
        pr = r.profiles.get(n)
        b = (spec.params[n].lo, spec.params[n].hi)
        lo.append(_phys(spec, n, pr.low.end) if pr else b[0])
        hi.append(_phys(spec, n, pr.high.end) if pr else b[1])
        se = r.lap.se[j]
        ok = np.isfinite(se) and not r.lap.insensitive[j]
        llo.append(max(_phys(spec, n, r.best.z[j] - 1.96 * se), b[0]) if ok else b[0])
        lhi.append(min(_phys(spec, n, r.best.z[j] + 1.96 * se), b[1]) if ok else b[1])
    corr = np.nan_to_num(r.lap.corr, nan=0.0)
    np.fill_diagonal(corr, 1.0)
    return {"param_units": np.array([units.PARAMETERS[n][0] for n in names]),
            "estimate": est, "ci95_low": lo, "ci95_high": hi, "laplace_low": llo,
            "laplace_high": lhi, "bound_low": [spec.params[n].lo for n in names],
            "bound_high": [spec.params[n].hi for n in names],
            "start": [spec.params[n].start for n in names],
            "interval_threshold": np.asarray(r.delta, float),
            "flag": np.array([r.flags[n][0] for n in names], np.int8),
            "flag_reason": np.array([r.flags[n][1] for n in names]), "correlation": corr}


def _obs_vars(r) -> dict:
    o, m = r.obj.obs, r.m
    model = r.obj.model(r.best.z)
    code = {"inflation": 0, "deflation": 1, "detachment": 2}
    return {"obs_row": m.row[o.row], "obs_stage": np.array([code[s] for s in m.stage[o.row]]),
            "obs_quantity": o.group, "obs_pressure": m.pressure[o.row], "obs_value": o.y,
            "obs_sigma": r.best.sigma, "obs_model": model,
            "obs_residual": (model - o.y) / r.best.sigma}


def _curve_vars(r) -> dict:
    c = r.curves
    out = {"curve_stage": c.stage, "curve_pressure": c.pressure}
    for q, arr in (("pole_height", c.pole_height), ("contact_radius", c.contact_radius)):
        out[f"curve_{q}"] = arr[0]
        band = arr[1:] if arr.shape[0] > 2 else arr[:1]
        out[f"curve_{q}_low"] = np.percentile(band, 2.5, axis=0)
        out[f"curve_{q}_high"] = np.percentile(band, 97.5, axis=0)
    return out


def _sample_vars(r) -> dict:
    spec, names = r.spec, r.spec.free
    out = {}
    if r.samples is not None:
        out["samples"] = np.column_stack([spec.params[n].to_physical(r.samples.z[:, j])
                                          for j, n in enumerate(names)])
        out["sample_weight"] = r.samples.weight
    pj, pv, pd = [], [], []
    for j, n in enumerate(names):
        if n in r.profiles:
            pr = r.profiles[n]
            for c, d in sorted(pr.low.points + pr.high.points[1:]):
                pj.append(j), pv.append(_phys(spec, n, c)), pd.append(d)
    out.update(profile_param=np.array(pj, int), profile_value=np.array(pv),
               profile_ddev=np.array(pd))
    return out


def _attrs(r) -> dict:
    spec, best, m = r.spec, r.best, r.m
    v = spec.physical(best.z)
    case = units.model_case(v, spec.geometry)
    a = dict(case, contact=spec.contact, stage="fit", method="fast", residual_tol=1e-12,
             n_grid=spec.n, n_check=spec.n_check, p_onset=-1.0, run=spec.name,
             fit_method="least squares (scipy trf, reweighted for estimated sigmas); 95 % "
                        "profile-likelihood intervals; importance samples from the Laplace "
                        "proposal (membrane_contact.fits)",
             data_file=m.path, Rf_m=spec.geometry.Rf, h_m=spec.geometry.h,
             gap_m=spec.geometry.gap, noise=spec.noise, deviance=best.deviance,
             grid_error_over_sigma=r.grid_error,
             effective_samples=r.samples.ess if r.samples else 0.0,
             spec=json.dumps({k: (str(x) if isinstance(x, float) and math.isinf(x) else x)
                              for k, x in _spec_dict(spec).items()}, sort_keys=True),
             description=spec.description, **r.timing, **r.smallstrain)
    for n, p in spec.params.items():
        if not p.free:
            a[f"fixed_{n}"] = p.value
    for key, val in m.meta.items():
        if key.startswith("true_"):
            a[key] = val
    for g, q in enumerate(("pole_height_m", "contact_radius_m")):
        sel = r.obj.obs.group == g
        if sel.any() and g in r.obj.estimated:
            a[f"sigma_{q}"] = float(best.sigma[sel][0])
            a[f"dof_{q}"] = float(r.obj.dof[g])
    return a


def _spec_dict(spec) -> dict:
    return {"data": spec.data_path, "contact": spec.contact, "noise": spec.noise, "n": spec.n,
            "n_check": spec.n_check, "n_extent": spec.n_extent, "samples": spec.samples,
            **{f"param_{n}": (p.value if not p.free else [p.lo, p.hi, p.start])
               for n, p in spec.params.items()}}


def dataset(r, extra: dict | None = None) -> xr.Dataset:
    """The fit dataset of a :class:`membrane_contact.fits.steps.FitResult`."""
    names = r.spec.free
    data = {**_param_vars(r), **_obs_vars(r), **_curve_vars(r), **_sample_vars(r)}
    ds = datasets.build(data, {"param": np.array(names), "param_b": np.array(names)},
                        _attrs(r), registry=FIT_VARIABLES)
    ds.attrs.update(extra or {})
    return ds


def markdown(ds: xr.Dataset) -> str:
    """One table row per free parameter: estimate, interval, truth (if known), flag."""
    lines = [f"### {ds.attrs['run']}", "",
             "| parameter | unit | estimate | 95 % low | 95 % high | true | identifiability |",
             "|---|---|---|---|---|---|---|"]
    for i, n in enumerate(ds["param"].values):
        t = ds.attrs.get(f"true_{n}")
        lines.append(f"| {n} | {ds['param_units'].values[i]} | {ds['estimate'].values[i]:.5g} "
                     f"| {ds['ci95_low'].values[i]:.5g} | {ds['ci95_high'].values[i]:.5g} | "
                     f"{'-' if t is None else f'{float(t):.5g}'} | "
                     f"{ds['flag_reason'].values[i]} |")
    lines += ["", f"Grid check: max |model(n={ds.attrs['n_check']}) - model(n="
                  f"{ds.attrs['n_grid']})| = {ds.attrs['grid_error_over_sigma']:.2g} sigma; "
                  f"{int(ds.sizes['obs'])} observations, effective samples "
                  f"{ds.attrs['effective_samples']:.0f}; total {ds.attrs['timing_total_s']} s.",
              ""]
    if "smallstrain_law" in ds.attrs:
        a = ds.attrs
        lines.append(f"Small-strain reading ({a['smallstrain_law']}, {a['smallstrain_points']} "
                     f"free points): E1 = {a['smallstrain_E1']:.5g} Pa, C1 = "
                     f"{a['smallstrain_C1']:.5g} Pa (full fit: E1 = {a['fit_E1']:.5g} Pa)"
                     + (f"; bias against the truth: small-strain E1 {a['smallstrain_E1_bias']:+.1%}, "
                        f"C1 {a['smallstrain_C1_bias']:+.1%}; full fit E1 {a['fit_E1_bias']:+.1%}, "
                        f"C1 {a['fit_C1_bias']:+.1%}" if "true_E1" in a else "") + ".")
        lines.append("")
    return "\n".join(lines)
