r"""Free and frictionless equilibria: :class:`MembraneSolver`, behind one interface for both methods.

One equilibrium has three scalars ``z = (lam0, t0, p)`` (pole stretch, pole height, pressure) and
two edge conditions (eqs. 20, 23)::

    r(z) = (rho(1/beta) - 1,  eta(1/beta)) = 0.

Fixing ``t0`` (displacement control, passes pressure maxima) or ``p`` (to land on a listed
pressure) leaves two unknowns. Two methods solve for them:

``fast`` (default)
    Newton-Broyden shooting on the two free unknowns (:func:`membrane_contact.newton.newton_free`),
    to the residual max-norm ``Settings.residual_tol``; the whole iteration runs compiled.
``paper``
    The paper's nested bisection at fixed ``t0`` (:func:`membrane_contact.bisection.paper_free`,
    sec. 3.1, eq. 24). A listed pressure is reached by a further bisection on ``t0`` here, to
    ``Settings.pressure_rtol``. It shares the compiled RK4 integrator with the fast method, so the
    comparison measures the root finding, not the language.

Both return :class:`~membrane_contact.types.State` objects; a failure raises
:class:`~membrane_contact.types.SolveError` naming the case and what was being solved.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import integrator as itg
from . import stiff
from .bisection import paper_free
from .newton import (LOWT_STRAIN, free_residual, low_tension, low_tension_rel, newton_free,
                     strain_scale)
from .physics import stress_resultants
from .types import (NUM_INTEGRATION, NUM_STIFF, OK, Case, Kind, Profile, Settings, SolveError,
                    State, status_message)

CONTACTS = {"none": itg.CONTACT_NONE, "frictionless": itg.CONTACT_FRICTIONLESS}
STIFF_K = 1e3  #: from this k on a predicted pole height is bounded by the penetration p/k
PENETRATION_BOUND = 10.0  #: ... a predicted t0 - l beyond this many p/k is reset to p/k
ONSET_OVERSHOOT = 0.05  #: ... and a step from out of contact lands this fraction past the onset
T0_HALVINGS = 200  # paper method: cap on the bisection on t0 that lands on a pressure
PLAIN_SCALES = np.array([0.0, 0.0, 0.0, 1.0, 1.0])  #: newton_free's plain steps and residual


def low_tension_scales(beta: float, z) -> np.ndarray:
    """``(h_lam0, h_t0, h_p, w_rho, w_eta)`` of :func:`~.newton.newton_free` for the state
    ``z = (lam0, t0, p)``: :data:`PLAIN_SCALES` where the strain scale ``e``
    (:func:`strain_scale`) is at least :data:`LOWT_STRAIN` and the pole height at least
    :data:`~.newton.LOWT_HEIGHT`; else difference steps relative to the unknowns' own scales (``e``,
    ``t0``, ``p``) and the residuals weighted by ``1/e`` (the radial one, a strain) and ``1/t0``
    (the height: with a pre-stretch, ``t0 ~ p`` and the plain absolute tolerance would measure a
    height of ``1e-10`` to 1 %). The relative step ``max(1e-7, 1e-8 / sqrt(e))`` (at most 1e-3)
    balances the residual's round-off, ``~1e-16/e`` relative, against its curvature on the scale
    ``e`` (docs/physics.md, 'The low-tension regime')."""
    lam0, t0, p = float(z[0]), abs(float(z[1])), abs(float(z[2]))
    e = strain_scale(beta, lam0, t0)
    if not low_tension(e, t0) or t0 == 0.0 or p == 0.0:
        return PLAIN_SCALES
    rel = low_tension_rel(e)
    return np.array([rel * e, rel * t0, rel * p, 1.0 / e, 1.0 / t0])


def foppl_guess(beta: float, alpha: float, p: float, b: State) -> tuple[float, float, float]:
    """``(lam0, t0, p)``: a near-flat state at the pressure ``p`` below the state ``b``, from the
    two-term membrane law ``p = 4 t0 (T_pre + c t0^2)`` (the pre-stretch's tension ``T_pre =
    t1(beta, beta)`` and the stretching's, ``~ t0^2``; ``c >= 0`` fitted to ``b``), with the
    pole's strain beyond the pre-stretch ``lam0 - beta ~ t0^2`` (docs/physics.md, 'The
    low-tension regime'). At ``beta = 1`` it is Hencky's similarity ``t0 ~ p^(1/3)``, at
    ``beta > 1`` and small ``p`` the linear membrane ``t0 ~ p``."""
    t_pre = stress_resultants(beta, beta, alpha)[0]
    c = max(0.0, (b.p / (4.0 * b.t0) - t_pre) / (b.t0 * b.t0))
    t0 = p / (4.0 * t_pre) if c == 0.0 else b.t0 * (p / b.p) ** (1.0 / 3.0)
    for _ in range(60):  # Newton on the monotone cubic 4 c t0^3 + 4 T_pre t0 - p = 0
        f = 4.0 * t0 * (t_pre + c * t0 * t0) - p
        t0 -= f / (4.0 * t_pre + 12.0 * c * t0 * t0)
        if abs(f) <= 1e-15 * p:
            break
    return beta + (b.lam0 - beta) * (t0 / b.t0) ** 2, t0, p


@dataclass
class MembraneSolver:
    """Free / frictionless equilibrium solver for one :class:`Case` and :class:`Settings`."""

    case: Case
    settings: Settings = field(default_factory=Settings)

    def __post_init__(self):
        if self.case.contact not in CONTACTS:
            raise ValueError(f"contact {self.case.contact!r} not in {sorted(CONTACTS)}")
        s = self.settings
        self._contact = CONTACTS[self.case.contact]
        c = self.case
        self._case_args = (c.alpha, c.beta, c.k, c.l, self._contact)
        self.nodes = itg.material_nodes(self.case.beta, s.n)
        self.nodes_ext = itg.material_nodes(self.case.beta, s.n, extend=2.0)
        self.x0 = s.x0_frac / (self.case.beta * s.n)
        self._jac: dict[int, tuple] = {}  # last converged (Jacobian, its scales) per fixed unknown
        self.stiff_state = stiff.StiffState()  # multiple shooting on stiff contact zones
        self._twin = None  # the same membrane without the substrate (solve_onset)

    # -- pieces ---------------------------------------------------------------------------------
    @property
    def shooting(self) -> str:
        """``single`` or ``multiple(<segments>)``: how the states were shot (dataset attribute)."""
        return self.stiff_state.attr

    def residual(self, lam0: float, t0: float, p: float) -> tuple[float, float]:
        """Edge residual ``(rho(1/beta) - 1, eta(1/beta))`` (fast method's conditions)."""
        st, r0, r1 = free_residual(np.array([lam0, t0, p]), *self.case_args, self.nodes,
                                   self.settings.n, self.x0)
        return (r0, r1) if st == OK else (math.nan, math.nan)

    @property
    def case_args(self) -> tuple:
        """``(alpha, beta, k, l, contact code)``: the case as the compiled kernels take it."""
        return self._case_args

    def _fail(self, what: str, guess, detail: str, status: int | None = None):
        """A numerical failure of one solve (no physical reason: the continuation halves its
        step, or names the physical reason of the path, :func:`~.continuation.physical_stop`);
        ``err.status`` is the kernel's status code (``BREAKDOWN``: at the guess itself)."""
        err = SolveError(f"{self.case.describe()}: {what}: the {self.settings.method!r} root "
                         f"finder from lam0={guess[0]:.6g}, t0={guess[1]:.6g}, p={guess[2]:.6g} "
                         f"found no state ({detail})")
        err.status = status
        raise err

    # -- what the continuation asks of the model ----------------------------------------------
    @property
    def stiff(self) -> bool:
        """Frictionless contact on a stiff substrate (``k >= STIFF_K``, fast method): in contact
        the pole height is pinned by the penetration ``t0 - l ~ p/k``. Stiff is relative to the
        membrane's tension: where the onset is in the low-tension regime (its strain scale
        ``e = max(beta - 1, l^2)`` below ``LOWT_STRAIN``), the tension there, ``12 (1 + alpha)
        e``, divides ``k`` (docs/physics.md, 'The low-tension regime': ``k = 50`` at ``l = 1e-4`` is
        as stiff as ``k = 4e8`` under a tension of 1)."""
        c = self.case
        return (c.contact == "frictionless" and self.settings.method != "paper"
                and self.relative_stiffness >= STIFF_K)

    @property
    def relative_stiffness(self) -> float:
        """``k`` relative to the membrane's tension at the onset (:attr:`stiff`): ``k`` itself
        outside the low-tension regime."""
        c = self.case
        e = strain_scale(c.beta, c.beta, c.l)
        return c.k if not e < LOWT_STRAIN else c.k / (12.0 * (1.0 + c.alpha) * e)

    #: the path model of :func:`membrane_contact.continuation.trace`: its unknowns, the scale of
    #: the pole height in the step metric, the height of the onset event
    unknowns = ("lam0", "t0", "p")

    @property
    def path_scale(self) -> float:
        return self.case.l

    @property
    def onset_height(self) -> float:
        return self.case.l

    @staticmethod
    def vector(st: State) -> np.ndarray:
        return np.array([st.lam0, st.t0, st.p])

    def path_start(self, pressures):
        """``(head, prev, cur)`` of a path from the flat state: the flat state (listed if
        ``p = 0`` is), then the spherical cap of pole height ``min(0.02, l/10)``."""
        from .continuation import cap_guess

        c = self.case
        flat = State(c.beta, 0.0, 0.0, OK, 0, 0.0)
        t0 = min(0.02, 0.1 * c.l)
        cur = self.solve_at_t0(t0, cap_guess(c.beta, c.alpha, t0))
        return [(flat, Kind.LISTED if any(p == 0.0 for p in pressures) else Kind.FLAT)], flat, cur

    def solve_at(self, i: int, value: float, guess) -> State:
        """The state with the unknown ``i`` of ``(lam0, t0, p)`` fixed at ``value``."""
        if i == 2:
            return self.solve_at_p(value, guess)
        if i == 1:
            return self.solve_at_t0(value, guess)
        return self.solve_at_lam0(value, guess)

    def solve_between(self, p: float, guess, a: State, b: State) -> State:
        """The state at ``p`` between the path states ``a`` and ``b`` (the paper method bisects
        on ``t0`` between them). Between the flat state and the first cap, where the linear
        guess puts a near-flat state far off the path (``t0 ~ p^(1/3)`` at ``beta = 1``), the
        fast method starts from :func:`foppl_guess` instead."""
        if (self.settings.method != "paper" and a.p == 0.0 and a.t0 == 0.0 and 0.0 < p < b.p
                and low_tension_scales(self.case.beta, guess) is not PLAIN_SCALES):
            guess = foppl_guess(self.case.beta, self.case.alpha, p, b)
        return self.solve_at_p(p, guess, t0_bracket=(a.t0, b.t0))

    def admit(self, st: State, p_max: float, targets) -> None:
        """Every state of a free or frictionless path may be followed by more."""

    def natural_parameters(self, order, z_prev, z_cur):
        """The natural parameters (indices of ``z = (lam0, t0, p)``) of the continuation's
        ``order`` that the model can be solved at from ``z_cur`` (the state before: ``z_prev``).
        The paper's method: only ``t0``, as the paper does. In contact on a stiff substrate not
        ``t0``: a step in ``t0`` is a step in ``p``
        magnified ``k`` times (its trials fail with residuals ~1e4); and from the landing just
        past the onset (the state before it out of contact) not ``lam0`` either: the secant
        there is the free path's (its ``lam0`` trials failed with residuals 1e1-1e3)."""
        if self.settings.method == "paper":  # the paper's method: always at fixed t0
            return (1,)
        l = self.case.l
        if not (self.stiff and z_cur[1] > l):
            return order
        return tuple(q for q in order if q != 1 and (q != 0 or z_prev[1] > l))

    def bounded_predictor(self, z_cur, step, f, guess):
        """``(guess, onset_step)`` where the secant predictor ``guess = z_cur + f step`` runs
        deep into a stiff substrate (``t0 - l`` beyond ``PENETRATION_BOUND p/k``), else None.
        In contact the spring carries the pressure at the pole plus the membrane's push,
        ``k (t0 - l) = p + O(T curvature)``: a penetration of order ``p/k`` (1-2 ``p/k``
        measured), not the free path's slope; the pole height is predicted at ``l + p/k`` and
        the state landed on at fixed ``p``. From out of contact (``onset_step``) the step lands
        ``ONSET_OVERSHOOT`` of the rest of the secant past the onset: the contact zone grows like
        ``sqrt(p - p_on)`` there, by many cells in one step of the free path's length."""
        c = self.case
        if not (self.stiff and guess[1] > c.l + PENETRATION_BOUND * abs(guess[2]) / c.k):
            return None
        onset_step = False
        if z_cur[1] < c.l < guess[1]:
            f_on = (c.l - z_cur[1]) / (guess[1] - z_cur[1])
            guess = z_cur + step * f * (f_on + ONSET_OVERSHOOT * (1.0 - f_on))
            onset_step = True
        guess[1] = c.l + abs(guess[2]) / c.k
        return guess, onset_step

    def numerical_limit(self, cur: State, err: SolveError) -> SolveError:
        """The numerical failure ``err`` of a path at ``cur``, with what the user can do about
        it on a very stiff frictionless substrate: there the penetration ``t0 - l`` is a few ulps
        of ``t0`` times the contact zone's amplification, and the rigid model is the limit."""
        c = self.case
        if c.contact != "frictionless" or not self.relative_stiffness >= STIFF_K or math.isinf(c.k):
            return err
        pen = cur.t0 - c.l
        return SolveError(f"{err} [the path stopped at p={cur.p:.6g} with a penetration t0 - l = "
                          f"{pen:.3g} on k={c.k:g}: the residual there stays above residual_tol "
                          f"(the penetration is a few ulps of t0 times the contact zone's "
                          f"amplification); a finer grid (solver.n) or the rigid substrate "
                          f"(k: .inf, penetration 0) may go on]", limit=NUM_STIFF)

    # -- solves ---------------------------------------------------------------------------------
    def _newton(self, fix: int, z: np.ndarray):
        """Single shooting, or multiple shooting where the contact zone is stiff
        (:func:`membrane_contact.stiff.solve_free_dispatch`)."""
        return stiff.solve_free_dispatch(self, fix, z)

    def discard_last(self) -> None:
        """The last solved state was not accepted (the continuation saw a branch jump): it is
        not the neighbour of the next solve."""
        self.stiff_state.undo()

    def newton_single(self, fix: int, z: np.ndarray, max_iter: int | None = None):
        """Newton-Broyden from ``z``, reusing the last Jacobian of the same mode (a neighbour);
        at most ``max_iter`` iterations (default ``settings.newton_max_iter``)."""
        s = self.settings
        sc = low_tension_scales(self.case.beta, z)
        J = self._jac.get(fix)
        if J is not None and J[1] is not sc and not np.array_equal(J[1][3:], sc[3:]):
            J = (J[0] * (sc[3:] / J[1][3:])[:, None], sc)  # the weighted residual's Jacobian
        args = (*self.case_args, self.nodes, s.n, self.x0, s.residual_tol,
                s.newton_max_iter if max_iter is None else max_iter)
        st, z, it, res, Jn, shots = newton_free(fix, z, *args,
                                                J[0] if J is not None else np.eye(2),
                                                J is not None, sc)
        if st != OK and J is not None:  # a stale Jacobian from far away: start afresh
            st, z, it, res, Jn, more = newton_free(fix, z, *args, np.eye(2), False, sc)
            shots += more
        if st == OK:
            self._jac[fix] = (Jn, sc)
        return st, z, it, res, shots

    def solve_at_t0(self, t0: float, guess: tuple[float, float, float]) -> State:
        """Equilibrium with the pole at height ``t0``; ``guess = (lam0, t0, p)``."""
        s = self.settings
        if s.method == "paper":
            dlam = 0.05 * abs(guess[0] - self.case.beta) + 1e-9
            st, lam0, p, it = paper_free(t0, guess[0], guess[2], dlam, *self.case_args,
                                         self.nodes_ext, s.n, self.x0, s.bracket_rtol,
                                         s.max_halvings)
            if st != OK:
                self._fail(f"pole height t0={t0:.6g}", guess,
                           f"{status_message(st)}: no bracket for delta = 1")
            return State(lam0, t0, p, OK, it, 0.0)
        z = np.array([guess[0], t0, guess[2]], dtype=float)
        st, z, it, res, shots = self._newton(1, z)
        if st != OK:
            self._fail(f"pole height t0={t0:.6g}", guess,
                       f"{status_message(st)}: residual {res:.3g} after {it} its", st)
        return State(z[0], z[1], z[2], OK, it, res, shots)

    def solve_onset(self, guess: tuple[float, float, float]) -> State:
        """The contact onset ``t0 = l``: the membrane touches the substrate at the pole only, so
        it is the free membrane of pole height ``l``, solved without the spring. (With it, the
        residual has a kink at ``t0 = l`` whose stiff side, ``k (eta - l)`` of a rounding
        error in ``eta``, sets a floor of ``1e-9`` at ``k = 1e6``.) The paper method, which
        never meets that floor, solves it as any other pole height."""
        if self.settings.method == "paper" or self.case.contact == "none":
            return self.solve_at_t0(self.case.l, guess)
        if self._twin is None:
            self._twin = MembraneSolver(replace(self.case, contact="none"), self.settings)
        return self._twin.solve_at_t0(self.case.l, guess)

    def solve_at_lam0(self, lam0: float, guess: tuple[float, float, float]) -> State:
        """Equilibrium with the pole stretch ``lam0`` (fast method only): the continuation's third
        natural parameter, where ``t0`` and ``p`` are both stationary along the path."""
        z = np.array([lam0, guess[1], guess[2]], dtype=float)
        st, z, it, res, shots = self._newton(0, z)
        if st != OK:
            self._fail(f"pole stretch lam0={lam0:.6g}", guess,
                       f"{status_message(st)}: residual {res:.3g} after {it} its", st)
        return State(z[0], z[1], z[2], OK, it, res, shots)

    def solve_at_p(self, p: float, guess: tuple[float, float, float],
                   t0_bracket: tuple[float, float] | None = None) -> State:
        """Equilibrium at pressure ``p``. The paper method bisects on ``t0`` within ``t0_bracket``."""
        s = self.settings
        if s.method == "paper":
            if t0_bracket is None:
                raise ValueError("the paper method needs a t0 bracket to reach a pressure")
            return self._paper_at_p(p, guess, t0_bracket)
        z = np.array([guess[0], guess[1], p], dtype=float)
        st, z, it, res, shots = self._newton(2, z)
        if st != OK:
            self._fail(f"pressure p={p:.6g}", guess,
                       f"{status_message(st)}: residual {res:.3g} after {it} its", st)
        return State(z[0], z[1], z[2], OK, it, res, shots)

    def _paper_at_p(self, p, guess, bracket):
        lo, hi = bracket
        s_lo = self.solve_at_t0(lo, guess)
        s_hi = self.solve_at_t0(hi, guess)
        if not (min(s_lo.p, s_hi.p) <= p <= max(s_lo.p, s_hi.p)):
            self._fail(f"pressure p={p:.6g}", guess, "pressure outside the t0 bracket")
        up = s_hi.p > s_lo.p
        st = s_lo
        for _ in range(T0_HALVINGS):
            tm = 0.5 * (lo + hi)
            st = self.solve_at_t0(tm, (st.lam0, tm, st.p))
            if (st.p > p) == up:
                hi = tm
            else:
                lo = tm
            # land on the pressure to the method's tolerance (t0 may move little while p moves much)
            if abs(st.p - p) <= self.settings.pressure_rtol * p or hi - lo < 1e-15 * hi:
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
            st, xs, rs = self.stiff_state.profile(state, out)  # a multiple-shooting solve's nodes
            if st is None:
                st, rf, ef, xf, xs, rs = itg.shoot(state.lam0, state.t0, state.p, *self.case_args,
                                                   self.nodes, s.n, self.x0, False, out)
        if st != OK:
            raise SolveError(f"{c.describe()}: profile integration failed at p={state.p:.6g} "
                             f"({status_message(st)})", limit=NUM_INTEGRATION)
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
        return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, xs, rs,
                       c.l if xs > 0 else 0.0)  # a frictionless edge is at eta = l
