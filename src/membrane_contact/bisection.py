r"""The paper's root finder for states with a locked zone: nested bisection (secs. 3.2, 3.3).

``Settings(method="paper")`` routes :class:`adhesive.AdhesiveSolver` here; the default ``fast``
method solves the same discrete equations by Newton-Broyden (``adhesive.newton_inflation``,
``adhesive.newton_contact``). Only the root finder differs, so the two agree to their tolerances
and the work-precision benchmark compares them at equal discretisation error.

Inflation (sec. 3.2)
--------------------
The paper fixes ``t0`` and bisects on ``(lam2*, p)`` until ``gamma = delta = 1``. Here the edge
advances node by node (``x* = x_j``, adhesive.py), so ``t0`` is an unknown as well: the node state
has unknowns ``(t0, p, s_j)`` and conditions ``eta(x*) = l``, ``rho(1/beta) = 1``,
``eta(1/beta) = 0``. The locked-zone equations contain ``t0`` and ``p`` only through the contact
pressure ``q = p - k (eta - l)``: the state ``(t0 + c, p + k c)`` has the same locked zone raised by
``c``. A trial is therefore the pole contact pressure ``q0 = p - k (t0 - l)`` and the edge slope
``s``: the locked zone is integrated from ``t0 = l``, raised by ``c = l - eta(x*)`` so that the edge
sits on ``eta = l`` exactly (``t0 = l + c``, ``p = q0 + k c``), and the free outer zone is
integrated at that ``p`` (``adhesive.shoot_locked(..., shift=True)``). The two remaining conditions
are met by the paper's nested bisection::

    inner: q0 with  gamma - 1 = rho(1/beta) - 1 = 0   at fixed s
    outer: s  with  delta     = eta(1/beta)     = 0   (each trial s with its inner solve)

A listed pressure between two nodes (``x*`` not a node) is landed on by a third, outermost
bisection on ``x*`` over the trial interval, as the free paper method bisects on ``t0``.

Deflation and peeling (sec. 3.3)
--------------------------------
The locked zone ``[0, x*]`` is fixed and ``p`` is the load; the unknowns are ``(t0, s+)``: inner
bisection on ``s+`` for ``gamma``, outer on ``t0`` for ``delta`` (``gamma`` is set mainly by the
outer slope, ``delta`` by the pole height: the other pairing has no inner root near the solution).

Brackets start at the guess (the march's extrapolation) +- a width and are widened by doubling
until the condition changes sign; a bisection stops when its bracket is narrower than
``tol * max(1, |x|)``. A bisection always ends somewhere, so a result is accepted only if it is a
solution: max edge residual below ``1e-3``, a check that rejects the O(1) non-solutions of a
spurious sign change (an integration breakdown between two trials), not a loose tolerance (as
``solvers.paper_solve``). ``iterations`` of a paper state are the halvings of its outermost
bisection, as for the free paper method.
"""
from __future__ import annotations

import math

import numpy as np
from .jit import njit

from .adhesive import _set_trial, shoot_locked

MODE_INFLATION, MODE_FIXED_ZONE = 0, 1
ACCEPT = 1e-3  # max edge residual of an accepted bisection result (rejects non-solutions)


@njit(cache=True)
def _trial(mode, a, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa, m, txs, tss, npts, n,
           x0):
    """One shot of the trial ``(a, b)``. Returns ``(status, gamma - 1, delta, t0, p)``.

    ``mode`` 0 (inflation): ``a = q0``, ``b = s`` at the new edge (the trial interval ``m``);
    ``mode`` 1 (fixed zone of ``m`` intervals): ``a = s+``, ``b = t0`` at pressure ``p_fixed``.
    """
    empty = np.zeros((0, 4))
    if mode == 0:
        _set_trial(coef, R, xa, m, txs, tss, npts, b, x_edge)
        res = shoot_locked(l, a, x_edge, 0, 0.0, alpha, beta, k, l, h, coef, R, xa, m + 1, n, x0,
                           empty, True)
        t0 = 2.0 * l - res[3]
        p = res[10]
    else:
        res = shoot_locked(b, p_fixed, x_edge, 1, a, alpha, beta, k, l, h, coef, R, xa, m, n, x0,
                           empty, False)
        t0 = b
        p = p_fixed
    if res[0] != 0:
        return 1, math.nan, math.nan, t0, p
    return 0, res[1] - 1.0, res[2], t0, p


@njit(cache=True)
def _inner(mode, b, a_guess, wa, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa, m, txs, tss,
           npts, n, x0, tol, max_iter):
    """Inner bisection: ``a`` with ``gamma = 1`` at fixed ``b``.

    Returns ``(status, a, gamma - 1, delta, t0, p, shots)`` of the final trial; status 1 if no
    sign change of ``gamma - 1`` was found or an integration broke down.
    """
    lo, hi = a_guess - wa, a_guess + wa
    shots = 0
    g_lo = math.nan
    g_hi = math.nan
    for _ in range(40):  # widen until gamma - 1 changes sign
        st, g_lo, _, _, _ = _trial(mode, lo, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
                                   xa, m, txs, tss, npts, n, x0)
        st2, g_hi, _, _, _ = _trial(mode, hi, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
                                    xa, m, txs, tss, npts, n, x0)
        shots += 2
        if st == 0 and st2 == 0 and g_lo * g_hi <= 0.0:
            break
        w = hi - lo
        lo, hi = lo - 0.5 * w, hi + 0.5 * w
    if not (g_lo * g_hi <= 0.0):
        return 1, a_guess, math.nan, math.nan, math.nan, math.nan, shots
    for _ in range(max_iter * 4):
        am = 0.5 * (lo + hi)
        st, g, _, _, _ = _trial(mode, am, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa,
                                m, txs, tss, npts, n, x0)
        shots += 1
        if st != 0:
            return 1, am, math.nan, math.nan, math.nan, math.nan, shots
        if (g > 0.0) == (g_lo > 0.0):
            lo, g_lo = am, g
        else:
            hi, g_hi = am, g
        if hi - lo < tol * max(1.0, abs(am)):
            break
    am = 0.5 * (lo + hi)
    st, g, delta, t0, p = _trial(mode, am, b, p_fixed, x_edge, alpha, beta, k, l, h, coef, R, xa,
                                 m, txs, tss, npts, n, x0)
    shots += 1
    return (0 if st == 0 else 1), am, g, delta, t0, p, shots


@njit(cache=True)
def paper_pair(mode, a_guess, b_guess, wa, wb, p_fixed, x_edge, alpha, beta, k, l, h, coef, R,
               xa, m, txs, tss, npts, n, x0, tol, max_iter):
    """Nested bisection (outer ``b`` for ``delta = 0``, inner ``a`` for ``gamma = 1``).

    Returns ``(status, t0, p, a, b, halvings, shots, residual)``: status 0 converged, 1 no bracket
    or the result is not a solution (``residual`` = max of ``|gamma - 1|``, ``|delta|`` there);
    ``halvings`` of the outer bisection, ``shots`` integrations in all.
    """
    shots = 0
    lo, hi = b_guess - wb, b_guess + wb
    a_lo = a_guess
    a_hi = a_guess
    d_lo = math.nan
    d_hi = math.nan
    for _ in range(40):  # widen until delta changes sign
        st, a_lo, _, d_lo, _, _, ns = _inner(mode, lo, a_guess, wa, p_fixed, x_edge, alpha, beta,
                                             k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, tol,
                                             max_iter)
        shots += ns
        st2, a_hi, _, d_hi, _, _, ns = _inner(mode, hi, a_guess, wa, p_fixed, x_edge, alpha, beta,
                                              k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, tol,
                                              max_iter)
        shots += ns
        if st == 0 and st2 == 0 and d_lo * d_hi <= 0.0:
            break
        w = hi - lo
        lo, hi = lo - 0.5 * w, hi + 0.5 * w
    if not (d_lo * d_hi <= 0.0):
        return 1, math.nan, math.nan, a_guess, b_guess, 0, shots, math.inf
    a = 0.5 * (a_lo + a_hi)
    halvings = 0
    for _ in range(max_iter * 4):
        bm = 0.5 * (lo + hi)
        halvings += 1
        wi = max(abs(a_hi - a_lo), 1e-3 * wa)
        st, a, _, d, _, _, ns = _inner(mode, bm, 0.5 * (a_lo + a_hi), wi, p_fixed, x_edge, alpha,
                                       beta, k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, tol,
                                       max_iter)
        shots += ns
        if st != 0:
            return 1, math.nan, math.nan, a, bm, halvings, shots, math.inf
        if (d > 0.0) == (d_lo > 0.0):
            lo, d_lo, a_lo = bm, d, a
        else:
            hi, d_hi, a_hi = bm, d, a
        if hi - lo < tol * max(1.0, abs(bm)):
            break
    bm = 0.5 * (lo + hi)
    wi = max(abs(a_hi - a_lo), 1e-3 * wa)
    st, a, g, d, t0, p, ns = _inner(mode, bm, 0.5 * (a_lo + a_hi), wi, p_fixed, x_edge, alpha,
                                    beta, k, l, h, coef, R, xa, m, txs, tss, npts, n, x0, tol,
                                    max_iter)
    shots += ns
    res = max(abs(g), abs(d)) if st == 0 else math.inf
    if not res < ACCEPT:
        return 1, t0, p, a, bm, halvings, shots, res
    return 0, t0, p, a, bm, halvings, shots, res
