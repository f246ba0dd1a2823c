"""The forward model: physical constants -> the measured quantities, by the package's solver.

For a parameter vector the measured pressures are made non-dimensional with its ``C1``
(units.py) and the solver is run through them (public API only):

* inflation rows: one :func:`membrane_contact.inflate` path through the listed pressures,
  ending at the highest (the path is not followed beyond the data);
* deflation rows (adhesive): :func:`membrane_contact.deflate` from that end state, contact zone
  held;
* the detachment row (adhesive): the membrane lets go at the deflation pressure ``p_d`` where the
  smallest energy release rate over the contact extents reaches the work of adhesion,
  ``min_rho* G(rho*; p_d) = W/(C1 h)`` (the criterion of membrane_contact.studies,
  ``detachment``). ``G_min(P)`` is tabulated by one :func:`membrane_contact.peel_sweep` on a
  few pressures around the measured one and inverted by linear interpolation (extrapolated past
  the ends), so ``p_d`` is a smooth function of ``w`` and every other constant.

``w`` enters only the last step: the solves depend on ``(C1, alpha, beta, K)`` only and are
cached on them, so a derivative in ``w`` costs no solve. A solve that fails raises
:class:`ForwardError` (the estimator treats the point as infeasible).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import units
from .data import Measurements
from .spec import FitSpec

DETACH_OFFSETS = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])  # pressure grid of G_min, in steps


class ForwardError(RuntimeError):
    """The solver could not produce the model values at this parameter vector."""


class Prediction(NamedTuple):
    """Model values aligned with the data rows (SI; NaN where the row has no such value)."""

    pole_height: np.ndarray
    contact_radius: np.ndarray
    detach_pressure: float  # Pa, NaN without a detachment row


class Solved(NamedTuple):
    """What the solves give for one ``(C1, alpha, beta, K)``: per data row, and ``G_min`` on
    the detachment pressure grid ``P_grid`` [Pa]."""

    pole_height: np.ndarray
    contact_radius: np.ndarray
    P_grid: np.ndarray
    G_min: np.ndarray  # min G / (C1 h) at each P_grid


def _settings(n):
    from membrane_contact import Settings

    return Settings(n=n)


def _listed_at(ds, p_nd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """t0 and rho* of the listed states nearest to each pressure of ``p_nd``."""
    from membrane_contact import datasets

    sel = datasets.listed(ds)
    lp = sel["p"].values
    j = np.abs(lp[None, :] - p_nd[:, None]).argmin(axis=1)
    if np.any(np.abs(lp[j] - p_nd) > 1e-6 * p_nd):
        raise ForwardError(f"{ds.attrs.get('run')}: listed states miss pressures")
    return sel["t0"].values[j], sel["rho_star"].values[j]


def detach_grid(m: Measurements) -> np.ndarray:
    """Pressures [Pa] on which ``G_min`` is tabulated: steps of ``max(1.5 sigma, 0.5 %)`` of the
    measured detachment pressure, +-2 steps (the band a 95 % interval of ``w`` can reach)."""
    j = m.detach
    P = m.pressure[j]
    step = max(1.5 * m.sigma_pressure[j], 0.005 * P)
    return P + DETACH_OFFSETS * step


def invert_gmin(P_grid, G_min, w_nd) -> float:
    """The pressure where the tabulated ``G_min(P)`` equals ``w_nd`` (linear, extrapolated)."""
    ok = np.isfinite(G_min)
    P, G = P_grid[ok], G_min[ok]
    if P.size < 2:
        return math.nan
    order = np.argsort(G)
    P, G = P[order], G[order]
    if w_nd <= G[0]:
        i = 0
    elif w_nd >= G[-1]:
        i = G.size - 2
    else:
        i = int(np.searchsorted(G, w_nd)) - 1
    f = (w_nd - G[i]) / (G[i + 1] - G[i])
    return float(P[i] + f * (P[i + 1] - P[i]))


class Forward:
    """The model of one fit (its spec and data) on grid ``n``; ``self.runs`` counts solves."""

    def __init__(self, spec: FitSpec, m: Measurements, n: int | None = None):
        self.spec, self.m = spec, m
        self.settings = _settings(n or spec.n)
        self.g = spec.geometry
        self.runs = 0
        self._cache: dict[tuple, Solved] = {}
        self.P_grid = detach_grid(m) if m.detach is not None else np.zeros(0)

    def case(self, v: dict):
        from membrane_contact import Case

        return Case(**units.model_case(v, self.g), contact=self.spec.contact, name=self.spec.name)

    def solve(self, v: dict) -> Solved:
        key = tuple(float(v[k]) for k in ("C1", "alpha", "beta", "K"))
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = self._solve(v)
        return self._cache[key]

    def _solve(self, v: dict) -> Solved:
        from membrane_contact import SolveError

        m = self.m
        Z = np.full(m.stage.size, np.nan)
        A = np.full(m.stage.size, np.nan)
        inf, dfl = m.where("inflation"), m.where("deflation")
        try:
            out = self.branches(v, m.pressure[inf], m.pressure[dfl], self.P_grid)
        except (SolveError, ValueError, KeyError, ArithmeticError) as err:
            raise ForwardError(f"{self.spec.name}: {err}") from err
        (Z[inf], A[inf]), (Z[dfl], A[dfl]), gmin = out
        return Solved(Z, A, self.P_grid, gmin)

    def branches(self, v: dict, P_inf, P_def, P_grid):
        """((Z, A) inflation, (Z, A) deflation, G_min on ``P_grid``) at the given pressures [Pa];
        raises the solver's errors."""
        from membrane_contact import deflate, inflate, peel_sweep

        self.runs += 1
        g, C1 = self.g, float(v["C1"])
        p_inf = units.to_p(np.asarray(P_inf, float), C1, g)
        ups = np.unique(p_inf)
        ds = inflate(self.case(v), self.settings, ups)
        t0, rs = _listed_at(ds, p_inf)
        res_inf = (units.from_length(t0, g), units.from_length(rs, g))
        res_def = (np.zeros(0), np.zeros(0))
        if len(P_def):
            p_def = units.to_p(np.asarray(P_def, float), C1, g)
            d = deflate(ds, self.settings, np.unique(p_def))
            t0, rs = _listed_at(d, p_def)
            res_def = (units.from_length(t0, g), units.from_length(rs, g))
        gmin = np.zeros(0)
        if len(P_grid):
            p_grid = units.to_p(np.asarray(P_grid, float), C1, g)
            peel = peel_sweep(ds, self.settings, p_grid, self.spec.n_extent)
            pp = peel["pressure"].values
            q = np.where(peel["has_pulloff"].values == 1, peel["q_G"].values, np.nan)
            gmin = np.array([q[np.argmin(np.abs(pp - p))] for p in p_grid])
        return res_inf, res_def, gmin

    def __call__(self, v: dict) -> Prediction:
        s = self.solve(v)
        Pd = math.nan
        if self.m.detach is not None:
            Pd = invert_gmin(s.P_grid, s.G_min, units.to_w(float(v["w"]), float(v["C1"]), self.g))
            if not math.isfinite(Pd):
                raise ForwardError(f"{self.spec.name}: no pull-off minimum of G near the "
                                   f"detachment pressure")
        return Prediction(s.pole_height, s.contact_radius, Pd)
