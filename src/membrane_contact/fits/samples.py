"""Posterior samples by importance sampling from the Laplace approximation.

Target: the posterior of the free parameters with a prior uniform within the bounds in the
internal coordinates (spec.py: log-uniform for C1, K, w) and, for estimated sigmas, the prior
``1/sigma`` integrated out, i.e. ``pi(z) ~ exp(-D(z)/2)`` with D of objective.py. Proposal: a
multivariate Student t (6 degrees of freedom: heavier tails than the target, so that the weights
stay bounded) centred at the best fit with the Laplace covariance widened by 1.2, uniform within
the bounds for a parameter the data do not touch (its posterior is its prior). Each draw costs
one solve; the weights ``pi/q`` make the weighted draws a sample of the target whatever its
shape near the mode, and the effective sample size ``(sum w)^2/sum w^2`` says how well the
proposal covered it. Used for the corner plot and the band of the fitted curves (the intervals
are the profile ones, profile.py).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import stats

from .estimate import BestFit, Laplace
from .objective import Objective

DF = 6
WIDEN = 1.2


class Samples(NamedTuple):
    z: np.ndarray  # (M, P) internal coordinates
    weight: np.ndarray  # (M,), normalised
    ess: float


def draw(obj: Objective, best: BestFit, lap: Laplace, M: int, seed: int = 0) -> Samples:
    rng = np.random.default_rng(seed)
    lo, hi = obj.spec.bounds()
    P = best.z.size
    keep = ~lap.insensitive
    z = np.empty((M, P))
    logq = np.zeros(M)
    if keep.any():
        cov = WIDEN ** 2 * lap.cov[np.ix_(keep, keep)]
        mvt = stats.multivariate_t(loc=best.z[keep], shape=cov, df=DF, seed=rng)
        z[:, keep] = mvt.rvs(size=M).reshape(M, -1)
        logq = mvt.logpdf(z[:, keep]).reshape(M)
    for j in np.flatnonzero(~keep):
        z[:, j] = rng.uniform(lo[j], hi[j], size=M)
    logp = np.full(M, -np.inf)
    for i in range(M):
        if np.all((z[i] >= lo) & (z[i] <= hi)):
            logp[i] = -0.5 * (obj.deviance(z[i]) - best.deviance)
    logw = logp - logq
    w = np.exp(logw - logw[np.isfinite(logw)].max()) if np.isfinite(logw).any() else np.ones(M)
    w = np.where(np.isfinite(logw), w, 0.0)
    w /= w.sum()
    return Samples(z, w, float(1.0 / np.sum(w ** 2)))


def resample(s: Samples, k: int, seed: int = 1) -> np.ndarray:
    """Indices of ``k`` draws by systematic resampling on the weights (for the band)."""
    u = (np.random.default_rng(seed).random() + np.arange(k)) / k
    return np.minimum(np.searchsorted(np.cumsum(s.weight), u), s.weight.size - 1)
