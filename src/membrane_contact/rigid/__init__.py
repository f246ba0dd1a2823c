r"""The rigid substrate as an exact model (``k = inf``): frictionless and adhesive contact.

``Case(k=math.inf)`` (``k: .inf`` in the configuration) is a rigid flat substrate at height ``l``:
``eta = l`` on the contact zone ``[0, x*]``; the substrate supplies whatever normal reaction (and,
with no slip, tangential traction) equilibrium asks and stores no energy; the pole height is
``t0 = l`` in every contact state and ``sigma = -p`` on the zone (docs/physics.md, 'Rigid
substrate'). The free membrane up to the onset is the same at any ``k``: the free path of
:mod:`membrane_contact.continuation` (:func:`onset_state` is its onset). Here only the contact
states:

:mod:`.free_zone`
    the free zone of a contact state shot from its edge, the Newton of a state, its profile;
:mod:`.path`
    frictionless contact, ``rho = lam0 x`` on the zone: :class:`RigidFrictionlessPath`, the path
    model of the one continuation (docs/physics.md, 'Rigid frictionless contact');
:mod:`.march`
    adhesive inflation, the history ODE ``dr/dx* = s(x*, r)`` and its locked map, and
    :func:`inflation_run`, this substrate's contact march (docs/physics.md, 'Rigid adhesive
    contact');
:mod:`.held`
    deflation and peeling with the zone held: :class:`RigidLockedZone`, the locked-zone model of
    :mod:`membrane_contact.fixed_zone`, and the closed-form :func:`edge_G` (docs/physics.md,
    'Rigid edge conditions', 'G on a rigid substrate').

Why a run stops: docs/physics.md, 'Physical stops and reason codes' (``pressure_maximum``,
``compressive_stress``, ``meridian_axis`` for a stretch at the axis, a fold of the held edge or
the free part rising above the plane, ``contact_at_edge``). A state that fails numerically is
retried at half the step down to :data:`~membrane_contact.fixed_zone.STEP_FLOOR` of the run's
scale; only there does the run stop, with the physical reason of its last converged state or the
numerical error. The datasets have the schema of every run (README, "The rigid substrate
(k = inf)").
"""
from __future__ import annotations

from ..continuation import onset_state
from .free_zone import EDGE_GRADE, RigidError, free_zone_profile
from .held import (EdgeState, FixedZoneState, RigidLockedZone, edge_G, edge_slope,
                   fixed_zone_state, winkler_edge_limit)
from .march import (AdhesiveInflation, InflationState, RigidLockedMap, adhesive_inflation,
                    edge_at_pressure, inflation_run)
from .path import FrictionlessState, RigidFrictionlessPath, frictionless_path, frictionless_state

__all__ = [
    "RigidError", "FrictionlessState", "EdgeState", "FixedZoneState", "InflationState",
    "RigidLockedMap", "AdhesiveInflation", "RigidFrictionlessPath", "RigidLockedZone",
    "onset_state", "frictionless_state", "frictionless_path", "adhesive_inflation",
    "fixed_zone_state", "edge_G", "winkler_edge_limit", "free_zone_profile", "edge_at_pressure",
    "edge_slope", "inflation_run", "EDGE_GRADE",
]
