r"""Equilibrium solvers for free and frictionless inflation, behind one interface.

One equilibrium has three scalars ``z = (lam0, t0, p)`` (pole stretch, pole height, pressure) and
two edge conditions (eqs. 20, 23)::

    r(z) = (rho(1/beta) - 1,  eta(1/beta)) = 0.

Fixing ``t0`` (displacement control, passes pressure maxima) or ``p`` (to land on a listed
pressure) leaves two unknowns. Two methods solve for them:

``fast`` (default)
    Newton shooting on the two free unknowns, Jacobian by forward differences, damped by
    backtracking; the whole iteration runs compiled (numba).
``paper``
    The paper's method (sec. 3.1): ``t0`` fixed, integrate until ``lam2 = beta``, then nested
    bisection: inner on ``p`` for ``gamma = 1/(beta x_f) = 1``, outer on ``lam0`` for
    ``delta = (t0 - t_f)/t0 = 1`` (eq. 24). A listed pressure is reached by a further bisection on
    ``t0``. It shares the compiled RK4 integrator with the fast method, so the comparison measures
    the root finding, not the language.

Both return :class:`State` objects carrying a status; a failure raises :class:`SolveError` naming
the case and what was being solved.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from .jit import njit

from . import integrator as itg
from .physics import stress_resultants

CONTACTS = {"none": itg.CONTACT_NONE, "frictionless": itg.CONTACT_FRICTIONLESS}


class SolveError(RuntimeError):
    """An equilibrium solve failed; the message names the case and the load step."""


@dataclass(frozen=True)
class Case:
    """Physical parameters of one run (non-dimensional, eq. 14)."""

    alpha: float
    beta: float
    k: float
    l: float
    contact: str = "none"
    name: str = "case"

    def __post_init__(self):
        # one numba specialisation for all cases: YAML integers (beta: 1) become floats
        for f in ("alpha", "beta", "k", "l"):
            object.__setattr__(self, f, float(getattr(self, f)))

    def describe(self) -> str:
        return (f"{self.name} (contact={self.contact}, alpha={self.alpha}, beta={self.beta}, "
                f"k={self.k}, l={self.l})")


@dataclass(frozen=True)
class Settings:
    """Numerical settings.

    n : intervals of the uniform material grid on ``[0, 1/beta]`` (RK4 steps; output grid).
    x0_frac : pole start ``x0 = x0_frac / (beta n)`` (a fraction of the first cell).
    tol : fast: max-norm of the edge residual; paper: bracket width of the bisections.
    max_iter : Newton iterations (fast) or bisection halvings per level (paper).
    lock_points : adhesive contact: nodes of the backward stencil of the locked map's slope
        (order of the history scheme in the edge advance; 1 = one strip locked per step).
    path_step : largest continuation step of a free/frictionless path in the scaled plane
        ``(t0/l, p/p_end)`` (paths.trace_inflation); sets the sampling density of a path.
    """

    method: str = "fast"
    n: int = 100
    x0_frac: float = 1e-2
    tol: float = 1e-12
    max_iter: int = 40
    lock_points: int = 4
    path_step: float = 0.02

    def __post_init__(self):
        for f in ("n", "max_iter", "lock_points"):
            object.__setattr__(self, f, int(getattr(self, f)))
        for f in ("x0_frac", "tol", "path_step"):
            object.__setattr__(self, f, float(getattr(self, f)))
        # the pole series is truncated at O(x0^4): its error grows as x0^3.75 (1e-9 at 0.5)
        if not 0.0 < self.x0_frac <= 0.5:
            raise ValueError(f"solver.x0_frac = {self.x0_frac}: must be in (0, 0.5]")
        if self.lock_points not in (1, 2, 3, 4):
            raise ValueError(f"solver.lock_points = {self.lock_points}: must be 1, 2, 3 or 4")

    def as_attrs(self) -> dict:
        return {"method": self.method, "n_grid": self.n, "x0_frac": self.x0_frac,
                "tol": self.tol, "max_iter": self.max_iter, "lock_points": self.lock_points,
                "path_step": self.path_step}


class State(NamedTuple):
    lam0: float
    t0: float
    p: float
    status: int  # 0 converged
    iterations: int
    residual: float


# ----------------------------------------------------------------------------------------------
# compiled root finders


@njit(cache=True)
def _residual(z, alpha, beta, k, l, contact, nodes, n, x0):
    st, rf, ef, xf, xs, rs = itg.shoot(z[0], z[1], z[2], alpha, beta, k, l, contact, nodes, n,
                                       x0, False, np.zeros((0, 4)))
    return st, rf - 1.0, ef


@njit(cache=True)
def _fd_jacobian(z, r0, r1, j1, alpha, beta, k, l, contact, nodes, n, x0):
    """Forward-difference Jacobian of the edge residual in the unknowns ``(z[0], z[j1])``."""
    J = np.empty((2, 2))
    for col in range(2):
        j = 0 if col == 0 else j1
        h = 1e-7 * max(1.0, abs(z[j]))
        zp = z.copy()
        zp[j] += h
        stp, a0, a1 = _residual(zp, alpha, beta, k, l, contact, nodes, n, x0)
        if stp != 0:
            zp[j] = z[j] - h
            stp, a0, a1 = _residual(zp, alpha, beta, k, l, contact, nodes, n, x0)
            h = -h
            if stp != 0:
                return False, J
        J[0, col] = (a0 - r0) / h
        J[1, col] = (a1 - r1) / h
    return True, J


@njit(cache=True)
def newton_solve(fix, z_in, alpha, beta, k, l, contact, nodes, n, x0, tol, max_iter, J_in,
                 have_J):
    """Newton-Broyden on the two unknowns other than ``z[fix]`` (``fix`` = 1: t0, 2: p).

    The Jacobian ``J_in`` of a neighbouring state (``have_J``) is reused and updated by Broyden's
    rank-one formula after each step; it is rebuilt by forward differences only when a step fails
    to lower the residual, and then a backtracking line search guards the step. Returns
    ``(status, z, iterations, residual, J)``; status 0 converged, 1 not converged, 2 integration
    breakdown at the start point.
    """
    z = z_in.copy()
    j1 = 2 if fix == 1 else 1
    st, r0, r1 = _residual(z, alpha, beta, k, l, contact, nodes, n, x0)
    J = J_in.copy()
    if st != 0:
        return 2, z, 0, math.inf, J
    res = max(abs(r0), abs(r1))
    fresh = False
    if not have_J:
        ok, J = _fd_jacobian(z, r0, r1, j1, alpha, beta, k, l, contact, nodes, n, x0)
        if not ok:
            return 1, z, 0, res, J
        fresh = True
    for it in range(max_iter):
        if res < tol:
            return 0, z, it, res, J
        det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
        if det == 0.0 or not math.isfinite(det):
            return 1, z, it, res, J
        d0 = -(J[1, 1] * r0 - J[0, 1] * r1) / det
        d1 = -(-J[1, 0] * r0 + J[0, 0] * r1) / det
        s = 1.0
        accepted = False
        for _ in range(30 if fresh else 1):
            zt = z.copy()
            zt[0] += s * d0
            zt[j1] += s * d1
            if zt[0] > 0.0:
                stt, t0_, t1_ = _residual(zt, alpha, beta, k, l, contact, nodes, n, x0)
                if stt == 0:
                    rt = max(abs(t0_), abs(t1_))
                    if rt < 0.5 * res or rt < tol or (fresh and rt < res):
                        # Broyden update with the step taken and the residual change
                        e0, e1 = s * d0, s * d1
                        y0 = t0_ - r0 - (J[0, 0] * e0 + J[0, 1] * e1)
                        y1 = t1_ - r1 - (J[1, 0] * e0 + J[1, 1] * e1)
                        nn = e0 * e0 + e1 * e1
                        J[0, 0] += y0 * e0 / nn
                        J[0, 1] += y0 * e1 / nn
                        J[1, 0] += y1 * e0 / nn
                        J[1, 1] += y1 * e1 / nn
                        z = zt
                        r0, r1, res = t0_, t1_, rt
                        accepted = True
                        break
            s *= 0.5
        if accepted:
            fresh = False
            continue
        if fresh:
            return 1, z, it + 1, res, J
        ok, J = _fd_jacobian(z, r0, r1, j1, alpha, beta, k, l, contact, nodes, n, x0)
        if not ok:
            return 1, z, it + 1, res, J
        fresh = True
    if res < tol:
        return 0, z, max_iter, res, J
    return 1, z, max_iter, res, J


@njit(cache=True)
def _gamma_delta(lam0, t0, p, alpha, beta, k, l, contact, nodes, n, x0):
    """Paper's deviation measures (eq. 24) from an integration stopped at ``lam2 = beta``."""
    st, rf, ef, xf, xs, rs = itg.shoot(lam0, t0, p, alpha, beta, k, l, contact, nodes, n, x0,
                                       True, np.zeros((0, 4)))
    if st == itg.BREAKDOWN:
        return st, math.nan, math.nan
    # lam2 never reached beta before the end of the extended grid: x_f is beyond it (gamma < 1)
    return st, 1.0 / (beta * xf), (t0 - ef) / t0


@njit(cache=True)
def _bisect_p(lam0, t0, p_lo, p_hi, alpha, beta, k, l, contact, nodes, n, x0, tol, max_iter):
    """Inner bisection: ``p`` with ``gamma = 1`` at fixed ``(lam0, t0)``; bracket expanded first."""
    # expand the bracket until gamma - 1 changes sign (gamma grows with p)
    if p_lo > p_hi:
        p_lo, p_hi = p_hi, p_lo
    width = max(p_hi - p_lo, 1e-12 * max(abs(p_hi), 1.0))
    for _ in range(60):
        st, g_lo, d = _gamma_delta(lam0, t0, p_lo, alpha, beta, k, l, contact, nodes, n, x0)
        if st != itg.BREAKDOWN and g_lo < 1.0:
            break
        width *= 2.0
        p_lo = max(p_lo - width, 0.0)
    for _ in range(60):
        st, g_hi, d = _gamma_delta(lam0, t0, p_hi, alpha, beta, k, l, contact, nodes, n, x0)
        if st != itg.BREAKDOWN and g_hi > 1.0:
            break
        width *= 2.0
        p_hi = p_hi + width
    delta = math.nan
    for _ in range(max_iter * 4):
        pm = 0.5 * (p_lo + p_hi)
        st, g, delta = _gamma_delta(lam0, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
        if st == itg.BREAKDOWN or g > 1.0:
            p_hi = pm
        else:
            p_lo = pm
        if p_hi - p_lo < tol * abs(p_hi):
            break
    pm = 0.5 * (p_lo + p_hi)
    st, g, delta = _gamma_delta(lam0, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
    return pm, delta


@njit(cache=True)
def paper_solve(t0, lam0_guess, p_guess, dlam, alpha, beta, k, l, contact, nodes, n, x0, tol,
                max_iter):
    """Nested bisection of sec. 3.1 at fixed ``t0``. Returns ``(status, lam0, p, halvings)``."""
    dp = 0.05 * max(p_guess, 0.1)
    lo, hi = lam0_guess - dlam, lam0_guess + dlam
    if lo <= 0.0:
        lo = 0.5 * lam0_guess
    p_lo, d_lo = _bisect_p(lo, t0, p_guess - dp, p_guess + dp, alpha, beta, k, l, contact, nodes,
                           n, x0, tol, max_iter)
    for _ in range(60):  # delta grows with lam0
        if d_lo < 1.0:
            break
        hi = lo
        lo = lo - 2.0 * dlam
        if lo <= 0.0:
            lo = 0.5 * hi
        p_lo, d_lo = _bisect_p(lo, t0, p_lo - dp, p_lo + dp, alpha, beta, k, l, contact, nodes,
                               n, x0, tol, max_iter)
    p_hi, d_hi = _bisect_p(hi, t0, p_guess - dp, p_guess + dp, alpha, beta, k, l, contact, nodes,
                           n, x0, tol, max_iter)
    for _ in range(60):
        if d_hi > 1.0:
            break
        lo, p_lo = hi, p_hi
        hi = hi + 2.0 * dlam
        p_hi, d_hi = _bisect_p(hi, t0, p_hi - dp, p_hi + dp, alpha, beta, k, l, contact, nodes,
                               n, x0, tol, max_iter)
    if not (d_lo < 1.0 < d_hi):
        return 1, lam0_guess, p_guess, 0
    halvings = 0
    pm = 0.5 * (p_lo + p_hi)
    for _ in range(max_iter * 4):
        lm = 0.5 * (lo + hi)
        # p(lam0) at fixed t0 may increase or decrease: the inner bracket is ordered and widened
        a, b = min(p_lo, p_hi), max(p_lo, p_hi)
        w = 0.1 * (b - a) + 1e-12 * b
        pm, dm = _bisect_p(lm, t0, a - w, b + w, alpha, beta, k, l, contact, nodes, n, x0, tol,
                           max_iter)
        halvings += 1
        if dm > 1.0:
            hi, p_hi = lm, pm
        else:
            lo, p_lo = lm, pm
        if hi - lo < tol * hi:
            break
    lm = 0.5 * (lo + hi)
    a, b = min(p_lo, p_hi), max(p_lo, p_hi)
    w = 0.1 * (b - a) + 1e-12 * b
    pm, dm = _bisect_p(lm, t0, a - w, b + w, alpha, beta, k, l, contact, nodes, n, x0, tol,
                       max_iter)
    # a bisection always ends somewhere: accept it only if it is a solution (eq. 24)
    st, g, d = _gamma_delta(lm, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
    # (a loose check: it rejects non-solutions, O(1) away, not a loose bisection tolerance)
    if st != 0 or not (abs(g - 1.0) < 1e-3 and abs(d - 1.0) < 1e-3):
        return 1, lm, pm, halvings
    return 0, lm, pm, halvings


# ----------------------------------------------------------------------------------------------
# the interface the path tracer and the run functions use


@dataclass
class Profile:
    """One equilibrium on the material grid. Arrays have shape ``(n + 1,)``."""

    x: np.ndarray
    rho: np.ndarray
    eta: np.ndarray
    lam1: np.ndarray
    lam2: np.ndarray
    th: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    sigma: np.ndarray
    x_star: float
    rho_star: float


@dataclass
class MembraneSolver:
    """Free / frictionless equilibrium solver for one :class:`Case` and :class:`Settings`."""

    case: Case
    settings: Settings = field(default_factory=Settings)

    def __post_init__(self):
        if self.case.contact not in CONTACTS:
            raise ValueError(f"contact {self.case.contact!r} not in {sorted(CONTACTS)}")
        s = self.settings
        if s.method not in ("fast", "paper"):
            raise ValueError(f"solver.method {s.method!r} not in ['fast', 'paper']")
        self._contact = CONTACTS[self.case.contact]
        self.nodes = itg.material_nodes(self.case.beta, s.n)
        self.nodes_ext = itg.material_nodes(self.case.beta, s.n, extend=2.0)
        self.x0 = s.x0_frac / (self.case.beta * s.n)
        self._jac: dict[int, np.ndarray] = {}  # last converged Jacobian per fixed unknown

    # -- pieces ---------------------------------------------------------------------------------
    def _args(self):
        c = self.case
        return c.alpha, c.beta, c.k, c.l, self._contact

    def residual(self, lam0: float, t0: float, p: float) -> tuple[float, float]:
        """Edge residual ``(rho(1/beta) - 1, eta(1/beta))`` (fast method's conditions)."""
        st, r0, r1 = _residual(np.array([lam0, t0, p]), *self._args(), self.nodes,
                               self.settings.n, self.x0)
        return (r0, r1) if st == 0 else (math.nan, math.nan)

    def _fail(self, what: str, guess, detail: str):
        raise SolveError(f"{self.case.describe()}: {what} did not converge with method "
                         f"{self.settings.method!r} from lam0={guess[0]:.6g}, t0={guess[1]:.6g}, "
                         f"p={guess[2]:.6g} ({detail})")

    # -- solves ---------------------------------------------------------------------------------
    def _newton(self, fix: int, z: np.ndarray):
        """Newton-Broyden from ``z``, reusing the last Jacobian of the same mode (a neighbour)."""
        s = self.settings
        J = self._jac.get(fix)
        st, z, it, res, Jn = newton_solve(fix, z, *self._args(), self.nodes, s.n, self.x0, s.tol,
                                          s.max_iter, J if J is not None else np.eye(2),
                                          J is not None)
        if st != 0 and J is not None:  # a stale Jacobian from far away: start afresh
            st, z, it, res, Jn = newton_solve(fix, z, *self._args(), self.nodes, s.n, self.x0,
                                              s.tol, s.max_iter, np.eye(2), False)
        if st == 0:
            self._jac[fix] = Jn
        return st, z, it, res

    def solve_at_t0(self, t0: float, guess: tuple[float, float, float]) -> State:
        """Equilibrium with the pole at height ``t0``; ``guess = (lam0, t0, p)``."""
        s = self.settings
        if s.method == "paper":
            dlam = 0.05 * abs(guess[0] - self.case.beta) + 1e-9
            st, lam0, p, it = paper_solve(t0, guess[0], guess[2], dlam, *self._args(),
                                          self.nodes_ext, s.n, self.x0, s.tol, s.max_iter)
            if st != 0:
                self._fail(f"pole height t0={t0:.6g}", guess, "no bracket for delta = 1")
            return State(lam0, t0, p, 0, it, 0.0)
        z = np.array([guess[0], t0, guess[2]], dtype=float)
        st, z, it, res = self._newton(1, z)
        if st != 0:
            self._fail(f"pole height t0={t0:.6g}", guess, f"residual {res:.3g} after {it} its")
        return State(z[0], z[1], z[2], 0, it, res)

    def solve_at_p(self, p: float, guess: tuple[float, float, float],
                   t0_bracket: tuple[float, float] | None = None) -> State:
        """Equilibrium at pressure ``p``. The paper method bisects on ``t0`` within ``t0_bracket``."""
        s = self.settings
        if s.method == "paper":
            if t0_bracket is None:
                raise ValueError("the paper method needs a t0 bracket to reach a pressure")
            return self._paper_at_p(p, guess, t0_bracket)
        z = np.array([guess[0], guess[1], p], dtype=float)
        st, z, it, res = self._newton(2, z)
        if st != 0:
            self._fail(f"pressure p={p:.6g}", guess, f"residual {res:.3g} after {it} its")
        return State(z[0], z[1], z[2], 0, it, res)

    def _paper_at_p(self, p, guess, bracket):
        lo, hi = bracket
        s_lo = self.solve_at_t0(lo, guess)
        s_hi = self.solve_at_t0(hi, guess)
        if not (min(s_lo.p, s_hi.p) <= p <= max(s_lo.p, s_hi.p)):
            self._fail(f"pressure p={p:.6g}", guess, "pressure outside the t0 bracket")
        up = s_hi.p > s_lo.p
        st = s_lo
        for _ in range(200):
            tm = 0.5 * (lo + hi)
            st = self.solve_at_t0(tm, (st.lam0, tm, st.p))
            if (st.p > p) == up:
                hi = tm
            else:
                lo = tm
            # land on the pressure to the method's tolerance (t0 may move little while p moves much)
            if abs(st.p - p) <= self.settings.tol * p or hi - lo < 1e-15 * hi:
                break
        return st

    # -- output ---------------------------------------------------------------------------------
    def profile(self, state: State) -> Profile:
        """The equilibrium fields on the material grid (nodes ``x_0 = 0 ... x_n = 1/beta``)."""
        c, s = self.case, self.settings
        out = np.zeros((s.n + 1, 4))
        if state.p == 0.0 and state.t0 == 0.0:  # the flat (pre-stretched) state, exactly
            x = np.concatenate([[0.0], self.nodes])
            out[:, 0], out[:, 2] = c.beta * x, c.beta
            st, xs, rs = 0, 0.0, 0.0
        else:
            st, rf, ef, xf, xs, rs = itg.shoot(state.lam0, state.t0, state.p, *self._args(),
                                               self.nodes, s.n, self.x0, False, out)
        if st != 0:
            raise SolveError(f"{c.describe()}: profile integration failed at p={state.p:.6g}")
        x = np.concatenate([[0.0], self.nodes])
        rho, eta, lam1, th = out.T
        lam2 = np.empty_like(rho)
        lam2[0] = state.lam0
        lam2[1:] = rho[1:] / x[1:]
        t1, t2 = stress_resultants.py_func(lam1, lam2, c.alpha)  # numpy, not compiled
        if c.contact == "frictionless":
            sigma = -c.k * np.clip(eta - c.l, 0.0, None)
        else:
            sigma = np.zeros_like(eta)
        return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, xs, rs)
