r"""The rigid substrate as an exact model (``k = inf``): frictionless and adhesive contact.

``Case(k=math.inf)`` (``k: .inf`` in the configuration) is a rigid flat substrate at height ``l``:
``eta = l`` on the contact zone ``[0, x*]``, the substrate supplies whatever normal reaction (and,
for no-slip contact, tangential traction) equilibrium asks, and nothing of it is stored as energy
(the Winkler term ``(k/2)(eta - l)^2 rho rho'`` vanishes with the penetration ``p/k``). Notation as
in PHYSICS.md and :mod:`membrane_contact.physics`: ``rho' = lam1 cos th``, ``eta' = lam1 sin th``,
``lam2 = rho/x``, ``w = w(lam1, lam2)``, ``W1 = dw/dlam1``, ``t1 = W1/lam2`` (meridional stress
resultant per unit deformed length), and for the free part

    H = x W1 rho'/lam1 = x W1 cos th,   V = x W1 eta'/lam1 = x W1 sin th

the radial and vertical membrane forces per radian (``H`` and ``V`` are the momenta
``dL/drho'``, ``dL/deta' - (p/2) rho^2`` of ``L = w x + (p/2) rho^2 eta'``).

Energy
------
With the contact zone flat (``eta' = 0`` there, so no pressure term)::

    Pi = int_0^{x*} w(rho', rho/x) x dx + int_{x*}^{1/beta} [w x + (p/2) rho^2 eta'] dx.

Flat zone, frictionless contact
-------------------------------
No shear traction: ``rho`` is free on the zone and only the radial equation holds, with
``eta' = 0`` (so ``lam1 = rho'``, ``th = 0``)::

    (x W1(rho', rho/x))' = W2(rho', rho/x)        [ d(rho t1)/d rho = t2 ]

The vertical equation ``(x W1 eta'/lam1)' = -q rho rho'`` with ``eta' = 0`` gives ``q = 0``: the
contact stress is ``sigma = -p`` (compressive, eq. 26 sign) everywhere on the zone. The regular
solution at the pole is the one-parameter family ``rho = lam0 x`` (``W1 = W2`` at equal
stretches makes ``(x W1)' = W1 = W2`` hold identically; the other solution is singular), so *the
frictionless contact zone is stretched uniformly and equibiaxially*, ``lam1 = lam2 = lam0``, and
only the free zone needs integrating.

Flat zone, adhesive (no-slip) contact
-------------------------------------
``rho = r(x)`` (the locked map), ``eta = l``: both are prescribed, no equation is left on the zone
(the radial equation's imbalance ``(x W1)' - W2`` is the tangential traction the substrate supplies,
and ``q = 0`` again gives the distributed contact stress ``-p``). ``lam1 = r'``, ``lam2 = r/x``.
The free zone sees the locked zone only through ``rho(x*) = r(x*)``.

Edge conditions
---------------
``rho`` is continuous (a membrane), ``eta(x*) = l``. Across the edge ring the substrate can exert
a line force (per radian) ``(F_H, F_V)``; ring equilibrium gives ``F_H = H^- - H^+`` and
``F_V = V^- - V^+ = -V^+`` (``V^- = 0`` on the flat side). Reported as ``line_force = -t1^+ sin th^+``
per unit deformed edge length, positive when the substrate pulls the membrane towards itself
(tensile, adhesive).

* Frictionless, edge position free: ``F_H = 0`` (no friction) and stationarity of ``Pi`` in ``x*``
  (Weierstrass-Erdmann: the "Hamiltonian" ``rho' H + eta' P - L`` continuous, the pressure terms
  cancel) give::

      W1^- = W1^+ cos th^+,     lam1^- W1^- - w^- = lam1^+ W1^+ - w^+.

  With ``a = lam1^-``, ``b = lam1^+``, ``c = cos th^+``: the first gives ``a <= b`` (``W11 > 0``);
  eliminating ``W1^-``, ``w(b) - w(a) = W1(b) (b - a c)``, while convexity of ``w`` in ``lam1``
  gives ``w(b) - w(a) <= W1(b) (b - a)``, so ``c >= 1``: ``th^+ = 0``, ``a = b``. Everything is
  continuous: ``rho, rho', lam1, eta' = 0`` and ``V = 0`` (no line force). The membrane leaves the
  plane tangentially. (Unilateral reading, same result: ``th^+ > 0`` penetrates the plane, ``th^+ < 0``
  needs a tensile line force.)
* Adhesive inflation (the edge advances, locking points as they touch): in the limit of small load
  steps the advancing edge carries no tangential line load, ``rho'`` is continuous
  (``lam1^- = lam1^+ cos th^+``, PHYSICS.md sec. 4), and with no work of adhesion the edge position
  is stationary (``G = 0`` below, unilateral contact). With ``a = b c``: ``w(b) - w(bc) =
  W1(b) b (1 - c^2) >= W1(b) b (1 - c)``, against convexity ``<= W1(b) b (1 - c)``: ``c = 1``. So
  ``th^+ = 0``, ``lam1`` continuous, no line force, as in the frictionless case; what differs is that
  the zone keeps the history ``r(x)``.
* Deflation and peeling (fixed locked zone): the edge is not free to move, ``rho'`` may jump and the
  outer slope ``th^+`` is free (an unknown); the line force ``-V^+`` is what the adhesion carries.

Unknowns and conditions of each state (conditions always ``rho(1/beta) = 1``, ``eta(1/beta) = 0``)
------------------------------------------------------------------------------------------------
==============================  ==========================  ====================================
state                           unknowns                    free-zone start at ``x*``
==============================  ==========================  ====================================
free (no contact), fixed ``p``  ``(lam0, t0)``              pole series at ``x0``
free, fixed ``t0`` (onset t0=l) ``(lam0, p)``               pole series at ``x0``
frictionless at ``p``           ``(lam0, x*)``              ``(lam0 x*, l, lam0, 0)``
adhesive inflation at ``x*``    ``(s, p)``                  ``(r(x*), l, s, 0)``
fixed zone at ``(p, x*)``       ``(lam1^+, th^+)``          ``(r(x*), l, lam1^+, th^+)``
==============================  ==========================  ====================================

(state = ``(rho, eta, lam1, th)``.) The pole height is ``t0 = l`` in every contact state.

Adhesive inflation history
--------------------------
A point locks with the slope of the state whose edge passes it: ``r'(x*) = s(x*)``, where
``(s, p) = S(x*, r(x*))`` solves the adhesive-inflation state above. Since the free zone depends on
the locked zone only through ``r(x*)``, the history is a *scalar* ODE::

    dr/dx* = S_1(x*, r),   r(0) = 0,   S(0, 0) = (lam0_onset, p_onset)

(the onset: the free membrane with ``t0 = l``). It is marched by classical RK4 in ``x*`` (steps
``1/(beta n)``, each stage one 2x2 Newton solve); the locked map is the cubic Hermite interpolant
of the nodes ``(x_j, r_j, s_j)`` (fourth order, ``C^1``). A listed pressure is reached by root
finding on ``x*`` along the Hermite interpolant inside its step.

Energy release rate at the edge (rigid, no slip)
------------------------------------------------
Peel at fixed ``p``: ``Pi(x*)`` with ``rho(x*+) = r(x*)``, ``eta(x*+) = l``. Differentiating at
equilibrium leaves the edge terms (the moving end point of the free zone contributes
``-L^+ - H^+ (r' - rho'^+) + P^+ eta'^+`` with ``P^+ = V^+ + (p/2) rho^2``)::

    dPi/dx* = x w^- - [x w^+ + (p/2) rho^2 eta'^+] - x W1^+ cos th (lam1^- - lam1^+ cos th)
              + (x W1^+ sin th + (p/2) rho^2) lam1^+ sin th
            = x [ w^- - w^+ + W1^+ (lam1^+ - lam1^- cos th^+) ]

(the pressure terms cancel). Per unit deformed area of the contact zone (eq. 25,
``G = dPi/dx* / (rho* lam1^-)``, ``rho* = x lam2``)::

    G = (w^- - w^+) / (lam1^- lam2) + t1^+ (lam1^+ / lam1^- - cos th^+)

with ``w^-  = w(lam1^-, lam2)`` (contact side, ``lam1^- = r'(x*)``), ``w^+ = w(lam1^+, lam2)``,
``t1^+ = W1(lam1^+, lam2)/lam2`` the meridional stress resultant and ``th^+`` the slope angle on the
free side (``lam2`` is continuous). This is the counterpart, for this model (strain energy per
reference area, a Mooney-Rivlin sheet, locked positions from the inflation history), of the
Long-Shull-Hui (2010) rigid no-slip edge formula: the jump of the strain energy density (per
deformed contact area) plus the work of the meridional tension through the jump of the tangent
(the "1 - cos" term) and of the stretch. It vanishes at an adhesive-inflation edge (``th = 0``,
``lam1^+ = lam1^-``) and, by the convexity argument above, only there. It is the ``k -> inf``
limit of the Winkler edge formula of :mod:`membrane_contact.peel` (``eta'^- -> 0``, the spring
energy ``-> 0``), but is checked here directly against energy differences of two rigid
equilibria (:func:`G_energy`).

Admissibility: membrane theory needs ``t1, t2 > 0`` (else wrinkling: :class:`RigidError` names
"compressive stress"); a meridian with ``rho' <= 0`` folds ("meridian folding"); a pressure above
the largest the path reaches is "beyond the path maximum".

Numerics
--------
The free zone ``[x_a, 1/beta]`` is integrated by classical RK4 in ``u = x^2`` on the state
``(lam2, eta, lam1, T = th/x)`` (the right-hand side is :func:`physics.rhs_free` with ``k = 0``)
plus the energy ``Pi``; ``n`` uniform cells in ``x`` whatever ``x_a`` (so the discrete solution is
smooth in ``x*``, as energy differences need), graded entry (``H <= u``) near the pole. Newton with
a forward-difference Jacobian and backtracking solves each 2x2 system.

The Winkler edge layer and the limit of its G
---------------------------------------------
On a Winkler zone with no slip only ``rho`` is locked; in a layer of width ``sqrt(T/k)`` inside
the edge the membrane tilts (``rho' = r'`` held, ``lam1 = r'/cos th``) and the springs carry the
line force of the rigid model as a distributed tension. With ``V = f(th) = x W1(r'/cos th) sin th``
the layer obeys ``V' = k (eta - l) r r'``, ``eta' = r' tan th``, so the spring energy density at
the edge is ``(k/2)(eta - l)^2 r r' = r' int_0^{th^-} tan(th) f'(th) dth`` (finite as
``k -> inf``) and ``V`` continuity fixes ``f(th^-) = V^+``. Inserting this in the Winkler edge
formula of :mod:`membrane_contact.peel` and integrating by parts (``r' int f sec^2 = int W1 dlam1``)
the layer terms cancel exactly: ``dPi/dx*`` tends to the rigid ``dPi/dx*``. But eq. 25 divides by
the deformed length ``lam1^- dx*`` on the contact side, and the layer keeps its tilt ``th^-`` at
the edge as ``k -> inf``: the Winkler ``G`` tends to ``G_rigid cos th^-``, not to ``G_rigid``
(:func:`winkler_edge_limit`). Per unit substrate (projected) area the two agree.

Which G is reported (decision, issue 12 item 4)
-----------------------------------------------
Every ``G`` the package reports (``peel_sweep``'s ``G`` and ``G_fd``, the figures, claims and
studies) is eq. 25 as the paper defines it: the energy released per unit *deformed contact area*,
``dPi/dx* / (rho* lam1^-)`` with ``lam1^-`` the meridional stretch on the contact side of the edge.
At ``k = inf`` that is the closed form above (``G_rigid``). For a stiff Winkler substrate the same
definition tends to ``G_rigid cos th^-``, *not* to ``G_rigid``: at the deflated state below
(p = 1.4) ``G_winkler -> 0.2411`` while ``G_rigid = 0.2599`` (``th^- = -0.3821``,
``cos th^- = 0.928``), because the Winkler contact-side length ``lam1^- dx*`` is measured on the
tilted edge layer (``lam1^- -> r'/cos th^- = 1.3679`` against the rigid ``r' = 1.2692``), while
``dPi/dx*`` itself converges (0.3298 per ``rho*`` on both sides). The two are the same energy
release per unit *projected* (substrate) area. We keep the paper's definition and do not
rescale either model; a comparison across ``k`` must compare ``G`` with ``G_rigid cos th^-``
(:func:`winkler_edge_limit`) or compare ``dPi/dx*``. README, "The rigid substrate (k = inf)".

Through the public API
----------------------
``contact_onset``, ``inflate`` (frictionless, adhesive), ``deflate`` and ``peel_sweep`` dispatch
here when ``case.k`` is inf (:func:`inflation_run`, :func:`deflation_run`, :func:`peel_run`;
``contact: none`` has no substrate and uses the free solver at any ``k``). The datasets have the
schema of every run: profiles on the material grid (flat zone in closed form, free zone integrated
through the grid nodes), ``sigma = -p`` on the contact zone (the distributed reaction; zero
outside), ``edge_line_force`` (declared variable: ``-t1^+ sin th^+`` per unit deformed edge
length, tensile > 0; 0 during inflation and frictionless contact), the locked map of an adhesive
inflation as its Hermite nodes (``lock_x``, ``rho_lock``, ``lock_s``; rebuilt exactly by
:meth:`RigidLockedMap.from_dataset`), the inflation path as the free path in ``t0`` up to the
onset and then the contact path in ``x*`` (adhesive: the nodes of the edge march).
Near the pole (``x*`` of a few grid cells) the free zone of a contact state varies on the scale
``x*``, finer than its ``n`` uniform cells: ``G`` and ``G_fd`` there carry a grid error (at
``n = 60`` ~1e-4 at ``x* = 0.09``, ~1e-3 at ``x* = 0.06``, falling as about ``h^4``).

The approach ``k -> inf`` (measured, tests/test_rigid.py; MR alpha = 0.1, beta = 1, l = 0.5)
----------------------------------------------------------------------------------------------
Winkler: the package's shooting solver (public ``inflate``/``peel_sweep``), n = 200, residual
1e-10 (n = 400 agrees to 2e-8); it does not converge at k >= 2e3 (single shooting). Rigid: this
module, n = 120-200. Orders between successive k (100 -> 300, 300 -> 1000) of the difference from
the k = inf value.

==========================================  ========  ========  ========  ========  ==============
quantity                                    k = 1e2   k = 3e2   k = 1e3   k = inf   orders
==========================================  ========  ========  ========  ========  ==============
frictionless p = 4: t0                      0.536913  0.513227  0.504000  0.5       0.93, 0.99
frictionless p = 4: rho*                    0.551710  0.509175  0.479400  0.439744  0.44, 0.47
adhesive inflation p = 3.477: t0            0.530782  0.511408  0.503476  0.5       0.90, 0.99
adhesive inflation p = 3.477: rho*          0.460716  0.426580  0.401106  0.365135  0.40, 0.45
deflated to p = 1.4: t0                     0.506610  0.504102  0.501394  0.5       0.43, 0.90
deflated p = 1.4: dPi/dx* / rho* (G lam1-)  0.291294  0.308425  0.318425  0.329841  0.54, 0.52
deflated p = 1.4: lam1 at x*-               1.346770  1.357075  1.362435  1.367885  0.61, 0.56
deflated p = 1.4: G (eq. 25)                0.216289  0.227271  0.233721  0.241133  0.53, 0.52
==========================================  ========  ========  ========  ========  ==============

(``k = inf`` of the last two rows: the layer limit ``r'/cos th^-`` and ``G_rigid cos th^-`` with
``th^- = -0.3821``; the rigid model itself has ``lam1^- = r' = 1.269218``, ``G = 0.259879``.)
Pole heights converge as ``1/k`` (the penetration ``p/k``), contact radii and edge quantities as
``k^(-1/2)`` (the layer width).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .jit import njit
from .physics import dw_dlam1, pole_series, rhs_free, strain_energy, stress_resultants
from .types import Kind, Profile, SolveError

__all__ = [
    "RigidError", "FreeState", "FrictionlessState", "EdgeState", "FixedZoneState",
    "InflationState", "RigidLockedMap", "AdhesiveInflation", "free_state", "onset_state",
    "frictionless_state", "adhesive_inflation", "fixed_zone_state", "adhesive_deflation",
    "edge_G", "G_energy", "winkler_edge_limit", "free_zone_profile", "is_rigid",
]

OK, BREAKDOWN, COMPRESSIVE, FOLDING = 0, 1, 2, 3
_REASON = {BREAKDOWN: "integration broke down (non-finite state or non-positive stretch)",
           COMPRESSIVE: "compressive stress (a principal stress resultant < 0: wrinkling)",
           FOLDING: "meridian folding (rho' <= 0)"}


class RigidError(SolveError):
    """A rigid-substrate state failed; the message names the case and the physical reason (a
    :class:`~membrane_contact.types.SolveError`, so callers of the API catch one type)."""


def is_rigid(case) -> bool:
    """True for the rigid substrate ``k = inf``."""
    return math.isinf(float(case.k))


def _describe(case) -> str:
    d = getattr(case, "describe", None)
    if callable(d):
        return d()
    return f"case (alpha={case.alpha}, beta={case.beta}, k={case.k}, l={case.l})"


# ----------------------------------------------------------------------------------------------
# compiled free-zone integration in u = x^2


@njit(cache=True)
def _dz(u, z0, z1, z2, z3, p, alpha):
    """``d(lam2, eta, lam1, T, Pi)/du`` of the free zone (no substrate)."""
    x = math.sqrt(u)
    drho, deta, dlam1, dth = rhs_free(x, x * z0, z1, z2, x * z3, p, alpha, 0.0, 0.0, 0)
    two_u = 2.0 * u
    w = strain_energy(z2, z0, alpha)
    # dPi/dx = w x + (p/2) rho^2 eta'  ->  dPi/du = w/2 + (p/4) x lam2^2 eta'
    dpi = 0.5 * w + 0.25 * p * x * z0 * z0 * deta
    return (drho - z0) / two_u, deta / (2.0 * x), dlam1 / (2.0 * x), (dth - z3) / two_u, dpi


@njit(cache=True)
def _rk4(u, H, z0, z1, z2, z3, p, alpha):
    a0, a1, a2, a3, a4 = _dz(u, z0, z1, z2, z3, p, alpha)
    h2 = 0.5 * H
    b0, b1, b2, b3, b4 = _dz(u + h2, z0 + h2 * a0, z1 + h2 * a1, z2 + h2 * a2, z3 + h2 * a3,
                             p, alpha)
    c0, c1, c2, c3, c4 = _dz(u + h2, z0 + h2 * b0, z1 + h2 * b1, z2 + h2 * b2, z3 + h2 * b3,
                             p, alpha)
    d0, d1, d2, d3, d4 = _dz(u + H, z0 + H * c0, z1 + H * c1, z2 + H * c2, z3 + H * c3,
                             p, alpha)
    f = H / 6.0
    return (z0 + f * (a0 + 2.0 * b0 + 2.0 * c0 + d0), z1 + f * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
            z2 + f * (a2 + 2.0 * b2 + 2.0 * c2 + d2), z3 + f * (a3 + 2.0 * b3 + 2.0 * c3 + d3),
            f * (a4 + 2.0 * b4 + 2.0 * c4 + d4))


@njit(cache=True)
def _check(x, z0, z2, z3, alpha):
    """Admissibility of a node: status code."""
    if not (z0 > 0.0 and z2 > 0.0 and math.isfinite(z0) and math.isfinite(z2)
            and math.isfinite(z3)):
        return BREAKDOWN
    if math.cos(x * z3) <= 0.0:
        return FOLDING
    if dw_dlam1(z2, z0, alpha) < 0.0 or dw_dlam1(z0, z2, alpha) < 0.0:  # W2(l1,l2)=W1(l2,l1)
        return COMPRESSIVE
    return OK


@njit(cache=True)
def shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out):
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` through the
    increasing ``nodes`` (all ``> xa``; the last is the end).

    ``out`` is ``(len(nodes) + 1, 5)`` (filled with ``x, rho, eta, lam1, th`` at ``xa`` and the
    nodes) or ``(0, 5)``. Returns ``status, rho(end), eta(end), Pi_free, x_fail``.
    """
    u = xa * xa
    pi = 0.0
    store = out.shape[0] > 0
    st = _check(xa, z0, z2, z3, alpha)
    if st != OK:
        return st, 0.0, 0.0, 0.0, xa
    if store:
        out[0, 0] = xa
        out[0, 1] = xa * z0
        out[0, 2] = z1
        out[0, 3] = z2
        out[0, 4] = xa * z3
    xe = xa
    for i in range(nodes.shape[0]):
        xe = nodes[i]
        ue = xe * xe
        for _ in range(200):
            if u >= ue:
                break
            H = ue - u
            if H > u:
                H = u
            y0, y1, y2, y3, dpi = _rk4(u, H, z0, z1, z2, z3, p, alpha)
            if not (y0 > 0.0 and y2 > 0.0 and math.isfinite(y1) and math.isfinite(y3)):
                return BREAKDOWN, 0.0, 0.0, 0.0, math.sqrt(u)
            z0, z1, z2, z3 = y0, y1, y2, y3
            pi += dpi
            u = u + H
            if abs(u - ue) < 1e-14 * ue:
                u = ue
        st = _check(xe, z0, z2, z3, alpha)
        if st != OK:
            return st, 0.0, 0.0, 0.0, xe
        if store:
            out[i + 1, 0] = xe
            out[i + 1, 1] = xe * z0
            out[i + 1, 2] = z1
            out[i + 1, 3] = z2
            out[i + 1, 4] = xe * z3
    return OK, xe * z0, z1, pi, xe


@njit(cache=True)
def shoot_free(xa, z0, z1, z2, z3, p, alpha, beta, n, out):
    """Integrate the free zone from ``x = xa`` with state ``(lam2, eta, lam1, T)`` to ``1/beta``.

    ``n`` uniform cells in ``x`` (:func:`shoot_nodes`); ``out`` is ``(n + 1, 5)`` (filled with
    ``x, rho, eta, lam1, th`` at the nodes) or ``(0, 5)``. Returns ``status, rho(1/beta),
    eta(1/beta), Pi_free, x_fail``.
    """
    xb = 1.0 / beta
    hx = (xb - xa) / n
    nodes = np.empty(n)
    for i in range(1, n + 1):
        nodes[i - 1] = xb if i == n else xa + i * hx
    return shoot_nodes(xa, nodes, z0, z1, z2, z3, p, alpha, out)


# ----------------------------------------------------------------------------------------------
# small named results


class FreeState(NamedTuple):
    """A free (no contact) equilibrium."""
    p: float
    t0: float
    lam0: float
    Pi: float
    iterations: int
    residual: float
    status: str = "ok"


class FrictionlessState(NamedTuple):
    """Rigid frictionless contact: flat zone ``[0, x*]`` uniformly stretched by ``lam0``."""
    p: float
    lam0: float
    x_star: float
    rho_star: float
    t0: float           # = l
    contact_stress: float  # -p on the whole zone (compressive); no edge line force
    Pi: float
    iterations: int
    residual: float
    status: str = "ok"


class EdgeState(NamedTuple):
    """Edge quantities at ``x*`` (contact side ``-``, free side ``+``)."""
    x_star: float
    rho_star: float
    lam2: float
    lam1_minus: float
    lam1_plus: float
    th_plus: float
    w_minus: float
    w_plus: float
    t1_plus: float
    V_plus: float        # vertical membrane force per radian on the free side, x W1 sin th
    line_force: float    # substrate line force per unit edge length, tensile > 0: -t1 sin th


class FixedZoneState(NamedTuple):
    """A state with the locked zone ``[0, x*]`` fixed (deflation, peeling)."""
    p: float
    x_star: float
    rho_star: float
    lam1_plus: float
    th_plus: float
    t0: float
    Pi: float
    G: float
    edge: EdgeState
    iterations: int
    residual: float
    status: str = "ok"


class InflationState(NamedTuple):
    """An adhesive inflation state (no contact: ``x_star = 0``, ``t0 < l``)."""
    p: float
    x_star: float
    rho_star: float
    s: float            # rho'(x*) on both sides (= r'(x*)); lam0 for a free state
    t0: float
    kind: str           # "free", "onset", "contact"


# ----------------------------------------------------------------------------------------------
# numerical set-up and the 2x2 Newton


def _num(settings):
    """``(n, x0_frac, residual tolerance, Newton iterations)`` of a Settings object (either the
    ``residual_tol``/``newton_max_iter`` or the older ``tol``/``max_iter`` names)."""
    def get(names, default):
        for nm in names:
            if getattr(settings, nm, None) is not None:
                return getattr(settings, nm)
        return default
    return (int(get(("n",), 100)), float(get(("x0_frac",), 1e-2)),
            float(get(("residual_tol", "tol"), 1e-12)),
            int(get(("newton_max_iter", "max_iter"), 40)))


def _newton(fun, z, tol, max_iter, what, case, lower=None, upper=None):
    """Damped Newton on ``fun(z) -> (status, r[2])`` with a forward-difference Jacobian."""
    z = np.array(z, dtype=float)
    st, r = fun(z)
    if st != OK:
        raise RigidError(f"{_describe(case)}: {what}: {_REASON[st]} at the initial guess {z}")
    res = float(np.max(np.abs(r)))
    for it in range(1, max_iter + 1):
        if res < tol:
            return z, it - 1, res
        J = np.empty((2, 2))
        for j in range(2):
            dz = 1e-7 * max(1.0, abs(z[j]))
            zp = z.copy()
            zp[j] += dz
            stp, rp = fun(zp)
            if stp != OK:
                zp[j] -= 2 * dz
                dz = -dz
                stp, rp = fun(zp)
                if stp != OK:
                    raise RigidError(f"{_describe(case)}: {what}: {_REASON[stp]} near {z}")
            J[:, j] = (rp - r) / dz
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            raise RigidError(f"{_describe(case)}: {what}: singular Jacobian at {z} "
                             "(a fold of the path: the pressure may be beyond the path maximum)")
        lam, last_st = 1.0, OK
        for _ in range(30):
            zt = z + lam * step
            if lower is not None:
                zt = np.maximum(zt, lower)
            if upper is not None:
                zt = np.minimum(zt, upper)
            stt, rt = fun(zt)
            last_st = stt
            if stt == OK and np.max(np.abs(rt)) < (1.0 - 1e-4 * lam) * res + 1e-15:
                break
            lam *= 0.5
        else:
            reason = _REASON.get(last_st, "no decrease of the residual")
            raise RigidError(f"{_describe(case)}: {what}: Newton stalled at {z} (residual "
                             f"{res:.3g}; last trial: {reason})")
        z, r, res = zt, rt, float(np.max(np.abs(rt)))
    if res < tol:
        return z, max_iter, res
    raise RigidError(f"{_describe(case)}: {what}: no convergence in {max_iter} iterations "
                     f"(residual {res:.3g})")


_EMPTY = np.zeros((0, 5))


def _shoot_from(case, n, xa, rho_a, lam1_a, th_a, p, out=_EMPTY):
    """Free zone from ``x_a`` at height ``l`` with ``(rho, lam1, th)``; returns shoot_free's tuple."""
    return shoot_free(xa, rho_a / xa, case.l, lam1_a, th_a / xa, p, case.alpha, case.beta, n, out)


def _shoot_pole(case, n, x0, lam0, t0, p, out=_EMPTY):
    rho, eta, lam1, th = pole_series(x0, lam0, t0, p, case.alpha)
    return shoot_free(x0, rho / x0, eta, lam1, th / x0, p, case.alpha, case.beta, n, out)


# ----------------------------------------------------------------------------------------------
# free states and onset


def _cap_guess(case, t0):
    """Spherical-cap guess ``(lam0, p)`` for a free membrane of pole height ``t0``."""
    R = (1.0 + t0 * t0) / (2.0 * t0)
    lam = R * math.asin(min(1.0, 1.0 / R)) * case.beta
    return lam, 2.0 * float(dw_dlam1(lam, lam, case.alpha)) / lam / R


def free_state(case, settings, p=None, t0=None, guess=None) -> FreeState:
    """Free equilibrium at fixed ``p`` (unknowns ``lam0, t0``) or fixed ``t0`` (``lam0, p``)."""
    n, x0f, tol, mi = _num(settings)
    x0 = x0f / (case.beta * n)
    if (p is None) == (t0 is None):
        raise ValueError("give exactly one of p, t0")
    if p is not None and p == 0.0:
        return FreeState(0.0, 0.0, case.beta, 0.0, 0, 0.0)
    if p is not None:
        if guess is None:
            # pole height from the cap relation p(t0), by a few secant steps on the cap law
            ts = np.linspace(1e-3, 2.0, 400)
            ps = np.array([_cap_guess(case, tt)[1] for tt in ts])
            i = int(np.argmin(np.abs(ps - p)))
            guess = (_cap_guess(case, ts[i])[0], ts[i])

        def fun(z):
            r = _shoot_pole(case, n, x0, z[0], z[1], p)
            return r[0], np.array([r[1] - 1.0, r[2]])

        z, it, res = _newton(fun, guess, tol, mi, f"free state p={p:.6g}", case)
        lam0, tt, pp = z[0], z[1], p
    else:
        if guess is None:
            guess = _cap_guess(case, t0)

        def fun(z):
            r = _shoot_pole(case, n, x0, z[0], t0, z[1])
            return r[0], np.array([r[1] - 1.0, r[2]])

        z, it, res = _newton(fun, guess, tol, mi, f"free state t0={t0:.6g}", case)
        lam0, tt, pp = z[0], t0, z[1]
    r = _shoot_pole(case, n, x0, lam0, tt, pp)
    return FreeState(float(pp), float(tt), float(lam0), float(r[3]), it, res)


def onset_state(case, settings) -> FreeState:
    """The contact onset: the free membrane whose pole touches the plane (``t0 = l``)."""
    return free_state(case, settings, t0=case.l)


# ----------------------------------------------------------------------------------------------
# frictionless


def _frictionless_fun(case, n, p):
    def fun(z):
        lam0, xs = z
        r = _shoot_from(case, n, xs, lam0 * xs, lam0, 0.0, p)
        return r[0], np.array([r[1] - 1.0, r[2]])
    return fun


def _frictionless_at_x(case, n, xs, guess, tol, mi):
    """Frictionless state with the edge at ``xs``: unknowns ``(lam0, p)``."""
    def fun(z):
        r = _shoot_from(case, n, xs, z[0] * xs, z[0], 0.0, z[1])
        return r[0], np.array([r[1] - 1.0, r[2]])
    return _newton(fun, guess, tol, mi, f"frictionless state x*={xs:.6g}", case)[0]


def frictionless_state(case, settings, p, guess=None) -> FrictionlessState | FreeState:
    """Rigid frictionless equilibrium at pressure ``p``; ``guess = (lam0, x*)``.

    Below the onset pressure the membrane does not touch: a :class:`FreeState` is returned. With
    no guess the path is followed in ``x*`` from the onset until ``p`` is bracketed (a
    :class:`RigidError` if the pressure falls first: beyond the path maximum).
    """
    n, _, tol, mi = _num(settings)
    xb = 1.0 / case.beta
    if guess is None:
        on = onset_state(case, settings)
        if p <= on.p:
            return free_state(case, settings, p=p)
        z = np.array([on.lam0, on.p])
        x_prev, z_prev = 0.0, z
        xs = 0.0
        dx = xb / 40
        while True:
            xs += dx
            if xs >= xb:
                raise RigidError(f"{_describe(case)}: frictionless p={p:.6g}: the contact zone "
                                 "reached the clamp before the pressure")
            z = _frictionless_at_x(case, n, xs, z, tol, mi)
            if z[1] >= p:
                f = (p - z_prev[1]) / (z[1] - z_prev[1])
                guess = (z_prev[0] + f * (z[0] - z_prev[0]), x_prev + f * (xs - x_prev))
                break
            if z[1] < z_prev[1]:
                raise RigidError(f"{_describe(case)}: frictionless p={p:.6g} is beyond the path "
                                 f"maximum (p <= {z_prev[1]:.6g})")
            x_prev, z_prev = xs, z
    z, it, res = _newton(_frictionless_fun(case, n, p), guess, tol, mi,
                         f"frictionless state p={p:.6g}", case,
                         lower=np.array([1e-6, 1e-9 * xb]), upper=np.array([np.inf, xb * 0.999]))
    lam0, xs = float(z[0]), float(z[1])
    r = _shoot_from(case, n, xs, lam0 * xs, lam0, 0.0, p)
    Pi = strain_energy(lam0, lam0, case.alpha) * 0.5 * xs * xs + r[3]
    return FrictionlessState(float(p), lam0, xs, lam0 * xs, case.l, -float(p), float(Pi), it, res)


# ----------------------------------------------------------------------------------------------
# the locked map


@dataclass
class RigidLockedMap:
    """Locked positions ``r(x)`` on ``[0, x_end]``: cubic Hermite through ``(x_j, r_j, s_j)``."""

    case: object
    settings: object
    x: np.ndarray
    r: np.ndarray
    s: np.ndarray

    def __post_init__(self):
        self.x, self.r, self.s = (np.asarray(a, dtype=float) for a in (self.x, self.r, self.s))

    @property
    def x_end(self) -> float:
        return float(self.x[-1])

    # the names the run datasets store (runs._steps_dataset: lock_x, lock_s, rho_lock, lock_h)
    @property
    def nodes_x(self) -> list:
        return self.x.tolist()

    @property
    def nodes_s(self) -> list:
        return self.s.tolist()

    @property
    def h(self) -> float:
        """Step of the edge march (the last node may be closer: the end state)."""
        return float(self.x[1] - self.x[0]) if len(self.x) > 2 else float(self.x[-1])

    @classmethod
    def from_dataset(cls, ds, case, settings) -> "RigidLockedMap":
        """The locked map an adhesive rigid inflation dataset stores (its nodes ``lock_x``,
        ``rho_lock``, ``lock_s``: the Hermite data itself, so the rebuilt map is the same)."""
        return cls(case, settings, ds["lock_x"].values, ds["rho_lock"].values, ds["lock_s"].values)

    def _eval(self, x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        i = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, len(self.x) - 2)
        x0, x1 = self.x[i], self.x[i + 1]
        h = x1 - x0
        t = (x - x0) / h
        r0, r1, s0, s1 = self.r[i], self.r[i + 1], self.s[i] * h, self.s[i + 1] * h
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, \
            t**3 - t**2
        d00, d10, d01, d11 = 6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, \
            3 * t**2 - 2 * t
        return (h00 * r0 + h10 * s0 + h01 * r1 + h11 * s1,
                (d00 * r0 + d10 * s0 + d01 * r1 + d11 * s1) / h)

    def __call__(self, x):
        return self._eval(x)[0]

    def slope(self, x):
        return self._eval(x)[1]

    def energy(self, a: float, b: float) -> float:
        """``int_a^b w(r', r/x) x dx`` (Gauss-Legendre, 6 points on each piece between nodes)."""
        if b <= a:
            return 0.0
        cuts = np.concatenate([[a], self.x[(self.x > a) & (self.x < b)], [b]])
        g, wg = np.polynomial.legendre.leggauss(6)
        tot = 0.0
        alpha = float(self.case.alpha)
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            xx = 0.5 * (hi + lo) + 0.5 * (hi - lo) * g
            rr, ss = self._eval(xx)
            ww = np.array([strain_energy(s_, r_ / x_, alpha) for s_, r_, x_ in zip(ss, rr, xx)])
            tot += 0.5 * (hi - lo) * float(np.sum(wg * ww * xx))
        return tot

    def check_admissible(self):
        """Raise if the locked zone has a compressive principal stress or folds."""
        alpha = float(self.case.alpha)
        xx = np.linspace(0, self.x_end, 4 * len(self.x) + 1)[1:]
        rr, ss = self._eval(xx)
        if np.any(ss <= 0):
            raise RigidError(f"{_describe(self.case)}: locked zone: meridian folding (r' <= 0)")
        lam2 = rr / xx
        if any(dw_dlam1(a, b, alpha) < 0 or dw_dlam1(b, a, alpha) < 0 for a, b in zip(ss, lam2)):
            raise RigidError(f"{_describe(self.case)}: locked zone: compressive stress")


# ----------------------------------------------------------------------------------------------
# adhesive inflation: the history ODE dr/dx* = S(x*, r)


@dataclass
class AdhesiveInflation:
    """Result of :func:`adhesive_inflation`."""

    case: object
    settings: object
    p_onset: float
    lam0_onset: float
    p_end: float
    locked_map: RigidLockedMap
    nodes_p: np.ndarray          # pressure at the locked-map nodes
    states: list = field(default_factory=list)   # InflationState at the listed pressures
    status: str = "ok"

    @property
    def x_end(self) -> float:
        return self.locked_map.x_end

    @property
    def end(self) -> InflationState:
        lm = self.locked_map
        return InflationState(self.p_end, lm.x_end, float(lm.r[-1]), float(lm.s[-1]),
                              float(self.case.l), "contact")


def inflation_slope(case, settings, x_star, r_star, guess):
    """``(s, p) = S(x*, r)``: the adhesive inflation state with the edge at ``x*`` (``th^+ = 0``,
    ``rho'`` continuous) and ``rho(x*) = r``; ``guess = (s, p)``."""
    n, _, tol, mi = _num(settings)

    def fun(z):
        r = _shoot_from(case, n, x_star, r_star, z[0], 0.0, z[1])
        return r[0], np.array([r[1] - 1.0, r[2]])

    z, it, res = _newton(fun, guess, tol, mi, f"adhesive inflation state x*={x_star:.6g}", case)
    return float(z[0]), float(z[1])


def _hermite(x0, r0, s0, x1, r1, s1, x):
    h = x1 - x0
    t = (x - x0) / h
    return ((2 * t**3 - 3 * t**2 + 1) * r0 + (t**3 - 2 * t**2 + t) * h * s0
            + (-2 * t**3 + 3 * t**2) * r1 + (t**3 - t**2) * h * s1)


def adhesive_inflation(case, settings, pressures=(), p_end=None, n_lock=None) -> AdhesiveInflation:
    """Rigid adhesive inflation through the listed ``pressures`` up to ``p_end``.

    The edge is marched by RK4 in ``x*`` (``n_lock`` steps per ``1/beta``, default
    ``settings.n``); the locked map ends exactly at the state of pressure ``p_end``.
    """
    n, _, tol, mi = _num(settings)
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else p_end)
    if pressures and pressures[-1] > p_end:
        raise ValueError("listed pressures must be <= p_end")
    on = onset_state(case, settings)
    xb = 1.0 / case.beta
    hx = xb / int(n_lock or n)
    states = []
    for p in pressures:
        if p < on.p:
            fs = free_state(case, settings, p=p)
            states.append(InflationState(p, 0.0, 0.0, fs.lam0, fs.t0, "free"))
    if p_end <= on.p:
        raise RigidError(f"{_describe(case)}: adhesive inflation to p={p_end:.6g} ends before "
                         f"the contact onset (p_onset = {on.p:.6g}): no locked zone")
    X, R, S, P = [0.0], [0.0], [on.lam0], [on.p]
    g = np.array([on.lam0, on.p])

    def slope(xs, rs):
        nonlocal g
        s, p = inflation_slope(case, settings, xs, rs, g)
        g = np.array([s, p])
        return s, p

    while P[-1] < p_end:
        x, r, s = X[-1], R[-1], S[-1]
        if x + hx >= xb:
            raise RigidError(f"{_describe(case)}: adhesive inflation: the contact zone reached "
                             f"the clamp before p={p_end:.6g}")
        k1 = s
        k2, _ = slope(x + 0.5 * hx, r + 0.5 * hx * k1)
        k3, _ = slope(x + 0.5 * hx, r + 0.5 * hx * k2)
        k4, _ = slope(x + hx, r + hx * k3)
        r1 = r + hx / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        s1, p1 = slope(x + hx, r1)
        if p1 < P[-1]:
            raise RigidError(f"{_describe(case)}: adhesive inflation: p={p_end:.6g} is beyond "
                             f"the path maximum (the pressure falls after p={P[-1]:.6g})")
        X.append(x + hx)
        R.append(r1)
        S.append(s1)
        P.append(p1)
    X, R, S, P = map(np.array, (X, R, S, P))

    def state_at(p):
        """Root of p(x*) = p inside the bracketing step, along the Hermite interpolant."""
        j = int(np.searchsorted(P, p) - 1)
        j = min(max(j, 0), len(P) - 2)
        if P[j + 1] == p:
            return X[j + 1], R[j + 1], S[j + 1]
        if P[j] == p:
            return X[j], R[j], S[j]
        ga = np.array([S[j], P[j]])
        lo, hi, plo, phi = X[j], X[j + 1], P[j], P[j + 1]
        xs = lo + (p - plo) / (phi - plo) * (hi - lo)
        for _ in range(60):  # secant safeguarded by the bracket
            rs = _hermite(X[j], R[j], S[j], X[j + 1], R[j + 1], S[j + 1], xs)
            s_, p_ = inflation_slope(case, settings, xs, rs, ga) if xs > 0 else (on.lam0, on.p)
            ga = np.array([s_, p_])
            if abs(p_ - p) <= 1e-13 * max(1.0, abs(p)):
                break
            if p_ < p:
                lo, plo = xs, p_
            else:
                hi, phi = xs, p_
            xs = lo + (p - plo) / (phi - plo) * (hi - lo)
        return xs, rs, s_

    for p in pressures:
        if p >= on.p:
            xs, rs, ss = state_at(p) if p > on.p else (0.0, 0.0, on.lam0)
            states.append(InflationState(p, float(xs), float(rs), float(ss), float(case.l),
                                         "onset" if p == on.p else "contact"))
    xe, re, se = state_at(p_end)
    keep = X < xe - 1e-9 * hx
    lm = RigidLockedMap(case, settings, np.append(X[keep], xe), np.append(R[keep], re),
                        np.append(S[keep], se))
    lm.check_admissible()
    return AdhesiveInflation(case, settings, on.p, on.lam0, p_end, lm,
                             np.append(P[keep], p_end), states)


# ----------------------------------------------------------------------------------------------
# fixed locked zone: deflation and peeling; the energy release rate


def edge_G(alpha, x_star, rho_star, lam1_minus, lam1_plus, th_plus):
    """Closed-form energy release rate at a rigid no-slip edge (module docstring), and the edge
    quantities: returns ``(G, EdgeState)``."""
    lam2 = rho_star / x_star
    wm = float(strain_energy(lam1_minus, lam2, alpha))
    wp = float(strain_energy(lam1_plus, lam2, alpha))
    W1p = float(dw_dlam1(lam1_plus, lam2, alpha))
    t1p = W1p / lam2
    G = (wm - wp) / (lam1_minus * lam2) + t1p * (lam1_plus / lam1_minus - math.cos(th_plus))
    V = x_star * W1p * math.sin(th_plus)
    return G, EdgeState(x_star, rho_star, lam2, lam1_minus, lam1_plus, th_plus, wm, wp, t1p, V,
                        -t1p * math.sin(th_plus))


def winkler_edge_limit(alpha, edge: EdgeState, G: float):
    """The ``k -> inf`` limit of the Winkler edge of a fixed-zone state (module docstring,
    "The Winkler edge layer"): ``(th_minus, lam1_minus, G_winkler)``, from ``V`` continuity
    ``x W1(r'/cos th^-, lam2) sin th^- = V^+`` and ``G_winkler = G cos th^-``."""
    x, lam2, rp, V = edge.x_star, edge.lam2, edge.lam1_minus, edge.V_plus
    f = lambda t: x * float(dw_dlam1(rp / math.cos(t), lam2, alpha)) * math.sin(t) - V
    lo, hi = (-0.5 * math.pi + 1e-9, 0.0) if V < 0 else (0.0, 0.5 * math.pi - 1e-9)
    if V == 0.0:
        return 0.0, rp, G
    for _ in range(200):  # bisection: f increases with t wherever the meridian is in tension
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    th = 0.5 * (lo + hi)
    return th, rp / math.cos(th), G * math.cos(th)


def _fixed_fun(lm, n, xe, re, p):
    case = lm.case

    def fun(z):
        r = _shoot_from(case, n, xe, re, z[0], z[1], p)
        return r[0], np.array([r[1] - 1.0, r[2]])
    return fun


def fixed_zone_state(locked_map: RigidLockedMap, p, guess, x_edge=None) -> FixedZoneState:
    """Equilibrium at pressure ``p`` with the locked zone ``[0, x_edge]`` (default: all of it).

    ``guess = (lam1^+, th^+)`` (the end of inflation: ``(s_end, 0)``).
    """
    lm = locked_map
    case = lm.case
    n, _, tol, mi = _num(lm.settings)
    xe = lm.x_end if x_edge is None else float(x_edge)
    if not 0.0 < xe <= lm.x_end * (1 + 1e-12):
        raise ValueError(f"x_edge={xe} outside the locked zone (0, {lm.x_end}]")
    re, sm = float(lm(xe)[0]), float(lm.slope(xe)[0])
    z, it, res = _newton(_fixed_fun(lm, n, xe, re, p), guess, tol, mi,
                         f"fixed-zone state p={p:.6g} x*={xe:.6g}", case,
                         lower=np.array([1e-6, -0.5 * math.pi + 1e-9]),
                         upper=np.array([np.inf, 0.5 * math.pi - 1e-9]))
    lam1p, thp = float(z[0]), float(z[1])
    r = _shoot_from(case, n, xe, re, lam1p, thp, p)
    Pi = lm.energy(0.0, xe) + r[3]
    G, edge = edge_G(case.alpha, xe, re, sm, lam1p, thp)
    return FixedZoneState(float(p), xe, re, lam1p, thp, float(case.l), float(Pi), G, edge, it,
                          res)


def _pi_free(lm, xe, p, guess):
    n, _, tol, mi = _num(lm.settings)
    re = float(lm(xe)[0])
    z, _, _ = _newton(_fixed_fun(lm, n, xe, re, p), guess, tol, mi,
                      f"peel state p={p:.6g} x*={xe:.6g}", lm.case)
    return _shoot_from(lm.case, n, xe, re, z[0], z[1], p)[3], z


def G_energy(locked_map: RigidLockedMap, state: FixedZoneState, d=None, levels=3):
    """Eq. 25 by energy differences: peel ``state`` by ``dx* = d, d/2, ...`` (``levels``
    halvings), one-sided quotients ``(Pi(x*) - Pi(x* - dx)) / (rho* lam1^- dx)``, Richardson in
    powers of ``dx``. Returns ``(G, raw quotients)``."""
    lm = locked_map
    xe, p = state.x_star, state.p
    if d is None:
        d = 0.25 / (lm.case.beta * _num(lm.settings)[0])
    _, _, _, Pi_free_e = _shoot_from(lm.case, _num(lm.settings)[0], xe, state.rho_star,
                                     state.lam1_plus, state.th_plus, p)[:4]
    rho, lam1m = state.rho_star, state.edge.lam1_minus
    raw = []
    guess = np.array([state.lam1_plus, state.th_plus])
    for j in range(levels):
        dx = d / 2**j
        Pf, _ = _pi_free(lm, xe - dx, p, guess)
        dPi = lm.energy(xe - dx, xe) + Pi_free_e - Pf
        raw.append(dPi / (rho * lam1m * dx))
    table = list(raw)
    for order in range(1, len(table)):
        fac = 2.0 ** order
        table = [(fac * table[i + 1] - table[i]) / (fac - 1.0) for i in range(len(table) - 1)]
    return float(table[0]), raw


def adhesive_deflation(inflation: AdhesiveInflation, pressures, dp_max=0.1, x_edge=None):
    """Deflation without peeling (or with the zone peeled to ``x_edge``) from the end state of a
    rigid adhesive inflation through ``pressures`` (decreasing): a list of FixedZoneState."""
    lm = inflation.locked_map
    guess = np.array([float(lm.s[-1]), 0.0])
    p_cur = inflation.p_end
    out = []
    for p in sorted((float(q) for q in pressures), reverse=True):
        if p > inflation.p_end:
            raise ValueError("deflation pressures must be <= the inflation's end pressure")
        nsub = max(1, int(math.ceil((p_cur - p) / dp_max - 1e-12)))
        for pp in np.linspace(p_cur, p, nsub + 1)[1:]:
            st = fixed_zone_state(lm, pp, guess)
            guess = np.array([st.lam1_plus, st.th_plus])
        p_cur = p
        if x_edge is not None:
            st = fixed_zone_state(lm, p, guess, x_edge=x_edge)
        out.append(st)
    return out


def free_zone_profile(case, settings, x_star, rho_star, lam1_plus, th_plus, p):
    """Nodes ``(x, rho, eta, lam1, th)`` of the free zone of a contact state, ``(n + 1, 5)``."""
    n = _num(settings)[0]
    out = np.zeros((n + 1, 5))
    r = _shoot_from(case, n, x_star, rho_star, lam1_plus, th_plus, p, out)
    if r[0] != OK:
        raise RigidError(f"{_describe(case)}: profile at p={p:.6g}: {_REASON[r[0]]}")
    return out



# ----------------------------------------------------------------------------------------------
# the runs of the public API at k = inf (runs.contact_onset / inflate / deflate / peel_sweep
# dispatch here; runs._steps_dataset and runs._dataset build the datasets, same schema)
#
# Profiles are on the material grid x_i = i/(beta n) of every run dataset: the flat zone
# x_i <= x* from its closed form (frictionless: rho = lam0 x; adhesive: rho = r(x)), the free zone
# integrated from the edge state through the grid nodes above x* (the states themselves are
# solved on n uniform cells of [x*, 1/beta], so the grid profile meets the clamp to the RK4 error
# of that grid, not to the residual). sigma = -p on the zone (the distributed reaction, q = 0);
# the edge line force is the declared variable ``edge_line_force``.


class RunStep(NamedTuple):
    """One state of a rigid run, with the fields of ``runs.Step``."""

    kind: Kind
    p: float
    t0: float
    lam0: float
    iterations: int
    residual: float
    profile: Profile


class RigidRun(NamedTuple):
    """What :mod:`membrane_contact.runs` turns into a dataset."""

    case: object
    steps: list
    attrs: dict
    locked_map: object  # RigidLockedMap or None
    extra: dict         # further per-step variables (edge_line_force)


def _grid(case, settings) -> np.ndarray:
    n = _num(settings)[0]
    return np.arange(n + 1, dtype=float) / (case.beta * n)


def _profile(case, settings, p, t0, x_star=0.0, flat=None, edge=None, lam0=None):
    """A state on the material grid. Free: ``lam0`` and ``t0`` (pole series at ``x0``).
    Contact: ``flat(x) -> (rho, lam1)`` on ``[0, x*]`` and ``edge = (rho*, lam1+, th+)``."""
    x = _grid(case, settings)
    n, x0f = _num(settings)[:2]
    rho, eta, lam1, th = (np.zeros_like(x) for _ in range(4))
    if x_star <= 0.0 and p == 0.0:  # the flat (pre-stretched) start
        lam = np.full_like(x, case.beta)
        t1, t2 = stress_resultants.py_func(lam, lam, case.alpha)
        return Profile(x, case.beta * x, np.zeros_like(x), lam, lam.copy(), np.zeros_like(x),
                       t1, t2, np.zeros_like(x), 0.0, 0.0, 0.0)
    if x_star <= 0.0:
        x0 = x0f / (case.beta * n)
        r0, e0, l0, th0 = pole_series(x0, lam0, t0, p, case.alpha)
        xa, start, above = x0, (r0 / x0, e0, l0, th0 / x0), np.arange(1, n + 1)
        rho[0], eta[0], lam1[0] = 0.0, t0, lam0
    else:
        above = np.flatnonzero(x > x_star * (1.0 + 1e-14))
        on = np.setdiff1d(np.arange(n + 1), above)
        rho[on], lam1[on] = flat(x[on])
        eta[on] = case.l
        rs, l1, tp = edge
        xa, start = x_star, (rs / x_star, case.l, l1, tp / x_star)
    out = np.zeros((len(above) + 1, 5))
    st = shoot_nodes(xa, x[above], *start, p, case.alpha, out)[0]
    if st != OK:
        raise RigidError(f"{_describe(case)}: profile at p={p:.6g}: {_REASON[st]}")
    rho[above], eta[above], lam1[above], th[above] = out[1:, 1], out[1:, 2], out[1:, 3], \
        out[1:, 4]
    lam2 = np.empty_like(x)
    lam2[1:] = rho[1:] / x[1:]
    lam2[0] = lam1[0]
    t1, t2 = stress_resultants.py_func(lam1, lam2, case.alpha)
    sigma = np.zeros_like(x)
    if x_star > 0.0:
        sigma[x <= x_star * (1.0 + 1e-14)] = -p
        return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, x_star, float(edge[0]),
                       case.l)
    return Profile(x, rho, eta, lam1, lam2, th, t1, t2, sigma, 0.0, 0.0, 0.0)


def _residual(case, settings, p, xs, rs, l1, tp):
    """Max-norm of the clamp residual of a contact state on its solve grid."""
    r = _shoot_from(case, _num(settings)[0], xs, rs, l1, tp, p)
    return max(abs(r[1] - 1.0), abs(r[2]))


def _locked_flat(lm):
    def flat(x):
        x = np.asarray(x, dtype=float)
        return lm(x), lm.slope(x)
    return flat


def _free_path(case, settings, pressures, p_end, path_step):
    """Free states from the flat start, in pole height ``t0`` up to ``l`` (the onset), through
    the listed pressures below the onset; stops at ``p_end`` if the path reaches it first.

    Returns ``(steps, onset FreeState or None)``."""
    flat = free_state(case, settings, p=0.0)
    steps = [RunStep(Kind.LISTED if 0.0 in pressures else Kind.FLAT, 0.0, 0.0, flat.lam0, 0, 0.0,
                     _profile(case, settings, 0.0, 0.0, lam0=flat.lam0))]
    todo = sorted(q for q in pressures if q > 0.0)
    m = max(2, int(math.ceil(1.0 / path_step)))
    prev = flat
    for j in range(1, m + 1):
        t0 = case.l * j / m
        cur = free_state(case, settings, t0=t0, guess=None if j == 1 else (prev.lam0, prev.p))
        for q in [q for q in todo + [p_end] if prev.p < q <= cur.p]:
            f = (q - prev.p) / (cur.p - prev.p)
            fs = free_state(case, settings, p=q, guess=(prev.lam0 + f * (cur.lam0 - prev.lam0),
                                                        prev.t0 + f * (cur.t0 - prev.t0)))
            listed = q in todo
            steps.append(RunStep(Kind.LISTED if listed else Kind.PATH, q, fs.t0, fs.lam0,
                                 fs.iterations, fs.residual,
                                 _profile(case, settings, q, fs.t0, lam0=fs.lam0)))
            if listed:
                todo.remove(q)
            if q == p_end:
                return steps, None
        steps.append(RunStep(Kind.ONSET if j == m else Kind.PATH, cur.p, cur.t0, cur.lam0,
                             cur.iterations, cur.residual,
                             _profile(case, settings, cur.p, cur.t0, lam0=cur.lam0)))
        prev = cur
    return steps, prev


def inflation_run(case, settings, pressures, p_end=None) -> RigidRun:
    """Rigid inflation (``contact`` frictionless or adhesive): the free path to the onset, then
    the contact path in the edge ``x*`` (frictionless: :func:`frictionless_state`; adhesive: the
    history march of :func:`adhesive_inflation`, whose nodes are the path states)."""
    pressures = sorted(float(p) for p in pressures)
    p_end = float(max(pressures) if p_end is None else max(p_end, max(pressures, default=0.0)))
    path_step = float(getattr(settings, "path_step", 0.02))
    n, _, tol, mi = _num(settings)
    xb = 1.0 / case.beta
    steps, on = _free_path(case, settings, pressures, p_end, path_step)
    attrs = dict(p_onset=on.p if on else -1.0, listed_pressures=pressures, p_end=p_end,
                 substrate="rigid (k = inf): flat zone eta = l; sigma = -p on the zone, the edge "
                           "line force in edge_line_force (rigid.py)")
    lm = None
    if case.contact == "adhesive":
        if on is None:
            raise RigidError(f"{_describe(case)}: adhesive run ends at p={p_end} before contact "
                             f"onset")
        inf = adhesive_inflation(case, settings, pressures, p_end)
        lm = inf.locked_map
        flat = _locked_flat(lm)
        rows = [(x, r, s, p, Kind.PATH, 0) for x, r, s, p in
                zip(lm.x[1:-1], lm.r[1:-1], lm.s[1:-1], inf.nodes_p[1:-1])]
        rows += [(st.x_star, st.rho_star, st.s, st.p, Kind.LISTED, 1) for st in inf.states
                 if st.kind == "contact" and st.p < p_end]
        end_kind = Kind.LISTED if p_end in pressures else Kind.PATH
        rows.sort(key=lambda r: (r[0], r[5]))
        rows.append((lm.x_end, float(lm.r[-1]), float(lm.s[-1]), p_end, end_kind, 1))
        for xs, rs, ss, p, kind, _ in rows:
            steps.append(RunStep(kind, p, case.l, inf.lam0_onset, 0,
                                 _residual(case, settings, p, xs, rs, ss, 0.0),
                                 _profile(case, settings, p, case.l, xs, flat, (rs, ss, 0.0))))
    elif on is not None:
        todo = [q for q in pressures if q > on.p]
        prev = (on.lam0, on.p, 0.0)  # (lam0, p, x*)
        dx = path_step * xb
        j = 0
        while True:
            j += 1
            xs = j * dx
            if xs >= xb:
                raise RigidError(f"{_describe(case)}: frictionless: the contact zone reached the "
                                 f"clamp before p={p_end:.6g}")
            z, it, res = _newton(lambda z: _fric_at(case, n, xs, z), prev[:2], tol, mi,
                                 f"frictionless state x*={xs:.6g}", case)
            cur = (float(z[0]), float(z[1]), xs)
            done = False
            for q in [q for q in todo + [p_end] if prev[1] < q <= cur[1]]:
                f = (q - prev[1]) / (cur[1] - prev[1])
                fs = frictionless_state(case, settings, q, guess=(
                    prev[0] + f * (cur[0] - prev[0]), prev[2] + f * (cur[2] - prev[2])))
                listed = q in todo
                steps.append(_fric_step(case, settings, fs, Kind.LISTED if listed else Kind.PATH))
                if listed:
                    todo.remove(q)
                done = done or q == p_end
            if done:
                break
            steps.append(_fric_step(case, settings, FrictionlessState(
                cur[1], cur[0], xs, cur[0] * xs, case.l, -cur[1], 0.0, it, res), Kind.PATH))
            prev = cur
    extra = {"edge_line_force": np.zeros(len(steps))}
    return RigidRun(case, steps, attrs, lm, extra)


def _fric_at(case, n, xs, z):
    r = _shoot_from(case, n, xs, z[0] * xs, z[0], 0.0, z[1])
    return r[0], np.array([r[1] - 1.0, r[2]])


def _fric_step(case, settings, fs, kind):
    lam0 = fs.lam0
    prof = _profile(case, settings, fs.p, case.l, fs.x_star,
                    lambda x: (lam0 * x, np.full_like(x, lam0)), (fs.rho_star, lam0, 0.0))
    return RunStep(kind, fs.p, case.l, lam0, fs.iterations, fs.residual, prof)


def parent_of(inflation, settings, stage, name=None):
    """``(case, locked map)`` of the rigid adhesive ``inflation`` dataset a deflation or peel
    run starts from (its stored nodes, :meth:`RigidLockedMap.from_dataset`)."""
    from .types import Case

    if inflation.attrs.get("contact") != "adhesive" or inflation.attrs.get("stage") != "inflation":
        raise ValueError(f"{stage} needs an adhesive inflation dataset")
    if _num(settings)[0] != int(inflation.attrs["n_grid"]):
        raise ValueError(f"{stage} must use the inflation's grid (solver.n)")
    case = Case.from_attrs(inflation.attrs, name)
    return case, RigidLockedMap.from_dataset(inflation, case, settings)


def _fixed_step(case, settings, lm, st, kind):
    return RunStep(kind, st.p, case.l, float(lm.s[0]), st.iterations, st.residual,
                   _profile(case, settings, st.p, case.l, st.x_star, _locked_flat(lm),
                            (st.rho_star, st.lam1_plus, st.th_plus)))


def deflation_run(inflation, settings, pressures, p_start, dp_max=0.1, peel_dx=None,
                  name=None) -> RigidRun:
    """Rigid deflation of the fixed locked zone (runs.deflate's kinds; ``p_start`` the
    inflation's end pressure and ``pressures`` descending, both checked by runs.deflate): each
    state :func:`fixed_zone_state`; with ``peel_dx`` each listed state is followed by its partner
    peeled to ``x* - peel_dx`` (``Kind.PEELED``)."""
    case, lm = parent_of(inflation, settings, "deflation", name)
    stops = [p_start]
    for q in pressures:
        if q < stops[-1]:
            nsub = max(1, int(math.ceil((stops[-1] - q) / dp_max - 1e-12)))
            stops.extend(np.linspace(stops[-1], q, nsub + 1)[1:].tolist())
    listed = set(pressures)
    guess = np.array([float(lm.s[-1]), 0.0])
    steps, force = [], []
    for i, p in enumerate(stops):
        st = fixed_zone_state(lm, p, guess)
        guess = np.array([st.lam1_plus, st.th_plus])
        kind = Kind.LISTED if (p in listed and i > 0) or (i == 0 and p_start in listed) \
            else Kind.PATH
        steps.append(_fixed_step(case, settings, lm, st, kind))
        force.append(st.edge.line_force)
        if peel_dx and kind == Kind.LISTED:
            xp = lm.x_end - peel_dx
            if xp <= 0.0:
                raise ValueError(f"peel_dx={peel_dx} must be smaller than x*={lm.x_end:.6g}")
            sp = fixed_zone_state(lm, p, guess, x_edge=xp)
            steps.append(_fixed_step(case, settings, lm, sp, Kind.PEELED))
            force.append(sp.edge.line_force)
    t0 = case.l
    attrs = dict(p_onset=float(inflation.attrs["p_onset"]), listed_pressures=pressures,
                 p_start=p_start, parent_run=str(inflation.attrs["run"]),
                 parent_state=f"p={p_start} t0={t0:.12g} x_star={lm.x_end:.12g}",
                 parent_git_commit=str(inflation.attrs["git_commit"]),
                 peel_dx=float(peel_dx or 0.0),
                 substrate=str(inflation.attrs.get("substrate", "rigid (k = inf)")))
    return RigidRun(case, steps, attrs, lm, {"edge_line_force": np.array(force)})


def inflation_extent(lm, p, p_onset, x_path, p_path):
    """Material contact extent ``x*`` the adhesive inflation reaches at ``p`` (0 below onset):
    the root of ``p(x*)`` of :func:`inflation_slope` along the locked map, from the run's path."""
    if p <= p_onset:
        return 0.0
    if p >= p_path[-1]:
        return lm.x_end
    j = int(np.searchsorted(p_path, p))
    lo, hi = x_path[j - 1], x_path[j]
    plo, phi = p_path[j - 1], p_path[j]
    g = np.array([float(lm.slope(hi)[0]), phi])
    xs = lo + (p - plo) / (phi - plo) * (hi - lo)
    for _ in range(60):  # regula falsi (Illinois) on the bracket of the path
        s_, p_ = inflation_slope(lm.case, lm.settings, xs, float(lm(xs)[0]), g)
        g = np.array([s_, p_])
        if abs(p_ - p) <= 1e-13 * max(1.0, abs(p)):
            break
        if p_ < p:
            lo, plo = xs, p_
        else:
            hi, phi = xs, p_
        xs = lo + (p - plo) / (phi - plo) * (hi - lo)
    return float(xs)


def _pull_off(lm, p, xs, states, G):
    """Interior minimum of ``G`` over the extents (bounded scalar minimisation between the
    neighbours of the discrete minimum): ``(x*, G)`` or None."""
    from scipy.optimize import minimize_scalar

    i = int(np.argmin(G))
    if not 0 < i < len(xs) - 1:
        return None
    z = {"g": (states[i].lam1_plus, states[i].th_plus)}

    def g_of(xe):
        st = fixed_zone_state(lm, p, z["g"], x_edge=xe)
        z["g"] = (st.lam1_plus, st.th_plus)
        return st.G

    lo, hi = sorted((xs[i - 1], xs[i + 1]))
    opt = minimize_scalar(g_of, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
    return float(opt.x), float(opt.fun)


def fd_step(lm, xe) -> float:
    """First peel step ``dx*`` of :func:`G_energy` at ``xe``: a quarter of the march step, kept
    inside the locked-map piece of ``xe`` (the energy is smooth within a piece; across a node its
    second derivative jumps, which would spoil the Richardson table)."""
    h = lm.h
    below = lm.x[lm.x < xe * (1.0 - 1e-12)]
    room = xe - (below[-1] if below.size else 0.0)
    return min(0.25 * h, 0.45 * room, 0.1 * xe)


def peel_run(inflation, settings, pressures, n_extent=40, x_min_frac=0.02, dp_max=0.1,
             name=None, log=None):
    """Rigid peel sweeps (runs.peel_sweep's arguments): ``G`` by the closed form
    :func:`edge_G` (eq. 25 per deformed contact length ``lam1^- dx*``) and ``G_fd`` by energy
    differences (:func:`G_energy`), the pull-off points. Returns ``(case, data, coords, attrs)``
    for ``runs._dataset`` with ``datasets.PEEL_VARIABLES``."""
    case, lm = parent_of(inflation, settings, "peeling", name)
    p_onset, p_inflate = float(inflation.attrs["p_onset"]), float(inflation.attrs["p_end"])
    pressures = sorted(float(p) for p in pressures)
    if pressures and pressures[-1] > p_inflate:
        raise ValueError(f"peel pressures must be <= the inflation's end pressure {p_inflate}")
    adh = inflation["x_star"].values > 0.0
    p_path = np.concatenate([[p_onset], inflation["p"].values[adh]])
    x_path = np.concatenate([[0.0], inflation["x_star"].values[adh]])
    order = np.argsort(p_path, kind="stable")
    p_path, x_path = p_path[order], x_path[order]
    x_end = lm.x_end
    guess = np.array([float(lm.s[-1]), 0.0])
    p_cur = p_inflate
    rows, prow = [], []
    for p in sorted(pressures, reverse=True):
        nsub = max(1, int(math.ceil((p_cur - p) / dp_max - 1e-12)))
        for pp in np.linspace(p_cur, p, nsub + 1)[1:]:
            st = fixed_zone_state(lm, pp, guess)
            guess = np.array([st.lam1_plus, st.th_plus])
        p_cur = p
        x_inf = inflation_extent(lm, p, p_onset, x_path, p_path)
        x_lo = max(x_inf, x_min_frac * x_end)
        g = guess.copy()
        curve = []
        for xe in np.linspace(x_end, x_lo, n_extent):
            st = fixed_zone_state(lm, p, g, x_edge=xe)
            g = np.array([st.lam1_plus, st.th_plus])
            curve.append((float(xe), st, G_energy(lm, st, d=fd_step(lm, xe))[0]))
        G = np.array([c[1].G for c in curve])
        q = _pull_off(lm, p, [c[0] for c in curve], [c[1] for c in curve], G)
        has_q = q is not None
        qx, qG = q if has_q else (0.0, 0.0)
        qrho = float(lm(qx)[0]) if has_q else 0.0
        G_inf = rho_inf = 0.0
        if x_inf > 0.0:
            si = fixed_zone_state(lm, p, (curve[-1][1].lam1_plus, curve[-1][1].th_plus),
                                  x_edge=x_inf)
            G_inf, rho_inf = si.G, si.rho_star
        prow.append((p, qx, qrho, qG, int(has_q), int(p > p_onset), rho_inf, G_inf))
        for xe, st, G_fd in reversed(curve):
            prof = _profile(case, settings, p, case.l, xe, _locked_flat(lm),
                            (st.rho_star, st.lam1_plus, st.th_plus))
            rows.append((p, xe, st.rho_star, st.t0, st.lam1_plus * math.cos(st.th_plus),
                         st.edge.lam1_minus, st.Pi, st.G, G_fd, st.edge.line_force,
                         float(min(prof.t1.min(), prof.t2.min()))))
        if log is not None:
            log(f"[{case.name}] rigid peel p={p}: {len(curve)} extents, x* in [{x_lo:.4f}, "
                f"{x_end:.4f}], min G={G.min():.4g}"
                + (f", pull-off rho*={qrho:.4f} G={qG:.4g}" if has_q else ""))
    from . import datasets

    data, coords = datasets.peel_columns(rows, prow, (
        "p", "x_star", "rho_star", "t0", "s_plus", "lam1_contact", "Pi", "G", "G_fd",
        "edge_line_force", "t_min"))
    a = inflation.attrs
    from dataclasses import replace
    case = replace(case, name=name or f"{a['run']}_peel")
    d0 = 0.25 / (case.beta * _num(settings)[0])
    attrs = dict(p_onset=p_onset, p_inflate=p_inflate, parent_run=str(a["run"]),
                 parent_git_commit=str(a["git_commit"]), n_extent=n_extent,
                 G_fd_dx=f"rigid.G_energy: dx* = {d0:.6g}, /2, /4 with Richardson",
                 G_definition="eq. 25 per deformed contact area: dPi/dx* / (rho* lam1^- ); "
                              "rigid closed form rigid.edge_G (a stiff Winkler G tends to "
                              "G cos(th^-), README 'The rigid substrate (k = inf)')",
                 substrate=str(a.get("substrate", "rigid (k = inf)")))
    return case, data, coords, attrs
