"""Units in, units out: the one place where measured (SI) values meet the non-dimensional model.

The model (docs/physics.md, 'Notation and units'; eq. 14 of the paper) divides lengths by the
stretched radius ``Rf``, pressures by ``C1 h/Rf`` and the Winkler stiffness by ``C1 h/Rf^2``::

    p = P Rf/(C1 h)        t0 = Z0/Rf        rho* = A/Rf        l = L/Rf
    k = K Rf^2/(C1 h)      w~ = W/(C1 h)

``Z0`` is the measured pole height above the clamp plane, ``A`` the contact radius, ``L`` the
gap (substrate height above the clamp plane). The last line follows from ``G``, an energy per
deformed area divided by ``C1 h`` (datasets.PEEL_VARIABLES): the work of adhesion ``W`` [J/m^2]
is compared with ``G C1 h``. ``C1`` is itself a fitted parameter, so every conversion of a
pressure or a stiffness takes the ``C1`` of the parameter vector being tried; lengths need only
the known geometry.

Column units of a data file are the suffix of the column name (``pressure_kPa``); the factors
to SI are :data:`PRESSURE_UNITS` and :data:`LENGTH_UNITS`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

#: fitted physical parameters: name -> (SI unit, meaning)
PARAMETERS = {
    "C1": ("Pa", "first Mooney-Rivlin constant"),
    "alpha": ("1", "Mooney-Rivlin ratio C2/C1"),
    "beta": ("1", "pre-stretch Rf/R0"),
    "K": ("Pa/m", "Winkler stiffness per unit area (inf: rigid)"),
    "w": ("J/m^2", "work of adhesion"),
}
PARAM_ORDER = tuple(PARAMETERS)

PRESSURE_UNITS = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "mbar": 100.0}
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6}


class Geometry(NamedTuple):
    """The known geometry [m]: clamp radius ``Rf``, unstretched thickness ``h``, gap ``L``."""

    Rf: float
    h: float
    gap: float

    @property
    def l(self) -> float:
        """Non-dimensional substrate height ``L/Rf``."""
        return self.gap / self.Rf


def pressure_scale(C1: float, g: Geometry) -> float:
    """``C1 h/Rf`` [Pa]: the pressure of ``p = 1``."""
    return C1 * g.h / g.Rf


def to_p(P, C1: float, g: Geometry):
    """Pressure [Pa] -> ``p = P Rf/(C1 h)``."""
    return P / pressure_scale(C1, g)


def from_p(p, C1: float, g: Geometry):
    """``p`` -> pressure [Pa]."""
    return p * pressure_scale(C1, g)


def to_k(K: float, C1: float, g: Geometry) -> float:
    """Winkler stiffness [Pa/m] -> ``k = K Rf^2/(C1 h)`` (``inf`` stays ``inf``: rigid)."""
    return math.inf if math.isinf(K) else K * g.Rf ** 2 / (C1 * g.h)


def from_k(k: float, C1: float, g: Geometry) -> float:
    """``k`` -> Winkler stiffness [Pa/m]."""
    return math.inf if math.isinf(k) else k * C1 * g.h / g.Rf ** 2


def to_w(W, C1: float, g: Geometry):
    """Work of adhesion [J/m^2] -> ``W/(C1 h)`` (the scale of ``G``)."""
    return W / (C1 * g.h)


def from_w(w, C1: float, g: Geometry):
    """``W/(C1 h)`` -> work of adhesion [J/m^2]."""
    return w * C1 * g.h


def to_length(Z, g: Geometry):
    """Length [m] -> ``Z/Rf``."""
    return Z / g.Rf


def from_length(z, g: Geometry):
    """``Z/Rf`` -> length [m]."""
    return z * g.Rf


def model_case(params: dict, g: Geometry) -> dict:
    """The non-dimensional case ``(alpha, beta, k, l)`` of physical ``params`` (C1, alpha, beta,
    K; w is not part of the case)."""
    return dict(alpha=float(params["alpha"]), beta=float(params["beta"]),
                k=to_k(float(params["K"]), float(params["C1"]), g), l=g.l)


def unit_factor(column: str, unit: str) -> float:
    """SI factor of ``unit`` for ``column`` (a pressure or a length); KeyError if unknown."""
    table = PRESSURE_UNITS if column.startswith(("pressure", "sigma_pressure")) else LENGTH_UNITS
    return table[unit]
