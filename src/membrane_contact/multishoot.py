r"""Multiple shooting through stiff Winkler contact zones (issue 12, items 3 and 6).

Why
---
On a Winkler contact zone the vertical equation is, to leading order, ``T eta'' ~ k (eta - l) - p``
(PHYSICS.md sec. 7): its homogeneous modes grow like ``exp(x lam)`` with ``lam = sqrt(k/T)``
(per material length, :func:`growth_rate`). Single shooting from the pole through a zone of
material extent ``x*`` amplifies a change of the unknowns by about ``exp(lam x*)`` (``e^50`` at
``k = 1e4``): beyond ``lam x* ~ 10`` the edge residual cannot be driven to ``1e-12``.

Segments and unknowns
---------------------
The interval ``[0, 1/beta]`` (free and frictionless states) or the locked zone ``[0, x*]``
(adhesive states) is cut at grid nodes into segments of ``cells`` cells, no longer than
``SEGMENT_DECAYS`` decay lengths ``1/lam`` (at least one cell; :func:`segment_cells`). Where one
cell is longer than that (``k = 1e6``: ``lam h`` up to ~40 at ``beta = 1``), the cells are split
too: a frictionless contact zone at sub-step points of the cell grid (:func:`free_layout`, the
steps taken do not depend on the joints), a locked zone into equal parts
(:func:`locked_layout`). Each joint
``j`` carries the state ``z_j`` (free: ``(lam2, eta, lam1, T)`` of :mod:`~.integrator`; locked zone:
``(eta, Y = V/x^2)`` of :mod:`~.locked`) *and* a copy of the scalar unknowns ``S`` (parameters
carried as constant states), so the Newton matrix of ``y = (S_0, [z_1, S_1], ..., [z_N-1, S_N-1])``
with the rows ``(y_{j+1} - Phi_j(y_j))`` (matching at the joints) and the edge conditions after the
last segment is banded (lower band ``d + m - 1 + d``, upper ``m + d + m - 1``, ``d`` state and
``m`` scalar unknowns). Its columns are forward differences of one segment each (``d + m``
integrations of one segment per joint, i.e. ``d + m`` integrations of the whole interval per
Jacobian); it is solved by LAPACK's banded LU with partial pivoting (``gbtrf``/``gbtrs``,
:func:`banded_lu`, one factorisation per Jacobian) and the Newton step is guarded by a
backtracking line search on the max-norm of all residuals (joint mismatches included), converged
below ``Settings.residual_tol``.

Inside a segment the integration is the package's RK4 in ``u = x^2`` (the same kernels' right-hand
sides, the same contact-edge event splitting), with ``msub`` sub-steps per cell
(:func:`substeps`): ``msub = ceil(lam h_100 / SUBSTEP_DECAY)``, ``h_100 = 1/(100 beta)`` the
default spacing, so a sub-step is at most ``SUBSTEP_DECAY`` decay lengths at ``n = 100`` and the
sub-steps refine with the grid (the scheme stays fourth order under refinement of ``n``); on
grids coarser than the default, at least :func:`stable_substeps` (no step beyond RK4's stability
on the decaying mode). With one
segment and ``msub = 1`` a segment kernel takes exactly the steps of the single shot
(tests/test_hard_cases.py checks bitwise equality). A frictionless state sub-steps only the cells
of its contact zone and a margin (those starting below ``x* + max(2 h, x*/4)``,
:func:`cell_grid`); off the substrate the equations are not stiff and one step per cell, the
single shot's, is as accurate as elsewhere in the package (at ``k = 1e6``, ``beta = 1`` this cuts
the steps of a whole-interval integration 4-fold). The refined cells are those of the state's own
``x*``: a state solved with other cells refined is solved again (the discrete solution does not
depend on the path that led to it).

Selection (:func:`use_multiple`)
--------------------------------
Multiple shooting is used when the estimated growth ``lam x*`` exceeds ``GROWTH_SWITCH`` (``x*``:
the contact extent of the neighbouring converged state, or the edge of an adhesive state), or when
single shooting failed and ``lam / beta > GROWTH_FALLBACK``. The paper's cases (``k <= 100``,
``lam x* < 7``) keep single shooting: their numbers do not change. The solvers record the number of
segments of each solve (dataset attribute ``shooting: single | multiple(<max segments>)``).

Initial joint values come from the neighbouring converged state (continuation moves in small
steps): its state at every sub-step point of the cell grid (:func:`free_dense`,
interpolated in ``u`` and extrapolated along the secant of the last two states); the converged
nodal profile is stored for the output.
"""
from __future__ import annotations

import math
from functools import partial

import numpy as np

from . import banded
from .banded import band_put, newton_banded
from .integrator import store_row
from .jit import njit
from .layouts import (FINE_DECAYS, SEGMENT_DECAYS, SUBSTEP_COARSE, SUBSTEP_DECAY, cell_rates,
                      growth_rate, local_rate, locked_layout, may_turn_stiff, refine_zones,
                      segment_cells, single_hopeless, single_iterations, stable_substeps,
                      substeps, use_multiple, zone_rate)
from .locked import edge_state, lock_eval, lock_march, locked_pole, outer_zone, set_trial
from .ms_free import plateau_capped, sample_guess, secant_guess, single_samples, solve_free
from .physics import dw_dlam1
from .types import BREAKDOWN, NOT_CONVERGED, OK



def shooting_attr(max_segments: int) -> str:
    """The dataset attribute ``shooting``."""
    return "single" if max_segments <= 1 else f"multiple({max_segments})"


# ----------------------------------------------------------------------------------------------
# free and frictionless states: segment kernel (integrator.shoot from node ja to node jb)


# ----------------------------------------------------------------------------------------------
# locked-zone states: segment kernels (locked.shoot_locked split at joints, sub-steps)
#
# Joints (segment starts): the positions ``jx[0 .. nfix-1]`` (the pole 0, grid nodes every
# ``cells`` nodes, or, where one cell is longer than SEGMENT_DECAYS decay lengths, ``nsplit``
# equal parts of every cell) below the last node ``xK`` under the edge, then the points
# ``xK + fr_q (x* - xK)`` of ``[xK, x*]`` (``fr`` empty: none; the segment of the last fixed
# joint ends at x*). They move with the ``x*`` a segment carries (a side state's unknown).


@njit(cache=True)
def _seg_start(q, jx, nfix, xK, fr, x_edge):
    """Start of segment ``q`` (the layout above)."""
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


# kinds of locked-zone state: unknown scalars S and the end rows
NODE, SIDE, FIXED = 0, 1, 2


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
    inward). The guess solves the linearised vertical equation (PHYSICS.md sec. 7): with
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


FIXED_HISTORY = 3  # fixed-zone states kept for the joint guess (quadratic in p)


def _fixed_zone_guess(hist, layout, p, S, m, nseg):
    """The Newton vector of a fixed-zone state at pressure ``p`` (a deflation step, the full
    zone between peel pressures) from the last converged states of the same zone and layout
    (``hist``: ``[(layout, p, y)]``, the last ``FIXED_HISTORY``): extrapolated in ``p`` through
    them (Lagrange, scalars included) where ``p`` is within two of their spacings of the last;
    else the last one's joints with the caller's scalars ``S``; None without such a state (then
    :func:`layer_guess`). The joints are then off by O(dp^3) everywhere, the edge layer
    included: on a k = 1e6 deflation (0.3, 2, 0.3) the first residual of a step is ~1e-7, where
    the joint guess from the nodal profile left the clamped-edge rows at ~4e-3 (11 chord steps,
    now 6). (A peel sweep's next extent with the same layout, its joints taken index by index,
    edge-relative, started worse than :func:`layer_guess`: k = 1e6, (1, 1, 0.3) took 748
    solves instead of 478.)"""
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


def solve_locked(kind, S, pf, xf, lm_arrays, case_args, h, n, x0, cells, msub, prev_nodes, tol,
                 max_iter, jac=None, lam=0.0, prev_edge=None):
    """Multiple-shooting solve of a locked-zone state. ``S``: the scalar guess (NODE ``(t0, p,
    s)``, SIDE ``(t0, x*, s)``, FIXED ``(t0, s+)``); ``lm_arrays = (coef, R, xa, mf, txs, tss,
    npts)`` (``mf``: frozen intervals used; NODE/SIDE write the trial interval ``mf``);
    ``cells`` per segment, ``msub`` sub-steps per cell, ``lam`` the growth rate (cells split
    into parts beyond SEGMENT_DECAYS decay lengths, :func:`locked_layout`); ``prev_nodes``:
    ``(eta, Y)`` at the nodes of a neighbouring state (the joint guesses; on split cells with
    the edge layer of :func:`layer_guess`, ``prev_edge`` the neighbour's edge). Returns
    ``(status, S, iterations, residual, evals, nseg, out, Pi, eta_edge, edge)``."""
    alpha, beta, k, l = case_args
    coef, R, xa, mf, txs, tss, npts = lm_arrays
    m = 2 if kind == FIXED else 3
    x_edge = float(S[1]) if kind == SIDE else float(xf)
    jx, nseg, xK, fr = locked_layout(kind == FIXED, x_edge, mf, h, cells, lam)
    nfix = nseg - fr.size
    starts = [float(_seg_start(q, jx, nfix, xK, fr, x_edge)) for q in range(1, nseg)]
    if kind != FIXED:  # the trial interval of the guess, for r(x) near the edge
        set_trial(coef, R, xa, mf, txs, tss, npts, float(S[2]), x_edge)
    mm = mf + 1 if kind != FIXED else mf

    def lm_eval(x):
        v = np.array([lock_eval(float(xx), h, coef, R, xa, mm)[:2] for xx in np.atleast_1d(x)])
        return (v[:, 0], v[:, 1]) if np.ndim(x) else (v[0, 0], v[0, 1])

    # a fixed zone solved before on this layout (a deflation, the full zone of a peel sweep):
    # its states' Newton vectors, and the row scaling and difference steps below
    layout = (x_edge, nseg, msub, lam, mf) if kind == FIXED and jac is not None else None
    y = _fixed_zone_guess(jac.get("fixed"), layout, float(pf), S, m, nseg) if layout else None
    if y is None:
        if fr.size == 0:  # joints on nodes: the neighbour's nodal values
            zj = [prev_nodes[int(round(x / h))] for x in starts]
        else:
            zj = layer_guess(starts, kind, x_edge, k, l, lam, alpha, lm_eval,
                             prev_nodes if prev_edge is not None else None, h, float(S[0]),
                             prev_edge) if starts else []
        y = list(map(float, S))
        for z in zj:
            y.extend([float(z[0]), float(z[1]), *map(float, S)])
        y = np.array(y, dtype=float)
    none = np.zeros((0, 4))
    # sub-steps: fine near the edge; on split cells coarse on the plateau below x* - FINE/lam
    x_fine = min(xK, x_edge - FINE_DECAYS / lam) if fr.size else -1.0
    m_coarse = max(1, int(math.ceil(msub * SUBSTEP_DECAY / SUBSTEP_COARSE)),
                   stable_substeps(lam, h))
    msc = np.array([float(max(msub, stable_substeps(lam, h))), float(m_coarse), x_fine])
    args = (kind, pf, xf, jx, nseg, xK, fr, alpha, beta, k, l, h, coef, R, xa, mf, txs, tss,
            npts, n, x0, msc)

    stiff = bool(fr.size) or msub > 1  # sub-stepped cells: k >~ 1e4 (k <= 1e3 keeps its numbers)
    kept = jac.get("fixed_scales") if layout else None
    if kept is not None and kept[0] == layout:
        D, hs = kept[1], kept[2]
    else:
        D, hs = _locked_scales(y.size, m, nseg, starts, x_edge, lam, alpha, stiff, lm_eval)
        if layout:
            jac["fixed_scales"] = (layout, D, hs)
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

    # round-off floor per row: the RK4 steps behind it (a segment; the end rows add the tail)
    steps = np.full(y.size, float(min(n, cells) * msub if fr.size == 0 else msub))
    steps[y.size - m:] += _tail_steps(x_edge, h, n)
    st, y, it, res, evals = newton_banded(F, J, y, 2, m, tol, max_iter, steps=steps, jac=jac)
    if st == OK and layout:
        hist = jac.setdefault("fixed", [])
        hist.append((layout, float(pf), y.copy()))
        del hist[:-FIXED_HISTORY]
    out = np.zeros((n + 1, 4))
    if st == BREAKDOWN:  # no state to evaluate (a degenerate trial)
        return (st, y[:m].copy(), it, res, evals / max(1, nseg) + it, nseg, out, 0.0, 0.0, ())
    _, _, Pi, eta_edge = locked_ms_residual(y, *args, out)
    edge = locked_ms_edge(y, *args)
    return (st, y[:m].copy(), it, res, evals / max(1, nseg) + it, nseg, out, Pi, eta_edge,
            edge[2:])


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


# ----------------------------------------------------------------------------------------------
# dispatch: the solvers' hooks (solvers.MembraneSolver._newton, adhesive.AdhesiveSolver)


class StiffState:
    """Per solver: nodal profile and contact extent of the last converged state (joint guesses,
    selection rule), the nodal profiles of recent multiple-shooting solves (for the output), and
    the largest number of segments used (the dataset attribute ``shooting``)."""

    CACHE = 16

    def __init__(self):
        self.last_out = None
        self.last_x = 0.0
        self.last_z = None
        self.last_samples = None  # free/frictionless: (u, z) at the nodes and joints
        self.older = None
        self.oldest = None  # the state before ``older`` (the quadratic joint guess)
        self._undo = None  # the record before the last push (undo)
        self.cache: dict = {}
        self.max_segments = 1
        self.solves = {"single": 0, "multiple": 0}
        self.jac: dict = {}  # per kind of state: the last banded Jacobian (chord reuse)
        self.locked_edge = None  # locked zones: (x*, eta(x*), V(x*)) of the last converged state
        self.locked_cache: dict = {}  # locked zones: recent multiply shot states (locked_profile)
        self.by_edge: dict = {}  # locked zones: x* -> (nodes, edge) of the last state at that edge

    def push(self, out, x_star, z, samples=None):
        """Store the nodal profile of a converged state and its state samples
        (:func:`free_dense`; the one before it is kept as well)."""
        self._undo = (self.last_out, self.last_x, self.last_z, self.last_samples, self.older,
                      self.oldest)
        if self.last_out is not None and self.last_z is not None:
            self.oldest = self.older
            self.older = (self.last_out, self.last_z, self.last_samples, self.last_x)
        self.last_out, self.last_x, self.last_z = out, x_star, np.array(z, dtype=float)
        self.last_samples = samples

    def undo(self):
        """Forget the last pushed state (one the continuation rejected: a branch jump), so the
        next solve's joint guesses come from the accepted neighbour."""
        if self._undo is not None:
            (self.last_out, self.last_x, self.last_z, self.last_samples, self.older,
             self.oldest) = self._undo
            self._undo = None

    def remember(self, key, value):
        self.cache[key] = value
        while len(self.cache) > self.CACHE:
            self.cache.pop(next(iter(self.cache)))

    def profile(self, state, out):
        """``(status, x*, rho*)`` with ``out`` filled if ``state`` was solved by multiple
        shooting, else ``(None, 0, 0)``."""
        hit = self.cache.get((float(state.lam0), float(state.t0), float(state.p)))
        if hit is None:
            return None, 0.0, 0.0
        out[:] = hit[0]
        return OK, hit[1], hit[2]

    @property
    def attr(self) -> str:
        return shooting_attr(self.max_segments)


REFINE_ATTEMPTS = 3  # solves of one state until its refined cells are its own contact zone's


def solve_free_dispatch(solver, fix, z):
    """``MembraneSolver._newton`` with the selection rule of the module docstring."""
    from .integrator import shoot
    c, s, rec = solver.case, solver.settings, solver._stiff
    if not (z[0] > 0.0 and dw_dlam1(float(z[0]), float(z[0]), c.alpha) > 0.0):
        return BREAKDOWN, z, 0, math.inf, 0  # a predictor with a non-tensile pole: no state
    lam = growth_rate(c.k, float(z[0]), c.alpha) if c.contact == "frictionless" else 0.0
    x = np.concatenate([[0.0], solver.nodes[:s.n]])
    tried_single = False
    # on a stiff substrate a single shot that needs many iterations is not going to make it (a
    # contact zone has appeared): multiple shooting takes over sooner, and a failed multiple
    # shot is not retried at length by a single one
    single_iter = single_iterations(lam, c.beta)

    # in contact where one cell holds more than GROWTH_SWITCH decay lengths (k >~ 1e5): no
    # contact zone a single shot could cross, and each of its trials costs ~1 ms per shot
    hopeless = (c.contact == "frictionless" and float(z[1]) > c.l
                and single_hopeless(lam, float(solver.nodes[0])))

    def single(failed_multiple=(BREAKDOWN, z, 0, math.inf, 0)):
        """A single shot (none where ``hopeless``: then the multiple shot's failure); where the
        state could turn stiff, its x* and nodes are kept (the neighbour of the next multiple
        shot, also after a failed multiple shot)."""
        if hopeless:
            return failed_multiple
        out_ = solver._newton_single(fix, z, single_iter)
        if out_[0] == OK:
            zz_ = out_[1]
            rec.solves["single"] += 1
            if may_turn_stiff(lam, c.beta):
                prof = np.zeros((s.n + 1, 4))
                r = shoot(zz_[0], zz_[1], zz_[2], *solver._args(), solver.nodes, s.n, solver.x0,
                          False, prof)
                if r[0] == OK:
                    rec.push(prof, r[4], zz_, single_samples(zz_, lam, solver._args(), solver.nodes, s.n, solver.x0))
        return out_

    if not hopeless and not use_multiple(lam, rec.last_x, c.beta):
        st, zz, it, res, shots = single()
        tried_single = True
        if st == OK:
            return st, zz, it, res, shots
        if not use_multiple(lam, 0.0, c.beta, single_failed=True):
            return st, zz, it, res, shots
        failed = (st, zz, it, res, shots)
    last, x_prev = rec.last_samples, rec.last_x
    if rec.last_out is None or last is None:
        prev = np.zeros((s.n + 1, 4))
        r = shoot(z[0], z[1], z[2], *solver._args(), solver.nodes, s.n, solver.x0, False, prev)
        if r[0] != OK:
            return failed if tried_single else single()
        last, x_prev, prev_out = single_samples(z, lam, solver._args(), solver.nodes, s.n, solver.x0), r[4], prev
        if last is None:
            return failed if tried_single else single()
    else:
        prev_out = rec.last_out
    guess = secant_guess(rec, last, z)
    # cells split on the neighbour's contact zone (frictionless, k >~ 1e5)
    rates = cell_rates(c.k, c.alpha, prev_out, x, lam) if c.contact == "frictionless" else None
    h = float(solver.nodes[0])
    split = rates is not None and bool(np.any(rates * h > SEGMENT_DECAYS))
    # sub-steps (k >~ 1e4) or split cells on the contact zone only (a margin past it)
    local = split or (rates is not None and substeps(lam, c.beta) > 1)
    if split and x_prev == 0.0:  # a neighbour out of contact
        guess = plateau_capped(guess, c.l, float(z[2]), c.k)
    if local:  # the contact zone of the guess (its edge moves by cells per step near the onset)
        xg = x[1:][guess(x[1:] ** 2)[:, 1] >= c.l]
        x_prev = max(x_prev, float(xg[-1]) if xg.size else 0.0)
    lo = np.concatenate([[0.0], solver.nodes[:s.n - 1]])
    hi = solver.nodes[:s.n]
    zs = np.asarray(z, dtype=float)

    def zones(xe, x_flat):  # x_split: sub-stepped below; x_plateau: coarser again below
        return refine_zones(xe, x_flat, h, lam, local)
    # the zones from the predicted edge of neighbours in contact, so that the first solve is
    # mostly on the state's own grid (from the neighbour's edge, half the k = 1e6 states were
    # solved twice); else from the neighbour's edge or, near the onset, the guess's contact zone
    # (a guess's heights above l there are no plateau)
    x_pred = float(getattr(guess, "x_star", 0.0))
    for _attempt in range(REFINE_ATTEMPTS):
        x_split, x_flat = zones(x_pred if x_pred > 0.0 else x_prev, x_pred)
        st, zz, it, res, shots, nseg, out, xs, rs, samples = solve_free(
            fix, zs, solver._args(), solver.nodes, s.n, solver.x0, lam, c.beta, guess,
            s.residual_tol, s.newton_max_iter, jac=rec.jac.setdefault("free", {}),
            rates=rates, x_split=x_split, x_sub=x_split if local else math.inf,
            x_plateau=x_flat)
        # the sub-stepped cells are the state's own: those starting below x* + the margin, the
        # coarser ones those ending FINE_DECAYS decay lengths inside x* (so the discretisation
        # does not depend on the path that led to the state); else again
        if not (st == OK and local and samples is not None):
            break
        own_split, own_flat = zones(xs, xs)
        if (np.array_equal(lo < own_split, lo < x_split)
                and np.array_equal(hi <= own_flat, hi <= x_flat)):
            break
        x_prev, x_pred, zs = xs, xs, zz
        guess = partial(sample_guess, samples)
    if st != OK:
        return failed if tried_single else single((st, z, it, res, int(round(shots))))
    rec.solves["multiple"] += 1
    rec.max_segments = max(rec.max_segments, nseg)
    rec.push(out, xs, zz, samples)
    rec.remember((float(zz[0]), float(zz[1]), float(zz[2])), (out, xs, rs))
    return st, zz, it, res, int(round(shots))


def _locked_arrays(lm, kind):
    txs, tss, npts = lm.stencil(0.0)
    return (lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts)


def _locked_key(t0, p, x_edge, mode, s_plus):
    return (float(t0), float(p), float(x_edge), int(mode), float(s_plus) if mode else 0.0)


def _locked_state_of(kind, S, pf, xf):
    """``(t0, p, x_edge, mode, s_plus)`` of a solved locked-zone state."""
    if kind == NODE:
        return S[0], S[1], xf, 0, 0.0
    if kind == SIDE:
        return S[0], pf, S[1], 0, 0.0
    return S[0], pf, xf, 1, S[1]


def locked_dispatch(solver, kind, lm, guess, pf, xf, single):
    """Solve a locked-zone state (kind NODE ``(t0, p, s)`` at edge ``xf``, SIDE ``(t0, x*, s)``
    at pressure ``pf``, FIXED ``(t0, s+)`` at ``pf``, edge ``xf``) by single shooting
    (``single()`` -> ``(status, S, iterations, residual)``) or multiple shooting (rule of the
    module docstring, ``x*`` the edge). Returns ``(status, S, iterations, residual)``.

    The neighbour of a solve (joint guesses, :func:`layer_guess`) is the last converged state:
    its nodal profile ``rec.last_out`` and its edge ``rec.locked_edge = (x*, eta(x*), V(x*))``."""
    c, s = solver.case, solver.settings
    rec = solver._stiff
    lam = growth_rate(c.k, float(lm.nodes_s[0]), c.alpha)
    x_edge = float(guess[1]) if kind == SIDE else float(xf)
    tried = None
    if not use_multiple(lam, x_edge, c.beta):
        tried = single()
        if tried[0] == OK:
            rec.solves["single"] += 1
            if may_turn_stiff(lam, c.beta):  # could turn stiff: keep the nodes
                st, _S, _i, _r, _e, _n, out, _pi, ee, ed = _locked_solve(
                    solver, kind, lm, tried[1], pf, xf, lam, None, max_iter=0)
                if st in (OK, NOT_CONVERGED):
                    rec.last_out = out
                    rec.locked_edge = (_locked_state_of(kind, tried[1], pf, xf)[2], ee, ed[-1])
            return tried
        if not use_multiple(lam, 0.0, c.beta, single_failed=True):
            return tried
    prev, prev_edge = rec.last_out, rec.locked_edge
    if kind == FIXED and rec.by_edge:
        prev, prev_edge = _neighbour(rec, float(pf), float(xf), solver.h)
    if prev is None:  # no neighbour: the stiff limit's plateau, eta = t0, V = 0 (q ~ 0)
        prev = np.zeros((s.n + 1, 4))
        prev[:, 1] = float(guess[0])
        prev[:, 0] = np.arange(s.n + 1) * solver.h * float(lm.nodes_s[0])
        prev[:, 2] = float(lm.nodes_s[0])
    key = (id(lm), lm.m)  # the zone's largest rate sets the segments (the pole's the rule)
    if rec.__dict__.get("zone_key") != key:
        rec.zone_key, rec.zone_lam = key, max(lam, zone_rate(c.k, c.alpha, lm))
    st, S, it, res, evals, nseg, out, Pi, eta_edge, edge = _locked_solve(
        solver, kind, lm, np.asarray(guess, dtype=float), pf, xf, rec.zone_lam, prev,
        s.newton_max_iter, prev_edge)
    if st != OK:
        if banded.DEBUG:
            print("multiple shooting failed:", kind, st, res, it)
        return tried if tried is not None else single()
    rec.solves["multiple"] += 1
    rec.max_segments = max(rec.max_segments, nseg)
    t0, p, xe, mode, sp = _locked_state_of(kind, S, pf, xf)
    _keep(rec, out, (xe, eta_edge, edge[-1]), p, _locked_key(t0, p, xe, mode, sp),
          (out, Pi, eta_edge, edge))
    return OK, S, it, res


LOCKED_CACHE = 64  # multiply shot locked-zone states kept (profiles, neighbours per edge)


def _neighbour(rec, p, x_edge, h):
    """The kept state nearest to a fixed-zone state ``(p, x*)`` (joint guesses): the last state
    at each edge, scored by ``|dx*| / max(x*, h) + |dp| / p``. A peel sweep's pull-off search
    or the next pressure's full zone returns to a state far from the last one solved."""
    best, score = (rec.last_out, rec.locked_edge), math.inf
    for xe, (out, edge, pe) in rec.by_edge.items():
        sc = abs(xe - x_edge) / max(x_edge, h) + abs(pe - p) / max(abs(p), 1e-300)
        if sc < score:
            best, score = (out, edge), sc
    return best


def _keep(rec, out, edge, p, key, value):
    """Record a converged multiply shot locked-zone state: the neighbour of the next solve, the
    last state at its edge ``x*`` (a deflation returns to its full zone after peel states), and
    its profile for the output (:func:`locked_profile`)."""
    rec.last_out, rec.locked_edge = out, edge
    for d, k, v in ((rec.by_edge, float(edge[0]), (out, edge, float(p))),
                    (rec.locked_cache, key, value)):
        d.pop(k, None)
        d[k] = v
        while len(d) > LOCKED_CACHE:
            d.pop(next(iter(d)))


def _locked_solve(solver, kind, lm, S, pf, xf, lam, prev_out, max_iter, prev_edge=None):
    c, s = solver.case, solver.settings
    if prev_out is None:  # one segment: the nodal profile of a (single-shot) solution
        prev_nodes = np.zeros((s.n + 1, 2))
        lam_use = 0.0
    else:
        prev_nodes = locked_joint_values(prev_out, solver.h, c.alpha)
        lam_use = lam
    if lam_use == 0.0:
        return _solve_locked_with(kind, S, pf, xf, _locked_arrays(lm, kind), solver, 1 << 30, 1,
                                  prev_nodes, max_iter)
    return _solve_locked_with(kind, S, pf, xf, _locked_arrays(lm, kind), solver,
                              segment_cells(lam, solver.h), substeps(lam, c.beta), prev_nodes,
                              max_iter, lam, prev_edge)


def _solve_locked_with(kind, S, pf, xf, arrays, solver, cells, msub, prev_nodes, max_iter,
                       lam=0.0, prev_edge=None):
    c, s = solver.case, solver.settings
    # chord reuse of the last Jacobian of the same kind (a neighbour on the inflation march,
    # along a deflation or a peel sweep); a chord step that does not contract is replaced by a
    # fresh Jacobian's
    jac = solver._stiff.jac.setdefault(("locked", kind), {}) if cells < 1 << 30 else None
    return solve_locked(kind, S, pf, xf, arrays, (c.alpha, c.beta, c.k, c.l), solver.h, s.n,
                        solver.x0, cells, msub, prev_nodes, s.residual_tol, max_iter, jac=jac,
                        lam=lam, prev_edge=prev_edge)


def locked_profile(solver, t0, p, x_edge, mode, s_plus):
    """``(out, Pi, eta_edge, (lam1_minus, s_edge, th_minus, th_plus, V))`` of a locked-zone
    state solved by multiple shooting, or None."""
    return solver._stiff.locked_cache.get(_locked_key(t0, p, x_edge, mode, s_plus))


def locked_resolve(solver, lm, t0, p, x_edge, s_plus):
    """The profile tuple of :func:`locked_profile` for a fixed-zone state ``(t0, s+)`` at
    ``(p, x*)`` no longer kept (a stop's diagnosis asks for an older state): solved again by
    multiple shooting from itself (a single shot through the stiff zone would blow up); None if
    the zone is not stiff or the solve fails."""
    c, s = solver.case, solver.settings
    rec = solver._stiff
    lam = growth_rate(c.k, float(lm.nodes_s[0]), c.alpha)
    if not use_multiple(lam, float(x_edge), c.beta):
        return None
    prev, prev_edge = _neighbour(rec, float(p), float(x_edge), solver.h)
    if prev is None:
        return None
    lam_ms = max(lam, zone_rate(c.k, c.alpha, lm))
    st, S, it, res, evals, nseg, out, Pi, eta_edge, edge = _locked_solve(
        solver, FIXED, lm, np.array([t0, s_plus], dtype=float), float(p), float(x_edge), lam_ms,
        prev, s.newton_max_iter, prev_edge)
    if st != OK:
        return None
    return out, Pi, eta_edge, edge
