r"""Banded Newton: the root finder of multiple shooting (pure numerics, no physics).

The Newton matrix of a multiple-shooting vector ``y = (S_0, [z_1, S_1], ..., [z_N-1, S_N-1])``
(``d`` state and ``m`` scalar unknowns per joint; docs/physics.md, 'Multiple shooting') is banded: lower band ``d + m - 1 + d``, upper ``m + d + m - 1`` (:func:`bands`). It is stored as
``scipy.linalg.solve_banded`` stores it (``ab[ku + i - j, j] = A[i, j]``, :func:`band_put`),
factored once per Jacobian by LAPACK's banded LU with partial pivoting (:func:`banded_lu`) and
solved by its triangular solves (:func:`banded_lu_solve`).

:func:`newton_banded` is Newton on ``F(y) = 0`` with a backtracking line search on the max-norm
of all residuals, converged below ``tol``, with

- chord reuse: a kept Jacobian (of the neighbouring state) while its full step contracts the
  residual by ``CHORD_RATE``;
- acceptance at the round-off floor: the residual within ``ROUNDOFF_ULPS`` ulps of the unknowns'
  effect on it (:func:`at_roundoff`), a fresh Jacobian's steps that stop halving a residual
  below :func:`floor_cap`, or a Newton update below ``FLOOR_UPDATE`` of the unknowns there;
- early failure: a trial whose fresh-Jacobian steps the line search cuts short far above the
  floor (``STUCK_STEPS`` in a row), or more than ``MAX_REBUILDS`` Jacobians.

Imports: numpy, scipy's LAPACK (lazily), and of the package only :mod:`~.newton`'s round-off
constants and :mod:`~.types`' status codes; nothing of the physics.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit
from .newton import EPS, ROUNDOFF_ULPS
from .types import BREAKDOWN, NOT_CONVERGED, OK

DEBUG = False
CHORD_RATE = 0.25  # a kept (chord) Jacobian while its step contracts the residual this much
MS_ROUNDOFF_CAP = 1e3  # round-off acceptance only below this many tol (the floor test with
# ``steps`` RK4 steps per segment is loose: a larger cap accepts states the chord could still
# improve)
FLOOR_HALVINGS = 4  # line-search halvings below floor_cap (30 above it)
FLOOR_UPDATE = 1e-8  # ... after which a state is accepted if its Newton update is this small
STUCK_STEP, STUCK_STEPS = 1.0 / 32.0, 3  # a trial whose Newton steps are cut this short this
# often in a row is given up (the continuation retries a shorter step) instead of running on to
# MAX_REBUILDS Jacobians
STALLS = 3  # fresh-Jacobian steps in the noise floor after which a state is accepted
MAX_REBUILDS = 12  # Jacobians per solve; a converging Newton needs ~6 (a failed trial stops early)


@njit(cache=True)
def band_put(ab, ku, r, c, v):
    """``A[r, c] = v`` in the band storage ``ab`` (upper bandwidth ``ku``)."""
    ab[ku + r - c, c] = v


def bands(d, m):
    """``(kl, ku)`` of the multiple-shooting matrix with ``d`` state and ``m`` scalar unknowns
    per joint."""
    return d + m - 1 + d, m + d + m - 1


def floor_cap(y, tol):
    """The residual (max-norm) below which a state may be accepted at its round-off floor:
    ``MS_ROUNDOFF_CAP tol`` times the size of the unknowns ``y`` (at least 1; the current
    iterate). A joint mismatch carries the rounding of its whole segment, amplified across it,
    so the floor grows with the state, not with the one component a row matches: neo-Hookean at
    l = 1 past the pressure maximum (``lam0`` up to 25) the floor is ~4e-9 in every row, above
    an absolute cap of 1e-9 (caps per row, by the unknown each matches, keep rejecting those
    states: the rows of ``T = th/x`` are below 1)."""
    return MS_ROUNDOFF_CAP * tol * max(1.0, float(np.max(np.abs(y))) if y.size else 1.0)


def at_roundoff(ab, kl, ku, r, y, dy, res, cap, steps=1):
    """The round-off acceptance of :mod:`~.newton` (``at_roundoff``) for the banded system: the
    residual within ``ROUNDOFF_ULPS`` ulps of the unknowns' effect on it, ``|r_i| <= ULPS eps
    sum_j |J_ij| |y_j|``, or the Newton update within ``ULPS`` ulps of every unknown; either only
    below ``cap`` (:func:`floor_cap`). The rounding of a segment's ``steps`` RK4 steps adds up: the
    floor is ``steps`` times that of one evaluation."""
    if not res < cap:
        return False
    M = y.shape[0]
    scale = np.zeros(M)
    ay = np.abs(y)
    for b in range(kl + ku + 1):
        off = b - ku  # row i = column j + off
        j = np.arange(max(0, -off), min(M, M - off))
        scale[j + off] += np.abs(ab[b, j]) * ay[j]
    ulps = ROUNDOFF_ULPS * EPS * steps
    if DEBUG:
        i = int(np.argmax(np.abs(r) / (ulps * scale + 1e-300)))
        print("  roundoff: worst row", i, "of", M, r[i], ulps * scale[i])
    if np.all(np.abs(r) <= ulps * scale):
        return True
    return bool(np.all(np.abs(dy) <= ulps * ay))


def negligible(dy, y, res, cap):
    """At the noise floor: a residual below ``cap`` (:func:`floor_cap`) that a Newton step
    ``dy`` failed to reduce, while ``dy`` is below ``FLOOR_UPDATE`` of the unknowns' size (the
    update estimates the error of ``y``; a chord step's, from a kept Jacobian within ~10 % of
    the current one, as well)."""
    return bool(res < cap and float(np.max(np.abs(dy))) <= FLOOR_UPDATE * max(
        1.0, float(np.max(np.abs(y)))))


def banded_lu(ab, kl, ku):
    """LU factors (LAPACK ``gbtrf``, partial pivoting) of the band matrix ``ab`` (the storage of
    ``scipy.linalg.solve_banded``: ``ab[ku + i - j, j] = A[i, j]``); ``solve_banded`` is
    ``gbtrf`` then ``gbtrs``, so :func:`banded_lu_solve` gives its results bit for bit."""
    from scipy.linalg.lapack import dgbtrf  # here: importing scipy.linalg costs a job ~0.15 s
    n = ab.shape[1]
    a2 = np.zeros((2 * kl + ku + 1, n))
    a2[kl:, :] = ab
    lu, piv, info = dgbtrf(a2, kl, ku, overwrite_ab=True)
    if info > 0:
        raise np.linalg.LinAlgError("singular banded matrix")
    if info < 0:
        raise ValueError(f"dgbtrf: illegal argument {-info}")
    return lu, piv


def banded_lu_solve(lu, kl, ku, b):
    """``A x = b`` from :func:`banded_lu` (LAPACK ``gbtrs``)."""
    from scipy.linalg.lapack import dgbtrs
    x, info = dgbtrs(lu[0], kl, ku, b, lu[1])
    if info != 0:
        raise ValueError(f"dgbtrs: illegal argument {-info}")
    return x


def newton_banded(F, J, y, d, m, tol, max_iter, steps=1, jac=None):
    """Newton on ``F(y) = 0`` (module docstring): ``F(y) -> (status, r)``, ``J(y, r, kl, ku) ->
    (ok, ab, evaluations)`` the banded Jacobian; ``d``, ``m`` as in :func:`bands`; ``steps`` the
    RK4 steps behind a residual (scalar or per row, :func:`at_roundoff`); ``jac`` a dict that
    keeps the Jacobian between solves (chord reuse) or None. Where a solve with a kept Jacobian
    ends unconverged (e.g. at a round-off floor reached on another path), once more without
    it, from ``y``. A trial whose compiled residual or Jacobian divides by zero (a degenerate
    segment of a trial state) counts as a breakdown of that trial, not as an exception. Returns
    ``(status, y, iterations, residual, evaluations)``."""
    F0, J0 = F, J

    def F(yy):
        try:
            return F0(yy)
        except ZeroDivisionError:
            return BREAKDOWN, np.full(yy.shape[0], np.inf)

    def J(yy, r, kl, ku):
        try:
            return J0(yy, r, kl, ku)
        except ZeroDivisionError:
            return False, np.zeros((kl + ku + 1, yy.shape[0])), 0
    out = _BandedNewton(F, J, y, d, m, tol, steps, jac).run(max_iter)
    if out[0] == OK or jac is None or not jac.get("chords"):  # no chord step: the same again
        return out
    jac["ab"] = jac["lu"] = None
    again = _BandedNewton(F, J, y, d, m, tol, steps, None).run(max_iter)
    return again[:4] + (again[4] + out[4],)


class _BandedNewton:
    """One Newton solve of :func:`newton_banded`: the iterate ``y``, its residual ``r`` (max-norm
    ``res``) and the Jacobian in use (band ``ab``, LU factors ``lu``).

    Converged below ``tol``, or at the round-off floor (:func:`at_roundoff`) when the line
    search or the iterations run out, or once ``STALLS`` consecutive steps with a fresh Jacobian
    fail to halve a residual already below :func:`floor_cap`: Newton with an exact Jacobian
    converges quadratically, so such steps are moving in the noise floor (at ``k = 1e6`` the
    rounding of the pole height, ``~1e-17`` in ``t0 ~ l``, reaches the edge residual amplified by
    the contact zone: ``~1e-10``), where the line search would otherwise spend the remaining
    iterations. Given up (``NOT_CONVERGED``) after ``STUCK_STEPS`` consecutive fresh-Jacobian
    steps that the line search cut below ``STUCK_STEP`` far above the floor: the trial state lies
    beyond this Newton's reach (a shorter continuation step is cheaper than ``MAX_REBUILDS``
    Jacobians), and at most ``FLOOR_HALVINGS`` halvings below that cap; a fresh Jacobian's step
    that none of them shortens there is the noise floor too, if the update is below
    ``FLOOR_UPDATE`` of the unknowns' size (k = 1e6 frictionless paths reach residuals 4e-12
    ... 2e-10 with updates 1e-12 ... 4e-9, which the row test of :func:`at_roundoff` rejects
    about half the time).

    Chord reuse: the last Jacobian (``jac["ab"]``, e.g. of the neighbouring state, if of the
    same size) is kept while its full step contracts the residual by ``CHORD_RATE``; otherwise it
    is rebuilt and the step taken with the line search. The Jacobian in use is left in
    ``jac["ab"]``, its LU factors in ``jac["lu"]`` (factored once per Jacobian: a chord step
    costs a residual and two banded triangular solves); ``jac["chords"]`` counts the chord
    steps taken."""

    def __init__(self, F, J, y, d, m, tol, steps, jac):
        self.F, self.J, self.y, self.m, self.tol = F, J, y, m, tol
        self.steps, self.jac = steps, jac
        self.kl, self.ku = bands(d, m)
        self.r = None
        self.res = math.inf
        self.evals = 0
        self.ab = self.dy = self.lu = None
        self.fresh = False  # the Jacobian in use was built at this solve's last iterate
        self.stalls = 0  # consecutive fresh-Jacobian steps that failed to halve a residual
        # below the cap
        self.stuck = 0  # consecutive fresh-Jacobian steps shorter than STUCK_STEP above the cap
        self.rebuilds = 0

    def result(self, status, it, keep=False):
        """``(status, y, it, res, evals)``; with ``keep`` the Jacobian in use is left in ``jac``."""
        if keep and self.jac is not None:
            self.jac["ab"], self.jac["lu"] = self.ab, self.lu
        return status, self.y, it, self.res, self.evals

    def run(self, max_iter):
        st, self.r = self.F(self.y)
        self.evals = 1
        if st != OK:
            return BREAKDOWN, self.y, 0, math.inf, self.evals
        self.res = float(np.max(np.abs(self.r)))
        jac = self.jac
        if jac is not None:
            old = jac.get("ab")
            if old is not None and old.shape == (self.kl + self.ku + 1, self.y.shape[0]):
                self.ab, self.lu = old, jac.get("lu")
            jac["chords"] = 0
        for it in range(max_iter):
            if self.res < self.tol:
                return self.result(OK, it, keep=True)
            cap = floor_cap(self.y, self.tol)
            if jac is not None and self.ab is not None and not self.fresh:
                done = self.chord_step(it, cap)
                if done is True:
                    continue
                if done is not None:
                    return done
            done = self.fresh_step(it, cap)
            if done is not None:
                return done
        if self.res < self.tol or (self.ab is not None
                                   and self.at_floor(self.dy, floor_cap(self.y, self.tol))):
            return self.result(OK, max_iter, keep=True)
        return self.result(NOT_CONVERGED, max_iter)

    def at_floor(self, dy, cap):
        """:func:`at_roundoff` of the current iterate with the update ``dy``."""
        return at_roundoff(self.ab, self.kl, self.ku, self.r, self.y, dy, self.res, cap,
                           self.steps)

    def solve(self):
        """The Newton update ``-A^-1 r`` with the Jacobian in use (factored once)."""
        if self.lu is None:
            self.lu = banded_lu(self.ab, self.kl, self.ku)
        return banded_lu_solve(self.lu, self.kl, self.ku, -self.r)

    def chord_step(self, it, cap):
        """A full step with the kept Jacobian: True if taken (it contracted the residual by
        ``CHORD_RATE``), the result if the state is at its round-off floor, else None (a fresh
        Jacobian next)."""
        try:
            dy = self.solve()
        except (np.linalg.LinAlgError, ValueError):
            dy = None
        self.dy = dy
        if dy is None or not np.all(np.isfinite(dy)):
            return None
        stt, rt = self.F(self.y + dy)
        self.evals += 1
        if stt == OK:
            rn = float(np.max(np.abs(rt)))
            if rn < CHORD_RATE * self.res or rn < self.tol:
                self.y, self.r, self.res = self.y + dy, rt, rn
                self.jac["chords"] += 1
                return True
        if self.at_floor(dy, cap) or negligible(dy, self.y, self.res, cap):
            return self.result(OK, it, keep=True)
        return None

    def fresh_step(self, it, cap):
        """A Newton step with a Jacobian built at the iterate, shortened by the line search
        (:meth:`line_search`). Returns the result where the solve ends, else None."""
        self.fresh = True
        self.rebuilds += 1
        if self.rebuilds > MAX_REBUILDS:  # Newton with a fresh Jacobian this often: not converging
            return self.result(NOT_CONVERGED, it)
        ok, self.ab, ne = self.J(self.y, self.r, self.kl, self.ku)
        self.lu = None
        if DEBUG:
            print("newton_banded", it, self.res, self.y[:self.m])
        self.evals += ne
        if not ok:
            if DEBUG:
                print("jacobian failed")
            return self.result(NOT_CONVERGED, it)
        try:
            self.dy = dy = self.solve()
        except (np.linalg.LinAlgError, ValueError):
            return self.result(NOT_CONVERGED, it)
        if not np.all(np.isfinite(dy)):
            return self.result(NOT_CONVERGED, it)
        return self.line_search(it, cap, dy)

    def line_search(self, it, cap, dy):
        """Backtracking on the max-norm along ``dy`` (at the noise floor a shorter step does not
        help: ``FLOOR_HALVINGS`` halvings, then the floor test). Returns the result where the
        solve ends, else None (the step is taken)."""
        s = 1.0
        for _ in range(FLOOR_HALVINGS if self.res < cap else 30):
            yt = self.y + s * dy
            stt, rt = self.F(yt)
            self.evals += 1
            if stt == OK:
                rn = float(np.max(np.abs(rt)))
                if rn < self.res or rn < self.tol:
                    return self.take(it, s, dy, yt, rt, rn)
            s *= 0.5
        # a fresh Jacobian's step that no fraction down to 1/2^FLOOR_HALVINGS shortens below
        # the cap: the noise floor, if the update itself is negligible
        ok = self.at_floor(dy, cap) or negligible(dy, self.y, self.res, cap)
        if DEBUG:
            print("line search failed; at round-off:", ok)
        return self.result(OK if ok else NOT_CONVERGED, it + 1)

    def take(self, it, s, dy, yt, rt, rn):
        """Take the line search's step ``s dy`` to ``yt`` (residual ``rt``, max-norm ``rn``);
        the result if the solve ends there (stuck, or stalled at the floor), else None."""
        slow = rn > 0.5 * self.res
        self.y, self.r, self.res = yt, rt, rn
        floor = self.res < floor_cap(self.y, self.tol)
        self.stalls = self.stalls + 1 if slow and floor else 0
        # far from the floor, a fresh Jacobian's step cut to a sliver: stuck
        self.stuck = self.stuck + 1 if s < STUCK_STEP and not floor else 0
        if self.stuck >= STUCK_STEPS:
            return self.result(NOT_CONVERGED, it + 1)
        if slow and self.res >= self.tol and (
                self.stalls >= STALLS or self.at_floor(s * dy, floor_cap(self.y, self.tol))):
            return self.result(OK, it + 1, keep=True)
        self.fresh = slow or s < 1.0  # a contracting full step: reuse the Jacobian next
        return None
