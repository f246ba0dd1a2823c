"""The best fit (maximum likelihood by least squares) and its local (Laplace) error model.

**Best fit.** With the sigmas given, maximising the likelihood is the weighted least-squares
problem ``min sum r_i^2`` (objective.py). With unknown sigmas the profiled deviance
``D = sum_g n_g log RSS_g`` has the gradient ``2 sum_g (n_g/RSS_g) J_g^T e_g``: a weighted
least-squares gradient whose weights ``n_g/RSS_g = 1/sigma_g^2`` are the current
maximum-likelihood sigmas. Both are minimised by one Levenberg-Marquardt iteration on ``D``
with the Gauss-Newton matrix ``J^T W J`` and the weights refreshed at every iteration
(reweighting inside the iteration, not around it), in the internal coordinates (spec.py),
steps clipped to the bounds, forward-difference Jacobians: ``P + 1`` solves an iteration,
typically 5-10 iterations. It stops when a step moves no parameter by more than 1e-4 of its
curvature scale or lowers D by less than DEV_TOL = 1e-3 (the 95 % threshold is ~4).

**Laplace.** At the best fit, with the normalised Jacobian ``J = d r/d z``, the curvature of
``D/2`` is ``J^T J`` (Gauss-Newton), so ``C = (J^T J)^-1`` is the covariance of the local
Gaussian approximation, ``sqrt(C_jj)`` the standard error and ``C_ij/sqrt(C_ii C_jj)`` the
correlation. These seed the profiles and the sampler and are reported; the intervals themselves
are not taken from them (profile.py).

**Identifiability.** A column of ``J`` that is zero (to 1e-9 of the largest) means the data do
not depend on that parameter at all (``w`` without a detachment pressure): it is not fitted,
and flagged. A correlation ``|C_ij| > CORR_LIMIT`` flags both parameters as pinned down only in
combination (``alpha`` against ``beta`` from an inflation curve alone); a profile interval
that runs into a bound flags the parameter as not determined on that side (profile.py).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from .forward import ForwardError
from .objective import Objective

CORR_LIMIT = 0.98
DEV_TOL = 1e-3  # a step lowering D by less ends the search (0.03 % of the 95 % threshold)


class BestFit(NamedTuple):
    z: np.ndarray  # internal coordinates of the free parameters
    sigma: np.ndarray  # per observation (given, or the ML estimate)
    deviance: float
    iterations: int  # Levenberg-Marquardt iterations
    nfev: int


class Laplace(NamedTuple):
    J: np.ndarray  # normalised Jacobian d r/dz at the best fit
    cov: np.ndarray
    se: np.ndarray
    corr: np.ndarray
    insensitive: np.ndarray  # bool per free parameter: no column in J


def _inside(z, lo, hi):
    span = hi - lo
    return np.clip(z, lo + 1e-9 * span, hi - 1e-9 * span)


def weights(obj: Objective, e: np.ndarray) -> np.ndarray:
    """Per-observation weights of the Gauss-Newton step: ``1/sigma_i^2`` where given,
    ``nu_g/RSS_g`` in an estimated group (the gradient of ``nu_g log RSS_g`` is
    ``2 (nu_g/RSS_g) J_g^T e_g``)."""
    o = obj.obs
    W = 1.0 / np.where(np.isfinite(o.sigma), o.sigma, 1.0) ** 2
    for g in obj.estimated:
        sel = obj.group_mask(g)
        W[sel] = obj.dof[g] / max(np.sum(e[sel] ** 2), 1e-300)
    return W


def best_fit(obj: Objective, z0, active=None, max_iter=60) -> BestFit:
    """Maximum-likelihood fit from ``z0`` by Levenberg-Marquardt on the deviance (module
    docstring), within the bounds (steps clipped), over the ``active`` free parameters."""
    lo, hi = obj.spec.bounds()
    act = np.arange(len(z0)) if active is None else np.asarray(active, int)
    z = _inside(np.asarray(z0, float), lo, hi)
    D, lam, it, runs0 = obj.deviance(z), 1e-3, 0, obj.fwd.runs
    if not np.isfinite(D):
        raise ForwardError(f"{obj.spec.name}: the solver fails at the start {obj.spec.physical(z)}")
    for it in range(1, max_iter + 1):
        e = obj.raw(z)
        W = weights(obj, e)
        J = obj.jacobian_raw(z, cols=act)[:, act]
        g, H = J.T @ (W * e), J.T @ (W[:, None] * J)
        dH = np.diag(H) + 1e-12 * max(np.diag(H).max(), 1e-300)
        for _ in range(12):
            dz = -np.linalg.solve(H + lam * np.diag(dH), g)
            zn = z.copy()
            zn[act] = np.clip(z[act] + dz, lo[act], hi[act])
            Dn = obj.deviance(zn)
            if Dn <= D:
                break
            lam *= 8.0
        else:
            break  # no descent step: at a minimum (or a corner of the bounds)
        small = np.max(np.abs(zn[act] - z[act]) * np.sqrt(dH)) < 1e-4
        z, dD, D = zn, D - Dn, Dn
        lam = max(lam / 5.0, 1e-9)
        if small or dD < DEV_TOL:
            break
    return BestFit(z, obj.sigmas(z), D, it, obj.fwd.runs - runs0)


def laplace(obj: Objective, best: BestFit) -> Laplace:
    """Gauss-Newton curvature, standard errors and correlations at the best fit."""
    J = obj.jacobian_raw(best.z) / best.sigma[:, None]
    norms = np.linalg.norm(J, axis=0)
    insensitive = norms <= 1e-9 * max(norms.max(), 1e-300)
    keep = ~insensitive
    P = best.z.size
    cov = np.full((P, P), np.nan)
    if keep.any():
        Jk = J[:, keep]
        cov[np.ix_(keep, keep)] = np.linalg.pinv(Jk.T @ Jk)
    se = np.sqrt(np.abs(np.diag(cov)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    return Laplace(J, cov, se, corr, insensitive)


def correlated_pairs(lap: Laplace, names) -> dict[str, list[tuple[str, float]]]:
    """For each parameter the others it is correlated with beyond CORR_LIMIT."""
    out = {n: [] for n in names}
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if i != j and np.isfinite(lap.corr[i, j]) and abs(lap.corr[i, j]) > CORR_LIMIT:
                out[a].append((b, float(lap.corr[i, j])))
    return out


def refit_dof(obj: Objective, best: BestFit, lap: Laplace, active) -> tuple[BestFit, Laplace]:
    """Residual degrees of freedom ``nu_g = n_g - h_g`` of the estimated groups from the
    leverages at the best fit (objective.py), then the fit and its Laplace approximation again
    with them (a few iterations from the best fit). Without estimated sigmas: unchanged."""
    if not obj.estimated:
        return best, lap
    keep = ~lap.insensitive
    Jk = lap.J[:, keep]
    lev = np.einsum("ij,jk,ik->i", Jk, np.linalg.pinv(Jk.T @ Jk), Jk)
    for g in obj.estimated:
        sel = obj.group_mask(g)
        obj.dof[g] = max(float(sel.sum() - lev[sel].sum()), 1.0)
    best = best_fit(obj, best.z, active)
    return best, laplace(obj, best)


def satterthwaite(obj: Objective, lap: Laplace) -> np.ndarray:
    """Effective degrees of freedom of each parameter's error (inf: all sigmas given).

    The Laplace variance ``C_jj`` is a sum of group shares ``a_gj = (C J_g^T J_g C)_jj``, each
    scaling with its group's ``sigma_g^2``; a share whose sigma is estimated on ``nu_g`` degrees
    of freedom carries the relative variance ``2/nu_g``, so (Satterthwaite)
    ``nu_j = C_jj^2 / sum_g a_gj^2/nu_g`` over the estimated groups."""
    P = lap.cov.shape[0]
    C = np.nan_to_num(lap.cov)
    num = np.diag(C) ** 2
    den = np.zeros(P)
    for g in obj.estimated:
        Jg = lap.J[obj.group_mask(g)]
        den += np.diag(C @ Jg.T @ Jg @ C) ** 2 / obj.dof[g]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / den, np.inf)
