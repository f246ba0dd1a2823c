"""The likelihood of a fit: normalised residuals, the noise model, derivatives.

Each measured value ``y_i`` (a pole height, a contact radius, the detachment pressure) has a
Gaussian error of standard deviation ``sigma_i``; with model values ``f_i(z)`` (forward.py) the
normalised residuals are ``r_i = (f_i - y_i)/sigma_i`` and

    -2 log L = sum_i r_i^2 + 2 sum_i log sigma_i + const.

``noise: given``: every ``sigma_i`` is in the data (``sigma_*`` columns), the deviance is
``D = sum r_i^2``. ``noise: estimate``: one unknown ``sigma_g`` per measured quantity ``g``
(pole height, contact radius); maximising over ``sigma_g`` gives ``sigma_g^2 = RSS_g/n_g``
(``RSS_g`` the unweighted residual sum of squares of the group) and the profiled deviance

    D = sum_g nu_g log RSS_g + sum_(given) r_i^2 + const,     nu_g = n_g.

``n_g`` counts every point as a free one, but the fit spends some on the parameters: a group of
10 contact radii that pins K and beta has fewer than 10 residual degrees of freedom, and its
maximum-likelihood sigma is biased low, which narrows every interval it weighs in. After the
best fit, ``nu_g = n_g - h_g`` (``h_g`` the sum of the leverages, the diagonal of the hat
matrix ``J (J^T J)^-1 J^T``, over the group; the residual degrees of freedom of a linear model,
group by group) replaces ``n_g``: the weights ``nu_g/RSS_g = 1/sigma_g^2`` are then those of the
unbiased sigmas (estimate.refit_dof), and ``nu_g`` enters the interval thresholds (profile.py).
For one group this changes nothing but a factor on D and on its threshold. ``D`` is, up to a
constant, -2 log of the likelihood integrated over ``sigma_g`` with the prior ``1/sigma_g``:
the same function serves the intervals (profile.py) and the samples. The detachment pressure is a single value and always has its sigma given.

Derivatives are forward differences in the internal coordinates (spec.py) with step
:data:`FD_STEP` (the solver converges to 1e-12, so the difference error is ~1e-8 relative), a
backward difference where the forward point fails. ``w`` costs no solve (forward.py, cache).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .data import Measurements
from .forward import Forward, ForwardError
from .spec import FitSpec

FD_STEP = 1e-5
GROUPS = ("pole_height", "contact_radius", "detach_pressure")
PENALTY = 1e3  # normalised residual of an infeasible point (the solver failed there)


class Observations(NamedTuple):
    """The measured values as one vector: ``row`` (data row index), ``group`` (index in GROUPS),
    value ``y`` [SI], ``sigma`` (NaN where estimated)."""

    row: np.ndarray
    group: np.ndarray
    y: np.ndarray
    sigma: np.ndarray


def observations(m: Measurements, noise: str) -> Observations:
    rows, groups, ys, ss = [], [], [], []
    for gi, q in enumerate(GROUPS[:2]):
        vals, sig = getattr(m, q), getattr(m, "sigma_" + q)
        for j in np.flatnonzero(np.isfinite(vals)):
            rows.append(j), groups.append(gi), ys.append(vals[j])
            ss.append(sig[j] if noise == "given" else np.nan)
    if m.detach is not None:
        rows.append(m.detach), groups.append(2), ys.append(m.pressure[m.detach])
        ss.append(m.sigma_pressure[m.detach])
    return Observations(np.array(rows, int), np.array(groups, int), np.array(ys),
                        np.array(ss, float))


class Objective:
    """Residuals, deviance and Jacobian of one fit in the internal coordinates ``z``."""

    def __init__(self, spec: FitSpec, m: Measurements, forward: Forward | None = None):
        self.spec, self.m = spec, m
        self.fwd = forward or Forward(spec, m)
        self.obs = observations(m, spec.noise)
        self.estimated = [g for g in range(3) if np.any(np.isnan(self.obs.sigma)
                                                        & (self.obs.group == g))]
        self._memo: dict[bytes, np.ndarray] = {}
        #: degrees of freedom of each estimated group: n_g, then n_g - (its leverage) once
        #: the best fit has set it (estimate.refit_dof)
        self.dof = {g: float(self.group_mask(g).sum()) for g in self.estimated}

    def group_mask(self, g) -> np.ndarray:
        """Observations of estimated group ``g``."""
        return (self.obs.group == g) & np.isnan(self.obs.sigma)

    def model(self, z) -> np.ndarray:
        """Model values at the observations (raises ForwardError)."""
        z = np.asarray(z, float)
        key = z.tobytes()
        if key not in self._memo:
            if len(self._memo) > 256:
                self._memo.clear()
            pred = self.fwd(self.spec.physical(z))
            o = self.obs
            f = np.where(o.group == 0, pred.pole_height[o.row], pred.contact_radius[o.row])
            f = np.where(o.group == 2, pred.detach_pressure, f)
            if not np.all(np.isfinite(f)):
                raise ForwardError(f"{self.spec.name}: non-finite model values")
            self._memo[key] = f
        return self._memo[key]

    def raw(self, z) -> np.ndarray:
        """Unweighted residuals model - data [SI]."""
        return self.model(z) - self.obs.y

    def sigmas(self, z) -> np.ndarray:
        """Per-observation sigma: the given ones, and ``sqrt(RSS_g/dof_g)`` at ``z`` for the
        estimated groups."""
        s = self.obs.sigma.copy()
        e = self.raw(z)
        for g in self.estimated:
            sel = self.group_mask(g)
            s[sel] = max(np.sqrt(np.sum(e[sel] ** 2) / self.dof[g]), 1e-300)
        return s

    def residuals(self, z, sigma) -> np.ndarray:
        """``(f - y)/sigma`` with the given per-observation ``sigma``; PENALTY where the solver
        fails."""
        try:
            return self.raw(z) / sigma
        except ForwardError:
            return np.full(self.obs.y.size, PENALTY)

    def deviance(self, z) -> float:
        """``D(z)`` of the module docstring (inf where the solver fails)."""
        try:
            e = self.raw(z)
        except ForwardError:
            return np.inf
        o, D = self.obs, 0.0
        given = np.isfinite(o.sigma)
        D += float(np.sum((e[given] / o.sigma[given]) ** 2))
        for g in self.estimated:
            sel = self.group_mask(g)
            D += self.dof[g] * np.log(max(np.sum(e[sel] ** 2), 1e-300))
        return D

    def jacobian_raw(self, z, cols=None) -> np.ndarray:
        """d(model)/dz by one-sided differences (columns ``cols``, default all)."""
        z = np.asarray(z, float)
        f0 = self.model(z)
        cols = range(z.size) if cols is None else cols
        lo, hi = self.spec.bounds()
        J = np.zeros((f0.size, z.size))
        for j in cols:
            for sgn in ((1.0, -1.0) if z[j] + FD_STEP <= hi[j] else (-1.0,)):
                zz = z.copy()
                zz[j] += sgn * FD_STEP
                try:
                    J[:, j] = (self.model(zz) - f0) / (sgn * FD_STEP)
                    break
                except ForwardError:
                    continue
            else:
                raise ForwardError(f"{self.spec.name}: no derivative in {self.spec.free[j]}")
        return J

    @property
    def n_estimated(self) -> int:
        """Number of observations whose sigma is estimated."""
        return int(np.isnan(self.obs.sigma).sum())
