"""The small-strain formulas, as the classical alternative to fitting the full model.

Two limits of a clamped circular membrane under a pressure ``p`` (non-dimensional, eq. 14),
each giving the pole height ``t0`` in units of ``Rf``:

* **No pre-stretch (Hencky).** For ``beta = 1`` the flat membrane carries no tension; the
  deflection is set by the stretching it causes, and Hencky's solution of the Foeppl-von
  Karman membrane gives ``t0 = 0.5949 (p/(6 (1 + alpha)))^(1/3)`` with the small-strain modulus
  of the Mooney-Rivlin solid ``E = 6 C1 (1 + alpha)`` and ``nu = 1/2`` (the constant 0.5949 is
  Hencky's for nu = 1/2 at ``P R/(E h)``: here ``p`` already carries ``Rf/(C1 h)``).
* **Pre-stretched (tension).** For ``beta > 1`` a small pressure meets the pre-tension
  ``T = C1 h 2 (1 - beta^-6)(1 + alpha beta^2)`` of the equibiaxially stretched sheet (its
  stress resultant in the reference ``h``), and the membrane is a paraboloid of height
  ``p Rf^2/(4 T)``: ``t0 = p/(8 (1 - beta^-6)(1 + alpha beta^2))``.

Both hold only while ``t0`` is small and before contact. Fitting them to the free part of an
inflation curve yields one combination of the constants (``C1 (1 + alpha)``, or
``C1 (1 - beta^-6)(1 + alpha beta^2)``): :func:`fit_free` returns that combination, so the
bias of the classical reading can be put beside the full fit (README, "Fits").
"""
from __future__ import annotations

import numpy as np

from . import units

HENCKY = 0.5949


def pole_height(p, alpha, beta):
    """Small-strain ``t0(p)``: Hencky for ``beta = 1``, else the pre-tension paraboloid (the
    larger of the two, which is the right limit on either side of their crossover)."""
    hencky = HENCKY * np.cbrt(np.asarray(p) / (6.0 * (1.0 + alpha)))
    if beta <= 1.0:
        return hencky
    tension = np.asarray(p) / (8.0 * (1.0 - beta ** -6) * (1.0 + alpha * beta ** 2))
    return np.minimum(hencky, tension)


def fit_free(P, Z, g: units.Geometry, beta: float) -> dict:
    """From free-inflation points (pressure P [Pa], pole height Z [m], below contact) the
    modulus combination the small-strain law determines, by least squares in log space:

    Hencky: ``Z/Rf = 0.5949 (P Rf/(6 E1 h))^(1/3)`` with ``E1 = C1 (1 + alpha)`` [Pa];
    tension: ``Z/Rf = P Rf/(8 E1 h)`` with ``E1 = C1 (1 - beta^-6)(1 + alpha beta^2)`` [Pa].
    """
    P, Z = np.asarray(P, float), np.asarray(Z, float)
    if beta <= 1.0:
        # log Z/Rf = log 0.5949 + (1/3)(log P Rf/(6 h) - log E1)
        logE = np.mean(np.log(P * g.Rf / (6 * g.h)) - 3 * np.log(Z / g.Rf / HENCKY))
        return {"law": "hencky", "C1_1_plus_alpha": float(np.exp(logE))}
    logE = np.mean(np.log(P * g.Rf / (8 * g.h)) - np.log(Z / g.Rf))
    return {"law": "tension", "C1_tension": float(np.exp(logE))}


def compare(m, g: units.Geometry, estimate: dict, truth: dict) -> dict:
    """The small-strain reading of the free inflation points of ``m`` beside the full fit.

    The law fixes one modulus combination ``E1`` (``fit_free``); with ``alpha`` (and ``beta``)
    taken as the full fit's estimates it gives a ``C1``. Returned as attributes: ``E1`` from
    the small-strain law, from the full fit and (synthetic data) from the truth, the implied
    ``C1`` and the relative biases against the truth. Points in contact (a contact radius > 0,
    or a pole height at or above the gap) are left out; ``{}`` if fewer than 2 remain.
    """
    inf = m.where("inflation")
    Z, A = m.pole_height[inf], m.contact_radius[inf]
    free = np.isfinite(Z) & ~(A > 0) & (Z < g.gap)
    if free.sum() < 2:
        return {}
    beta = float(estimate["beta"])
    ss = fit_free(m.pressure[inf][free], Z[free], g, beta)
    E1_ss = ss.get("C1_1_plus_alpha", ss.get("C1_tension"))

    def comb(v):
        if ss["law"] == "hencky":
            return v["C1"] * (1 + v["alpha"])
        b = float(v["beta"])
        return v["C1"] * (1 - b ** -6) * (1 + v["alpha"] * b ** 2)

    C1_ss = E1_ss / comb({**estimate, "C1": 1.0})
    out = {"smallstrain_law": ss["law"], "smallstrain_points": int(free.sum()),
           "smallstrain_E1": E1_ss, "fit_E1": comb(estimate), "smallstrain_C1": C1_ss}
    if all(k in truth for k in ("C1", "alpha", "beta")):
        E1_true = comb(truth)
        out.update(true_E1=E1_true, smallstrain_E1_bias=E1_ss / E1_true - 1,
                   fit_E1_bias=comb(estimate) / E1_true - 1,
                   smallstrain_C1_bias=C1_ss / truth["C1"] - 1,
                   fit_C1_bias=estimate["C1"] / truth["C1"] - 1)
    return out
