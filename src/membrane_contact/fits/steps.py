"""``fit``: measurements -> constants with 95 % intervals (the steps of the fit, in order).

1. the spec and the data are checked (spec.py, data.py: one-line errors, no solve yet);
2. best fit by (reweighted) least squares (estimate.py), a parameter the data cannot touch
   (``w`` without a detachment pressure) held at its start and flagged;
3. Laplace covariance and correlations at the best fit; the residual degrees of freedom of
   the estimated sigmas from the leverages, and the fit once more with them (estimate.py);
4. a profile-likelihood interval for every free parameter (profile.py);
5. importance samples of the posterior (samples.py) for the corner plot and the curve band;
6. the fitted curves on a fine pressure list, and the band of ``BAND_DRAWS`` resampled draws;
7. the grid check: the best fit's model values on the grid ``n_check`` against ``n``, in units
   of the noise (the cheap grid is accepted when its error is far below the noise);
8. the small-strain constants on the same data (smallstrain.py) and the dataset (results.py).

Each step's solves and wall time are recorded in the dataset (``timing_*`` attributes).
"""
from __future__ import annotations

import time
from typing import Mapping, NamedTuple

import numpy as np

from . import results, smallstrain, spec as fspec
from .estimate import best_fit, correlated_pairs, laplace, refit_dof, satterthwaite
from .forward import Forward
from .objective import Objective
from .profile import profile, threshold
from .samples import draw, resample

BAND_DRAWS = 20


class Curves(NamedTuple):
    stage: np.ndarray  # 0 inflation, 1 deflation
    pressure: np.ndarray  # Pa
    pole_height: np.ndarray  # (draw 0 = best fit, then the band draws, points)
    contact_radius: np.ndarray


class FitResult(NamedTuple):
    spec: fspec.FitSpec
    m: object
    obj: Objective
    best: object
    lap: object
    delta: np.ndarray  # interval threshold per free parameter
    profiles: dict
    samples: object
    curves: Curves
    grid_error: float
    timing: dict
    flags: dict
    smallstrain: dict


def _curves(fwd: Forward, spec, m, zs, log) -> Curves:
    inf, dfl = m.where("inflation"), m.where("deflation")
    P_inf = np.linspace(m.pressure[inf].min(), m.pressure[inf].max(), spec.curve_points)
    P_def = (np.linspace(m.pressure[dfl].min(), m.pressure[inf].max() * (1 - 1e-6),
                         spec.curve_points // 2) if dfl.size else np.zeros(0))
    Z, A = [], []
    for z in zs:
        try:
            (zi, ai), (zd, ad), _ = fwd.branches(spec.physical(z), P_inf, P_def, [])
        except Exception as err:  # noqa: BLE001 - a failed band draw is skipped, not fatal
            log(f"band draw skipped: {err}")
            continue
        Z.append(np.concatenate([zi, zd]))
        A.append(np.concatenate([ai, ad]))
    stage = np.concatenate([np.zeros(P_inf.size, int), np.ones(P_def.size, int)])
    return Curves(stage, np.concatenate([P_inf, P_def]), np.array(Z), np.array(A))


def _grid_error(spec, m, obj, best) -> float:
    """max |f_n_check - f_n| / sigma at the best fit."""
    fine = Objective(spec, m, Forward(spec, m, spec.n_check))
    return float(np.max(np.abs(fine.model(best.z) - obj.model(best.z)) / best.sigma))


def _flags(spec, lap, profiles, active) -> dict:
    names = spec.free
    pairs = correlated_pairs(lap, names)
    out = {}
    for j, n in enumerate(names):
        if j not in active or lap.insensitive[j]:
            out[n] = (2, "not determined: the data do not depend on it")
            continue
        pr = profiles.get(n)
        open_ = [s for s, sd in (("low", pr.low), ("high", pr.high)) if sd.open] if pr else []
        if open_:
            out[n] = (2, f"not determined: the interval reaches the {' and '.join(open_)} bound")
        elif pairs[n]:
            txt = ", ".join(f"{b} (r = {r:+.3f})" for b, r in pairs[n])
            out[n] = (1, f"determined only in combination with {txt}")
        else:
            out[n] = (0, "determined")
    return out


def run(spec: fspec.FitSpec, log=print, seed: int = 0) -> FitResult:
    """Every step of the module docstring for a checked ``spec``."""
    timing = {}
    tic = time.perf_counter()
    m = fspec.load(spec)
    fwd = Forward(spec, m)
    obj = Objective(spec, m, fwd)
    names = spec.free
    z0 = spec.internal({n: spec.params[n].start for n in names})
    active = [j for j, n in enumerate(names) if not (n == "w" and m.detach is None)]

    def mark(step, t0, r0):
        timing[f"timing_{step}_s"] = round(time.perf_counter() - t0, 3)
        timing[f"solves_{step}"] = fwd.runs - r0
        log(f"[{spec.name}] {step}: {timing[f'timing_{step}_s']} s, {fwd.runs - r0} solves")

    t, r = time.perf_counter(), fwd.runs
    best = best_fit(obj, z0, active)
    mark("lsq", t, r)
    t, r = time.perf_counter(), fwd.runs
    lap = laplace(obj, best)
    best, lap = refit_dof(obj, best, lap, active)
    mark("laplace", t, r)
    delta = np.array([threshold(nu) for nu in satterthwaite(obj, lap)])
    t, r = time.perf_counter(), fwd.runs
    profiles = {names[j]: profile(obj, best, lap, j, delta[j]) for j in active
                if not lap.insensitive[j]}
    mark("profiles", t, r)
    t, r = time.perf_counter(), fwd.runs
    smp = draw(obj, best, lap, spec.samples, seed) if spec.samples else None
    mark("samples", t, r)
    t, r = time.perf_counter(), fwd.runs
    zs = [best.z] + ([smp.z[i] for i in resample(smp, BAND_DRAWS)] if smp else [])
    curves = _curves(fwd, spec, m, zs, log)
    mark("curves", t, r)
    t = time.perf_counter()
    grid_error = _grid_error(spec, m, obj, best)
    timing["timing_grid_check_s"] = round(time.perf_counter() - t, 3)
    timing["timing_total_s"] = round(time.perf_counter() - tic, 3)
    flags = _flags(spec, lap, profiles, active)
    truth = {k[5:]: float(v) for k, v in m.meta.items() if k.startswith("true_")}
    small = smallstrain.compare(m, spec.geometry, spec.physical(best.z), {**{
        n: p.value for n, p in spec.params.items() if not p.free}, **truth})
    return FitResult(spec, m, obj, best, lap, delta, profiles, smp, curves, grid_error, timing,
                     flags, small)


def fit(config: Mapping | fspec.FitSpec, name: str = "fit", *, base=None, log=print,
        seed: int = 0):
    """Fit one data set: ``config`` is a ``fits.<name>`` entry (a mapping, keys in the schema)
    or a :class:`FitSpec`. Returns the fit dataset (results.py: dim ``param``, ``estimate``,
    ``ci95_low``, ``ci95_high``, ...); save it with :func:`membrane_contact.datasets.write`."""
    spec = config if isinstance(config, fspec.FitSpec) else fspec.from_config(name, config, base)
    return results.dataset(run(spec, log=log, seed=seed))
