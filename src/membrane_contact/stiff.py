r"""Single or multiple shooting of each state: the solvers' hooks and their per-solver record.

:class:`~.solvers.MembraneSolver` solves every free and frictionless state through
:func:`solve_free_dispatch`, :class:`~.adhesive.AdhesiveSolver` every locked-zone state through
:func:`locked_dispatch`: by single shooting, or by multiple shooting (:mod:`~.ms_free`,
:mod:`~.ms_locked`) where the contact zone is stiff (the selection rule of :mod:`~.layouts`;
docs/physics.md, 'Stiff substrates'). Each solver keeps a :class:`StiffState`: the last
converged states (the neighbours whose profiles give the joint guesses of the next multiple
shot and whose contact extent the rule reads), the nodal profiles of recent multiple-shooting
solves (the output: a single shot through a stiff zone cannot rebuild them;
:func:`locked_profile`, :func:`locked_resolve`), the banded Jacobians kept for chord reuse, and
the largest number of segments used (the dataset attribute ``shooting``: ``single`` or
``multiple(<max segments>)``).

What the hooks use of a solver is public: ``case``, ``settings``, ``nodes``, ``x0``, ``h``,
``case_args``, ``stiff_state`` and ``newton_single``.

Imports: :mod:`~.banded` (its ``DEBUG`` switch), :mod:`~.integrator`, :mod:`~.layouts`,
:mod:`~.ms_free`, :mod:`~.ms_locked`, :mod:`~.physics`; the solvers import this module, never
the other way round.
"""
from __future__ import annotations

import math
from functools import partial

import numpy as np

from . import banded
from .integrator import shoot
from .layouts import (SEGMENT_DECAYS, cell_rates, growth_rate, may_turn_stiff, refine_zones,
                      segment_cells, single_hopeless, single_iterations, substeps, use_multiple,
                      zone_rate)
from .ms_free import plateau_capped, sample_guess, secant_guess, single_samples, solve_free
from .ms_locked import FIXED, NODE, SIDE, locked_arrays, locked_joint_values, solve_locked
from .physics import dw_dlam1
from .types import BREAKDOWN, NOT_CONVERGED, OK

REFINE_ATTEMPTS = 3  # solves of one state until its refined cells are its own contact zone's
LOCKED_CACHE = 64  # multiply shot locked-zone states kept (profiles, neighbours per edge)


def shooting_attr(max_segments: int) -> str:
    """The dataset attribute ``shooting``."""
    return "single" if max_segments <= 1 else f"multiple({max_segments})"


PENDING = 6  # singly shot neighbours kept unevaluated (any 4 determine the record)


class _SingleShot:
    """A converged singly shot state whose nodal profile, contact extent and state samples are
    computed on first use (the neighbour of a multiple shot that may never come: along a path
    at the paper's parameters none does, and the extra shot and samples of every state cost as
    much as its solve). The same arithmetic as computing them at once. ``args = (case_args,
    nodes, n, x0)`` of the solver."""

    __slots__ = ("z", "_lam", "_args", "_shot", "_samples")

    def __init__(self, z, lam, args):
        self.z, self._lam, self._args = z, lam, args
        self._shot = self._samples = None

    def shot(self):
        """``(status, nodal profile, x*)`` of the single shot of ``z``."""
        if self._shot is None:
            case_args, nodes, n, x0 = self._args
            prof = np.zeros((n + 1, 4))
            r = shoot(self.z[0], self.z[1], self.z[2], *case_args, nodes, n, x0, False, prof)
            self._shot = (r[0], prof, r[4])
        return self._shot

    def samples(self):
        if self._samples is None:
            self._samples = (single_samples(self.z, self._lam, *self._args),)
        return self._samples[0]


def _free_of_contact(z, l):
    """Out of contact for certain: the pole of ``z = (lam0, t0, p)`` at or below the substrate
    height ``l`` under a positive pressure. Over a cap of radius ``r`` the tension's vertical part
    balances the pressure, ``2 pi r T1 sin(phi) = p pi r^2``: with ``p > 0`` the height falls from
    the pole, so ``eta`` never reaches ``l`` and the shot's ``x* = 0``."""
    return z[1] <= l and z[2] > 0.0


class _Settled:
    """A field of :class:`StiffState` (stored as ``_<name>``), read and written up to date: the
    pending single shots are pushed first (:meth:`StiffState._settle`)."""

    def __set_name__(self, owner, name):
        self.attr = f"_{name}"

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        obj._settle()
        return getattr(obj, self.attr)

    def __set__(self, obj, value):
        obj._settle()
        setattr(obj, self.attr, value)


class StiffState:
    """Per solver: nodal profile and contact extent of the last converged state (joint guesses,
    selection rule), the nodal profiles of recent multiple-shooting solves (for the output), and
    the largest number of segments used (the dataset attribute ``shooting``).

    Singly shot neighbours are pushed unevaluated (:meth:`push_single`); the record is brought up
    to date (:meth:`_settle`: their shots, in order) when one of its fields is read."""

    CACHE = 16

    def __init__(self):
        self._last_out = None
        self._last_x = 0.0
        self._last_z = None
        self._last_samples = None  # free/frictionless: (u, z) at the nodes and joints
        self._older = None  # (out, z, samples, x*) of the state before the last
        self._oldest = None  # the state before ``older`` (the quadratic joint guess)
        self._undo = None  # the record before the last push (undo)
        self._pending: list = []  # singly shot states pushed, not yet evaluated (oldest first)
        self._undone = False  # the last change was an undo (a second one does nothing)
        self._shot_args = None  # (case_args, nodes, n, x0) of the solver (push_single)
        self.cache: dict = {}
        self.max_segments = 1
        self.solves = {"single": 0, "multiple": 0}
        self.jac: dict = {}  # per kind of state: the last banded Jacobian (chord reuse)
        self.locked_edge = None  # locked zones: (x*, eta(x*), V(x*)) of the last converged state
        self.locked_cache: dict = {}  # locked zones: recent multiply shot states (locked_profile)
        self.by_edge: dict = {}  # locked zones: x* -> (nodes, edge) of the last state at that edge
        self.zone_key = None  # locked zones: (id, intervals) of the map zone_lam belongs to
        self.zone_lam = 0.0  # ... and the largest growth rate over it (ms_locked segments)

    def _settle(self):
        """Bring the record's fields up to date: push the pending single shots, in order."""
        if not self._pending:
            return
        pending, self._pending = self._pending, []
        for e in pending:
            st, prof, x_star = e.shot()
            if st == OK:
                self._push(prof, x_star, e.z, e.samples())
        if self._undone:
            self._undo = None

    last_out = _Settled()
    last_x = _Settled()
    last_z = _Settled()
    last_samples = _Settled()
    older = _Settled()
    oldest = _Settled()

    def selection_extent(self, l):
        """The contact extent ``x*`` of the last converged state as the selection rule reads it
        (:func:`~.layouts.use_multiple`): 0 without a shot where that state was singly shot and
        is out of contact for certain (:func:`_free_of_contact`)."""
        if not self._pending:
            return self.last_x
        e = self._pending[-1]
        if _free_of_contact(e.z, l):
            return 0.0
        st, _prof, x_star = e.shot()  # only its shot, for x*
        return x_star if st == OK else self.last_x

    def push(self, out, x_star, z, samples=None):
        """Store the nodal profile of a converged state and its state samples
        (:func:`~.ms_free.free_dense`; the one before it is kept as well)."""
        self._settle()
        self._undone = False
        self._push(out, x_star, z, samples)

    def push_single(self, solver, z, lam):
        """Push the singly shot converged state ``z`` of ``solver`` (growth rate ``lam``),
        unevaluated (:class:`_SingleShot`). Its shot succeeds (the root finder's last shot of
        ``z`` did), so it is pushed as :meth:`push` would; the record after the last four pushes
        does not depend on those before, so only the last ``PENDING`` are kept."""
        if self._shot_args is None:
            s = solver.settings
            self._shot_args = (solver.case_args, solver.nodes, s.n, solver.x0)
        self._undone = False
        self._pending.append(_SingleShot(z.copy(), lam, self._shot_args))  # z: float (3,)
        if len(self._pending) > PENDING:
            del self._pending[0]

    def _push(self, out, x_star, z, samples=None):
        self._undo = (self._last_out, self._last_x, self._last_z, self._last_samples, self._older,
                      self._oldest)
        if self._last_out is not None and self._last_z is not None:
            self._oldest = self._older
            self._older = (self._last_out, self._last_z, self._last_samples, self._last_x)
        self._last_out, self._last_x, self._last_z = out, x_star, np.array(z, dtype=float)
        self._last_samples = samples

    def undo(self):
        """Forget the last pushed state (one the continuation rejected: a branch jump), so the
        next solve's joint guesses come from the accepted neighbour."""
        if self._undone:
            return
        if self._pending:
            self._pending.pop()
            self._undone = True
            return
        if self._undo is not None:
            (self._last_out, self._last_x, self._last_z, self._last_samples, self._older,
             self._oldest) = self._undo
            self._undo = None

    def remember(self, key, value):
        """Keep the profile ``value`` of a multiply shot free state ``key = (lam0, t0, p)`` (the
        last ``CACHE``)."""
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
        """The dataset attribute ``shooting``."""
        return shooting_attr(self.max_segments)


# ----------------------------------------------------------------------------------------------
# free and frictionless states


def solve_free_dispatch(solver, fix, z):
    """Solve the free/frictionless state of ``z = (lam0, t0, p)`` with ``z[fix]`` fixed (the
    solve of :class:`~.solvers.MembraneSolver`) by single or multiple shooting (the selection
    rule of :mod:`~.layouts`). Returns ``(status, z, iterations, residual, shots)``."""
    c, rec = solver.case, solver.stiff_state
    lam0 = float(z[0])
    w1 = dw_dlam1(lam0, lam0, c.alpha) if lam0 > 0.0 else 0.0
    if not w1 > 0.0:
        return BREAKDOWN, z, 0, math.inf, 0  # a predictor with a non-tensile pole: no state
    frictionless = c.contact == "frictionless"
    lam = growth_rate(c.k, lam0, c.alpha, w1) if frictionless else 0.0
    # in contact where one cell holds more than GROWTH_SWITCH decay lengths: no single shot
    hopeless = (frictionless and float(z[1]) > c.l
                and single_hopeless(lam, float(solver.nodes[0])))
    failed = None  # a single shot's failure, once tried
    if not hopeless and not use_multiple(lam, rec.selection_extent(c.l), c.beta):
        failed = _single(solver, fix, z, lam, False)
        if failed[0] == OK or not use_multiple(lam, 0.0, c.beta, single_failed=True):
            return failed
    return _multiple(solver, fix, z, lam, hopeless, failed)


def _multiple(solver, fix, z, lam, hopeless, failed):
    """The multiple shot of :func:`solve_free_dispatch` (after the single shot's failure
    ``failed``, if one was tried; if the multiple shot fails, that failure or a single shot)."""
    rec = solver.stiff_state
    single = partial(_single, solver, fix, z, lam, hopeless)
    start = _neighbour_start(solver, z, lam)
    if start is None:
        return failed if failed is not None else single()
    sol = _refined_solve(solver, fix, z, lam, *_joint_guess(solver, z, lam, *start))
    if sol.status != OK:
        return failed if failed is not None else single(
            (sol.status, z, sol.iterations, sol.residual, int(round(sol.shots))))
    rec.solves["multiple"] += 1
    rec.max_segments = max(rec.max_segments, sol.segments)
    rec.push(sol.out, sol.x_star, sol.z, sol.samples)
    rec.remember((float(sol.z[0]), float(sol.z[1]), float(sol.z[2])),
                 (sol.out, sol.x_star, sol.rho_star))
    return OK, sol.z, sol.iterations, sol.residual, int(round(sol.shots))


def _single(solver, fix, z, lam, hopeless, failed_multiple=None):
    """A single shot (none where ``hopeless``: then the multiple shot's failure
    ``failed_multiple``); on a stiff substrate with few iterations (one that needs many is not
    going to make it: a contact zone has appeared, and a failed multiple shot is not retried at
    length by a single one). Where the state could turn stiff, its x* and nodes are kept (the
    neighbour of the next multiple shot, also after a failed multiple shot)."""
    if hopeless:
        return failed_multiple if failed_multiple is not None else (BREAKDOWN, z, 0, math.inf, 0)
    c, rec = solver.case, solver.stiff_state
    out = solver.newton_single(fix, z, single_iterations(lam, c.beta))
    if out[0] == OK:
        rec.solves["single"] += 1
        if may_turn_stiff(lam, c.beta):  # its shot and samples when a multiple shot asks
            rec.push_single(solver, out[1], lam)
    return out


def _neighbour_start(solver, z, lam):
    """``(samples, x*, nodal profile)`` of the neighbour of a multiple shot: the last converged
    state, or without one the single shot of the guess ``z`` itself; None if that breaks down."""
    rec, s = solver.stiff_state, solver.settings
    if rec.last_out is not None and rec.last_samples is not None:
        return rec.last_samples, rec.last_x, rec.last_out
    prev = np.zeros((s.n + 1, 4))
    r = shoot(z[0], z[1], z[2], *solver.case_args, solver.nodes, s.n, solver.x0, False, prev)
    if r[0] != OK:
        return None
    last = single_samples(z, lam, solver.case_args, solver.nodes, s.n, solver.x0)
    if last is None:
        return None
    return last, r[4], prev


def _joint_guess(solver, z, lam, last, x_prev, prev_out):
    """``(guess, rates, local, x_prev)`` of a multiple shot from its neighbour: the joint guess
    (:func:`~.ms_free.secant_guess`; on the plateau where a neighbour out of contact has split
    cells, :func:`~.ms_free.plateau_capped`), the cells' growth rates (frictionless: cells split
    on the neighbour's contact zone, ``k >~ 1e5``), whether sub-steps (``k >~ 1e4``) or split
    cells are on the contact zone only (``local``, a margin past it), and the contact extent
    (with ``local``, that of the guess too: its edge moves by cells per step near the onset)."""
    c, s = solver.case, solver.settings
    x = np.concatenate([[0.0], solver.nodes[:s.n]])
    guess = secant_guess(solver.stiff_state, last, z)
    rates = cell_rates(c.k, c.alpha, prev_out, x, lam) if c.contact == "frictionless" else None
    h = float(solver.nodes[0])
    split = rates is not None and bool(np.any(rates * h > SEGMENT_DECAYS))
    local = split or (rates is not None and substeps(lam, c.beta) > 1)
    if split and x_prev == 0.0:  # a neighbour out of contact
        guess = plateau_capped(guess, c.l, float(z[2]), c.k)
    if local:
        xg = x[1:][guess(x[1:] ** 2)[:, 1] >= c.l]
        x_prev = max(x_prev, float(xg[-1]) if xg.size else 0.0)
    return guess, rates, local, x_prev


def _refined_solve(solver, fix, z, lam, guess, rates, local, x_prev):
    """:func:`~.ms_free.solve_free` until the sub-stepped cells are the state's own: those
    starting below its ``x*`` and the margin, the coarser ones those ending ``FINE_DECAYS`` decay
    lengths inside it (:func:`~.layouts.refine_zones`; so the discretisation does not depend on
    the path that led to the state), at most ``REFINE_ATTEMPTS`` solves. The first solve's zones
    are those of the predicted edge of neighbours in contact (so that it is mostly on the
    state's own grid), else of the neighbour's edge or, near the onset, the guess's contact zone
    (a guess's heights above ``l`` there are no plateau). Returns the last
    :class:`~.ms_free.FreeSolve`."""
    c, s, rec = solver.case, solver.settings, solver.stiff_state
    h = float(solver.nodes[0])
    lo = np.concatenate([[0.0], solver.nodes[:s.n - 1]])
    hi = solver.nodes[:s.n]
    zs = np.asarray(z, dtype=float)
    x_pred = float(getattr(guess, "x_star", 0.0))
    for _attempt in range(REFINE_ATTEMPTS):
        # x_split: sub-stepped below; x_plateau: coarser again below
        x_split, x_flat = refine_zones(x_pred if x_pred > 0.0 else x_prev, x_pred, h, lam, local)
        sol = solve_free(fix, zs, solver.case_args, solver.nodes, s.n, solver.x0, lam, c.beta,
                         guess, s.residual_tol, s.newton_max_iter,
                         jac=rec.jac.setdefault("free", {}), rates=rates, x_split=x_split,
                         x_sub=x_split if local else math.inf, x_plateau=x_flat)
        if not (sol.status == OK and local and sol.samples is not None):
            break
        own_split, own_flat = refine_zones(sol.x_star, sol.x_star, h, lam, local)
        if (np.array_equal(lo < own_split, lo < x_split)
                and np.array_equal(hi <= own_flat, hi <= x_flat)):
            break
        x_prev, x_pred, zs = sol.x_star, sol.x_star, sol.z
        guess = partial(sample_guess, sol.samples)
    return sol


# ----------------------------------------------------------------------------------------------
# locked-zone states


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
    at pressure ``pf``, FIXED ``(t0, s+)`` at ``pf``, edge ``xf``; :mod:`~.ms_locked`) by single
    shooting (``single()`` -> ``(status, S, iterations, residual)``) or multiple shooting (the
    rule of :mod:`~.layouts`, ``x*`` the edge). Returns ``(status, S, iterations, residual)``.

    The neighbour of a solve (joint guesses, :func:`~.ms_locked.layer_guess`) is the last
    converged state: its nodal profile ``rec.last_out`` and its edge ``rec.locked_edge = (x*,
    eta(x*), V(x*))``; for a fixed zone the kept state nearest to it."""
    c, s = solver.case, solver.settings
    rec = solver.stiff_state
    lam = growth_rate(c.k, float(lm.nodes_s[0]), c.alpha)
    x_edge = float(guess[1]) if kind == SIDE else float(xf)
    tried = None
    if not use_multiple(lam, x_edge, c.beta):
        tried = single()
        if tried[0] == OK:
            rec.solves["single"] += 1
            if may_turn_stiff(lam, c.beta):  # could turn stiff: keep the nodes
                one = _locked_solve(solver, kind, lm, tried[1], pf, xf, lam, None, max_iter=0)
                if one.status in (OK, NOT_CONVERGED):
                    rec.last_out = one.out
                    rec.locked_edge = (_locked_state_of(kind, tried[1], pf, xf)[2], one.eta_edge,
                                       one.edge[-1])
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
    if rec.zone_key != key:
        rec.zone_key, rec.zone_lam = key, max(lam, zone_rate(c.k, c.alpha, lm))
    sol = _locked_solve(solver, kind, lm, np.asarray(guess, dtype=float), pf, xf, rec.zone_lam,
                        prev, s.newton_max_iter, prev_edge)
    if sol.status != OK:
        if banded.DEBUG:
            print("multiple shooting failed:", kind, sol.status, sol.residual, sol.iterations)
        return tried if tried is not None else single()
    rec.solves["multiple"] += 1
    rec.max_segments = max(rec.max_segments, sol.segments)
    t0, p, xe, mode, sp = _locked_state_of(kind, sol.S, pf, xf)
    _keep(rec, sol.out, (xe, sol.eta_edge, sol.edge[-1]), p, _locked_key(t0, p, xe, mode, sp),
          (sol.out, sol.Pi, sol.eta_edge, sol.edge))
    return OK, sol.S, sol.iterations, sol.residual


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
    """:func:`~.ms_locked.solve_locked` of the solver's state: in segments at the rate ``lam``
    from the neighbour's profile ``prev_out``, or without one (or without a rate) in one segment
    (the nodal profile of a single-shot solution, no chord reuse)."""
    c, s = solver.case, solver.settings
    if prev_out is None:  # one segment: the nodal profile of a (single-shot) solution
        prev_nodes = np.zeros((s.n + 1, 2))
        lam = 0.0
    else:
        prev_nodes = locked_joint_values(prev_out, solver.h, c.alpha)
    args = (kind, S, pf, xf, locked_arrays(lm), solver.case_args, solver.h, s.n, solver.x0)
    if lam == 0.0:
        return solve_locked(*args, 1 << 30, 1, prev_nodes, s.residual_tol, max_iter)
    cells = segment_cells(lam, solver.h)
    # chord reuse of the last Jacobian of the same kind (a neighbour on the inflation march,
    # along a deflation or a peel sweep); a chord step that does not contract is replaced by a
    # fresh Jacobian's
    jac = solver.stiff_state.jac.setdefault(("locked", kind), {}) if cells < 1 << 30 else None
    return solve_locked(*args, cells, substeps(lam, c.beta), prev_nodes, s.residual_tol,
                        max_iter, jac=jac, lam=lam, prev_edge=prev_edge)


def locked_profile(solver, t0, p, x_edge, mode, s_plus):
    """``(out, Pi, eta_edge, (lam1_minus, s_edge, th_minus, th_plus, V))`` of a locked-zone
    state solved by multiple shooting, or None."""
    return solver.stiff_state.locked_cache.get(_locked_key(t0, p, x_edge, mode, s_plus))


def locked_resolve(solver, lm, t0, p, x_edge, s_plus):
    """The profile tuple of :func:`locked_profile` for a fixed-zone state ``(t0, s+)`` at
    ``(p, x*)`` no longer kept (a stop's diagnosis asks for an older state): solved again by
    multiple shooting from itself (a single shot through the stiff zone would blow up); None if
    the zone is not stiff or the solve fails."""
    c, s = solver.case, solver.settings
    rec = solver.stiff_state
    lam = growth_rate(c.k, float(lm.nodes_s[0]), c.alpha)
    if not use_multiple(lam, float(x_edge), c.beta):
        return None
    prev, prev_edge = _neighbour(rec, float(p), float(x_edge), solver.h)
    if prev is None:
        return None
    lam_ms = max(lam, zone_rate(c.k, c.alpha, lm))
    sol = _locked_solve(solver, FIXED, lm, np.array([t0, s_plus], dtype=float), float(p),
                        float(x_edge), lam_ms, prev, s.newton_max_iter, prev_edge)
    if sol.status != OK:
        return None
    return sol.out, sol.Pi, sol.eta_edge, sol.edge
