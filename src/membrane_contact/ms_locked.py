r"""Multiple shooting of locked-zone states: segment kernels, residual, Jacobian, joint guesses.

Unknowns
--------
A state with the locked zone ``[0, x*]`` (adhesive contact, :mod:`~.locked`) is cut into
segments on the locked zone (:func:`~.layouts.locked_layout`); the last segment includes the
edge and the free outer zone. Joint ``j`` carries the state ``z_j = (eta, Y = V/x^2)`` and a copy
of the scalar unknowns ``S`` of the kind of state:

- ``NODE``, an inflation node state: ``S = (t0, p, s_j)``, edge at ``xf``;
- ``SIDE``, an inflation pressure state: ``S = (t0, x*, s*)`` at pressure ``pf`` (the joints on
  the last partial cell move with the ``x*`` a segment carries);
- ``FIXED``, a fixed-zone state (deflation, peeling): ``S = (t0, s+)`` at ``pf``, edge at ``xf``.

The rows are the joint mismatches and the end conditions (NODE, SIDE: ``eta(x*) = l``,
``rho(1/beta) = 1``, ``eta(1/beta) = 0``; FIXED: the last two), the Newton matrix is banded
(:mod:`~.banded`, ``d = 2``, ``m = len(S)``). NODE and SIDE segments write the trial interval of
their carried ``(x*, s)`` into the locked map (:func:`~.locked.set_trial`) before integrating.

Segments
--------
A segment is :func:`~.locked.shoot_locked` between two joints, sub-stepped by
:func:`~.locked.lock_march` (fine near the edge, coarse on the plateau ``FINE_DECAYS`` decay
lengths inside it); one segment, one sub-step a cell: exactly the single shot's steps.

Joint guesses: the neighbour's nodal profile at nodes (:func:`locked_joint_values`), the edge
layer of the linearised equation on split cells (:func:`layer_guess`), for a fixed zone the
extrapolation in ``p`` of its last states (:func:`fixed_zone_guess`). Rows and difference steps
are scaled to the edge layer (:func:`_locked_scales`), or to the low-tension scales
(:func:`low_tension_steps`).

Imports: :mod:`~.banded`, :mod:`~.integrator`, :mod:`~.layouts`, :mod:`~.locked`, :mod:`~.newton`,
:mod:`~.physics`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .banded import band_put, newton_banded
from .integrator import store_row
from .jit import njit
from .layouts import (FINE_DECAYS, SUBSTEP_COARSE, SUBSTEP_DECAY, local_rate, locked_layout,
                      stable_substeps)
from .locked import edge_state, lock_eval, lock_march, locked_pole, outer_zone, set_trial
from .newton import LOWT_STRAIN, low_tension_rel, strain_scale
from .physics import dw_dlam1
from .types import BREAKDOWN, OK

# kinds of locked-zone state: unknown scalars S and the end rows
NODE, SIDE, FIXED = 0, 1, 2
FIXED_HISTORY = 3  # fixed-zone states kept for the joint guess (quadratic in p)


# ----------------------------------------------------------------------------------------------
# segment kernels (locked.shoot_locked split at joints, sub-steps), residual and Jacobian


@njit(cache=True)
def _seg_start(q, jx, nfix, xK, fr, x_edge):
    """Start of segment ``q`` of the layout ``(jx, nfix, xK, fr)`` (:func:`~.layouts.locked_layout`,
    ``nfix`` the starts below ``xK``) of the zone ``[0, x_edge]``."""
    if q < nfix:
        return jx[q]
    return xK + (x_edge - xK) * fr[q - nfix]


@njit(cache=True)
def locked_segment(eta, Y, x_a, x_b, t0, p, alpha, k, l, h, coef, R, xa, m, x0, msub, out):
    """Locked-zone RK4 in ``u`` from ``x_a`` (0: the pole start of ``(t0, p)``; a node or a
    point inside a cell) with the state ``(eta, Y)`` to ``x_b`` (a node, a joint or the edge).
    ``msub = (m_fine, m_coarse, x_fine)``: sub-steps per cell, ``m_coarse`` in the cells that
    end at or below ``x_fine`` (the plateau, more than ``FINE_DECAYS`` decay lengths inside the
    edge: nothing varies there on the decay length, and RK4 stays stable up to 2.78 decay lengths
    per step), ``m_fine`` beyond; with more than one sub-step, steps are at most ``h / m`` in
    ``x`` in the first cell too (uniform steps in ``u`` would be long in ``x`` near the pole).
    ``out`` receives ``(rho, eta, lam1, th)`` at the nodes reached (contact side). Returns
    ``(status, eta, Y, Pi)``, ``Pi`` the energy of the segment."""
    m_fine = int(msub[0])
    m_coarse = int(msub[1])
    x_fine = msub[2]
    if x_a == 0.0:
        eta, Y, Pi, lam0 = locked_pole(t0, p, alpha, k, l, h, coef, R, xa, m, x0)
        u = x0 * x0
        i = 1
        if out.shape[0] > 0:
            store_row(out, 0, 0.0, t0, lam0, 0.0)
    else:
        Pi = 0.0
        u = x_a * x_a
        j = int(math.floor(x_a / h + 0.5))
        i = j + 1 if abs(j * h - x_a) <= 1e-12 * h else int(x_a / h) + 1
    ok, eta, Y, Pi, u, i = lock_march(eta, Y, Pi, u, i, x_b, p, alpha, k, l, h, coef, R, xa, m,
                                      out.shape[0] - 1, m_fine, m_coarse, x_fine, out)
    return (OK if ok else BREAKDOWN), eta, Y, Pi


@njit(cache=True)
def locked_tail(eta, Y, x_edge, mode, s_plus, p, alpha, k, l, h, coef, R, xa, m, n, out):
    """Edge and outer (free, no spring) zone of :func:`~.locked.shoot_locked` from the contact-side
    state ``(eta, Y)`` at ``x_edge``. Returns ``(status, rho_f, eta_f, Pi, lam1_m, s, th_m, th_p,
    V)``."""
    lam2, s, lam1_m, th_m, th_p, V, lam1_p, T_p = edge_state(x_edge, Y, mode, s_plus, alpha, h,
                                                             coef, R, xa, m)
    i = int(x_edge / h * (1.0 + 1e-14)) + 1
    if (i - 1) * h > x_edge * (1.0 + 1e-14):
        i -= 1
    ok, rho_f, eta_f, Pi = outer_zone(i, x_edge * x_edge, lam2, eta, lam1_p, T_p, 0.0, p, alpha,
                                      k, l, h, n, out)
    if not ok:
        return BREAKDOWN, 0.0, 0.0, Pi, lam1_m, s, th_m, th_p, V
    return OK, rho_f, eta_f, Pi, lam1_m, s, th_m, th_p, V


@njit(cache=True)
def _locked_params(y, seg, kind, pf, xf):
    """``(t0, p, x_edge, s)`` carried by segment ``seg``: NODE ``S = (t0, p, s_j)`` (edge ``xf``),
    SIDE ``(t0, x*, s*)`` at pressure ``pf``, FIXED ``(t0, s+)`` at ``pf``, edge ``xf``."""
    m = 2 if kind == FIXED else 3
    b = 0 if seg == 0 else m + (2 + m) * (seg - 1) + 2
    if kind == NODE:
        return y[b], y[b + 1], xf, y[b + 2]
    if kind == SIDE:
        return y[b], pf, y[b + 1], y[b + 2]
    return y[b], pf, xf, y[b + 1]


@njit(cache=True)
def _locked_start(y, seg, kind, pf, xf, coef, R, xa, mf, txs, tss, npts):
    """Start of segment ``seg`` of a locked-zone state: ``(ok, t0, p, x_edge, s, mm, mode, eta,
    Y)``. NODE/SIDE write the trial interval of the carried ``(x*, s)`` into the locked map
    (``mm`` intervals then, ``mode`` 0); FIXED uses the map as it is (mode 1). ``ok`` is False
    where the carried edge lies inside the frozen map (no trial interval)."""
    t0, p, x_edge, s = _locked_params(y, seg, kind, pf, xf)
    m = 2 if kind == FIXED else 3
    if kind != FIXED:
        if x_edge <= xa[mf]:
            return False, t0, p, x_edge, s, mf, 0, 0.0, 0.0
        set_trial(coef, R, xa, mf, txs, tss, npts, s, x_edge)
        mm, mode = mf + 1, 0
    else:
        mm, mode = mf, 1
    if seg == 0:
        return True, t0, p, x_edge, s, mm, mode, 0.0, 0.0
    b = m + (2 + m) * (seg - 1)
    return True, t0, p, x_edge, s, mm, mode, y[b], y[b + 1]


@njit(cache=True)
def _locked_map(y, seg, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R, xa,
                mf, txs, tss, npts, n, x0, msub, out):
    """Segment ``seg``: ``(status, eta, Y, Pi, [tail results])``; the last segment includes the
    edge and the outer zone. NODE/SIDE write the trial interval of the carried ``(x*, s)``."""
    ok, t0, p, x_edge, s, mm, mode, eta, Y = _locked_start(y, seg, kind, pf, xf, coef, R, xa,
                                                           mf, txs, tss, npts)
    if not ok:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    last = seg == nseg - 1
    nfix = nseg - fr.shape[0]
    x_a = _seg_start(seg, jx, nfix, xK, fr, x_edge)
    xb = x_edge if last else _seg_start(seg + 1, jx, nfix, xK, fr, x_edge)
    if not xb > x_a:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    st, eta, Y, Pi = locked_segment(eta, Y, x_a, xb, t0, p, alpha, k, l, h, coef, R, xa, mm, x0,
                                    msub, out)
    if st != OK or not last:
        return st, eta, Y, Pi, 0.0, 0.0, 0.0, 0.0
    eta_edge = eta
    res = locked_tail(eta, Y, x_edge, mode, s, p, alpha, k, l, h, coef, R, xa, mm, n, out)
    if res[0] != OK:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # eta_edge - l, rho_f - 1, eta_f, Pi (locked part + outer)
    return OK, eta_edge, Y, Pi + res[3], eta_edge - l, res[1] - 1.0, res[2], 0.0


@njit(cache=True)
def locked_ms_edge(y, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R, xa, mf,
                   txs, tss, npts, n, x0, msub):
    """Edge quantities of the last segment (as :func:`~.locked.shoot_locked` returns them):
    ``(status, eta_edge, lam1_minus, s_edge, th_minus, th_plus, V)``; restores the trial
    interval of ``y`` (NODE/SIDE)."""
    none = np.zeros((0, 4))
    seg = nseg - 1
    ok, t0, p, x_edge, s, mm, mode, eta, Y = _locked_start(y, seg, kind, pf, xf, coef, R, xa,
                                                           mf, txs, tss, npts)
    if not ok:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    x_a = _seg_start(seg, jx, nseg - fr.shape[0], xK, fr, x_edge)
    st, eta, Y, Pi = locked_segment(eta, Y, x_a, x_edge, t0, p, alpha, k, l, h, coef, R, xa, mm,
                                    x0, msub, none)
    if st != OK:
        return st, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    res = locked_tail(eta, Y, x_edge, mode, s, p, alpha, k, l, h, coef, R, xa, mm, n, none)
    if res[0] != OK:
        return BREAKDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return OK, eta, res[4], res[5], res[6], res[7], res[8]


@njit(cache=True)
def locked_ms_residual(y, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R, xa,
                       mf, txs, tss, npts, n, x0, msub, out):
    """Joint mismatches and the end rows (NODE, SIDE: ``eta(x*) - l, rho_f - 1, eta_f``; FIXED:
    ``rho_f - 1, eta_f``). Returns ``(status, F, Pi, eta_edge)``."""
    m = 2 if kind == FIXED else 3
    w = 2 + m
    F = np.empty(y.shape[0])
    Pi = 0.0
    eta_edge = 0.0
    for seg in range(nseg):
        st, e, Y, pi, g0, g1, g2, _ = _locked_map(y, seg, kind, pf, xf, jx, nseg, xK, fr,
                                                  alpha, beta, k, l, h, coef, R, xa, mf, txs,
                                                  tss, npts, n, x0, msub, out)
        if st != OK:
            return st, F, 0.0, 0.0
        Pi += pi
        if seg < nseg - 1:
            b = m + w * seg
            pb = 0 if seg == 0 else m + w * (seg - 1) + 2
            F[w * seg] = y[b] - e
            F[w * seg + 1] = y[b + 1] - Y
            for q in range(m):
                F[w * seg + 2 + q] = y[b + 2 + q] - y[pb + q]
        else:
            eta_edge = e
            if kind == FIXED:
                F[w * seg] = g1
                F[w * seg + 1] = g2
            else:
                F[w * seg] = g0
                F[w * seg + 1] = g1
                F[w * seg + 2] = g2
    return OK, F, Pi, eta_edge


@njit(cache=True)
def locked_ms_jacobian(y, r, kl, ku, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h,
                       coef, R, xa, mf, txs, tss, npts, n, x0, msub, hs):
    """Banded forward-difference Jacobian of :func:`locked_ms_residual`; column ``c`` is
    perturbed by ``1e-7 max(1, |y_c|) hs_c`` (``hs``: the unknown's own scale)."""
    m = 2 if kind == FIXED else 3
    w = 2 + m
    M = y.shape[0]
    ab = np.zeros((kl + ku + 1, M))
    none = np.zeros((0, 4))
    evals = 0
    for seg in range(nseg):
        c0 = 0 if seg == 0 else m + w * (seg - 1)
        ncol = m if seg == 0 else w
        pc = c0 if seg == 0 else c0 + 2
        base = _locked_map(y, seg, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef,
                           R, xa, mf, txs, tss, npts, n, x0, msub, none)
        if base[0] != OK:
            return False, ab, evals
        row = w * seg
        for jc in range(ncol):
            c = c0 + jc
            hj = 1e-7 * max(1.0, abs(y[c])) * hs[c]
            yp = y.copy()
            yp[c] += hj
            pert = _locked_map(yp, seg, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h,
                               coef, R, xa, mf, txs, tss, npts, n, x0, msub, none)
            evals += 1
            if pert[0] != OK:
                yp[c] = y[c] - hj
                hj = -hj
                pert = _locked_map(yp, seg, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k,
                                   l, h, coef, R, xa, mf, txs, tss, npts, n, x0, msub, none)
                evals += 1
                if pert[0] != OK:
                    return False, ab, evals
            if seg < nseg - 1:
                band_put(ab, ku, row, c, -(pert[1] - base[1]) / hj)
                band_put(ab, ku, row + 1, c, -(pert[2] - base[2]) / hj)
            elif kind == FIXED:
                band_put(ab, ku, row, c, (pert[5] - base[5]) / hj)
                band_put(ab, ku, row + 1, c, (pert[6] - base[6]) / hj)
            else:
                band_put(ab, ku, row, c, (pert[4] - base[4]) / hj)
                band_put(ab, ku, row + 1, c, (pert[5] - base[5]) / hj)
                band_put(ab, ku, row + 2, c, (pert[6] - base[6]) / hj)
        if seg < nseg - 1:
            for q in range(m):
                band_put(ab, ku, row + 2 + q, pc + q, -1.0)
            for q in range(w):
                band_put(ab, ku, row + q, m + w * seg + q, 1.0)
    # restore the trial interval of the unperturbed state
    _locked_map(y, nseg - 1, kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R,
                xa, mf, txs, tss, npts, n, x0, msub, none)
    return True, ab, evals


def _tail_steps(x_edge, h, n):
    """About the RK4 steps of the outer zone of :func:`locked_tail` from ``x_edge``."""
    j = int(x_edge / h)
    graded = math.ceil(math.log(max(1.0, 10.0 * h / max(x_edge, 1e-300))) / math.log(1.1))
    return n - j + 10 + graded


def layer_guess(xs, kind, x_edge, k, l, lam, alpha, lm_eval, prev_nodes, h, t0_guess,
                prev_edge):
    r"""Joint values ``(eta, Y)`` at the positions ``xs`` on a stiff locked zone ``[0, x*]``.

    On a Winkler zone with ``lam h`` of many decay lengths the nodal profile of the neighbouring
    state does not resolve the edge layer, and the edge has moved (inflation: by a cell; peeling:
    inward). The guess solves the linearised vertical equation (docs/physics.md,
    'Growth rate of the contact-zone modes'): with
    ``V = x W1 sin th``, ``eta' = lam1 sin th`` and ``V' = -q r r'``,

        eta'' + eta'/x = lam^2 (eta - P),   lam^2 = k lam1^2 lam2 / W1   (:func:`local_rate`),

    ``P = l + p/k`` the plateau where the spring carries the pressure. Regular at the pole:
    ``eta = P + A I0(lam x) / I0(lam x*)`` (a layer ``~ sqrt(x*/x) exp(-lam (x* - x))`` at the
    edge of a deep zone), ``V = x W1 eta'/lam1 = x W1 A lam I1(lam x) / (lam1 I0(lam x*))``, at
    the edge's rate (a layer guessed at the pole's rate excites the growing mode of the last
    segment where the stretches differ). Where the zone is deeper than ``3/lam`` the interior
    ``P(x)``, ``V_P(x)`` is the neighbour's nodal profile there (else ``P`` constant, ``V_P = 0``,
    and ``t0 = eta(0)``). The amplitude: inflation (NODE, SIDE) ``eta(x*) = l``; a fixed zone the
    neighbour's edge force ``V(x*)`` (the edge state moves smoothly along a deflation or a peel),
    or ``eta(x*) = l`` without a neighbour (the deflation's first state is the inflation's end
    state). ``prev_edge = (x*, eta(x*), V(x*))`` of the neighbour or None; ``lm_eval(x) -> (r,
    r')``."""
    from scipy.special import i0e, i1e

    xs = np.asarray(xs, dtype=float)
    t0 = float(t0_guess)
    interior = False
    P, PV, Pe, PVe = np.full(xs.shape, t0), np.zeros(xs.shape), t0, 0.0
    if prev_nodes is not None and prev_edge is not None:
        xn = np.arange(prev_nodes.shape[0]) * h
        ok = xn <= min(prev_edge[0], x_edge) - 3.0 / lam
        if np.count_nonzero(ok) >= 2:
            interior = True
            xo, eo, Vo = xn[ok], prev_nodes[ok, 0], prev_nodes[ok, 1] * xn[ok] ** 2
            P, PV = np.interp(xs, xo, eo), np.interp(xs, xo, Vo)
            Pe, PVe = float(np.interp(x_edge, xo, eo)), float(np.interp(x_edge, xo, Vo))
    r_e, s_e = lm_eval(x_edge)
    w1_e = float(dw_dlam1.py_func(s_e, r_e / x_edge, alpha))
    lam_e = float(local_rate(k, s_e, r_e / x_edge, alpha))
    ze = lam_e * x_edge
    inv0 = math.exp(-ze) / i0e(ze)  # 1 / I0(lam x*)
    g_e = i1e(ze) / i0e(ze)  # I1 / I0 at the edge
    if kind == FIXED and prev_edge is not None:
        A = (prev_edge[2] - PVe) * s_e / (x_edge * w1_e * lam_e * g_e)
    elif interior:
        A = l - Pe
    else:  # eta(0) = P + A inv0 = t0, eta(x*) = P + A = l
        A = (l - t0) / (1.0 - inv0)
    if not interior:
        P = np.full(xs.shape, t0 - A * inv0)
    z = lam_e * xs
    sc = np.exp(z - ze) / i0e(ze)
    I0n, I1n = i0e(z) * sc, i1e(z) * sc
    eta = P + A * I0n
    r, s = lm_eval(xs)
    w1 = dw_dlam1.py_func(s, r / xs, alpha)
    V = PV + xs * w1 * A * lam_e * I1n / s
    return np.column_stack([eta, V / xs ** 2])


def _locked_scales(size, m, nseg, starts, x_edge, lam, alpha, stiff, lm_eval):
    """Row scaling ``D`` and difference steps ``hs`` of a locked-zone Newton vector (size
    ``size``, joints at ``starts``).

    Row scaling (sub-stepped cells): a mismatch dY = dV/x^2 of the vertical force at a joint x_j
    tilts the meridian by dth = x_j dY / W1 and moves eta by about dth / lam over the next decay
    length: the Y rows are measured in those height units (times D = x_j / (W1 lam), at most 1),
    like the eta rows and the edge conditions, so the tolerance means one thing on every row.

    Difference steps. Inside the zone the joint maps are nearly linear: a joint's Y is perturbed
    by 1e-7 / D (eta ~ 1e-7). The last segment feeds the edge slope to the free zone, whose
    response to it is not linear on that scale: a change d(eta) at the last joint tilts the edge
    by about lam e^(lam L) d(eta) (L: the segment's length), dY by x e^(lam L) / W1 dY; these
    columns are perturbed by 1e-7 in that edge slope."""
    D = np.ones(size)
    w1 = None
    if stiff and nseg > 1:
        xj = np.array(starts)
        r_j, s_j = lm_eval(xj)
        w1 = dw_dlam1.py_func(s_j, r_j / xj, alpha)
        D[(2 + m) * np.arange(nseg - 1) + 1] = np.minimum(1.0, xj / (w1 * lam))
    hs = np.ones(size)
    hs[m:] = 1.0 / D[:size - m]
    if w1 is not None:
        xl = starts[-1]
        g = math.exp(min(lam * (x_edge - xl), 30.0))
        c0 = m + (2 + m) * (nseg - 2)
        hs[c0] = 1.0 / max(1.0, lam * g)
        hs[c0 + 1] = min(hs[c0 + 1], 1.0 / max(1.0, xl * g / float(w1[-1])))
    return D, hs


def low_tension_steps(kind, y, hs, m, nseg, pf, beta, k, l):
    """The difference steps ``hs`` of :func:`locked_ms_jacobian` on the low-tension scales
    (docs/physics.md, 'The low-tension regime'): ``hs`` itself (the plain arithmetic) off the
    regime (strain scale ``e`` of ``s`` and ``t0`` at least :data:`~.newton.LOWT_STRAIN`) or off
    a Winkler substrate; else each column's step at most ``rel`` (:func:`~.newton.low_tension_rel`)
    times its unknown's scale, as in the single shot: heights the smaller of ``t0`` and the
    penetration ``max(|t0 - l|, p/k)``, ``p``, the stretch ``e``, joint forces ``Y`` the larger
    of ``|Y|`` and ``p``; ``x*`` keeps its step."""
    t0 = abs(float(y[0]))
    s_edge = float(y[1] if kind == FIXED else y[2])
    p = float(y[1]) if kind == NODE else pf
    e = strain_scale(beta, s_edge, t0)
    if not e < LOWT_STRAIN or t0 == 0.0 or p <= 0.0 or not 0.0 < k < math.inf:
        return hs
    rel = low_tension_rel(e)
    height = rel * min(t0, max(abs(t0 - l), p / k))
    scal = [height, rel * e] if kind == FIXED else [height, rel * p * (kind == NODE), rel * e]
    target = np.zeros(y.size)
    for q in range(nseg):
        b = 0 if q == 0 else m + (2 + m) * (q - 1) + 2  # the scalar copies of segment q
        target[b:b + m] = scal
        if q > 0:  # the joint (eta, Y) before them
            target[b - 2] = height
            target[b - 1] = rel * max(abs(float(y[b - 1])), p)
    base = 1e-7 * np.maximum(1.0, np.abs(y))
    low = np.where(target > 0.0, np.minimum(hs * base, target) / base, hs)
    return low


def fixed_zone_guess(hist, layout, p, S, m, nseg):
    """The Newton vector of a fixed-zone state at pressure ``p`` (a deflation step, the full
    zone between peel pressures) from the last converged states of the same zone and layout
    (``hist``: ``[(layout, p, y)]``, the last ``FIXED_HISTORY``): extrapolated in ``p`` through
    them (Lagrange, scalars included) where ``p`` is within two of their spacings of the last;
    else the last one's joints with the caller's scalars ``S``; None without such a state (then
    :func:`layer_guess`). The joints are then off by O(dp^3) everywhere, the edge layer
    included: on a k = 1e6 deflation (0.3, 2, 0.3) the first residual of a step is ~1e-7, where
    a joint guess from the nodal profile leaves the clamped-edge rows at ~4e-3. A peel sweep's
    next extent (another layout) starts from :func:`layer_guess`."""
    same = [(pp, yy) for lay, pp, yy in (hist or ()) if lay == layout]
    if not same:
        return None
    ps = np.array([pp for pp, _ in same])
    gaps = np.abs(np.diff(ps))
    if ps.size > 1 and np.all(gaps > 0.0) and abs(p - ps[-1]) <= 2.0 * gaps.min():
        z = np.zeros(same[0][1].size)
        for i, (pi, yi) in enumerate(same):
            others = np.delete(ps, i)
            z += float(np.prod((p - others) / (pi - others))) * yi
        return z
    z = same[-1][1].copy()
    for q in range(nseg):  # the scalar copies of every segment
        b = 0 if q == 0 else m + (2 + m) * (q - 1) + 2
        z[b:b + m] = S
    return z


class LockedSolve(NamedTuple):
    """Result of :func:`solve_locked`."""

    status: int  # OK, NOT_CONVERGED or BREAKDOWN (types)
    S: np.ndarray  # the scalar unknowns (kinds of the module docstring)
    iterations: int  # Newton iterations
    residual: float  # max-norm of the (scaled) residuals, joint mismatches included
    shots: float  # work in whole-interval integrations
    segments: int
    out: np.ndarray  # (n + 1, 4): (rho, eta, lam1, th) at the nodes
    Pi: float  # total potential energy
    eta_edge: float  # eta(x*) on the contact side
    edge: tuple  # (lam1_minus, s_edge, th_minus, th_plus, V); () after a breakdown


def locked_arrays(lm):
    """``(coef, R, xa, m, txs, tss, npts)`` of the locked map ``lm`` for :func:`solve_locked`
    (the trial-interval stencil at 0)."""
    txs, tss, npts = lm.stencil(0.0)
    return (lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts)


def solve_locked(kind, S, pf, xf, lm_arrays, case_args, h, n, x0, cells, msub, prev_nodes, tol,
                 max_iter, jac=None, lam=0.0, prev_edge=None):
    """Multiple-shooting solve of a locked-zone state. ``S``: the scalar guess (NODE ``(t0, p,
    s)``, SIDE ``(t0, x*, s)``, FIXED ``(t0, s+)``); ``lm_arrays = (coef, R, xa, mf, txs, tss,
    npts)`` (:func:`locked_arrays`; ``mf``: frozen intervals used; NODE/SIDE write the trial
    interval ``mf``); ``case_args = (alpha, beta, k, l)``; ``cells`` per segment, ``msub``
    sub-steps per cell, ``lam`` the growth rate (cells split into parts beyond SEGMENT_DECAYS
    decay lengths, :func:`~.layouts.locked_layout`); ``prev_nodes``: ``(eta, Y)`` at the nodes of
    a neighbouring state (the joint guesses; on split cells with the edge layer of
    :func:`layer_guess`, ``prev_edge`` the neighbour's edge); ``jac``: the chord-reuse record of
    :func:`~.banded.newton_banded`, which also keeps a fixed zone's history
    (:func:`fixed_zone_guess`). Returns a :class:`LockedSolve`."""
    alpha, beta, k, l = case_args
    coef, R, xa, mf, txs, tss, npts = lm_arrays
    m = 2 if kind == FIXED else 3
    x_edge = float(S[1]) if kind == SIDE else float(xf)
    jx, nseg, xK, fr = locked_layout(kind == FIXED, x_edge, mf, h, cells, lam)
    nfix = nseg - fr.size
    starts = [float(_seg_start(q, jx, nfix, xK, fr, x_edge)) for q in range(1, nseg)]
    if kind != FIXED:  # the trial interval of the guess, for r(x) near the edge
        set_trial(coef, R, xa, mf, txs, tss, npts, float(S[2]), x_edge)
    lm_eval = _map_eval(h, coef, R, xa, mf + 1 if kind != FIXED else mf)
    # a fixed zone solved before on this layout (a deflation, the full zone of a peel sweep):
    # its states' Newton vectors, and the row scaling and difference steps below
    layout = (x_edge, nseg, msub, lam, mf) if kind == FIXED and jac is not None else None
    y = fixed_zone_guess(jac.get("fixed"), layout, float(pf), S, m, nseg) if layout else None
    if y is None:
        y = _joint_vector(S, starts, kind, x_edge, k, l, lam, alpha, lm_eval, prev_nodes, h,
                          prev_edge, fr.size == 0)
    args = (kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R, xa, mf, txs, tss,
            npts, n, x0, _substep_plan(msub, lam, h, xK, x_edge, fr.size > 0))
    stiff = bool(fr.size) or msub > 1  # sub-stepped cells: k >~ 1e4 (k <= 1e3: no scaling)
    D, hs = _scales_of(jac, layout, y.size, m, nseg, starts, x_edge, lam, alpha, stiff, lm_eval)
    hs = low_tension_steps(kind, y, hs, m, nseg, float(pf), beta, k, l)
    # round-off floor per row: the RK4 steps behind it (a segment; the end rows add the tail)
    steps = np.full(y.size, float(min(n, cells) * msub if fr.size == 0 else msub))
    steps[y.size - m:] += _tail_steps(x_edge, h, n)
    st, y, it, res, evals = _scaled_newton(args, D, hs, y, m, tol, max_iter, steps, jac)
    if st == OK and layout:
        hist = jac.setdefault("fixed", [])
        hist.append((layout, float(pf), y.copy()))
        del hist[:-FIXED_HISTORY]
    out = np.zeros((n + 1, 4))
    shots = evals / max(1, nseg) + it
    if st == BREAKDOWN:  # no state to evaluate (a degenerate trial)
        return LockedSolve(st, y[:m].copy(), it, res, shots, nseg, out, 0.0, 0.0, ())
    _, _, Pi, eta_edge = locked_ms_residual(y, *args, out)
    edge = locked_ms_edge(y, *args)
    return LockedSolve(st, y[:m].copy(), it, res, shots, nseg, out, Pi, eta_edge, edge[2:])


def _map_eval(h, coef, R, xa, mm):
    """``lm_eval(x) -> (r, r')`` of the locked map's first ``mm`` intervals (scalar or array)."""
    def lm_eval(x):
        v = np.array([lock_eval(float(xx), h, coef, R, xa, mm)[:2] for xx in np.atleast_1d(x)])
        return (v[:, 0], v[:, 1]) if np.ndim(x) else (v[0, 0], v[0, 1])
    return lm_eval


def _joint_vector(S, starts, kind, x_edge, k, l, lam, alpha, lm_eval, prev_nodes, h, prev_edge,
                  on_nodes):
    """The Newton vector ``(S, [z_1, S], ...)`` with the joint guesses at ``starts``: the
    neighbour's nodal values where the joints are nodes (``on_nodes``), else
    :func:`layer_guess`."""
    if on_nodes:  # joints on nodes: the neighbour's nodal values
        zj = [prev_nodes[int(round(x / h))] for x in starts]
    else:
        zj = layer_guess(starts, kind, x_edge, k, l, lam, alpha, lm_eval,
                         prev_nodes if prev_edge is not None else None, h, float(S[0]),
                         prev_edge) if starts else []
    y = list(map(float, S))
    for z in zj:
        y.extend([float(z[0]), float(z[1]), *map(float, S)])
    return np.array(y, dtype=float)


def _substep_plan(msub, lam, h, xK, x_edge, split):
    """``(m_fine, m_coarse, x_fine)`` of :func:`locked_segment`: fine sub-steps near the edge;
    on split cells coarse on the plateau below ``x* - FINE_DECAYS / lam``."""
    x_fine = min(xK, x_edge - FINE_DECAYS / lam) if split else -1.0
    m_coarse = max(1, int(math.ceil(msub * SUBSTEP_DECAY / SUBSTEP_COARSE)),
                   stable_substeps(lam, h))
    return np.array([float(max(msub, stable_substeps(lam, h))), float(m_coarse), x_fine])


def _scales_of(jac, layout, size, m, nseg, starts, x_edge, lam, alpha, stiff, lm_eval):
    """:func:`_locked_scales`, kept in ``jac`` for a fixed zone's ``layout``."""
    kept = jac.get("fixed_scales") if layout else None
    if kept is not None and kept[0] == layout:
        return kept[1], kept[2]
    D, hs = _locked_scales(size, m, nseg, starts, x_edge, lam, alpha, stiff, lm_eval)
    if layout:
        jac["fixed_scales"] = (layout, D, hs)
    return D, hs


def _scaled_newton(args, D, hs, y, m, tol, max_iter, steps, jac):
    """:func:`~.banded.newton_banded` on :func:`locked_ms_residual` with the rows scaled by
    ``D`` and the difference steps ``hs`` (:func:`_locked_scales`)."""
    none = np.zeros((0, 4))
    scaled = bool(np.any(D != 1.0))

    def F(yy):
        st, r, _, _ = locked_ms_residual(yy, *args, none)
        return st, (r * D if scaled else r)

    def J(yy, r, kl, ku):
        ok, ab, ne = locked_ms_jacobian(yy, r, kl, ku, *args, hs)
        if scaled:  # row i of the band storage: ab[ku + i - j, j]
            M = yy.size
            for b in range(kl + ku + 1):
                j = np.arange(max(0, ku - b), min(M, M + ku - b))
                ab[b, j] *= D[j + b - ku]
        return ok, ab, ne
    return newton_banded(F, J, y, 2, m, tol, max_iter, steps=steps, jac=jac)


def locked_joint_values(out, h, alpha):
    """``(eta, Y)`` at the nodes ``x_j = j h`` of a stored profile ``(rho, eta, lam1, th)``
    (``Y = V/x^2 = W1(lam1, rho/x) sin th / x``; meaningful on the locked zone)."""
    z = np.zeros((out.shape[0], 2))
    z[:, 0] = out[:, 1]
    x = np.arange(out.shape[0]) * h
    x[0] = 1.0
    lam2 = np.where(out[:, 0] > 0, out[:, 0] / x, out[:, 2])
    w1 = dw_dlam1.py_func(out[:, 2], lam2, alpha)  # numpy, not compiled
    z[:, 1] = w1 * np.sin(out[:, 3]) / x
    return z
