r"""How stiff a contact zone is, when to shoot it in segments, and how to cut and step them.

Stiffness
---------
On a Winkler contact zone the vertical equation is, to leading order, ``T eta'' ~ k (eta - l) - p``
(docs/physics.md, 'Growth rate of the contact-zone modes' and 'Why single shooting fails'): its
homogeneous modes grow like ``exp(lam x)`` with ``lam = sqrt(k/T)`` per material length
(:func:`growth_rate` at the pole, :func:`local_rate` where the stretches differ;
:func:`cell_rates`, :func:`zone_rate` over a neighbouring state). Single shooting from the pole
through a zone of material extent ``x*`` amplifies a change of the unknowns by about
``exp(lam x*)`` (``e^50`` at ``k = 1e4``): beyond ``lam x* ~ 10`` the edge residual cannot be
driven to ``1e-12``.

Selection (:func:`use_multiple`)
--------------------------------
Multiple shooting is used when the estimated growth ``lam x*`` exceeds ``GROWTH_SWITCH`` (``x*``:
the contact extent of the neighbouring converged state, or the edge of an adhesive state), or when
single shooting failed and ``lam / beta > GROWTH_FALLBACK``. The paper's cases (``k <= 100``,
``lam x* < 7``) keep single shooting. Where one cell holds more than ``GROWTH_SWITCH`` decay
lengths no single shot is tried in contact (:func:`single_hopeless`); on a stiff substrate a single
shot gets few iterations (:func:`single_iterations`).

Segments and sub-steps
----------------------
Segments are ``cells`` cells long, no longer than ``SEGMENT_DECAYS`` decay lengths ``1/lam`` (at
least one cell; :func:`segment_cells`). Where one cell is longer than that (``k = 1e6``: ``lam h``
up to ~40 at ``beta = 1``), the cells are split too: a frictionless contact zone at sub-step
points of the cell grid (:func:`free_layout`: the steps taken do not depend on the joints), a
locked zone into equal parts (:func:`locked_layout`).

Inside a segment the integration is the package's RK4 in ``u = x^2`` with ``msub`` sub-steps per
cell (:func:`substeps`): ``msub = ceil(lam h_100 / SUBSTEP_DECAY)``, ``h_100 = 1/(100 beta)`` the
default spacing, so a sub-step is at most ``SUBSTEP_DECAY`` decay lengths at ``n = 100`` and the
sub-steps refine with the grid (the scheme stays fourth order under refinement of ``n``); on grids
coarser than the default, at least :func:`stable_substeps` (no step beyond RK4's stability on the
decaying mode; docs/physics.md, 'RK4 stability and sub-steps'). A frictionless state sub-steps
only the cells of its contact zone and a margin (:func:`cell_grid`, :func:`refine_zones`); off
the substrate the equations are not stiff and one step per cell, the single shot's, is as
accurate as elsewhere in the package (at ``k = 1e6``, ``beta = 1`` a whole-interval integration
takes a quarter of the steps of sub-stepping every cell). The plateau of a contact zone, more than ``FINE_DECAYS`` decay lengths inside its edge,
takes coarser sub-steps (:func:`plateau_substeps`).

Imports: :mod:`~.physics`, :mod:`~.locked` (the locked map's evaluation).
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit
from .locked import lock_eval
from .physics import dw_dlam1
from .types import NUM_STIFF, SolveError

GROWTH_SWITCH = 8.0  # lam * x*: e^8 ~ 3e3 amplification, single shooting still reaches 1e-12
GROWTH_FALLBACK = 4.0  # lam / beta above which a failed single shot is retried by multiple
SEGMENT_DECAYS = 4.0  # segment length in decay lengths 1/lam (amplification <= e^4 per segment)
STIFF_SINGLE = 100.0  # lam / beta (k >~ 1e4) above which a single shot gets SINGLE_TRY_ITER
SINGLE_TRY_ITER = 12  # Newton iterations (a converging free state takes 3-9 at k = 1e6)
SUBSTEP_DECAY = 0.5  # sub-step in decay lengths at the default spacing n = 100
EDGE_DECAYS = (1.0, 0.3)  # locked zones: joints this many decay lengths before the edge
SUBSTEP_COARSE = 2.0  # locked zones: sub-step in decay lengths on the plateau (split cells)
FINE_DECAYS = 8.0  # locked zones: fine sub-steps from this many decay lengths inside the edge
SPLIT_MARGIN = (2.0, 0.0)  # frictionless: cells split and sub-stepped up to x* + max(2 cells,
# 0 x*) (the quadratic joint guess predicts the edge to ~1e-5)


# ----------------------------------------------------------------------------------------------
# stiffness


def growth_rate(k: float, lam: float, alpha: float, w1: float | None = None) -> float:
    """``sqrt(k/T)`` per material length at an equibiaxial stretch ``lam``: the vertical equation
    ``(x W1 eta'/lam1)' = k (eta - l) rho rho'`` has ``T = W1/lam1`` and ``rho rho' ~ x lam^2``
    (``w1``: ``W1`` at ``(lam, lam)`` if the caller has it)."""
    if not k > 0:
        return 0.0
    return math.sqrt(k * lam ** 3 / (dw_dlam1(lam, lam, alpha) if w1 is None else w1))


def local_rate(k, lam1, lam2, alpha):
    r"""Growth rate per material length of the locked zone's vertical equation where the
    stretches are ``(lam1, lam2)``: with ``V = x W1 sin th ~ x W1 th``, ``eta' ~ lam1 th`` and
    ``V' = -q r r'`` (``r = x lam2``, ``r' = lam1``), ``eta'' = k lam1^2 lam2 / W1 (eta - l -
    p/k)``: ``sqrt(k lam1^2 lam2 / W1)`` (:func:`growth_rate` at ``lam1 = lam2``)."""
    lam1 = np.asarray(lam1, dtype=float)
    w1 = dw_dlam1.py_func(lam1, np.asarray(lam2, dtype=float), alpha)
    return np.sqrt(k * lam1 * lam1 * lam2 / w1) if k > 0 else 0.0 * lam1


def zone_rate(k, alpha, lm):
    """The largest :func:`local_rate` over the nodes of the locked map ``lm`` (segment lengths
    and sub-steps of a multiple-shooting solve are set by it: at the edge of a deep zone the
    rate can exceed the pole's by half)."""
    xs = np.asarray(lm.nodes_x[1:], dtype=float)
    lam0 = float(lm.nodes_s[0])
    best = float(local_rate(k, lam0, lam0, alpha))
    if xs.size:
        r = np.array([lock_eval(float(x), lm.h, lm.coef, lm.R, lm.xa, lm.m)[0] for x in xs])
        best = max(best, float(np.max(local_rate(k, np.asarray(lm.nodes_s[1:]), r / xs, alpha))))
    return best


def cell_rates(k, alpha, out, x, lam):
    """Growth rate per material length on each cell ``i`` (``[x_{i-1}, x_i]``) of a neighbouring
    state's nodal profile ``out``: the larger of :func:`local_rate` at its two ends, at least the
    pole's ``lam`` (where a stretch is not tensile the pole's)."""
    lam1 = out[:, 2].copy()
    lam2 = np.empty_like(lam1)
    lam2[0] = lam1[0]
    lam2[1:] = out[1:, 0] / x[1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        r = local_rate(k, lam1, lam2, alpha)
    r = np.where(np.isfinite(r), r, lam)
    return np.maximum(lam, np.maximum(r[:-1], r[1:]))


# ----------------------------------------------------------------------------------------------
# selection


def use_multiple(lam: float, x_extent: float, beta: float, single_failed: bool = False) -> bool:
    """The selection rule of the module docstring."""
    if single_failed:
        return lam / beta > GROWTH_FALLBACK
    return lam * x_extent > GROWTH_SWITCH


def may_turn_stiff(lam: float, beta: float) -> bool:
    """A singly shot state whose path may turn stiff (``lam / beta > GROWTH_SWITCH``): its nodes
    are kept as the neighbour of a later multiple shot."""
    return lam / beta > GROWTH_SWITCH


def single_hopeless(lam: float, h: float) -> bool:
    """One cell ``h`` holds more than ``GROWTH_SWITCH`` decay lengths (``k >~ 1e5``): in contact
    no zone a single shot could cross (and each of its trials costs ~1 ms per shot)."""
    return lam * h > GROWTH_SWITCH


def single_iterations(lam: float, beta: float):
    """Newton iterations of a single shot: ``SINGLE_TRY_ITER`` on a stiff substrate (``lam /
    beta > STIFF_SINGLE``: one that needs more has met a contact zone, multiple shooting takes
    over sooner), else None (the settings')."""
    return SINGLE_TRY_ITER if lam / beta > STIFF_SINGLE else None


# ----------------------------------------------------------------------------------------------
# segments and sub-steps


def segment_cells(lam: float, h: float) -> int:
    """Cells per segment: at most ``SEGMENT_DECAYS`` decay lengths, at least one cell."""
    return max(1, int(SEGMENT_DECAYS / (lam * h))) if lam > 0 else 1 << 30


def substeps(lam: float, beta: float) -> int:
    """RK4 sub-steps per cell (module docstring), independent of ``n``."""
    return max(1, int(math.ceil(lam / (100.0 * beta) / SUBSTEP_DECAY)))


def stable_substeps(lam: float, h: float) -> int:
    """The fewest RK4 sub-steps per cell of ``h`` at the rate ``lam`` for which no step is longer
    than ``SUBSTEP_COARSE`` decay lengths: RK4 damps the decaying mode ``e^(-lam x)`` only up to
    2.78 decay lengths per step (its amplification ``|R(-z)| = |1 - z + z^2/2 - z^3/6 + z^4/24|``
    is 2.4 at ``z = 3.4``). A plateau sub-stepped more coarsely turns that mode into a growing one
    and the multiple-shooting matrix singular (on the coarse-grid ``n = 40``, ``k ~ 1e6`` adhesive
    marches: a null vector growing 2.4-fold per segment on the last frozen cell). The count of
    :func:`substeps` is fixed per cell (independent of ``n``), so this floor binds only on grids
    coarser than the default (``n < 100``; the plateau count there is ``lam h / 2``)."""
    return max(1, int(math.ceil(lam * h / SUBSTEP_COARSE))) if lam > 0 else 1


def plateau_substeps(msub, lam, lo, hi):
    """Sub-steps of a plateau cell ``[lo, hi]`` (``lo > 0``) at the rate ``lam`` (``msub``: the
    count of the edge layer): a quarter of ``msub`` (steps of ``SUBSTEP_COARSE`` decay lengths
    at ``n = 100``), and never a step beyond ``SUBSTEP_COARSE`` decay lengths
    (:func:`stable_substeps`; the steps are equal in ``u = x^2``, so the first, at ``lo``, is
    ``(hi + lo) / (2 lo)`` times the mean in ``x``)."""
    longest = (hi - lo) * (hi + lo) / (2.0 * lo)
    return min(msub, max(int(math.ceil(msub * SUBSTEP_DECAY / SUBSTEP_COARSE)),
                         stable_substeps(lam, longest)))


def refine_zones(x_edge, x_flat, h, lam, local):
    """``(x_split, x_plateau)`` of a frictionless state whose contact edge is (predicted) at
    ``x_edge``: its cells are split and sub-stepped below ``x_split = x_edge + max(SPLIT_MARGIN[0]
    h, SPLIT_MARGIN[1] x_edge)``, and sub-stepped more coarsely again where they end below
    ``x_plateau = x_flat - FINE_DECAYS / lam`` (only with ``local`` sub-steps and an edge
    ``x_flat > 0``; else 0)."""
    return (x_edge + max(SPLIT_MARGIN[0] * h, SPLIT_MARGIN[1] * x_edge),
            x_flat - FINE_DECAYS / lam if local and x_flat > 0.0 else 0.0)


def joints_for(n_last: int, cells: int) -> np.ndarray:
    """Node indices ``0 = j_0 < j_1 < ... < j_N-1 < n_last`` of the segment starts."""
    return np.arange(0, n_last, cells, dtype=np.int64)


# ----------------------------------------------------------------------------------------------
# the cell grid of free and frictionless states (sub-step points)


MAX_GRID_POINTS = 1_000_000  #: sub-step points of one cell grid (its dense states: 32 MB)


def cell_grid(n, msub, x_sub=math.inf, nodes=None, x_plateau=0.0, lam=0.0):
    """``gs`` (n + 1,) of the cell grid: cell ``i`` (``[x_{i-1}, x_i]``, ``x_{-1} = 0``) has the
    sub-step points ``gs[i] .. gs[i+1] - 1`` (``gs[i]`` is the node ``x_{i-1}``), ``msub`` of
    them on the cells that start below ``x_sub``, one on the others (the free zone of a stiff
    state, where the single shot's steps are the right ones); ``gs[n]`` is the last node.

    The cells that end at or below ``x_plateau`` (the plateau of a contact zone, more than
    ``FINE_DECAYS`` decay lengths inside its edge, where nothing varies on the decay length)
    take :func:`plateau_substeps` at the rate ``lam``, as the plateau of a locked zone does
    (not the first cell, whose steps in ``u`` are long in ``x`` near the pole). A grid of more
    than :data:`MAX_GRID_POINTS` points is the numerical limit ``numerical_stiff_substrate``
    (a :class:`~.types.SolveError`, raised before the states are allocated)."""
    per = np.full(n, msub, dtype=np.int64)
    if x_sub < math.inf:
        lo = np.concatenate([[0.0], nodes[:n - 1]])
        per[lo >= x_sub] = 1
    if x_plateau > 0.0 and lam > 0.0:
        for i in range(1, n):
            if nodes[i] > x_plateau:
                break
            per[i] = min(per[i], plateau_substeps(msub, lam, nodes[i - 1], nodes[i]))
    if int(per.sum()) > MAX_GRID_POINTS:  # the states at every point would not fit in memory
        raise SolveError(f"the contact zone's decay length needs {msub} RK4 sub-steps per cell, "
                         f"{int(per.sum())} points on {n} cells (more than {MAX_GRID_POINTS}): "
                         f"a substrate this stiff against this membrane tension is beyond "
                         f"multiple shooting", limit=NUM_STIFF)
    return np.concatenate([[0], np.cumsum(per)]).astype(np.int64)


@njit(cache=True)
def grid_cell(gs, g):
    """The cell ``i`` with ``gs[i] <= g < gs[i+1]`` (``g < gs[n]``)."""
    return np.searchsorted(gs, g, side="right") - 1


@njit(cache=True)
def grid_u(nodes, g, gs):
    """``u = x^2`` of the sub-step point ``g`` of the cell grid ``gs`` (:func:`cell_grid`): point
    ``m = g - gs[i]`` of the ``gs[i+1] - gs[i]`` equal parts (in ``u``) of cell ``i``; ``g =
    gs[i]`` is the node ``x_{i-1}`` exactly, ``g = gs[n]`` the last node."""
    n = gs.shape[0] - 1
    if g >= gs[n]:
        return nodes[n - 1] * nodes[n - 1]
    i = grid_cell(gs, g)
    m = g - gs[i]
    lo = nodes[i - 1] * nodes[i - 1] if i > 0 else 0.0
    if m == 0:
        return lo
    hi = nodes[i] * nodes[i]
    return lo + m * ((hi - lo) / (gs[i + 1] - gs[i]))


@njit(cache=True)
def free_layout(nodes, n, gs, cells, rates, x_split):
    """Segment starts (sub-step points ``g`` of the cell grid ``gs``, :func:`grid_u`; ``g = 0``
    the pole) of a free/frictionless state: a joint every ``cells`` nodes
    (:func:`segment_cells`), and, on the cells below ``x_split`` (the contact zone, where a
    neighbour has one) that are longer than ``SEGMENT_DECAYS`` decay lengths at their growth
    rate ``rates[i]``, joints at sub-step points, each at most ``SEGMENT_DECAYS`` decay lengths
    past the one before (``k = 1e6`` at ``beta = 1``: ``lam h ~ 40`` per cell; one segment
    amplifies by at most ``e^SEGMENT_DECAYS`` however stiff the substrate; a single sub-step,
    the pole's first, may be longer). Without such cells: the nodes ``0, cells, 2 cells, ...``."""
    g = np.empty(gs[n] + 1, dtype=np.int64)
    g[0] = 0
    ng = 1
    acc = 0.0
    for i in range(n):
        lo = nodes[i - 1] if i > 0 else 0.0
        if i > 0 and i % cells == 0:
            g[ng] = gs[i]
            ng += 1
            acc = 0.0
        if lo < x_split and rates[i] * (nodes[i] - lo) > SEGMENT_DECAYS:
            xa = lo
            for m in range(1, gs[i + 1] - gs[i] + 1):
                xb = math.sqrt(grid_u(nodes, gs[i] + m, gs))
                step = rates[i] * (xb - xa)
                if acc + step > SEGMENT_DECAYS and acc > 0.0 and g[ng - 1] != gs[i] + m - 1:
                    g[ng] = gs[i] + m - 1
                    ng += 1
                    acc = 0.0
                acc += step
                xa = xb
        elif lo < x_split:
            acc += rates[i] * (nodes[i] - lo)
    return g[:ng].copy()


# ----------------------------------------------------------------------------------------------
# locked zones


def locked_layout(kind_fixed, x_edge, mf, h, cells, lam):
    """Joint layout ``(jx, nseg, xK, fr)`` of a locked zone ``[0, x_edge]`` (``kind_fixed``: a
    fixed zone, else an inflation state). The segment starts are the positions ``jx[0 .. nfix -
    1]`` below ``xK`` (the pole 0, grid nodes every ``cells`` nodes, or, where one cell is longer
    than ``SEGMENT_DECAYS`` decay lengths ``1/lam``, ``ceil(lam h / SEGMENT_DECAYS)`` equal parts
    of every cell, so no segment amplifies by more than ``e^SEGMENT_DECAYS`` however stiff the
    substrate; ``k = 1e6``: ``lam h ~ 10``), then the points ``xK + fr_q (x* - xK)`` of the last,
    partial cell ``[xK, x*]`` (``fr`` empty: none; the segment of the last fixed joint ends at
    ``x*``), split likewise, with joints at ``EDGE_DECAYS`` decay lengths before the edge: the
    last segment, which feeds the edge slope to the free zone, amplifies an error of its start
    only ``e^0.3`` times (the free zone responds nonlinearly to that slope; a guess off the
    decaying mode of a longer last segment can tilt the edge by radians). They move with the
    ``x*`` a segment carries (a pressure state's unknown). Inflation states: ``xK`` is the end of
    the frozen map (``mf`` intervals); fixed zones: the last node below the edge."""
    j_last = int(math.ceil(x_edge / h * (1.0 - 1e-12)))  # first node at or beyond the edge
    if not lam * h > SEGMENT_DECAYS:
        jx = joints_for(j_last, cells) * h
        return jx, jx.size, 0.0, np.zeros(0)
    nsplit = int(math.ceil(lam * h / SEGMENT_DECAYS))
    jK = mf if not kind_fixed else max(0, j_last - 1)
    jx = (np.arange(jK)[:, None] + np.arange(nsplit)[None, :] / nsplit).ravel() * h
    xK = jK * h
    L = (x_edge - xK) if kind_fixed else h
    nu = max(1, int(math.ceil(lam * L / SEGMENT_DECAYS)))
    fr = list(np.arange(nu) / nu)
    for c in EDGE_DECAYS:
        f = 1.0 - c / (lam * L)
        if f > fr[-1] + 0.25 / (lam * L):
            fr.append(f)
    return jx, jx.size + len(fr), xK, np.array(fr)
