"""Profile-likelihood intervals: non-linear, without sampling.

For one free parameter ``z_j`` the profile deviance is ``D_j(c) = min D(z)`` over the other
parameters with ``z_j = c`` fixed. The 95 % interval is ``{c : D_j(c) - D_min <= Delta}``.
With given sigmas ``Delta = chi2_1(0.95) = 3.841`` (Wilks). With estimated sigmas
the deviance is ``sum_g nu_g log RSS_g`` (objective.py). For one group in a linear model
``(RSS_j - RSS)/(RSS/nu)`` is ``F(1, nu) = t_nu^2`` distributed, so ``D_j - D_min =
nu log(1 + t_nu^2/nu)`` at the exact 95 % end: that is the threshold, with ``nu`` the effective
degrees of freedom ``nu_j`` of the parameter (estimate.satterthwaite: the groups weighted by
their share of its variance), ``Delta -> 3.841`` as ``nu_j -> inf``. For 40 points, four
parameters and one group it is 4.3 instead of 3.84 (the small-sample width Wilks' limit leaves
out); a parameter pinned by a group of 10 contact radii gets ``nu_j`` near 7 and 5.6.

Each end is found on the signed root ``R(c) = sign(c - c_hat) sqrt(D_j(c) - D_min)``, which is
linear in ``c`` for a linear model (``R = (c - c_hat)/se``) and close to it otherwise: a first
point at the Laplace end ``c_hat +- sqrt(Delta) se``, then secant steps on ``R = +-sqrt(Delta)``
until within 2 % of it (an interval end to ~2 % of a standard error). The other parameters follow by the conditional mean of the Laplace
Gaussian (predictor) and Gauss-Newton steps with the Jacobian evaluated once per side at the
first point (corrector; it changes little along one side), each step one solve, so one end
costs ``P`` solves for the Jacobian plus 3-4 per secant point. An end that reaches the
parameter's bound with ``D_j - D_min < Delta`` leaves the interval open there: the data do not
determine the parameter on that side (flagged).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import stats

from .estimate import BestFit, Laplace
from .objective import Objective

RTOL_ROOT = 0.02
MAX_SECANT = 6
MAX_INNER = 8
INNER_TOL = 0.05  # a corrector step below 5 % of every standard error ends it (D error ~ 1e-3)


class Side(NamedTuple):
    end: float  # internal coordinate of the interval end
    open: bool  # reached the bound without crossing the threshold
    points: list  # [(c, D_j(c) - D_min)]
    nfev: int


class Profile(NamedTuple):
    low: Side
    high: Side


def threshold(nu: float, level: float = 0.95) -> float:
    """``Delta`` of the module docstring for ``nu`` effective degrees of freedom."""
    if not np.isfinite(nu) or nu > 1e6:
        return float(stats.chi2.ppf(level, 1))
    nu = max(float(nu), 1.0)
    t = stats.t.ppf(0.5 + level / 2, nu)
    return float(nu * np.log1p(t * t / nu))


def _inner(obj, z, j, pinv, sigma, lo, hi, se):
    """Gauss-Newton over the other parameters with a fixed Jacobian (``pinv`` its pseudo-
    inverse over them); returns the corrected ``z`` and the number of solves."""
    others = np.arange(z.size) != j
    n = 0
    for _ in range(MAX_INNER):
        r = obj.residuals(z, sigma)
        n += 1
        dz = -pinv @ r
        zn = z.copy()
        zn[others] = np.clip(z[others] + dz, lo[others], hi[others])
        step = np.max(np.abs(zn - z)[others] / np.maximum(se[others], 1e-12), initial=0.0)
        if obj.deviance(zn) > obj.deviance(z):  # chord step overshoots: halve it
            zn[others] = z[others] + 0.5 * (zn[others] - z[others])
        z = zn
        if step < INNER_TOL:
            break
    return z, n


def _predict(best, lap, j, c, z_from, c_from):
    """Laplace conditional mean of the others, moved from ``(c_from, z_from)`` to ``c``."""
    z = z_from.copy()
    col = lap.cov[:, j] / lap.cov[j, j]
    z += np.nan_to_num(col) * (c - c_from)
    z[j] = c
    return z


def side(obj: Objective, best: BestFit, lap: Laplace, j: int, s: int, delta: float) -> Side:
    """One end of the interval of free parameter ``j`` (``s = -1`` low, ``+1`` high)."""
    lo, hi = obj.spec.bounds()
    bound = lo[j] if s < 0 else hi[j]
    target = np.sqrt(delta)
    c_hat, D_min = best.z[j], best.deviance
    se = np.nan_to_num(lap.se, nan=1.0)
    c = c_hat + s * target * se[j]
    c = min(max(c, lo[j]), hi[j])
    z = _predict(best, lap, j, c, best.z, c_hat)
    z = np.clip(z, lo, hi)
    others = np.arange(z.size) != j
    nfev = 0
    try:
        J = obj.jacobian_raw(z, cols=np.flatnonzero(others)) / best.sigma[:, None]
        nfev += int(others.sum())
    except Exception:  # noqa: BLE001 - an infeasible first point: fall back to the best-fit J
        J = lap.J
    pinv = np.linalg.pinv(J[:, others])
    pts = [(c_hat, 0.0)]
    hist = [(c_hat, 0.0, best.z)]
    for _ in range(MAX_SECANT):
        z, n = _inner(obj, z, j, pinv, best.sigma, lo, hi, se)
        nfev += n
        D = obj.deviance(z) - D_min
        if not np.isfinite(D):  # the solver fails here: step back halfway
            c = 0.5 * (c + hist[-1][0])
            z = _predict(best, lap, j, c, hist[-1][2], hist[-1][0])
            continue
        R = s * np.sqrt(max(D, 0.0))
        pts.append((c, D))
        hist.append((c, R, z.copy()))
        if abs(abs(R) - target) < RTOL_ROOT * target:
            return Side(c, False, pts, nfev)
        if c == bound and abs(R) < target:
            return Side(c, True, pts, nfev)
        (c1, R1, _), (c2, R2, _) = hist[-2], hist[-1]
        cn = c2 + (s * target - R2) * (c2 - c1) / (R2 - R1) if R2 != R1 else c2 + s * se[j]
        if s * (cn - c_hat) <= 0:  # a non-monotone profile: walk outwards instead
            cn = c2 + s * se[j]
        cn = min(max(cn, lo[j]), hi[j])
        z = _predict(best, lap, j, cn, z, c)
        z = np.clip(z, lo, hi)
        c = cn
    # best of what was seen: interpolate the root on the last two points
    (c1, R1, _), (c2, R2, _) = hist[-2], hist[-1]
    end = c2 if R2 == R1 else c1 + (s * target - R1) * (c2 - c1) / (R2 - R1)
    return Side(float(end), False, pts, nfev)


def profile(obj: Objective, best: BestFit, lap: Laplace, j: int, delta: float) -> Profile:
    return Profile(side(obj, best, lap, j, -1, delta), side(obj, best, lap, j, +1, delta))
