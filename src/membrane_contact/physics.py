r"""Physics of an axisymmetric Mooney-Rivlin membrane against a Winkler substrate.

Everything is non-dimensional (Patil, DasGupta & Eriksson 2015, eq. 14): lengths over the stretched
radius ``Rf``, pressure ``p = P Rf / (C1 h)``, substrate stiffness ``k = K Rf^2 / (C1 h)``, stress
resultants ``t_i = T_i / (C1 h)``. Material radius ``x in [0, 1/beta]``, deformed radius
``rho(x)`` and height ``eta(x)``, ``lam1 = sqrt(rho'^2 + eta'^2)``, ``lam2 = rho / x`` (eqs. 1, 11).

What each function evaluates, and where it is derived (docs/physics.md):

* :func:`strain_energy` ``w(lam1, lam2)`` (eq. 2), its derivatives ``W1, W2, W11, W12, W22`` and
  :func:`stress_resultants` ``t1 = W1/lam2``, ``t2 = W2/lam1`` (eq. 3): 'Mooney-Rivlin energy and
  stress resultants'; the small-strain form of ``w``: 'The low-tension regime'.
* :func:`load_q` ``q = p - k (eta - l)`` where the springs act: 'Equilibrium equations'.
* :func:`rhs_free`, the first-order state ``y = (rho, eta, lam1, th)`` that replaces eqs. 15-19
  (the force balances projected on the meridian's tangent and normal): 'The x-form'.
* :func:`pole_series`, the regular start at ``x0`` near the pole: 'The pole start'.

Boundary conditions (eqs. 13, 20-23): ``rho(0) = 0``, ``th(0) = 0``, ``rho(1/beta) = 1`` and
``eta(1/beta) = 0`` ('Boundary conditions and unknowns'). All functions are scalar functions
compiled by numba so that the integrator can call them; they are equally callable from Python.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit

__all__ = [
    "strain_energy",
    "dw_dlam1",
    "dw_dlam2",
    "d2w_dlam1dlam1",
    "d2w_dlam1dlam2",
    "d2w_dlam2dlam2",
    "stress_resultants",
    "load_q",
    "rhs_free",
    "pole_series",
]


SMALL_STRAIN = 1e-3  #: below this strain strain_energy uses the cancellation-free invariants


@njit(cache=True)
def strain_energy(lam1, lam2, alpha):
    """Mooney-Rivlin strain energy ``w`` per ``C1 h`` per reference area (eq. 2).

    ``I1 - 3`` and ``I2 - 3`` are ``O(strain^2)``: computed from the invariants they lose all
    digits below strains of ~1e-8 (and half of them at 1e-4). Where both stretches are within
    :data:`SMALL_STRAIN` of 1 they are computed from ``u = lam1^2 - 1``, ``v = lam2^2 - 1`` in
    the cancellation-free form (docs/physics.md, 'The low-tension regime')::

        I1 - 3 = (u^2 + u v + v^2 + u v (u + v)) / ((1 + u)(1 + v))
        I2 - 3 = (u^2 + u v + v^2 + 2 u v (u + v) + u^2 v^2) / ((1 + u)(1 + v))

    (``lam - 1`` is exact in floating point for stretches near 1), elsewhere as above. The two
    are selected by a 0/1 mask (``m cf + (1 - m) w``: exactly the invariants' value where
    ``m = 0``), so the function takes arrays as well as scalars.
    """
    e1, e2 = lam1 - 1.0, lam2 - 1.0
    u = e1 * (lam1 + 1.0)
    v = e2 * (lam2 + 1.0)
    uv = u * v
    quad = u * u + uv + v * v
    # the denominator (1 + u)(1 + v) as lam1^2 lam2^2: 1 + u cancels to 0 where lam1 -> 0
    cf = (quad + uv * (u + v) + alpha * (quad + 2.0 * uv * (u + v) + uv * uv)) / (
        lam1 * lam1 * lam2 * lam2)
    m = (np.abs(e1) < SMALL_STRAIN) * (np.abs(e2) < SMALL_STRAIN) * 1.0
    i1 = lam1 * lam1 + lam2 * lam2 + 1.0 / (lam1 * lam1 * lam2 * lam2)
    i2 = 1.0 / (lam1 * lam1) + 1.0 / (lam2 * lam2) + lam1 * lam1 * lam2 * lam2
    return m * cf + (1.0 - m) * ((i1 - 3.0) + alpha * (i2 - 3.0))


@njit(cache=True)
def dw_dlam1(lam1, lam2, alpha):
    """``W1 = dw/dlam1``."""
    return 2.0 * lam1 - 2.0 / (lam1**3 * lam2**2) + alpha * (-2.0 / lam1**3 + 2.0 * lam1 * lam2**2)


@njit(cache=True)
def dw_dlam2(lam1, lam2, alpha):
    """``W2 = dw/dlam2``."""
    return 2.0 * lam2 - 2.0 / (lam1**2 * lam2**3) + alpha * (-2.0 / lam2**3 + 2.0 * lam1**2 * lam2)


@njit(cache=True)
def d2w_dlam1dlam1(lam1, lam2, alpha):
    """``W11 = d^2 w / dlam1^2``."""
    return 2.0 + 6.0 / (lam1**4 * lam2**2) + alpha * (6.0 / lam1**4 + 2.0 * lam2**2)


@njit(cache=True)
def d2w_dlam1dlam2(lam1, lam2, alpha):
    """``W12 = d^2 w / dlam1 dlam2``."""
    return 4.0 / (lam1**3 * lam2**3) + 4.0 * alpha * lam1 * lam2


@njit(cache=True)
def d2w_dlam2dlam2(lam1, lam2, alpha):
    """``W22 = d^2 w / dlam2^2``."""
    return 2.0 + 6.0 / (lam1**2 * lam2**4) + alpha * (6.0 / lam2**4 + 2.0 * lam1**2)


@njit(cache=True)
def stress_resultants(lam1, lam2, alpha):
    """Return ``(t1, t2)`` of eq. 3: ``t1 = W1/lam2``, ``t2 = W2/lam1``.

    Equivalently ``t1 = 2 (lam1/lam2 - 1/(lam1^3 lam2^3)) (1 + alpha lam2^2)``.
    """
    return dw_dlam1(lam1, lam2, alpha) / lam2, dw_dlam2(lam1, lam2, alpha) / lam1


@njit(cache=True)
def load_q(p, eta, k, l, spring):
    """Net normal load ``q = p - k (eta - l)`` where the spring acts (``spring = 1``), else ``p``."""
    if spring:
        return p - k * (eta - l)
    return p


@njit(cache=True)
def rhs_free(x, rho, eta, lam1, th, p, alpha, k, l, spring):
    """Right-hand side ``dy/dx`` of the regular state ``y = (rho, eta, lam1, th)``.

    Valid for ``x > 0`` wherever the full (radial and vertical) equations hold: free membrane and
    frictionless contact. ``spring`` selects whether the Winkler term acts on this segment; the
    caller splits the integration where ``eta = l`` instead of switching inside a step.
    Returns ``(drho_dx, deta_dx, dlam1_dx, dth_dx)``.
    """
    lam2 = rho / x
    c = math.cos(th)
    s = math.sin(th)
    w1 = dw_dlam1(lam1, lam2, alpha)
    w2 = dw_dlam2(lam1, lam2, alpha)
    w11 = d2w_dlam1dlam1(lam1, lam2, alpha)
    w12 = d2w_dlam1dlam2(lam1, lam2, alpha)
    q = load_q(p, eta, k, l, spring)
    drho = lam1 * c
    deta = lam1 * s
    dlam1 = (w2 * c - w1 - w12 * (lam1 * c - lam2)) / (x * w11)
    dth = -(w2 * s + q * rho * lam1) / (x * w1)
    return drho, deta, dlam1, dth


@njit(cache=True)
def pole_series(x0, lam0, t0, q0, alpha):
    """State ``(rho, eta, lam1, th)`` at ``x0`` from the pole series (docs/physics.md, 'The pole
    start'): with ``W0, a = W11, b = W12`` at ``(lam0, lam0)``::

        th   = th1 x,             th1 = -q0 lam0^2 / (2 W0)
        rho  = lam0 x + d2 x^3,   d2  = -th1^2 (W0 + (3a - b) lam0) / (16 a)
        lam1 = lam0 + c2 x^2,     c2  = 3 d2 + lam0 th1^2 / 2
        eta  = t0 + b2 x^2,       b2  = lam0 th1 / 2

    ``q0`` is the net normal load at the pole. Truncation errors are ``O(x0^3)`` in ``th`` and
    ``O(x0^4)`` in ``eta`` and ``lam1``.
    """
    w0 = dw_dlam1(lam0, lam0, alpha)
    a = d2w_dlam1dlam1(lam0, lam0, alpha)
    b = d2w_dlam1dlam2(lam0, lam0, alpha)
    th1 = -q0 * lam0 * lam0 / (2.0 * w0)
    d2 = -th1 * th1 * (w0 + (3.0 * a - b) * lam0) / (16.0 * a)
    c2 = 3.0 * d2 + 0.5 * lam0 * th1 * th1
    b2 = 0.5 * lam0 * th1
    x2 = x0 * x0
    return lam0 * x0 + d2 * x2 * x0, t0 + b2 * x2, lam0 + c2 * x2, th1 * x0
