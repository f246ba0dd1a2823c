"""The contact models and the one place that picks one for a case or a dataset.

A contact model is a substrate (none, Winkler of stiffness ``k``, rigid at ``k = inf``) with an
interface (frictionless, adhesive). The stage drivers (:mod:`membrane_contact.fixed_zone`) see a
model only through its interface; this module is where the substrate of a run decides which
model that is.
"""
from __future__ import annotations

import math


def is_rigid(k) -> bool:
    """The rigid substrate: ``k = inf``."""
    return math.isinf(float(k))


def locked_zone_model(inflation, settings, stage: str, name: str | None = None):
    """The locked-zone model (deflation, peeling) of the adhesive ``inflation`` dataset:
    :class:`~membrane_contact.rigid.RigidLockedZone` at ``k = inf``, else
    :class:`~membrane_contact.peel.WinklerLockedZone`; ``stage`` names the run in errors,
    ``name`` its case."""
    if is_rigid(inflation.attrs.get("k", 0.0)):
        from .rigid import RigidLockedZone

        return RigidLockedZone.from_dataset(inflation, settings, stage, name)
    from .peel import WinklerLockedZone

    return WinklerLockedZone(inflation, settings, stage, name)


def contact_march(case):
    """The contact part of the inflation of ``case`` after its free path to the onset,
    ``march(case, settings, onset, steps, pressures, p_end, log) -> ContactRun``, or None where
    one path model traces the whole inflation from the flat state (no contact, or frictionless on
    a Winkler substrate: :class:`membrane_contact.solvers.MembraneSolver`)."""
    if case.contact == "none":
        return None
    if is_rigid(case.k):
        from .rigid import inflation_run

        return inflation_run
    if case.contact == "adhesive":
        from .adhesive import inflation_march

        return inflation_march
    return None
