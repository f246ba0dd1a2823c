r"""States with a locked zone (adhesive contact): :class:`AdhesiveSolver`, both methods.

What is integrated, and the locked map, are in :mod:`membrane_contact.locked`; the root finders in
:mod:`~membrane_contact.newton` (``fast``) and :mod:`~membrane_contact.bisection` (``paper``). Three
kinds of state (docs/physics.md, 'Unknowns of the adhesive states'):

- an inflation *node state*: the edge on a new grid node ``x* = x_j``, unknowns ``(t0, p, s_j)``;
- an inflation *pressure state*: a listed pressure between two nodes, unknowns ``(t0, x*, s*)``
  on the trial interval ``[x_J, x*]``;
- a *fixed-zone state* (deflation, peeling): the locked zone ``[0, x*]`` at pressure ``p``,
  unknowns ``(t0, s+)``.

:func:`parent_of` checks that a dataset is an adhesive inflation a deflation or peel can start
from and returns its case and locked map.
"""
from __future__ import annotations

import numpy as np

from . import bisection, stiff
from .integrator import material_nodes
from .locked import LockedMap, LockedShot, shoot
from .ms_locked import FIXED, NODE, SIDE
from .newton import PLAIN_INFLATION, newton_contact, newton_inflation
from .physics import stress_resultants
from .continuation import physical_stop
from .solvers import LOWT_STRAIN, strain_scale
from .fixed_zone import Step
from .types import (CLAMPED_EDGE, NO_CONTACT, NUM_INTEGRATION, OK, PRESSURE_MAXIMUM, Case,
                    ContactRun, Kind, Profile, Settings, SolveError, status_message, stop)

X_HALVINGS = 200  # paper method: cap on the bisection on x* that lands on a listed pressure


def low_tension_scales(case: Case, zz, fix_x: bool, p_fixed: float) -> np.ndarray:
    """The difference steps and residual weights of
    :func:`~.newton.newton_inflation` for the adhesive inflation state ``zz = (t0, p or
    x*, s)``: :data:`~.newton.PLAIN_INFLATION` where the strain scale ``e``
    (:func:`~.solvers.strain_scale` of ``s`` and ``t0``) is at least
    :data:`~.solvers.LOWT_STRAIN`; else steps relative to the unknowns' scales (``t0``: the
    smaller of ``t0`` and the penetration ``d = max(|t0 - l|, p/k)``; ``p``; ``s``: ``e``; ``x*``
    keeps its plain step) and the residuals ``(eta(x*) - l, rho(1/beta) - 1, eta(1/beta))``
    weighted by ``(1/d, 1/e, 1/t0)`` (docs/physics.md, 'The low-tension regime')."""
    t0, s_edge = abs(float(zz[0])), float(zz[2])
    p = float(zz[1]) if fix_x else float(p_fixed)
    e = strain_scale(case.beta, s_edge, t0)
    if not e < LOWT_STRAIN or t0 == 0.0 or p <= 0.0 or not 0.0 < case.k < np.inf:
        return PLAIN_INFLATION
    d = max(abs(t0 - case.l), p / case.k)
    rel = min(1e-3, max(1e-7, 1e-8 / np.sqrt(e)))
    return np.array([rel * min(t0, d), rel * p if fix_x else 0.0, rel * e, 1.0 / d, 1.0 / e,
                     1.0 / t0])


def parent_of(inflation, settings: Settings, stage: str, name: str | None = None):
    """``(case, locked map)`` of the adhesive ``inflation`` dataset a ``stage`` (deflation or peel)
    run starts from; a ``ValueError`` unless it is one, computed on the same grid."""
    if inflation.attrs.get("contact") != "adhesive" or inflation.attrs.get("stage") != "inflation":
        raise ValueError(f"{stage} needs an adhesive inflation dataset")
    if settings.n != int(inflation.attrs["n_grid"]):
        raise ValueError(f"{stage} must use the inflation's grid (solver.n)")
    return Case.from_attrs(inflation.attrs, name), LockedMap.from_dataset(inflation)


class AdhesiveSolver:
    """Adhesive states for one case: inflation march, side states, fixed-zone states."""

    def __init__(self, case: Case, settings: Settings):
        self.case, self.settings = case, settings
        self.n = settings.n
        self.h = 1.0 / (case.beta * settings.n)
        self.x0 = settings.x0_frac * self.h
        self._jac: dict[bool, tuple] = {}  # last (Jacobian, its scales) per kind of inflation solve
        self.stiff_state = stiff.StiffState()  # multiple shooting on stiff locked zones
        self.x = np.concatenate([[0.0], material_nodes(case.beta, settings.n)])  # output grid

    @property
    def case_args(self) -> tuple:
        """``(alpha, beta, k, l)``: the case as the compiled kernels take it."""
        c = self.case
        return c.alpha, c.beta, c.k, c.l

    @property
    def shooting(self) -> str:
        """``single`` or ``multiple(<segments>)``: how the states were shot (dataset attribute)."""
        return self.stiff_state.attr

    def fail(self, what, detail, status=None):
        """A numerical failure (no physical reason): what was solved, the kernel status, the
        residual and iterations in ``detail``."""
        why = "" if status is None else f"{status_message(status)}; "
        raise SolveError(f"{self.case.describe()}: adhesive {what}: no solution of the edge "
                         f"conditions ({why}{detail})")

    # -- inflation --------------------------------------------------------------------------
    def inflation_state(self, lm: LockedMap, guess, x_edge=None, p=None):
        """Solve the state whose edge is ``x_edge`` (a new node) or whose pressure is ``p``.

        ``guess = (t0, p, s)`` for a node state, ``(t0, x*, s)`` for a pressure state. The trial
        interval is ``[lm.x_end, x*]``; ``lm`` is not changed.
        """
        s = self.settings
        fix_x = x_edge is not None
        if s.method == "paper":
            return (self._paper_node(lm, guess, x_edge) if fix_x
                    else self._paper_at_p(lm, guess, p))
        txs, tss, npts = lm.stencil(0.0)
        zz = np.array(guess, dtype=float)
        args = (fix_x, x_edge if fix_x else 0.0, p if p is not None else 0.0, *self.case_args,
                self.h, lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts, self.n, self.x0, s.residual_tol,
                s.newton_max_iter)

        sc = low_tension_scales(self.case, zz, fix_x, 0.0 if p is None else float(p))

        def single():
            J = self._jac.get(fix_x)
            if J is not None and J[1] is not sc and not np.array_equal(J[1][3:], sc[3:]):
                J = (J[0] * (sc[3:] / J[1][3:])[:, None], sc)  # the weighted residual's
            st, zz1, it, res, Jn = newton_inflation(
                zz, *args, J[0] if J is not None else np.eye(3), J is not None, sc)
            if st != OK and J is not None:  # a stale Jacobian: start afresh
                st, zz1, it, res, Jn = newton_inflation(zz, *args, np.eye(3), False, sc)
            if st == OK:
                self._jac[fix_x] = (Jn, sc)
            return st, zz1, it, res

        # single shooting, or multiple shooting on a stiff locked zone (stiff.py)
        st, zz, it, res = stiff.locked_dispatch(
            self, NODE if fix_x else SIDE, lm, guess,
            0.0 if p is None else float(p), float(x_edge) if fix_x else 0.0, single)
        what = f"inflation state x*={x_edge:.6g}" if fix_x else f"inflation state p={p:.6g}"
        if st != OK:
            self.fail(what, f"residual {res:.3g} after {it} iterations, guess {guess}", st)
        return zz, it, res

    def integrate(self, lm: LockedMap, t0, p, x_edge, mode, s_plus):
        """Integrate the state with the locked zone ``[0, x_edge]`` of ``lm`` (mode 0: inflation,
        1: fixed zone with outer slope ``s_plus``). Returns ``(out, shot)``: ``out`` (n + 1, 4)
        holds ``(rho, eta, lam1, th)`` at the nodes, ``shot`` the :class:`~.locked.LockedShot`."""
        out = np.zeros((self.n + 1, 4))
        ms = stiff.locked_profile(self, t0, p, x_edge, mode, s_plus)
        if ms is None and mode == 1:  # a stiff fixed zone no longer kept: solved again
            ms = stiff.locked_resolve(self, lm, t0, p, x_edge, s_plus)
        if ms is not None:  # solved by multiple shooting: its nodes (a single shot would blow up)
            out[:] = ms[0]
            return out, LockedShot(OK, out[-1, 0], out[-1, 1], ms[2], ms[1], *ms[3], p)
        shot = shoot(lm, t0, p, x_edge, mode, s_plus, *self.case_args, self.n, self.x0, out)
        if shot.status != OK:
            raise SolveError(f"{self.case.describe()}: adhesive profile failed at p={p:.6g} "
                             f"({status_message(shot.status)})", limit=NUM_INTEGRATION)
        return out, shot

    def profile(self, lm: LockedMap, t0, p, x_edge, mode, s_plus, lam0) -> Profile:
        """The fields of a state (:meth:`integrate`) on the material grid; ``lam0`` is the locked
        pole stretch. The spring acts on the whole locked zone, in tension too."""
        c = self.case
        out, shot = self.integrate(lm, t0, p, x_edge, mode, s_plus)
        x = self.x
        rho, eta, lam1, th = out.T
        lam2 = np.empty_like(rho)
        lam2[0] = lam0
        lam2[1:] = rho[1:] / x[1:]
        t1, t2 = stress_resultants.py_func(lam1, lam2, c.alpha)  # numpy: no array compile
        inside = x <= x_edge * (1.0 + 1e-12)
        sigma = np.where(inside, -c.k * (eta - c.l), 0.0)
        return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, x_edge, float(lm(x_edge)[0]),
                       shot.eta_edge)

    def contact_state(self, lm: LockedMap, p, guess, x_edge=None):
        """Locked zone ``[0, x_edge]`` (default ``lm.x_end``) at pressure ``p``; ``guess = (t0, s+)``."""
        s = self.settings
        x_edge = lm.x_end if x_edge is None else float(x_edge)
        if s.method == "paper":
            return self._paper_fixed_zone(lm, p, guess, x_edge)
        zz = np.array(guess, dtype=float)

        def single():
            return newton_contact(zz, p, x_edge, *self.case_args, self.h, lm.coef, lm.R, lm.xa,
                                  lm.m, self.n, self.x0, s.residual_tol, s.newton_max_iter)

        # single shooting, or multiple shooting on a stiff locked zone (stiff.py)
        st, zz, it, res = stiff.locked_dispatch(self, FIXED, lm, zz, float(p), x_edge, single)
        if st != OK:
            self.fail(f"state p={p:.6g} with x*={x_edge:.6g}",
                      f"residual {res:.3g} after {it} iterations", st)
        return zz, it, res

    # -- the paper's nested bisection (bisection.paper_locked) -------------------------------
    def _paper(self, mode, lm, a, b, p_fixed, x_edge, what):
        """One nested-bisection solve: ``(t0, p, a, b)``, outer halvings, residual; or a
        SolveError naming the state."""
        s = self.settings
        txs, tss, npts = lm.stencil(0.0)
        wa, wb = 1e-3 * max(1.0, abs(a)), 1e-3 * max(1.0, abs(b))
        st, t0, pp, aa, bb, halvings, shots, res = bisection.paper_locked(
            mode, a, b, wa, wb, p_fixed, x_edge, *self.case_args, self.h, lm.coef, lm.R, lm.xa,
            lm.m, txs, tss, npts, self.n, self.x0, s.bracket_rtol, s.max_halvings)
        if st != OK:
            self.fail(what, f"nested bisection from ({a:.6g}, {b:.6g}), residual {res:.3g}, "
                            f"{shots} shots", st)
        return (t0, pp, aa, bb), halvings, res

    def _paper_node(self, lm, guess, x_edge):
        t0, p, s_edge = guess
        q0 = p - self.case.k * (t0 - self.case.l)
        (t0, p, _, s_edge), halvings, res = self._paper(0, lm, q0, s_edge, 0.0, x_edge,
                                                        f"inflation state x*={x_edge:.6g}")
        return np.array([t0, p, s_edge]), halvings, res

    def _paper_at_p(self, lm, guess, p):
        """Bisection on ``x*`` in the trial interval until the node-type solve lands on ``p``
        (as the free paper method bisects on ``t0``); its iterations are the ``x*`` halvings."""
        c, h = self.case, self.h
        t0, x_g, s_g = guess
        lo_lim, hi_lim = lm.x_end + 1e-6 * h, lm.x_end + h
        q0 = p - c.k * (t0 - c.l)

        def at(xe, q0, s_edge):
            (t0, pp, _, s_edge), _, res = self._paper(0, lm, q0, s_edge, 0.0, xe,
                                                      f"inflation state p={p:.6g} (x*={xe:.6g})")
            return (t0, pp, s_edge), res

        lo, hi = max(lo_lim, x_g - 0.05 * h), min(hi_lim, x_g + 0.05 * h)
        z_lo, _ = at(lo, q0, s_g)
        z_hi, _ = at(hi, q0, s_g)
        for _ in range(30):  # widen to the trial interval until p is bracketed
            if z_lo[1] <= p <= z_hi[1]:
                break
            if z_lo[1] > p:
                lo = max(lo_lim, lo - 2.0 * (hi - lo))
                z_lo, _ = at(lo, q0, s_g)
            if z_hi[1] < p:
                hi = min(hi_lim, hi + 2.0 * (hi - lo))
                z_hi, _ = at(hi, q0, s_g)
        if not z_lo[1] <= p <= z_hi[1]:
            self.fail(f"inflation state p={p:.6g}", f"p not bracketed on x* in [{lo:.6g}, {hi:.6g}]")
        z, res = z_lo, 0.0
        for halvings in range(1, X_HALVINGS + 1):
            xm = 0.5 * (lo + hi)
            z, res = at(xm, z[1] - c.k * (z[0] - c.l), z[2])
            if z[1] > p:
                hi = xm
            else:
                lo = xm
            if abs(z[1] - p) <= self.settings.pressure_rtol * p or hi - lo < 1e-15 * hi:
                break
        return np.array([z[0], xm, z[2]]), halvings, res

    def _paper_fixed_zone(self, lm, p, guess, x_edge):
        (t0, _, s_plus, _), halvings, res = self._paper(
            1, lm, float(guess[1]), float(guess[0]), p, x_edge,
            f"state p={p:.6g} with x*={x_edge:.6g}")
        return np.array([t0, s_plus]), halvings, res


# ----------------------------------------------------------------------------------------------
# the adhesive inflation march


def _extrapolate(hist, k=4):
    """Polynomial extrapolation of the next entry of equally spaced history rows."""
    hist = np.asarray(hist[-k:])
    m = len(hist)
    if m == 1:
        return hist[-1]
    # Lagrange extrapolation to the next equally spaced point
    wts = {2: [-1, 2], 3: [1, -3, 3], 4: [-1, 4, -6, 4]}[m]
    return np.tensordot(wts, hist, axes=1)


def inflation_march(case: Case, settings: Settings, onset, steps, pressures, p_end,
                    log=None) -> ContactRun:
    """The contact part of an adhesive Winkler inflation after the free path ``steps``, which
    ends at the contact ``onset`` (None: the run ends before it, an error): the locked-zone march
    in ``x*``, one grid node per step (node states, unknowns ``(t0, p, s)``; the next guessed by
    Lagrange extrapolation of the last four), and the states at the listed pressures (side
    states, unknowns ``(t0, x*, s)``, between two nodes).

    ``steps`` is extended by every state; the run carries the locked map of its end state
    (``lock_x``, ``lock_s``, ``rho_lock``), where deflation and peeling start.
    """
    if onset is None:
        raise stop(NO_CONTACT, case.describe(), f"the adhesive run ends at p={p_end}")
    solver = AdhesiveSolver(case, settings)
    remaining = [p for p in pressures if p > onset.p]
    lam0 = onset.lam0

    lm = LockedMap(solver.h, lam0, settings.lock_points)
    hist = [np.array([onset.t0, onset.p, lam0])]
    j = 0
    end_lm = None
    while True:
        j += 1
        x_new = j * solver.h
        p_top = max(h_[1] for h_ in hist)
        if j > settings.n - 2:
            if p_top < p_end and hist[-1][1] < p_top:
                raise stop(PRESSURE_MAXIMUM, case.describe(),
                           f"p={p_end:.6g} is not reached on the adhesive inflation path "
                           f"(maximum p={p_top:.6g}, then falling to the clamped edge)")
            raise stop(CLAMPED_EDGE, case.describe(), f"x*={lm.x_end:.6g} at p={hist[-1][1]:.6g}, "
                                                      f"before p={p_end:.6g}")
        guess = _extrapolate(hist) if len(hist) > 1 else hist[-1] + np.array([0.0, 0.0, 0.0])
        try:
            zz, it, res = solver.inflation_state(lm, guess, x_edge=x_new)
        except SolveError as err:
            raise _adhesive_stopped(case, steps[-1], p_top, p_end, hist, j, err) from err
        t0, p, s_new = zz
        prev = hist[-1]
        # listed pressures (and p_end) crossed between the previous state and this one
        for target in [q for q in remaining + [p_end] if prev[1] < q <= p]:
            f = (target - prev[1]) / (p - prev[1])
            g = (prev[0] + f * (t0 - prev[0]), lm.x_end + f * solver.h,
                 prev[2] + f * (s_new - prev[2]))
            zs, its, ress = solver.inflation_state(lm, g, p=target)
            side = LockedMap.from_nodes(solver.h, lm.nodes_x + [zs[1]], lm.nodes_s + [zs[2]],
                                        settings.lock_points)
            kind = Kind.LISTED if target in remaining else Kind.PATH
            steps.append(Step(kind, target, zs[0], lam0, its, ress,
                              solver.profile(side, zs[0], target, zs[1], 0, 0.0, lam0)))
            if target in remaining:
                remaining.remove(target)
            if target == p_end:
                end_lm = side
        if end_lm is not None:
            break
        lm.freeze(x_new, s_new)
        hist.append(zz)
        steps.append(Step(Kind.PATH, p, t0, lam0, it, res,
                          solver.profile(lm, t0, p, x_new, 0, 0.0, lam0)))
        if j % 20 == 0 and log is not None:
            log(f"[{case.name}] adhesive step {j}: x*={x_new:.4f} p={p:.5f}")
    attrs = dict(p_onset=onset.p, listed_pressures=pressures, p_end=p_end,
                 shooting=solver.shooting)
    return ContactRun(steps, attrs, end_lm)


def _adhesive_stopped(case, last: Step, p_top, p_end, hist, j, err):
    """Why the adhesive march stops at edge step ``j``: ``p_end`` beyond the maximum of the
    path (the pressure has fallen since), a compressive stress or the meridian at the axis at
    the last converged state; else the numerical error ``err``."""
    where = case.describe()
    if p_top < p_end and hist[-1][1] < p_top:
        return stop(PRESSURE_MAXIMUM, where,
                    f"p={p_end:.6g} is not reached on the adhesive inflation path (maximum "
                    f"p={p_top:.6g}; followed beyond it to p={hist[-1][1]:.6g} at edge step {j})")
    return physical_stop(where, last.profile, f"edge step {j - 1} (p={last.p:.6g}, "
                                              f"x*={last.profile.x_star:.6g})", err) or err
