"""Synthetic data from known constants, by a route independent of the fit's forward model.

The fit's forward model is the package's shooting (forward.py). Synthetic data for checking it
come from :mod:`membrane_contact.collocation` instead: scipy's ``solve_bvp`` on the x-form
equations, its own mesh, its own root finder, no shooting code. Collocation needs a starting
profile; here it is made without the solver too: a paraboloid of the small-strain pole height at
the first pressure (``eta = t0 (1 - X^2)``, ``rho = X (1 + t0^2 (1 - X^2)/2)``, ``X = beta x``), then each pressure starts from the
collocation solution of the previous one. At the first pressure where the free solution rises
above the substrate, the frictionless two-zone problem starts from the free profile with the
contact edge where it crosses ``eta = l``.

Adhesive data come from :mod:`membrane_contact.collocation_adhesive` (:func:`adhesive_branches`):
the same collocation with a locked map of its own (node slopes on an edge grid ``dx = DX``,
marched from the collocation onset), the deflation with that map held, and the detachment
pressure where the pull-off ``G`` (edge formula on held collocation states) equals ``w``. No
shooting code is involved; :func:`shooting_branches` (the shooting on ``n = N_FINE``) is kept
as the reference the tests compare with.

``write_csv`` adds Gaussian noise of the given sigmas and records the generating constants in
the header (``# true_C1: ...``), which the fit copies into its dataset.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from . import smallstrain, units

N_FINE = 400
TOL = 1e-9
DX = 0.005  # edge grid of the adhesive collocation (its difference to the shooting n = 400: 4e-10)


def _profile(x, y4, x_star=0.0):
    rho, eta, lam1, th = y4
    return SimpleNamespace(x=x, rho=rho, eta=eta, lam1=lam1, th=th, lam2=rho / x, x_star=x_star)


def paraboloid_guess(case, p):
    """The free profile guessed without a solver at pressure ``p`` (module docstring)."""
    X0, X1 = 1e-4, 1.0 / case.beta
    x = np.linspace(X0, X1, 81)
    t0 = smallstrain.pole_height(p, case.alpha, case.beta)
    d = -2.0 * t0 * case.beta ** 2 * x
    X = case.beta * x  # the pole stretches by ~t0^2/2 (a cap); never exactly beta = 1 there
    return _profile(x, (X * (1.0 + 0.5 * t0 ** 2 * (1.0 - X ** 2)), t0 * (1 - X ** 2),
                        np.hypot(case.beta, d), np.arctan2(d, case.beta)))


def _as_profile(case, out):
    """A collocation result as the guess profile of the next pressure."""
    sol, X1, X0 = out["sol"], 1.0 / case.beta, 1e-4
    s = np.linspace(0.0, 1.0, 121)
    if out["x_star"] == 0.0:
        return _profile(X0 + s * (X1 - X0), sol.sol(s))
    xs = out["x_star"]
    y = sol.sol(s)
    x = np.concatenate([X0 + s * (xs - X0), xs + s[1:] * (X1 - xs)])
    return _profile(x, np.hstack([y[:4], y[4:, 1:]]), xs)


def collocation_path(case, pressures, tol=TOL):
    """(t0, rho*) at increasing ``pressures`` by collocation only (module docstring)."""
    from dataclasses import replace

    from membrane_contact import collocation

    free_case = replace(case, contact="none")
    guess = paraboloid_guess(case, pressures[0])
    out_t0, out_rs = [], []
    for p in pressures:
        if guess.x_star == 0.0:
            out = collocation.free_state(free_case, p, guess, tol=tol)
            prof = _as_profile(case, out)
            if case.contact == "frictionless" and out["t0"] > case.l:
                above = prof.eta > case.l
                j = int(np.argmin(above))  # first point below the substrate
                guess = SimpleNamespace(**{**vars(prof), "x_star": float(prof.x[j])})
                out = collocation.free_state(case, p, guess, tol=tol)
                prof = _as_profile(case, out)
        else:
            out = collocation.free_state(case, p, guess, tol=tol)
            prof = _as_profile(case, out)
        guess = prof
        out_t0.append(out["t0"])
        out_rs.append(out["rho_star"])
    return np.array(out_t0), np.array(out_rs)


def adhesive_branches(case, p_inf, p_def, w_nd, dx=DX, tol=TOL, n_extent=24):
    """Adhesive data by collocation only: inflation and deflation (t0, rho*) and the detachment
    pressure for ``w_nd`` (NaN if ``w_nd`` is None); the layout of :func:`shooting_branches`."""
    from membrane_contact import collocation_adhesive as ca

    path = ca.adhesive_path(case, p_inf, p_def, paraboloid_guess(case, p_inf[0]), dx=dx, tol=tol)
    order = np.argsort(p_def)
    res = [(path.t0_inflate, path.rho_inflate)]
    if len(p_def):
        res.append((path.t0_deflate[order], path.rho_deflate[order]))
    p_det = math.nan
    if w_nd is not None:
        p_det = ca.detachment_pressure(case, path, w_nd, n_extent=n_extent, tol=tol)
    return res, p_det


def shooting_branches(case, p_inf, p_def, w_nd, n=N_FINE, n_extent=24):
    """Adhesive data by the shooting on a fine grid: inflation and deflation (t0, rho*) and the
    detachment pressure for ``w_nd = W/(C1 h)`` (NaN if none)."""
    from membrane_contact import Settings, datasets, deflate, inflate

    s = Settings(n=n)
    ds = inflate(case, s, p_inf)
    L = datasets.listed(ds)
    res = [(L["t0"].values, L["rho_star"].values)]
    if len(p_def):
        d = datasets.listed(deflate(ds, s, p_def))
        order = np.argsort(d["p"].values)
        res.append((d["t0"].values[order], d["rho_star"].values[order]))
    p_det = math.nan
    if w_nd is not None:
        p_det = _detachment(ds, s, w_nd, n_extent, max(p_inf))
    return res, p_det


def _detachment(ds, s, w_nd, n_extent, p_top):
    """The deflation pressure where min G = w_nd (bracketing sweep, then bisection)."""
    from scipy.optimize import brentq

    from membrane_contact import peel_sweep

    def gmin(p):
        pe = peel_sweep(ds, s, [p], n_extent)
        return float(pe["q_G"].values[0]) if pe["has_pulloff"].values[0] else math.nan

    grid = np.linspace(0.98 * p_top, 0.1 * p_top, 12)
    g = np.array([gmin(p) for p in grid])
    for i in range(grid.size - 1):
        if np.isfinite(g[i]) and np.isfinite(g[i + 1]) and (g[i] - w_nd) * (g[i + 1] - w_nd) <= 0:
            return brentq(lambda p: gmin(p) - w_nd, grid[i + 1], grid[i], xtol=1e-10)
    raise ValueError(f"w = {w_nd:g} is not reached by min G on the deflation path ({g})")


def write_csv(path, truth: dict, geom: units.Geometry, rows: list, sigma: dict, route: str,
              seed: int, given_sigma: bool = True) -> None:
    """Write a data file with noise: ``rows`` = [(stage, P [Pa], Z [m], A [m] or None)]."""
    rng = np.random.default_rng(seed)
    head = [f"# true_{k}: {v!r}" for k, v in truth.items()]
    head += [f"# route: {route}", f"# seed: {seed}", f"# Rf_m: {geom.Rf}", f"# h_m: {geom.h}",
             f"# gap_m: {geom.gap}"]
    cols = "stage,pressure_Pa,pole_height_m,contact_radius_m"
    if given_sigma:
        cols += ",sigma_pole_height_m,sigma_contact_radius_m,sigma_pressure_Pa"
    lines = head + [cols]
    for stage, P, Z, A in rows:
        if stage == "detachment":
            Pn = P + rng.normal(0, sigma["pressure"])
            cells = [stage, f"{Pn:.10g}", "", ""] + (["", "", f"{sigma['pressure']:.6g}"]
                                                     if given_sigma else [])
        else:
            z = Z + rng.normal(0, sigma["pole_height"])
            a = "" if A is None else f"{A + rng.normal(0, sigma['contact_radius']):.10g}"
            cells = [stage, f"{P:.10g}", f"{z:.10g}", a]
            if given_sigma:
                cells += [f"{sigma['pole_height']:.6g}",
                          "" if A is None else f"{sigma['contact_radius']:.6g}", ""]
        lines.append(",".join(cells))
    from pathlib import Path

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text("\n".join(lines) + "\n")


#: the worked examples (config/fits/*.csv; benchmarks/fit_recovery.py draws replicas of them)
EXAMPLES = {
    "prestretched_stiff": dict(
        truth={"C1": 2.0e5, "alpha": 0.15, "beta": 1.2, "K": 2.0e8},
        geometry=(0.01, 1e-4, 0.005), contact="frictionless",
        p_inflation=(0.3, 5.0, 30), p_deflation=None, w=None,
        sigma={"pole_height": 2e-5, "contact_radius": 2e-5, "pressure": 0.0}),
    "adhesive_beta1": dict(
        truth={"C1": 2.0e5, "alpha": 0.1, "beta": 1.0, "K": 1.0e7, "w": 2.5},
        geometry=(0.01, 1e-4, 0.005), contact="adhesive",
        p_inflation=(0.8, 4.0, 20), p_deflation=(3.6, 1.4, 10), w=2.5,
        sigma={"pole_height": 2e-5, "contact_radius": 2e-5, "pressure": 15.0}),
}


def exact(example: dict):
    """Noise-free rows [(stage, P, Z, A or None)] of an example and its route."""
    from membrane_contact import Case

    g = units.Geometry(*example["geometry"])
    t = example["truth"]
    case = Case(**units.model_case(t, g), contact=example["contact"], name="synthetic")
    pc = units.pressure_scale(t["C1"], g)
    p_inf = np.linspace(*example["p_inflation"])
    rows = []
    if example["contact"] == "adhesive":
        p_def = np.linspace(*example["p_deflation"])
        w_nd = units.to_w(example["w"], t["C1"], g)
        branches, p_det = adhesive_branches(case, p_inf, p_def, w_nd)
        stages = [("inflation", p_inf), ("deflation", np.sort(p_def))]
        route = (f"collocation (membrane_contact.collocation_adhesive, own locked map on "
                 f"dx = {DX:g}, tol = {TOL:g}; detachment from its pull-off G)")
    else:
        branches, p_det = [collocation_path(case, p_inf)], math.nan
        stages = [("inflation", p_inf)]
        route = f"collocation (membrane_contact.collocation, tol = {TOL:g})"
    for (stage, ps), (t0, rs) in zip(stages, branches):
        for p, z, a in zip(ps, t0, rs):
            rows.append((stage, p * pc, z * g.Rf, None if a == 0.0 else a * g.Rf))
    if math.isfinite(p_det):
        rows.append(("detachment", p_det * pc, None, None))
    return rows, route, g


def make(name: str, path, seed: int = 0, rows=None) -> None:
    """Write example ``name`` with noise (seed) to ``path``; ``rows`` reuses exact rows."""
    ex = EXAMPLES[name]
    if rows is None:
        rows, route, g = exact(ex)
    else:
        rows, route, g = rows
    write_csv(path, ex["truth"], g, rows, ex["sigma"], route, seed)


if __name__ == "__main__":  # python -m membrane_contact.fits.synthetic NAME OUT.csv [SEED]
    import sys

    make(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 0)
