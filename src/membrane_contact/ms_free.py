r"""Multiple shooting of free and frictionless states: segment kernels, residual, Jacobian, guesses.

Unknowns
--------
The interval ``[0, 1/beta]`` is cut at joints, sub-step points ``g`` of the cell grid
(:func:`~.layouts.cell_grid`, :func:`~.layouts.free_layout`). Joint ``j`` carries the state
``z_j = (lam2, eta, lam1, T)`` of :mod:`~.integrator` *and* a copy of the two scalar unknowns of
``(lam0, t0, p)`` (one of them is fixed: ``fix``), so the Newton vector ``y = (S_0, [z_1, S_1],
..., [z_N-1, S_N-1])`` (``d = 4``, ``m = 2``) with the rows ``(y_{j+1} - Phi_j(y_j))`` (matching
at the joints) and the edge conditions ``(rho(1/beta) - 1, eta(1/beta))`` after the last segment
has a banded Newton matrix (:mod:`~.banded`). Its columns are forward differences of one segment
each: ``d + m`` integrations of one segment per joint, i.e. ``d + m`` integrations of the whole
interval per Jacobian.

Segments
--------
A segment is :func:`~.integrator.shoot` from one sub-step point to another: one RK4 step per
sub-step, the first cell entered by the graded steps, split at contact-edge events
(:func:`~.integrator.free_step`), so the steps taken do not depend on where the segments start.
With one segment and one sub-step per cell a segment takes exactly the steps of the single shot
(tests/test_hard_cases.py checks bitwise equality). The sub-stepped cells are those of the
state's own ``x*`` (:func:`~.layouts.refine_zones`): a state solved with other cells refined is
solved again by the caller (the discrete solution does not depend on the path that led to it).

Joint guesses
-------------
The joint values come from the neighbouring converged states (continuation moves in small
steps): their states at every sub-step point of the cell grid (:func:`free_dense`, interpolated
in ``u``, :func:`sample_guess`) extrapolated along the path (:func:`secant_guess`, following the
contact edge), capped on the plateau at the first step into contact (:func:`plateau_capped`).

Imports: :mod:`~.banded`, :mod:`~.integrator`, :mod:`~.layouts`, :mod:`~.newton` (difference
steps), :mod:`~.physics`.
"""
from __future__ import annotations

import math
from functools import partial
from typing import NamedTuple

import numpy as np

from .banded import band_put, newton_banded
from .integrator import CONTACT_FRICTIONLESS, free_step, store_row
from .jit import njit
from .layouts import (SEGMENT_DECAYS, cell_grid, free_layout, grid_cell, grid_u, segment_cells,
                      stable_substeps, substeps)
from .newton import PENETRATION_SCALES, low_tension, low_tension_rel, strain_scale
from .physics import pole_series
from .types import BREAKDOWN, OK

PLATEAU_BOUND = 10.0  #: a joint guess deeper than this many p/k into the substrate is capped


# ----------------------------------------------------------------------------------------------
# segment kernels (integrator.shoot from sub-step point ga to gb), residual and Jacobian


@njit(cache=True)
def free_segment(z0, z1, z2, z3, ga, gb, lam0, t0, p, alpha, k, l, contact, nodes, x0, gs,
                 out):
    """RK4 in ``u`` from the sub-step point ``ga`` of the cell grid (:func:`grid_u`; ``0``: the
    pole series of ``(lam0, t0, p)`` at ``x0``) with the state ``z`` to the point ``gb``: one RK4
    step per sub-step (the first cell entered through the graded steps of
    :func:`~.integrator.shoot`), split at contact-edge events as there, so the steps taken do not
    depend on where the segments start (a joint is a sub-step point). ``out`` ((n + 1, 4) or
    (0, 4)) receives ``(rho, eta, lam1, th)`` at the nodes reached. Returns ``(status, z0, z1, z2,
    z3, x_star, rho_star)`` (last edge crossing). With one point per cell the points are the
    nodes and the steps are the single shot's."""
    store = out.shape[0] > 0
    if ga == 0:
        spring = contact == CONTACT_FRICTIONLESS and t0 > l
        q0 = p - k * (t0 - l) if spring else p
        rho, eta, lam1, th = pole_series(x0, lam0, t0, q0, alpha)
        z0, z1, z2, z3 = rho / x0, eta, lam1, th / x0
        u = x0 * x0
        if store:
            store_row(out, 0, 0.0, t0, lam0, 0.0)
    else:
        spring = contact == CONTACT_FRICTIONLESS and z1 > l
        u = grid_u(nodes, ga, gs)
    x_star = 0.0
    rho_star = 0.0
    for g in range(ga, gb):
        i = grid_cell(gs, g)
        u_end = grid_u(nodes, g + 1, gs)
        budget = 200
        while u < u_end:
            budget -= 1
            if budget < 0:
                return BREAKDOWN, z0, z1, z2, z3, x_star, rho_star
            ok, y0, y1, y2, y3, H, spring, x_star, rho_star = free_step(
                i, u, u_end, z0, z1, z2, z3, p, alpha, k, l, contact, spring, x_star, rho_star)
            if not ok:
                return BREAKDOWN, z0, z1, z2, z3, x_star, rho_star
            z0, z1, z2, z3 = y0, y1, y2, y3
            u = u + H
            if abs(u - u_end) < 1e-14 * u_end:
                u = u_end
        if store and g + 1 == gs[i + 1]:
            x = nodes[i]
            store_row(out, i + 1, x * z0, z1, z2, x * z3)
    return OK, z0, z1, z2, z3, x_star, rho_star


@njit(cache=True)
def _free_params(y, seg, fix, fv):
    """``(lam0, t0, p)`` carried by segment ``seg``'s start."""
    b = 0 if seg == 0 else 2 + 6 * (seg - 1) + 4
    a0, a1 = y[b], y[b + 1]
    if fix == 0:
        return fv, a0, a1
    if fix == 1:
        return a0, fv, a1
    return a0, a1, fv


@njit(cache=True)
def _free_map(y, seg, fix, fv, joints, nseg, n, alpha, k, l, contact, nodes, x0, gs, out):
    lam0, t0, p = _free_params(y, seg, fix, fv)
    if seg == 0:
        z0 = z1 = z2 = z3 = 0.0
    else:
        b = 2 + 6 * (seg - 1)
        z0, z1, z2, z3 = y[b], y[b + 1], y[b + 2], y[b + 3]
    jb = joints[seg + 1] if seg + 1 < nseg else gs[n]
    return free_segment(z0, z1, z2, z3, joints[seg], jb, lam0, t0, p, alpha, k, l, contact,
                        nodes, x0, gs, out)


@njit(cache=True)
def free_ms_residual(y, fix, fv, joints, nseg, n, alpha, k, l, contact, nodes, x0, gs, out):
    """Joint mismatches and the edge residual ``(rho(1/beta) - 1, eta(1/beta))``. Returns
    ``(status, F, x_star, rho_star)``."""
    F = np.empty(y.shape[0])
    xs_last = 0.0
    rs_last = 0.0
    for seg in range(nseg):
        st, a0, a1, a2, a3, xs, rs = _free_map(y, seg, fix, fv, joints, nseg, n, alpha, k, l,
                                               contact, nodes, x0, gs, out)
        if st != OK:
            return st, F, 0.0, 0.0
        if xs > 0.0:
            xs_last, rs_last = xs, rs
        if seg < nseg - 1:
            b = 2 + 6 * seg
            pb = 0 if seg == 0 else 2 + 6 * (seg - 1) + 4
            F[6 * seg + 0] = y[b] - a0
            F[6 * seg + 1] = y[b + 1] - a1
            F[6 * seg + 2] = y[b + 2] - a2
            F[6 * seg + 3] = y[b + 3] - a3
            F[6 * seg + 4] = y[b + 4] - y[pb]
            F[6 * seg + 5] = y[b + 5] - y[pb + 1]
        else:
            xf = nodes[n - 1]
            F[6 * seg + 0] = xf * a0 - 1.0
            F[6 * seg + 1] = a1
    return OK, F, xs_last, rs_last


@njit(cache=True)
def _free_fd_step(v, seg, jc, fix, t0, p, k, l, contact):
    """Difference step of column ``jc`` of segment ``seg`` (value ``v``): ``1e-7 max(1, |v|)``,
    except a height in frictionless contact, the joint ``eta`` or the carried pole height ``t0``:
    there the residual bends on the scale of the penetration (``newton.fd_step``), which bounds
    the step (``1e-7 PENETRATION_SCALES max(|v - l|, p/k)``)."""
    base = max(1.0, abs(v))
    if contact != 0 and k > 0.0:
        carried = jc >= 4 or seg == 0  # a carried scalar: which one depends on ``fix``
        which = (jc - 4 if seg > 0 else jc) if carried else -1
        is_t0 = carried and ((fix == 0 and which == 0) or (fix == 2 and which == 1))
        if is_t0 or (not carried and jc == 1):
            base = min(base, PENETRATION_SCALES * max(abs(v - l), abs(p) / k))
    return 1e-7 * base


@njit(cache=True)
def free_ms_jacobian(y, r, kl, ku, fix, fv, joints, nseg, n, alpha, k, l, contact, nodes, x0,
                     gs, hs):
    """Banded forward-difference Jacobian of :func:`free_ms_residual` (module docstring); a
    column's step is bounded by ``hs[c]`` where ``hs`` is not empty and ``hs[c] > 0`` (the
    low-tension scales, :func:`low_tension_steps`)."""
    M = y.shape[0]
    ab = np.zeros((kl + ku + 1, M))
    none = np.zeros((0, 4))
    evals = 0
    for seg in range(nseg):
        c0 = 0 if seg == 0 else 2 + 6 * (seg - 1)
        ncol = 2 if seg == 0 else 6
        pc = c0 if seg == 0 else c0 + 4  # columns of the carried scalars
        st, b0, b1, b2, b3, xs, rs = _free_map(y, seg, fix, fv, joints, nseg, n, alpha, k, l,
                                               contact, nodes, x0, gs, none)
        if st != OK:
            return False, ab, evals
        row = 6 * seg
        lam0, t0, p = _free_params(y, seg, fix, fv)
        for jc in range(ncol):
            c = c0 + jc
            hj = _free_fd_step(y[c], seg, jc, fix, t0, p, k, l, contact)
            if hs.shape[0] > 0 and hs[c] > 0.0:
                hj = min(hj, hs[c])
            yp = y.copy()
            yp[c] += hj
            st, a0, a1, a2, a3, xs, rs = _free_map(yp, seg, fix, fv, joints, nseg, n, alpha, k,
                                                   l, contact, nodes, x0, gs, none)
            evals += 1
            if st != OK:
                yp[c] = y[c] - hj
                hj = -hj
                st, a0, a1, a2, a3, xs, rs = _free_map(yp, seg, fix, fv, joints, nseg, n, alpha,
                                                       k, l, contact, nodes, x0, gs, none)
                evals += 1
                if st != OK:
                    return False, ab, evals
            if seg < nseg - 1:
                band_put(ab, ku, row + 0, c, -(a0 - b0) / hj)
                band_put(ab, ku, row + 1, c, -(a1 - b1) / hj)
                band_put(ab, ku, row + 2, c, -(a2 - b2) / hj)
                band_put(ab, ku, row + 3, c, -(a3 - b3) / hj)
            else:
                xf = nodes[n - 1]
                band_put(ab, ku, row + 0, c, xf * (a0 - b0) / hj)
                band_put(ab, ku, row + 1, c, (a1 - b1) / hj)
        if seg < nseg - 1:
            band_put(ab, ku, row + 4, pc, -1.0)
            band_put(ab, ku, row + 5, pc + 1, -1.0)
            for q in range(6):
                band_put(ab, ku, row + q, 2 + 6 * seg + q, 1.0)
    return True, ab, evals


@njit(cache=True)
def free_dense(y, fix, fv, joints, nseg, n, alpha, k, l, contact, nodes, x0, gs):
    """``(status, u, Z)``: the state ``z = (lam2, eta, lam1, T)`` of a solved state at every
    sub-step point ``g = 1 .. gs[n]`` of the cell grid (``u = x^2``), each segment integrated
    from its start (``y``, ``joints`` as in :func:`free_ms_residual`; a single shot: ``joints =
    [0]``): the joint guesses of a neighbour (:func:`sample_guess`) resolve the contact zone's
    edge layer and plateau, ``eta - l ~ p/k``, which the nodes alone do not (a guess off by more
    than ``p/k`` there changes the spring force by more than the pressure)."""
    N = gs[n]
    u = np.empty(N)
    Z = np.empty((N, 4))
    none = np.zeros((0, 4))
    for seg in range(nseg):
        lam0, t0, p = _free_params(y, seg, fix, fv)
        ga = joints[seg]
        gb = joints[seg + 1] if seg + 1 < nseg else N
        if seg == 0:
            z0 = z1 = z2 = z3 = 0.0
        else:
            b = 2 + 6 * (seg - 1)
            z0, z1, z2, z3 = y[b], y[b + 1], y[b + 2], y[b + 3]
        for g in range(ga, gb):
            st, z0, z1, z2, z3, xs, rs = free_segment(z0, z1, z2, z3, g, g + 1, lam0, t0, p,
                                                      alpha, k, l, contact, nodes, x0, gs,
                                                      none)
            if st != OK:
                return st, u, Z
            u[g] = grid_u(nodes, g + 1, gs)
            Z[g, 0], Z[g, 1], Z[g, 2], Z[g, 3] = z0, z1, z2, z3
    return OK, u, Z


def sample_guess(samples, u):
    """The state at ``u`` interpolated (linearly in ``u``) from ``samples = (u_s, z_s)``."""
    us, zs = samples
    return np.column_stack([np.interp(u, us, zs[:, c]) for c in range(4)])


class FreeSolve(NamedTuple):
    """Result of :func:`solve_free`."""

    status: int  # OK, NOT_CONVERGED or BREAKDOWN (types)
    z: np.ndarray  # (lam0, t0, p)
    iterations: int  # Newton iterations
    residual: float  # max-norm of the residuals, joint mismatches included
    shots: float  # work in whole-interval integrations
    segments: int
    out: np.ndarray  # (n + 1, 4): (rho, eta, lam1, th) at the nodes
    x_star: float  # the last contact-edge crossing (0: none)
    rho_star: float
    samples: tuple | None  # (u, z) at every sub-step point (free_dense), None if it broke down


def solve_free(fix, z, case_args, nodes, n, x0, lam, beta, guess, tol, max_iter, jac=None,
               rates=None, x_split=0.0, x_sub=math.inf, x_plateau=0.0):
    """Multiple-shooting solve of a free/frictionless state (``fix`` = 0: lam0, 1: t0, 2: p
    fixed) from the scalar guess ``z = (lam0, t0, p)``; ``guess(u)`` gives the joint states
    ``(N, 4)`` at ``u = x^2`` (a neighbouring state's, :func:`sample_guess`); ``rates`` and
    ``x_split`` as in :func:`free_layout` (``None``: joints on nodes only); the cells that start
    below ``x_sub`` take ``substeps`` sub-steps, the others one (:func:`cell_grid`; the free
    zone of a stiff state needs no more than the single shot's), those that end below
    ``x_plateau`` fewer (the contact zone's plateau). Returns ``(status, z, iterations,
    residual, evals, nseg, out, x_star, rho_star, samples)``."""
    alpha, _beta, k, l, contact = case_args
    h = nodes[0]
    msub = max(substeps(lam, beta), stable_substeps(lam, h))
    cells = segment_cells(lam, h)
    gs = cell_grid(n, msub, x_sub, nodes, x_plateau, lam)
    if rates is None:  # no contact zone to split: joints on the nodes
        rates, x_split = np.zeros(n), 0.0
    joints = free_layout(nodes, n, gs, cells, rates, x_split)
    nseg = joints.size
    uj = np.array([grid_u(nodes, int(g), gs) for g in joints[1:]])
    zj = guess(uj) if uj.size else np.zeros((0, 4))
    fv = z[fix]
    free = [j for j in range(3) if j != fix]  # the two scalar unknowns
    sc = (z[free[0]], z[free[1]])
    y = [sc[0], sc[1]]
    for zq in zj:
        y.extend([*zq, sc[0], sc[1]])
    y = np.array(y, dtype=float)
    none = np.zeros((0, 4))
    args = (fix, fv, joints, nseg, n, alpha, k, l, contact, nodes, x0, gs)

    def F(yy):
        st, r, _, _ = free_ms_residual(yy, *args, none)
        return st, r

    hs = low_tension_steps(fix, z, y, nseg, beta)

    def J(yy, r, kl, ku):
        return free_ms_jacobian(yy, r, kl, ku, *args, hs)

    # round-off floor: the RK4 steps of the longest segment
    steps = int(np.max(np.diff(np.append(joints, gs[n]))))
    st, y, it, res, evals = newton_banded(F, J, y, 4, 2, tol, max_iter, steps=steps, jac=jac)
    out = np.zeros((n + 1, 4))
    _, _, xs, rs = free_ms_residual(y, *args, out)
    zz = np.array(z, dtype=float)
    zz[free[0]], zz[free[1]] = y[0], y[1]
    sd, us, Zs = free_dense(y, *args)
    samples = (us, Zs) if sd == OK else None
    # shots in units of whole-interval integrations
    return FreeSolve(st, zz, it, res, evals / max(1, nseg) + it, nseg, out, xs, rs, samples)


def low_tension_steps(fix, z, y, nseg, beta):
    """Bounds on the difference steps of the columns of :func:`free_ms_jacobian` on the
    low-tension scales (docs/physics.md, 'The low-tension regime'), as the single shot's
    (:func:`~.solvers.low_tension_scales`, the same rule on ``z = (lam0, t0, p)``): an empty
    array (the plain steps, bit for bit) where the strain scale ``e`` is at least
    :data:`~.newton.LOWT_STRAIN` and the pole height at least :data:`~.newton.LOWT_HEIGHT`;
    else ``rel`` (:func:`~.newton.low_tension_rel`) times each unknown's own scale: ``e`` for
    ``lam0`` and the joint stretches, ``t0`` for the pole and joint heights (in frictionless
    contact the penetration's bound of ``_free_fd_step`` still applies), ``p``, and
    ``max(|T|, t0)`` for the joint ``T = th/x`` (a cap's ``th ~ -2 t0 x``). The plain steps
    ``1e-7 max(1, |y|)`` are 3000 times the pressure ``3e-11`` of the onset at ``l = 1e-4``
    and 10 times its strain ``1e-8``."""
    lam0, t0, p = float(z[0]), abs(float(z[1])), abs(float(z[2]))
    e = strain_scale(beta, lam0, t0)
    if not low_tension(e, t0) or t0 == 0.0 or p == 0.0:
        return np.zeros(0)
    rel = low_tension_rel(e)
    own = [rel * e, rel * t0, rel * p]
    scal = [own[j] for j in range(3) if j != fix]
    hs = np.empty(y.size)
    hs[0:2] = scal
    for q in range(1, nseg):
        b = 2 + 6 * (q - 1)  # the joint (lam2, eta, lam1, T), then the scalars' copies
        hs[b:b + 4] = (rel * e, rel * t0, rel * e, rel * max(abs(float(y[b + 3])), t0))
        hs[b + 4:b + 6] = scal
    return hs


def single_samples(z, lam, case_args, nodes, n, x0):
    """:func:`free_dense` of the single shot of ``z = (lam0, t0, p)`` (None if it breaks down;
    ``case_args = (alpha, beta, k, l, contact)``): at the nodes, by the single shot's own steps,
    unless the cells will be split (``lam h > SEGMENT_DECAYS``); then at the sub-step points (a
    contact zone inside the first cell has no node; the sub-stepped shot departs from the single
    one there by its discretisation error times at most ``e^(lam x*)``, ``x* < GROWTH_SWITCH /
    lam``)."""
    alpha, beta, k, l, contact = case_args
    h = float(nodes[0])
    msub = (max(substeps(lam, beta), stable_substeps(lam, h)) if lam * h > SEGMENT_DECAYS
            else 1)
    st, u, Z = free_dense(np.array([z[0], z[2]], dtype=float), 1, float(z[1]),
                          np.zeros(1, dtype=np.int64), 1, n, alpha, k, l, contact, nodes, x0,
                          cell_grid(n, msub))
    return (u, Z) if st == OK else None


# ----------------------------------------------------------------------------------------------
# joint guesses from the neighbouring states


def plateau_capped(guess, l, p, k):
    """Joint guesses on a very stiff frictionless substrate from a neighbour out of contact (the
    first step into contact): where a guess sinks deeper than ``PLATEAU_BOUND p/k`` into the
    substrate it is put on the plateau ``eta = l + p/k``, flat
    (``T = th/x = 0``), where the spring carries the pressure. A guess from a neighbour out of
    contact, extrapolated past the onset, runs through the substrate by far more than the
    penetration (the spring force ``k (eta - l)`` then exceeds the pressure many times); the
    plateau is what the contact zone of the new state looks like (docs/physics.md,
    'Growth rate of the contact-zone modes')."""
    deep = l + PLATEAU_BOUND * abs(p) / k

    def capped(u):
        Z = guess(u)
        sink = Z[:, 1] > deep
        Z[sink, 1] = l + abs(p) / k
        Z[sink, 3] = 0.0
        return Z
    return capped


def secant_guess(rec, last, z):
    """Joint states at ``u`` for the scalar guess ``z``: the last converged state's samples
    ``last``, extrapolated along the path through the one before, and the one before that where
    there is one (quadratic), where all are in contact or all out of it (``rec``: the
    :class:`~.stiff.StiffState` record of those states; ``last`` not its ``last_samples``: no
    extrapolation). The step ``f`` is ``z``'s
    projection on the last secant of the scalars (clipped to ``[-1, 2]``); the older step is
    measured in secants of the last (``g``), so the states sit at ``0, -1, -1 - g``.

    In contact the extrapolation follows the edge: ``x*`` is extrapolated with the same weights
    and each state is sampled in coordinates that put its own edge at the predicted one
    (:func:`_edge_map`). On a stiff substrate the edge layer is ``1/lam`` wide (``k = 1e6``:
    ~1e-3) and the edge moves by several layer widths per step; extrapolated at fixed ``x`` the
    layer would sit at the old edge, and the moment jump ``T = th/x`` across it (the largest
    joint mismatch, O(1)) costs Newton iterations that the edge-relative guess saves. The
    guess's error is then that of ``x*`` times the jump's slope ``~lam``: along a k = 1e6 path
    (1, 1, 0.3) the edge moves ~4e-3 per step, predicted to 1.4e-4 (median) by the secant and
    to 1.2e-5 by the quadratic."""
    f = 0.0
    older = rec.older[2] if rec.older is not None else None
    # not across the contact onset: the heights of a state out of contact extrapolate to a
    # penetration many times p/k (a spring force many times the pressure)
    if (older is not None and last is rec.last_samples
            and (rec.older[3] > 0.0) == (rec.last_x > 0.0)):
        dz = rec.last_z - rec.older[1]
        dd = float(dz @ dz)
        if dd > 0.0:
            f = max(-1.0, min(2.0, float((np.asarray(z, dtype=float) - rec.last_z) @ dz) / dd))
    x_last = rec.last_x if last is rec.last_samples else 0.0
    if f == 0.0:
        guess = partial(sample_guess, last)
        guess.x_star = x_last  # the predicted edge (0: none)
        return guess
    states = [(last, x_last, 1.0), (older, rec.older[3], -f)]  # (samples, x*, weight)
    third = rec.oldest
    if third is not None and third[2] is not None and (third[3] > 0.0) == (x_last > 0.0):
        g = math.sqrt(float((rec.older[1] - third[1]) @ (rec.older[1] - third[1])) / dd)
        if 0.1 < g < 10.0:  # Lagrange weights at f of the nodes 0, -1, -1 - g
            states = [(last, x_last, (f + 1.0) * (f + 1.0 + g) / (1.0 + g)),
                      (older, rec.older[3], -f * (f + 1.0 + g) / g),
                      (third[2], third[3], f * (f + 1.0) / (g * (1.0 + g)))]
    if len(states) == 2:
        states[0] = (last, x_last, 1.0 + f)
    in_contact = all(xs > 0.0 for _, xs, _ in states)
    x_pred = sum(w * xs for _, xs, w in states) if in_contact else x_last

    def guess(u):
        u = np.asarray(u, dtype=float)
        return sum(w * sample_guess(smp, _edge_map(u, xs, x_pred, smp[0][-1]))
                   for smp, xs, w in states)
    guess.x_star = x_pred if in_contact else 0.0  # the predicted edge (0: none in contact)
    return guess


def _edge_map(u, x_from, x_to, u_end):
    """``u = x^2`` of a state with its contact edge at ``x_to`` mapped to the point of a state
    with its edge at ``x_from`` (piecewise linear in ``x``: ``[0, x_to] -> [0, x_from]``,
    ``[x_to, x_end] -> [x_from, x_end]``); the identity without an edge or a move."""
    x_end = math.sqrt(u_end)
    if not (0.0 < x_from < x_end and 0.0 < x_to < x_end) or x_from == x_to:
        return u
    x = np.sqrt(u)
    xm = np.where(x <= x_to, x * (x_from / x_to),
                  x_from + (x - x_to) * ((x_end - x_from) / (x_end - x_to)))
    return xm * xm
