"""membrane-contact: a Mooney-Rivlin membrane inflated against a Winkler substrate (Patil,
DasGupta & Eriksson 2015), free, frictionless and adhesive contact, deflation and peeling.

The public API (README, "Use the solver from Python")::

    from membrane_contact import Case, Settings, SolveError, contact_onset, inflate, deflate, peel_sweep

Importing the package is light: the names are imported on first use (PEP 562), so the figures
and the archive (which redraws without numba) never import the solver. ``_LAZY`` must stay a
literal dict: :mod:`membrane_contact.sources` reads it to follow ``from membrane_contact import
inflate`` in the workflow's code tracking.

Layout (one concept per module; imports run downwards)::

    types         Case, Settings, SolveError, State, Profile, state kinds, status codes
    physics       strain energy, its derivatives, the pole series (compiled)
    integrator    RK4 in u = x^2 of the free equations, contact-edge events (compiled)
    locked        the locked map and the integration through a locked zone (compiled)
    newton        Newton-Broyden root finders of every state (compiled, ``fast``)
    bisection     the paper's nested bisections (compiled, ``paper``)
    banded        banded Newton of multiple shooting (chord reuse, round-off acceptance)
    layouts       stiffness, the single/multiple shooting rule, segment and sub-step layouts
    ms_free       multiple shooting of free and frictionless states (compiled segments)
    ms_locked     multiple shooting of locked-zone states (compiled segments)
    stiff         single or multiple shooting of each state, the per-solver record
    solvers       MembraneSolver: free and frictionless states
    adhesive      AdhesiveSolver: states with a locked zone
    peel          PeelSolver: energies and G at (p, x*), pull-off points
    continuation  load-path continuation through pressure maxima onto listed pressures
    runs          the run of every stage (the API functions) and the one dataset builder
    collocation   scipy collocation, the independent third method
    collocation_adhesive  the adhesive history by collocation (its own locked map)
    datasets, config, analysis, claims, archive, plotting/, warmup, workflow_io, jit, sources
    fits/         measurements -> constants with intervals (``fit``; its own subpackage)
"""
from importlib import import_module

_LAZY = {
    "Case": "types",
    "Settings": "types",
    "SolveError": "types",
    "Kind": "types",
    "contact_onset": "runs",
    "inflate": "runs",
    "deflate": "runs",
    "peel_sweep": "runs",
    "fit": "fits",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
