r"""The paper's root finder: nested bisection (secs. 3.1-3.3), compiled.

``Settings(method="paper")`` routes the solvers here; the default ``fast`` method solves the same
discrete equations by Newton-Broyden (:mod:`membrane_contact.newton`). Only the root finder
differs (both integrate with :mod:`~membrane_contact.integrator` and
:mod:`~membrane_contact.locked`), so the two agree to their tolerances and the work-precision
benchmark compares the root finding, not the language.

Settings: a bisection stops when its bracket is narrower than ``bracket_rtol`` relative to its
unknown (``|x|``; for the locked-zone unknowns, which may pass through 0, ``max(1, |x|)``), and
after at most ``max_halvings`` halvings. A bisection always ends somewhere, so a result is accepted
only if it is a solution: each deviation below :data:`ACCEPT`, a check that rejects the O(1)
non-solutions of a spurious sign change (an integration breakdown between two trials), not a
loose tolerance. ``iterations`` of a paper state are the halvings of its outermost bisection.

Free and frictionless states (sec. 3.1): :func:`paper_free`
-----------------------------------------------------------
``t0`` fixed, integrate until ``lam2 = beta`` (``x = x_f``), then nested bisection with the
paper's deviation measures (eq. 24)::

    inner: p     with  gamma = 1/(beta x_f)     = 1   at fixed lam0
    outer: lam0  with  delta = (t0 - t_f)/t0    = 1

A listed pressure is reached by a further bisection on ``t0`` (``solvers.MembraneSolver``).

Locked-zone states (secs. 3.2, 3.3): :func:`paper_locked`
---------------------------------------------------------
The conditions are the edge residuals ``r_rho = rho(1/beta) - 1`` and ``r_eta = eta(1/beta)``
(the clamped edge is integrated to, not searched for).

*Inflation* (sec. 3.2). The paper fixes ``t0`` and bisects on ``(lam2*, p)``. Here the edge
advances node by node (``x* = x_j``, :mod:`membrane_contact.locked`), so ``t0`` is an unknown as
well: the node state has unknowns ``(t0, p, s_j)`` and conditions ``eta(x*) = l``, ``r_rho = 0``,
``r_eta = 0``. The locked-zone equations contain ``t0`` and ``p`` only through the contact
pressure ``q = p - k (eta - l)``: the state ``(t0 + c, p + k c)`` has the same locked zone raised by
``c``. A trial is therefore the pole contact pressure ``q0 = p - k (t0 - l)`` and the edge slope
``s``: the locked zone is integrated from ``t0 = l``, raised by ``c = l - eta(x*)`` so that the edge
sits on ``eta = l`` exactly (``t0 = l + c``, ``p = q0 + k c``), and the free outer zone is
integrated at that ``p`` (``locked.shoot_locked(..., shift=True)``)::

    inner: q0 with  r_rho = 0   at fixed s
    outer: s  with  r_eta = 0   (each trial s with its inner solve)

A listed pressure between two nodes (``x*`` not a node) is landed on by a third, outermost
bisection on ``x*`` over the trial interval (``adhesive.AdhesiveSolver``), as the free paper
method bisects on ``t0``.

*Deflation and peeling* (sec. 3.3). The locked zone ``[0, x*]`` is fixed and ``p`` is the load;
the unknowns are ``(t0, s+)``: inner bisection on ``s+`` for ``r_rho``, outer on ``t0`` for
``r_eta`` (``r_rho`` is set mainly by the outer slope, ``r_eta`` by the pole height: the other
pairing has no inner root near the solution). Brackets start at the guess (the march's
extrapolation) +- a width and are widened by halves of their width until the condition changes
sign.
"""
from __future__ import annotations

import math

import numpy as np
from .jit import njit

from . import integrator as itg
from .locked import set_trial, shoot_locked
from .types import BREAKDOWN, NO_BRACKET, OK

ACCEPT = 1e-3  # max deviation of an accepted bisection result (rejects non-solutions)
WIDENINGS = 40  # locked-zone brackets: widenings before giving up


# ----------------------------------------------------------------------------------------------
# free and frictionless states (sec. 3.1)


@njit(cache=True)
def _gamma_delta(lam0, t0, p, alpha, beta, k, l, contact, nodes, n, x0):
    """Paper's deviation measures (eq. 24) from an integration stopped at ``lam2 = beta``."""
    st, rf, ef, xf, xs, rs = itg.shoot(lam0, t0, p, alpha, beta, k, l, contact, nodes, n, x0,
                                       True, np.zeros((0, 4)))
    if st == BREAKDOWN:
        return st, math.nan, math.nan
    # lam2 never reached beta before the end of the extended grid: x_f is beyond it (gamma < 1)
    return st, 1.0 / (beta * xf), (t0 - ef) / t0


@njit(cache=True)
def _bisect_p(lam0, t0, p_lo, p_hi, alpha, beta, k, l, contact, nodes, n, x0, rtol,
              max_halvings):
    """Inner bisection: ``p`` with ``gamma = 1`` at fixed ``(lam0, t0)``; bracket expanded first."""
    # expand the bracket until gamma - 1 changes sign (gamma grows with p)
    if p_lo > p_hi:
        p_lo, p_hi = p_hi, p_lo
    width = max(p_hi - p_lo, 1e-12 * max(abs(p_hi), 1.0))
    for _ in range(60):
        st, g_lo, d = _gamma_delta(lam0, t0, p_lo, alpha, beta, k, l, contact, nodes, n, x0)
        if st != BREAKDOWN and g_lo < 1.0:
            break
        width *= 2.0
        p_lo = max(p_lo - width, 0.0)
    for _ in range(60):
        st, g_hi, d = _gamma_delta(lam0, t0, p_hi, alpha, beta, k, l, contact, nodes, n, x0)
        if st != BREAKDOWN and g_hi > 1.0:
            break
        width *= 2.0
        p_hi = p_hi + width
    delta = math.nan
    for _ in range(max_halvings):
        pm = 0.5 * (p_lo + p_hi)
        st, g, delta = _gamma_delta(lam0, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
        if st == BREAKDOWN or g > 1.0:
            p_hi = pm
        else:
            p_lo = pm
        if p_hi - p_lo < rtol * abs(p_hi):
            break
    pm = 0.5 * (p_lo + p_hi)
    st, g, delta = _gamma_delta(lam0, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
    return pm, delta


@njit(cache=True)
def paper_free(t0, lam0_guess, p_guess, dlam, alpha, beta, k, l, contact, nodes, n, x0, rtol,
                max_halvings):
    """Nested bisection of sec. 3.1 at fixed ``t0``. Returns ``(status, lam0, p, halvings)``;
    status ``OK`` or ``NO_BRACKET`` (no bracket for ``delta = 1``, or not a solution)."""
    dp = 0.05 * max(p_guess, 0.1)
    lo, hi = lam0_guess - dlam, lam0_guess + dlam
    if lo <= 0.0:
        lo = 0.5 * lam0_guess
    p_lo, d_lo = _bisect_p(lo, t0, p_guess - dp, p_guess + dp, alpha, beta, k, l, contact, nodes,
                           n, x0, rtol, max_halvings)
    for _ in range(60):  # delta grows with lam0
        if d_lo < 1.0:
            break
        hi = lo
        lo = lo - 2.0 * dlam
        if lo <= 0.0:
            lo = 0.5 * hi
        p_lo, d_lo = _bisect_p(lo, t0, p_lo - dp, p_lo + dp, alpha, beta, k, l, contact, nodes,
                               n, x0, rtol, max_halvings)
    p_hi, d_hi = _bisect_p(hi, t0, p_guess - dp, p_guess + dp, alpha, beta, k, l, contact, nodes,
                           n, x0, rtol, max_halvings)
    for _ in range(60):
        if d_hi > 1.0:
            break
        lo, p_lo = hi, p_hi
        hi = hi + 2.0 * dlam
        p_hi, d_hi = _bisect_p(hi, t0, p_hi - dp, p_hi + dp, alpha, beta, k, l, contact, nodes,
                               n, x0, rtol, max_halvings)
    if not (d_lo < 1.0 < d_hi):
        return NO_BRACKET, lam0_guess, p_guess, 0
    halvings = 0
    pm = 0.5 * (p_lo + p_hi)
    for _ in range(max_halvings):
        lm = 0.5 * (lo + hi)
        # p(lam0) at fixed t0 may increase or decrease: the inner bracket is ordered and widened
        a, b = min(p_lo, p_hi), max(p_lo, p_hi)
        w = 0.1 * (b - a) + 1e-12 * b
        pm, dm = _bisect_p(lm, t0, a - w, b + w, alpha, beta, k, l, contact, nodes, n, x0, rtol,
                           max_halvings)
        halvings += 1
        if dm > 1.0:
            hi, p_hi = lm, pm
        else:
            lo, p_lo = lm, pm
        if hi - lo < rtol * hi:
            break
    lm = 0.5 * (lo + hi)
    a, b = min(p_lo, p_hi), max(p_lo, p_hi)
    w = 0.1 * (b - a) + 1e-12 * b
    pm, dm = _bisect_p(lm, t0, a - w, b + w, alpha, beta, k, l, contact, nodes, n, x0, rtol,
                       max_halvings)
    # a bisection always ends somewhere: accept it only if it is a solution (eq. 24)
    st, g, d = _gamma_delta(lm, t0, pm, alpha, beta, k, l, contact, nodes, n, x0)
    # (a loose check: it rejects non-solutions, O(1) away, not a loose bisection tolerance)
    if st != OK or not (abs(g - 1.0) < ACCEPT and abs(d - 1.0) < ACCEPT):
        return NO_BRACKET, lm, pm, halvings
    return OK, lm, pm, halvings


# ----------------------------------------------------------------------------------------------
# locked-zone states (secs. 3.2, 3.3)


@njit(cache=True)
def _trial(mode, a, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa, m, txs, tss, npts, n,
           x0):
    """One shot of the trial ``(a, b)``. Returns ``(status, r_rho, r_eta, t0, p)``, the edge
    residuals ``r_rho = rho(1/beta) - 1`` and ``r_eta = eta(1/beta)``.

    ``mode`` 0 (inflation): ``a = q0``, ``b = s`` at the new edge (the trial interval ``m``);
    ``mode`` 1 (fixed zone of ``m`` intervals): ``a = s+``, ``b = t0`` at pressure ``p_fixed``.
    """
    empty = np.zeros((0, 4))
    if mode == 0:
        set_trial(coef, R, xa, m, txs, tss, npts, b, x_edge)
        res = shoot_locked(l, a, x_edge, 0, 0.0, alpha, beta, k, l, h, coef, R, xa, m + 1, n, x0,
                           empty, True)
        t0 = 2.0 * l - res[3]
        p = res[10]
    else:
        res = shoot_locked(b, p_fixed, x_edge, 1, a, alpha, beta, k, l, h, coef, R, xa, m, n, x0,
                           empty, False)
        t0 = b
        p = p_fixed
    if res[0] != OK:
        return BREAKDOWN, math.nan, math.nan, t0, p
    return OK, res[1] - 1.0, res[2], t0, p


@njit(cache=True)
def _inner(mode, b, a_guess, wa, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa, m, txs, tss,
           npts, n, x0, rtol, max_halvings):
    """Inner bisection: ``a`` with ``r_rho = 0`` at fixed ``b``.

    Returns ``(status, a, r_rho, r_eta, t0, p, shots)`` of the final trial; status
    ``NO_BRACKET`` if no sign change of ``r_rho`` was found, ``BREAKDOWN`` if an integration broke
    down.
    """
    lo, hi = a_guess - wa, a_guess + wa
    shots = 0
    g_lo = math.nan
    g_hi = math.nan
    for _ in range(WIDENINGS):  # widen until r_rho changes sign
        st, g_lo, _, _, _ = _trial(mode, lo, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
                                   xa, m, txs, tss, npts, n, x0)
        st2, g_hi, _, _, _ = _trial(mode, hi, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
                                    xa, m, txs, tss, npts, n, x0)
        shots += 2
        if st == OK and st2 == OK and g_lo * g_hi <= 0.0:
            break
        w = hi - lo
        lo, hi = lo - 0.5 * w, hi + 0.5 * w
    if not (g_lo * g_hi <= 0.0):
        return NO_BRACKET, a_guess, math.nan, math.nan, math.nan, math.nan, shots
    for _ in range(max_halvings):
        am = 0.5 * (lo + hi)
        st, g, _, _, _ = _trial(mode, am, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa,
                                m, txs, tss, npts, n, x0)
        shots += 1
        if st != OK:
            return BREAKDOWN, am, math.nan, math.nan, math.nan, math.nan, shots
        if (g > 0.0) == (g_lo > 0.0):
            lo, g_lo = am, g
        else:
            hi, g_hi = am, g
        if hi - lo < rtol * max(1.0, abs(am)):
            break
    am = 0.5 * (lo + hi)
    st, g, r_eta, t0, p = _trial(mode, am, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa,
                                 m, txs, tss, npts, n, x0)
    shots += 1
    return (OK if st == OK else BREAKDOWN), am, g, r_eta, t0, p, shots


@njit(cache=True)
def paper_locked(mode, a_guess, b_guess, wa, wb, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
               xa, m, txs, tss, npts, n, x0, rtol, max_halvings):
    """Nested bisection (outer ``b`` for ``r_eta = 0``, inner ``a`` for ``r_rho = 0``).

    Returns ``(status, t0, p, a, b, halvings, shots, residual)``: status ``OK``, or
    ``NO_BRACKET`` (no bracket, or the result is not a solution: ``residual`` = max of ``|r_rho|``,
    ``|r_eta|`` there);
    ``halvings`` of the outer bisection, ``shots`` integrations in all.
    """
    shots = 0
    lo, hi = b_guess - wb, b_guess + wb
    a_lo = a_guess
    a_hi = a_guess
    d_lo = math.nan
    d_hi = math.nan
    for _ in range(WIDENINGS):  # widen until r_eta changes sign
        st, a_lo, _, d_lo, _, _, ns = _inner(mode, lo, a_guess, wa, p_fixed, x_edge, alpha, beta,
                                             k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, rtol,
                                             max_halvings)
        shots += ns
        st2, a_hi, _, d_hi, _, _, ns = _inner(mode, hi, a_guess, wa, p_fixed, x_edge, alpha, beta,
                                              k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, rtol,
                                              max_halvings)
        shots += ns
        if st == OK and st2 == OK and d_lo * d_hi <= 0.0:
            break
        w = hi - lo
        lo, hi = lo - 0.5 * w, hi + 0.5 * w
    if not (d_lo * d_hi <= 0.0):
        return NO_BRACKET, math.nan, math.nan, a_guess, b_guess, 0, shots, math.inf
    a = 0.5 * (a_lo + a_hi)
    halvings = 0
    for _ in range(max_halvings):
        bm = 0.5 * (lo + hi)
        halvings += 1
        wi = max(abs(a_hi - a_lo), 1e-3 * wa)
        st, a, _, d, _, _, ns = _inner(mode, bm, 0.5 * (a_lo + a_hi), wi, p_fixed, x_edge, alpha,
                                       beta, k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, rtol,
                                       max_halvings)
        shots += ns
        if st != OK:
            return NO_BRACKET, math.nan, math.nan, a, bm, halvings, shots, math.inf
        if (d > 0.0) == (d_lo > 0.0):
            lo, d_lo, a_lo = bm, d, a
        else:
            hi, d_hi, a_hi = bm, d, a
        if hi - lo < rtol * max(1.0, abs(bm)):
            break
    bm = 0.5 * (lo + hi)
    wi = max(abs(a_hi - a_lo), 1e-3 * wa)
    st, a, g, d, t0, p, ns = _inner(mode, bm, 0.5 * (a_lo + a_hi), wi, p_fixed, x_edge, alpha,
                                    beta, k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, rtol,
                                    max_halvings)
    shots += ns
    res = max(abs(g), abs(d)) if st == OK else math.inf
    if not res < ACCEPT:
        return NO_BRACKET, t0, p, a, bm, halvings, shots, res
    return OK, t0, p, a, bm, halvings, shots, res
