r"""Closed-form limits beside the solver: the table of ``results/validation.md``.

Each check solves a few states through the public API (:func:`membrane_contact.inflate`,
:func:`~membrane_contact.contact_onset`, :func:`~membrane_contact.peel_sweep`) and sets them
beside a limit that the solver does not contain (docs/physics.md, 'Closed-form limits'):

- Hencky's membrane (``beta = 1``, ``p -> 0``): ``t0 -> K (p / E)^(1/3)``, ``E = 6 (1 + alpha)``,
  ``K = 0.5949`` (Hencky 1915, Fichter 1997, ``nu = 1/2``); the error decays as ``p^(2/3)``;
- the small-gap onset (``beta = 1``, ``l -> 0``): ``p_onset -> E (l / K)^3``, error ``~ l^2``;
- the pre-stretched linear membrane (``beta > 1``, ``p -> 0``):
  ``t0 -> p / (8 (1 - beta^-6) (1 + alpha beta^2))``, error ``~ p^2``;
- the rigid limit of frictionless contact at fixed ``p``: ``t0 - l -> p / k`` (order 1 in
  ``1/k``) and ``rho*(k) -> rho*(inf)`` of the rigid model (order 1/2);
- the rigid no-slip edge: ``G`` in closed form against central differences of the energies
  ``Pi(x*)`` of a peel sweep (order 2 in the spacing of the extents).

Nothing here shares code with the solver: the closed forms, the Mooney-Rivlin energy of the edge
formula and the Hencky constant (:func:`hencky_constant`, a scipy shooting of the Foppl-Hencky
equations) are written out below. Every check is split in two: ``*_values`` solves, ``*_row``
turns the values into a :class:`Row` (pure, so the tests can feed it perturbed values).

Convergence is measured without the limit: for a geometric sequence of the small parameter
``s_i`` (ratio ``R``) the differences of successive values scale as ``s_i^q``, and ``q`` is the
least-squares slope of ``log |X_{i+1} - X_i|`` against ``log s_i`` (:func:`measured_order`).
The limit is then the Richardson extrapolation over the error series ``s^q, s^2q, ...`` with the
*expected* ``q`` (:func:`richardson`), compared with the closed form. A row agrees when the
measured order is within ``order_tol`` of the expected one and the relative error is within
``rel_tol``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import Case, Settings, contact_onset, datasets, inflate, peel_sweep

#: Hencky's constant for nu = 1/2 (Hencky 1915; Fichter 1997, NASA TP-3658): the pole height of a
#: clamped linear-elastic membrane of radius a under pressure q is K a (q a / (E h))^(1/3)
HENCKY = 0.5949
HENCKY_DIGITS_TOL = 1e-4  #: the printed constant has 4 digits: half a unit is 8.4e-5 relative


@dataclass(frozen=True)
class Row:
    """One line of the table: the check, its closed form, our values, the measured and expected
    orders (with the allowed deviation), the relative error (with its tolerance), the verdict."""

    check: str
    closed_form: str
    ours: str
    order: float
    order_expected: float
    order_tol: float
    rel_error: float
    rel_tol: float
    verdict: str


class Series(NamedTuple):
    """Our values ``X`` at the small parameters ``s`` (a geometric sequence towards the limit)."""

    s: np.ndarray
    X: np.ndarray


# ----------------------------------------------------------------------------------------------
# convergence measurement and verdicts


def measured_order(s, X) -> float:
    """Order ``q`` of ``X(s) = X0 + c s^q + ...`` from a geometric sequence ``s`` (3+ points),
    without ``X0``: the least-squares slope of ``log |X_{i+1} - X_i|`` against ``log s_i``."""
    s, X = np.asarray(s, float), np.asarray(X, float)
    if s.size < 3:
        raise ValueError("an order needs 3 or more points")
    d = np.abs(np.diff(X))
    if np.any(d == 0.0):
        return float("nan")
    return float(np.polyfit(np.log(s[:-1]), np.log(d), 1)[0])


def richardson(s, X, q: float) -> float:
    """The limit ``s -> 0`` of ``X(s) = X0 + c1 s^q + c2 s^(2q) + ...`` from a geometric
    sequence ``s`` (ratio ``R = s_i / s_{i+1}``): the Richardson table over the error terms."""
    s, X = np.asarray(s, float), list(np.asarray(X, float))
    R = s[0] / s[1]
    for j in range(1, len(X)):
        f = R ** (j * q)
        X = [(f * X[i + 1] - X[i]) / (f - 1.0) for i in range(len(X) - 1)]
    return float(X[0])


def verdict(order, order_expected, order_tol, rel_error, rel_tol) -> str:
    """``agrees`` if the order is within ``order_tol`` and the relative error within
    ``rel_tol``, else ``differs`` (a NaN fails both)."""
    ok = abs(order - order_expected) <= order_tol and abs(rel_error) <= rel_tol
    return "agrees" if ok else "differs"


def _row(check, closed_form, ours, order, q, q_tol, rel, rel_tol) -> Row:
    return Row(check, closed_form, ours, order, q, q_tol, rel, rel_tol,
               verdict(order, q, q_tol, rel, rel_tol))


def _pairs(s, X, fmt="{:.6g}") -> str:
    return ", ".join(f"{si:.3g}: {fmt.format(xi)}" for si, xi in zip(s, X))


# ----------------------------------------------------------------------------------------------
# closed forms (independent of the solver)


def hencky_constant(nu: float = 0.5) -> float:
    """Hencky's constant by shooting the Foppl-Hencky equations (docs/physics.md, 'Closed-form
    limits'): with the radial stress resultant ``f`` in units of ``E h (q/(E h))^(2/3)``,
    ``f'' + 3 f'/r = -1/(8 f^2)`` on ``[0, 1]``, ``f'(0) = 0``, ``f'(1) = (nu - 1) f(1)`` (no
    radial displacement at the clamp), and the pole height ``w0 = int_0^1 r / (2 f) dr``."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def rhs(r, y):
        f, g, _ = y
        return [g, -1.0 / (8.0 * f * f) - 3.0 * g / r, r / (2.0 * f)]

    def shoot(f0):
        r0 = 1e-6  # series start: f = f0 - r^2 / (64 f0^2)
        y0 = [f0 - r0**2 / (64 * f0**2), -r0 / (32 * f0**2), r0**2 / (4 * f0)]
        return solve_ivp(rhs, (r0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]

    f0 = brentq(lambda f0: (lambda y: y[1] - (nu - 1.0) * y[0])(shoot(f0)), 0.4, 0.6,
                xtol=1e-14)
    return float(shoot(f0)[2])


def hencky_t0(p, alpha, K=HENCKY):
    """Pole height of Hencky's membrane: ``K (p / (6 (1 + alpha)))^(1/3)``."""
    return K * (np.asarray(p, float) / (6.0 * (1.0 + alpha))) ** (1.0 / 3.0)


def hencky_onset(l, alpha, K=HENCKY):
    """Contact onset of Hencky's membrane at gap ``l``: ``6 (1 + alpha) (l / K)^3``."""
    return 6.0 * (1.0 + alpha) * (np.asarray(l, float) / K) ** 3


def linear_membrane_t0(p, alpha, beta):
    """Pole height of the pre-stretched linear membrane, ``p / (4 T)`` with the equibiaxial
    tension ``T = 2 (1 - beta^-6) (1 + alpha beta^2)``."""
    return np.asarray(p, float) / (8.0 * (1.0 - beta**-6) * (1.0 + alpha * beta**2))


def mr_energy(l1, l2, alpha):
    """Mooney-Rivlin energy ``(I1 - 3) + alpha (I2 - 3)`` of an incompressible sheet."""
    l3 = 1.0 / (l1 * l2)
    return (l1**2 + l2**2 + l3**2 - 3.0) + alpha * (l1**-2 + l2**-2 + l3**-2 - 3.0)


def mr_W1(l1, l2, alpha):
    """``dw/dlam1`` of :func:`mr_energy`."""
    return 2.0 * l1 - 2.0 / (l1**3 * l2**2) + alpha * (2.0 * l1 * l2**2 - 2.0 / l1**3)


def outer_edge(s_plus, line_force, lam2, alpha):
    """``(lam1^+, th^+)`` at a held rigid edge from the outer slope ``s+ = lam1^+ cos th^+`` and
    the line force ``F = -t1^+ sin th^+`` (``t1^+ = W1 / lam2``): ``F`` grows with ``|th^+|``
    at fixed ``s+``, so the root is unique (bisection)."""
    from scipy.optimize import brentq

    if line_force == 0.0:
        return float(s_plus), 0.0
    sgn = -1.0 if line_force > 0 else 1.0

    def F(th):
        return -mr_W1(s_plus / math.cos(th), lam2, alpha) / lam2 * math.sin(th) - line_force

    th = brentq(F, 0.0, sgn * (0.5 * math.pi - 1e-9), xtol=1e-15)
    return float(s_plus / math.cos(th)), float(th)


def rigid_edge_G(lam1_minus, lam2, lam1_plus, th_plus, alpha):
    """Energy release rate at a rigid no-slip edge (docs/physics.md, 'G on a rigid substrate'):
    ``(w^- - w^+) / (lam1^- lam2) + t1^+ (lam1^+ / lam1^- - cos th^+)``."""
    wm, wp = mr_energy(lam1_minus, lam2, alpha), mr_energy(lam1_plus, lam2, alpha)
    t1p = mr_W1(lam1_plus, lam2, alpha) / lam2
    return (wm - wp) / (lam1_minus * lam2) + t1p * (lam1_plus / lam1_minus - math.cos(th_plus))


# ----------------------------------------------------------------------------------------------
# the checks: the states solved (``*_values``) and the rows made of them (``*_row``)

ALPHA = 0.1  #: material of every check (the paper's MR membrane)
HENCKY_P = 10.0 ** np.arange(-2.0, -4.01, -0.5)  #: free inflation at beta = 1 (p >= 1e-4)
ONSET_L = np.array([0.08, 0.04, 0.02])  #: small gaps at beta = 1
LINEAR_BETA = 2.0
LINEAR_P = np.array([0.1, 0.05, 0.025])
LIMIT_P, LIMIT_L = 4.0, 0.5  #: the rigid limit of frictionless contact at fixed p
LIMIT_K = np.array([1e4, 1e5, 1e6])
PEEL = dict(p_end=3.477, p=1.4, l=0.5, n_extent=17, centre=8, spacings=(4, 2, 1))


def _settings(settings):
    return Settings() if settings is None else settings


def _listed_t0(case, settings, p) -> float:
    """Pole height of ``case`` inflated to ``p`` (the state at the listed pressure)."""
    ds = inflate(case, settings, [float(p)])
    return float(datasets.at_pressure(ds, float(p)).t0)


def hencky_values(settings=None) -> Series:
    """``t0`` of the free unstretched membrane at :data:`HENCKY_P`."""
    s = _settings(settings)
    return Series(HENCKY_P, np.array([_listed_t0(Case(ALPHA, 1.0, 50.0, 10.0, "none", "hencky"),
                                                 s, p) for p in HENCKY_P]))


def hencky_row(v: Series, K=HENCKY, alpha=ALPHA, K_shot: float | None = None) -> Row:
    """``t0 / (p/E)^(1/3) -> K`` with an error ``~ p^(2/3)``; ``K_shot``: the constant of
    :func:`hencky_constant`, quoted beside the extrapolation (the verdict is against ``K``)."""
    X = v.X / hencky_t0(v.s, alpha, 1.0)
    q, lim = measured_order(v.s, X), richardson(v.s, X, 2.0 / 3.0)
    shot = ("" if K_shot is None else
            f" (our shooting of the Foppl-Hencky equations: {K_shot:.6f}, extrapolated / shot "
            f"- 1 = {lim / K_shot - 1.0:.1e})")
    return _row("Hencky's membrane, beta = 1, p -> 0",
                f"t0 -> {K} (p / (6 (1 + alpha)))^(1/3) (Hencky 1915, Fichter 1997; nu = 1/2, "
                f"E = 6 C1 (1 + alpha))",
                f"alpha = {alpha}; p: t0 / (p/E)^(1/3) = {_pairs(v.s, X)}; extrapolated "
                f"{lim:.6f}{shot}", q, 2.0 / 3.0, 0.05, lim / K - 1.0, HENCKY_DIGITS_TOL)


def onset_values(settings=None) -> Series:
    """Contact-onset pressures at the gaps :data:`ONSET_L` (``beta = 1``)."""
    s = _settings(settings)
    return Series(ONSET_L, np.array([contact_onset(Case(ALPHA, 1.0, 50.0, l, "frictionless",
                                                        "onset"), s) for l in ONSET_L]))


def onset_row(v: Series, K=HENCKY, alpha=ALPHA) -> Row:
    """``l (E / p_onset)^(1/3) -> K`` with an error ``~ l^2``."""
    X = v.s * (6.0 * (1.0 + alpha) / v.X) ** (1.0 / 3.0)
    q, lim = measured_order(v.s, X), richardson(v.s, X, 2.0)
    ref = hencky_onset(v.s, alpha, K)
    return _row("Small-gap contact onset, beta = 1, l -> 0",
                f"p_onset -> 6 (1 + alpha) (l / {K})^3",
                f"alpha = {alpha}; l: p_onset = {_pairs(v.s, v.X, '{:.6e}')} (closed form "
                f"{', '.join(f'{r:.6e}' for r in ref)}); l (E/p_onset)^(1/3) extrapolated "
                f"{lim:.6f}", q, 2.0, 0.1, lim / K - 1.0, HENCKY_DIGITS_TOL)


def linear_values(settings=None) -> Series:
    """``t0`` of the pre-stretched membrane (``beta = 2``) at the small pressures
    :data:`LINEAR_P`."""
    s = _settings(settings)
    case = Case(ALPHA, LINEAR_BETA, 50.0, 10.0, "none", "linear")
    return Series(LINEAR_P, np.array([_listed_t0(case, s, p) for p in LINEAR_P]))


def linear_row(v: Series, alpha=ALPHA, beta=LINEAR_BETA) -> Row:
    """``t0 / p -> 1 / (8 (1 - beta^-6) (1 + alpha beta^2))`` with an error ``~ p^2``."""
    X = v.X / v.s
    ref = float(linear_membrane_t0(1.0, alpha, beta))
    q, lim = measured_order(v.s, X), richardson(v.s, X, 2.0)
    return _row(f"Pre-stretched linear membrane, beta = {beta:g}, p -> 0",
                "t0 -> p / (8 (1 - beta^-6) (1 + alpha beta^2)) (uniform tension, "
                "docs/physics.md)",
                f"alpha = {alpha}; p: t0 / p = {_pairs(v.s, X, '{:.9f}')}; extrapolated "
                f"{lim:.9f}, closed form {ref:.9f}", q, 2.0, 0.1, lim / ref - 1.0, 1e-6)


class LimitValues(NamedTuple):
    """Frictionless states at :data:`LIMIT_P` for the stiffnesses ``k`` and on the rigid
    substrate: pole heights and contact radii."""

    k: np.ndarray
    t0: np.ndarray
    rho_star: np.ndarray
    t0_rigid: float
    rho_star_rigid: float


def limit_values(settings=None) -> LimitValues:
    """Frictionless inflation to :data:`LIMIT_P` at :data:`LIMIT_K` and at ``k = inf``."""
    s = _settings(settings)
    out = []
    for k in [*LIMIT_K, math.inf]:
        ds = inflate(Case(ALPHA, 1.0, float(k), LIMIT_L, "frictionless", "rigid_limit"), s,
                     [LIMIT_P])
        st = datasets.at_pressure(ds, LIMIT_P)
        out.append((float(st.t0), float(st.rho_star)))
    t0, rho = np.array(out).T
    return LimitValues(LIMIT_K, t0[:-1], rho[:-1], float(t0[-1]), float(rho[-1]))


def limit_rows(v: LimitValues, p=LIMIT_P, l=LIMIT_L) -> list[Row]:
    """``t0 - l -> p/k`` (order 1 in ``1/k``) and ``rho*(k) -> rho*(inf)`` (order 1/2)."""
    s = 1.0 / v.k
    q_t = measured_order(s, v.t0)
    rel_t = float(np.max(np.abs(v.k * (v.t0 - v.t0_rigid) / p - 1.0)))
    q_r, lim_r = measured_order(s, v.rho_star), richardson(s, v.rho_star, 0.5)
    head = f"alpha = {ALPHA}, beta = 1, l = {l}, frictionless, p = {p}"
    return [
        _row("Rigid limit of the pole height, k -> inf",
             "t0 - l -> p / k (the springs carry the pressure on the flat zone; rigid t0 = l)",
             f"{head}; k: k (t0 - l) / p = {_pairs(v.k, v.k * (v.t0 - v.t0_rigid) / p, '{:.12f}')};"
             f" rigid model t0 - l = {v.t0_rigid - l:.1e}", q_t, 1.0, 0.05, rel_t, 1e-6),
        _row("Rigid limit of the contact radius, k -> inf",
             "rho*(k) - rho*(inf) ~ k^(-1/2) (edge layer of width sqrt(t1/k)); rho*(inf) of "
             "the rigid model, Case(k=inf)",
             f"{head}; k: rho* = {_pairs(v.k, v.rho_star, '{:.9f}')}; extrapolated "
             f"{lim_r:.9f}, rigid model {v.rho_star_rigid:.9f}", q_r, 0.5, 0.05,
             lim_r / v.rho_star_rigid - 1.0, 1e-5),
    ]


class PeelValues(NamedTuple):
    """One rigid peel sweep at a fixed pressure: the columns of its points (extents ascending)."""

    x_star: np.ndarray
    rho_star: np.ndarray
    lam1_contact: np.ndarray
    s_plus: np.ndarray
    line_force: np.ndarray
    Pi: np.ndarray
    G: np.ndarray
    G_fd: np.ndarray


def peel_values(settings=None) -> PeelValues:
    """A rigid (``k = inf``) adhesive inflation to ``PEEL['p_end']`` and its peel sweep at
    ``PEEL['p']`` over ``PEEL['n_extent']`` equally spaced extents."""
    s = _settings(settings)
    inf = inflate(Case(ALPHA, 1.0, math.inf, PEEL["l"], "adhesive", "rigid_peel"), s,
                  [PEEL["p_end"]])
    ds = peel_sweep(inf, s, [PEEL["p"]], PEEL["n_extent"])
    ds = ds.sortby("x_star")
    return PeelValues(*(ds[v].values for v in ("x_star", "rho_star", "lam1_contact", "s_plus",
                                               "edge_line_force", "Pi", "G", "G_fd")))


def peel_row(v: PeelValues, alpha=ALPHA) -> Row:
    """``G`` in closed form at the centre extent against central differences of ``Pi(x*)``
    over the spacings ``PEEL['spacings']`` (error ``~ h^2``), Richardson-extrapolated."""
    i = PEEL["centre"]
    lam2 = v.rho_star[i] / v.x_star[i]
    lp, thp = outer_edge(v.s_plus[i], v.line_force[i], lam2, alpha)
    G_cf = rigid_edge_G(v.lam1_contact[i], lam2, lp, thp, alpha)
    m = np.array(PEEL["spacings"])
    h = m * (v.x_star[i + 1] - v.x_star[i])
    dPi = (v.Pi[i + m] - v.Pi[i - m]) / (v.x_star[i + m] - v.x_star[i - m])
    X = dPi / (v.rho_star[i] * v.lam1_contact[i])
    q, lim = measured_order(h, X), richardson(h, X, 2.0)
    return _row("Rigid no-slip edge: G against energy differences",
                "G = (w^- - w^+) / (lam1^- lam2) + t1^+ (lam1^+ / lam1^- - cos th^+) "
                "(docs/physics.md, 'G on a rigid substrate'; lam1^+, th^+ from the sweep's "
                "outer slope and edge line force)",
                f"alpha = {alpha}, beta = 1, l = {PEEL['l']}, k = inf, deflated from "
                f"p = {PEEL['p_end']} to p = {PEEL['p']}, x* = {v.x_star[i]:.5f}: closed form "
                f"G = {G_cf:.9f}; h: dPi/dx* / (rho* lam1^-) = {_pairs(h, X, '{:.9f}')}; "
                f"extrapolated {lim:.9f}; the solver's edge formula {v.G[i]:.9f}, its "
                f"energy-difference G_fd {v.G_fd[i]:.9f}", q, 2.0, 0.1, lim / G_cf - 1.0, 1e-5)


def validation(settings=None, log=None) -> list[Row]:
    """Every check: its states solved with ``settings`` (default :class:`Settings`); ``log``
    gets the CPU time of each."""
    rows = []
    K_shot = hencky_constant()
    for name, values, row in (("hencky", hencky_values,
                               lambda v: hencky_row(v, K_shot=K_shot)),
                              ("onset", onset_values, onset_row),
                              ("linear", linear_values, linear_row),
                              ("rigid limit", limit_values, limit_rows),
                              ("rigid peel", peel_values, peel_row)):
        tic = time.process_time()
        out = row(values(settings))
        rows.extend(out if isinstance(out, list) else [out])
        if log is not None:
            log(f"{name}: {time.process_time() - tic:.2f} s CPU")
    return rows


def to_markdown(rows: list[Row], settings: Settings | None = None) -> str:
    """The table of ``results/validation.md`` (with the solver ``settings`` the states were
    solved with, if given)."""
    used = "" if settings is None else ", ".join(f"{k}={v}" for k, v in
                                                  settings.as_attrs().items())
    lines = ["# Closed-form limits beside this solver", "",
             "Generated by `membrane_contact.validation` (derivations: "
             "docs/physics.md, 'Closed-form limits'). The order is measured from our values "
             "alone (differences of successive values); the limit is their Richardson "
             "extrapolation with the expected order. A "
             "row agrees when |order - expected| and the relative error of the limit are both "
             "within their tolerances.", "",
             *([f"Solver settings: {used}.", ""] if used else []),
             "| check | closed form | ours | order (expected +- tol) | relative error (tol) | "
             "verdict |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.check} | {r.closed_form} | {r.ours} | {r.order:.3f} "
                     f"({r.order_expected:.3g} +- {r.order_tol:g}) | {r.rel_error:.1e} "
                     f"({r.rel_tol:g}) | **{r.verdict}** |")
    n = {v: sum(r.verdict == v for r in rows) for v in ("agrees", "differs")}
    lines += ["", f"{n['agrees']} agree, {n['differs']} differ."]
    return "\n".join(lines) + "\n"
