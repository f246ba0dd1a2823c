"""Shared types of the solver: the case, the numerical settings, a state, its kind, status codes.

No numba and no numerics here: every solver module imports this one, and light modules
(:mod:`membrane_contact.datasets`, the figures) can read the state kinds without the solver.

State kinds (the ``kind`` variable of a run dataset) are :class:`Kind`; the status codes the
compiled kernels return are the integers :data:`OK` ... :data:`NO_BRACKET` (plain ``int``
constants, which numba folds into the kernels), each with a message in :data:`STATUS_MESSAGES`.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from enum import IntEnum
from typing import NamedTuple

import numpy as np


class SolveError(RuntimeError):
    """An equilibrium solve failed or a run stopped; the message names the case and the load step.

    ``reason`` is one of the physical reason codes of :data:`REASONS` when the run stopped for a
    physical reason (``err.reason``; the message then starts with ``REASONS[reason]``). Inside
    the solver a numerical failure has ``reason = None`` (the continuation retries it with a
    shorter step); one that leaves the public API (:mod:`membrane_contact.runs`) carries a
    numerical code of :data:`LIMITS` or a request code of :data:`REQUESTS` instead
    (:func:`coded`; ``err.physical`` tells the kinds apart). ``limit``: the numerical code a
    raise site names for its failure (else None: :data:`NUM_CONVERGENCE`). ``partial``: where a
    run of several parts stopped after some of them (``peel_sweep``: the pressures completed),
    their dataset; else None.
    """

    def __init__(self, message: str, reason: str | None = None, limit: str | None = None):
        if reason is not None and reason not in CODES:
            raise ValueError(f"unknown reason code {reason!r}; one of {sorted(CODES)}")
        if limit is not None and limit not in LIMITS:
            raise ValueError(f"unknown numerical limit {limit!r}; one of {sorted(LIMITS)}")
        super().__init__(message)
        self.reason = reason
        self.limit = limit
        self.partial = None

    @property
    def physical(self) -> bool:
        """The run stopped for a physical reason (:data:`REASONS`)."""
        return self.reason in REASONS


def stop(reason: str, where: str, detail: str) -> SolveError:
    """A :class:`SolveError` for a run that stops for the physical ``reason`` (or a request
    code, :data:`REQUESTS`): ``"<where>: <message of the reason>: <detail>"``."""
    return SolveError(f"{where}: {CODES[reason]}: {detail}", reason)


# ----------------------------------------------------------------------------------------------
# physical reasons a run stops (SolveError.reason). Every run in the box (README, "Robustness")
# converges or stops with one of these; tests/test_robustness.py checks the codes.

PRESSURE_MAXIMUM = "pressure_maximum"  #: a listed pressure lies beyond the path's maximum
COMPRESSIVE = "compressive_stress"  #: a principal stress turned compressive (wrinkling)
AXIS = "meridian_axis"  #: the meridian reaches the axis or folds back (lam <= 0, rho -> 0)
CLAMPED_EDGE = "contact_at_edge"  #: the contact zone reached the clamped edge

REASONS = {
    PRESSURE_MAXIMUM: "pressure beyond the maximum of the load path",
    COMPRESSIVE: "a principal stress turned compressive: membrane theory stops, the sheet would "
                 "wrinkle",
    AXIS: "the meridian reaches the axis or folds back",
    CLAMPED_EDGE: "the contact zone reached the clamped edge",
}

# numerical limits (SolveError.reason of a numerical failure leaving the public API; the
# message ends with the remedy). Distinct from the physical reasons: the physics would go on.
NUM_CONVERGENCE = "numerical_convergence"  #: no state found at the smallest step
NUM_STIFF = "numerical_stiff_substrate"  #: penetration at round-off on a very stiff substrate
NUM_INTEGRATION = "numerical_integration"  #: a converged state's profile could not be integrated
NUM_SEARCH = "numerical_onset_search"  #: the contact onset not found within the search

LIMITS = {
    NUM_CONVERGENCE: "numerical limit: the root finder found no state (where the run halves "
                     "its steps: at the smallest step); a finer grid (solver.n), more "
                     "iterations (solver.newton_max_iter) or a shorter step (solver.path_step) "
                     "may go on",
    NUM_STIFF: "numerical limit: the penetration of the very stiff substrate is at round-off; a "
               "finer grid (solver.n) or the rigid substrate (k: .inf) may go on",
    NUM_INTEGRATION: "numerical limit: the profile of a converged state could not be integrated "
                     "on the grid; a finer grid (solver.n) may go on",
    NUM_SEARCH: "numerical limit: the free path did not reach the substrate within 32 times a "
                "spherical cap's pressure at height l",
}

# requests the run cannot serve (the input, not the physics or the numerics)
NO_CONTACT = "below_onset"  #: an adhesive run whose end pressure is below the contact onset
NOTHING = "nothing_to_trace"  #: an end pressure <= 0

REQUESTS = {
    NO_CONTACT: "the run ends before the contact onset; raise p_end above contact_onset(case)",
    NOTHING: "nothing to trace: the end pressure must be > 0",
}

CODES = {**REASONS, **LIMITS, **REQUESTS}


def coded(err: SolveError) -> SolveError:
    """``err`` as it leaves the public API: a numerical failure (``reason`` None) becomes a
    :class:`SolveError` with its numerical code (``err.limit``, default
    :data:`NUM_CONVERGENCE`) whose message ends with what may go on (unless it names a remedy
    already); a coded error is returned as it is."""
    if err.reason is not None:
        return err
    code = err.limit or NUM_CONVERGENCE
    msg = str(err)
    if "may go on" not in msg:
        msg = f"{msg} [{LIMITS[code]}]"
    out = SolveError(msg, code, code)
    out.partial = err.partial
    out.status = getattr(err, "status", None)
    return out


# ----------------------------------------------------------------------------------------------
# status codes of the compiled kernels (integrator, locked-zone shooting, root finders)

OK = 0  #: converged / integrated to the end
BREAKDOWN = 1  #: the integration broke down (lam1 <= 0, lam2 <= 0, non-finite, meridian turns back)
NO_STOP = 2  #: paper method: lam2 = beta not reached before the end of the extended grid
NOT_CONVERGED = 3  #: a root finder used its iterations or could not lower the residual
NO_BRACKET = 4  #: a bisection found no sign change, or its end point is not a solution

STATUS_MESSAGES = {
    OK: "converged",
    BREAKDOWN: "integration breakdown (lam1 <= 0, lam2 <= 0 or a non-finite state)",
    NO_STOP: "lam2 = beta not reached on the extended grid (paper method)",
    NOT_CONVERGED: "no convergence within the iteration limit",
    NO_BRACKET: "no bracket with a sign change, or the bisection end point is not a solution",
}


def status_message(status: int) -> str:
    """The message of a kernel status code."""
    return STATUS_MESSAGES.get(int(status), f"unknown status {status}")


class Kind(IntEnum):
    """Kind of a state of a run (dataset variable ``kind``)."""

    PATH = 0  #: a step of the load path
    LISTED = 1  #: the state at a listed pressure
    ONSET = 2  #: contact onset (pole at eta = l)
    FLAT = 3  #: the flat (pre-stretched) start
    PEELED = 4  #: a listed deflation state peeled by peel_dx (Fig. 2)


KIND_NAMES = {int(k): k.name.lower() for k in Kind}


# ----------------------------------------------------------------------------------------------
# case and settings


@dataclass(frozen=True)
class Case:
    """Physical parameters of one run (non-dimensional, eq. 14)."""

    alpha: float
    beta: float
    k: float
    l: float
    contact: str = "none"
    name: str = "case"

    def __post_init__(self):
        # one numba specialisation for all cases: YAML integers (beta: 1) become floats
        for f in ("alpha", "beta", "k", "l"):
            object.__setattr__(self, f, float(getattr(self, f)))

    def describe(self) -> str:
        return (f"{self.name} (contact={self.contact}, alpha={self.alpha}, beta={self.beta}, "
                f"k={self.k}, l={self.l})")

    @classmethod
    def from_attrs(cls, attrs, name: str | None = None) -> "Case":
        """The case stored in a run dataset's attributes (``name`` defaults to its run)."""
        return cls(float(attrs["alpha"]), float(attrs["beta"]), float(attrs["k"]),
                   float(attrs["l"]), str(attrs["contact"]), name or str(attrs["run"]))


#: settings of earlier versions -> the settings that replaced them, with what each measures
RENAMED_SETTINGS = {
    "tol": (("residual_tol", "fast: residual max-norm"),
            ("bracket_rtol", "paper: relative bracket width"),
            ("pressure_rtol", "paper: landing on a pressure")),
    "max_iter": (("newton_max_iter", "fast: Newton iterations"),
                 ("max_halvings", "paper: halvings per bisection, was 4 * max_iter")),
}


def renamed(old: str, prefix: str = "") -> str:
    """``"<prefix>new (meaning), ..."`` for the renamed setting ``old``."""
    parts = [f"{prefix}{new} ({what})" for new, what in RENAMED_SETTINGS[old]]
    return ", ".join(parts[:-1]) + " and " + parts[-1]


@dataclass(frozen=True)
class Settings:
    """Numerical settings (config section ``solver``; schema: workflow/schemas/config.schema.yaml).

    method : ``fast`` (Newton-Broyden shooting) or ``paper`` (nested bisection, secs. 3.1-3.3).
    n : intervals of the uniform material grid on ``[0, 1/beta]`` (RK4 steps; output grid).
    x0_frac : pole start ``x0 = x0_frac / (beta n)`` (a fraction of the first cell).
    residual_tol : fast: a state is converged when the max-norm of its edge residual is below.
    newton_max_iter : fast: Newton-Broyden iterations per state.
    bracket_rtol : paper: a bisection stops when its bracket is narrower than ``bracket_rtol``
        relative to its unknown (``|x|``; the locked-zone unknowns ``q0``, ``s``, ``t0``, which
        may pass through 0: ``max(1, |x|)``).
    pressure_rtol : paper: a state is on a listed pressure ``p`` when ``|p_state - p| <=
        pressure_rtol * p`` (the bisection on ``t0`` or ``x*`` that lands on it).
    max_halvings : paper: cap on the halvings of one bisection (each level of the nesting).
    lock_points : adhesive contact: nodes of the backward stencil of the locked map's slope
        (order of the history scheme in the edge advance; 1 = one strip locked per step).
    path_step : largest continuation step of a free/frictionless path in the scaled plane
        ``(t0/l, p/p_end)`` (continuation.trace_inflation); sets the sampling density of a path.
    """

    method: str = "fast"
    n: int = 100
    x0_frac: float = 1e-2
    residual_tol: float = 1e-12
    newton_max_iter: int = 40
    bracket_rtol: float = 1e-12
    pressure_rtol: float = 1e-12
    max_halvings: int = 160
    lock_points: int = 4
    path_step: float = 0.02

    def __post_init__(self):
        for f in ("n", "newton_max_iter", "max_halvings", "lock_points"):
            object.__setattr__(self, f, int(getattr(self, f)))
        for f in ("x0_frac", "residual_tol", "bracket_rtol", "pressure_rtol", "path_step"):
            object.__setattr__(self, f, float(getattr(self, f)))
        if self.method not in ("fast", "paper"):
            raise ValueError(f"solver.method {self.method!r} not in ['fast', 'paper']")
        # the pole series is truncated at O(x0^4): its error grows as x0^3.75 (1e-9 at 0.5)
        if not 0.0 < self.x0_frac <= 0.5:
            raise ValueError(f"solver.x0_frac = {self.x0_frac}: must be in (0, 0.5]")
        if self.lock_points not in (1, 2, 3, 4):
            raise ValueError(f"solver.lock_points = {self.lock_points}: must be 1, 2, 3 or 4")

    def as_attrs(self) -> dict:
        """The settings as dataset attributes (``n`` is stored as ``n_grid``)."""
        a = {f.name: getattr(self, f.name) for f in fields(self)}
        a["n_grid"] = a.pop("n")
        return a


def _settings_init_guard(init):
    def __init__(self, *args, **kwargs):
        for old in RENAMED_SETTINGS.keys() & kwargs.keys():
            raise TypeError(f"Settings({old}=...): renamed to {renamed(old)}")
        init(self, *args, **kwargs)

    __init__.__doc__ = init.__doc__
    return __init__


Settings.__init__ = _settings_init_guard(Settings.__init__)


@dataclass
class Profile:
    """One equilibrium on the material grid (``MembraneSolver.profile``,
    ``AdhesiveSolver.profile``). Arrays have shape ``(n + 1,)``."""

    x: np.ndarray
    rho: np.ndarray
    eta: np.ndarray
    lam1: np.ndarray
    lam2: np.ndarray
    th: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    sigma: np.ndarray
    x_star: float
    rho_star: float
    eta_star: float = 0.0  # eta(x*) (0 before contact)


class ContactRun(NamedTuple):
    """The contact part of an inflation after its free path (the model's ``contact_march``):
    every state (:class:`membrane_contact.fixed_zone.Step`), the run's attributes, the locked
    map of its end state (adhesive contact) and further declared per-step variables."""

    steps: list
    attrs: dict
    locked_map: object = None
    extra: dict | None = None


class State(NamedTuple):
    """One free or frictionless equilibrium, as the solvers return it."""

    lam0: float
    t0: float
    p: float
    status: int  # OK
    iterations: int  # Newton iterations (fast) or outer halvings (paper)
    residual: float  # max-norm of the edge residual (0 for the paper method)
    shots: int = 0  # integrations of the fast solve (benchmarks/bench_core.py)
