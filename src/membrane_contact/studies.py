r"""Parameter studies: sweeps over ``alpha, beta, k, l`` with quantities of interest.

A study (config ``studies.<name>``) names the parameters it sweeps, the values it holds fixed and
the quantities it asks for. Every point of the grid (the product of the swept values) is one
independent computation (:mod:`membrane_contact.quantities`, through the public API); a point that
fails keeps its place, with NaN values, a status and the solver's reason. This module holds the
specification (grid, chunks, validation, the menu of quantities) and the gather into one dataset;
it imports no solver code.

Quantities of interest (:data:`QUANTITIES`)
-------------------------------------------
``onset``
    the contact-onset pressure ``p_onset`` (free inflation until the pole reaches ``eta = l``).
``indentation`` (``p``, ``contacts``)
    at pressure ``p``, for each contact model (frictionless, adhesive): the indentation
    ``t0 - l`` (negative: no contact yet), the contact radius ``rho*`` and the peak contact stress
    (the most compressive ``sigma``, eq. 26); with both models also the excess indentation of
    adhesive over frictionless contact (the claim of the paper's Fig. 6).
``pulloff`` (``p_inflate``, ``p``, ``n_extent``)
    adhesive inflation to ``p_inflate``, deflation to ``p`` and a peel sweep there: the pull-off
    point ``(rho*_q, G_q)``, the interior minimum of ``G(rho*)``, or the note that there is none.
``detachment`` (``w``, ``p_inflate``, ``pressures``, ``n_extent``)
    for a work of adhesion ``w``: the critical deflation pressure ``p_c`` at which the minimum of
    ``G(rho*)`` equals ``w`` (below ``p_c`` peeling needs no work: spontaneous detachment). The
    minimum is tabulated on the ``pressures`` grid and the crossing refined by Brent's method.

Pressures may be absolute or, with ``relative_to: onset``, multiples of each point's onset
pressure (so that one study spans membranes whose onsets differ by a factor of several).

Chunks and reruns
-----------------
Points go to jobs in *chunks* (about ``chunk_size`` points each) so that the per-job start-up does
not dominate. Chunk boundaries are content-defined: walking the points in canonical order, a chunk
ends after a point whose hash is 0 modulo ``h = ceil(chunk_size / 2)`` once it holds at least ``h``
points (and at ``2 chunk_size`` points at the latest), so chunks hold ``chunk_size`` points on
average. Extending a sweep therefore changes only the chunks the new points fall into (and the
next few until the boundaries fall back in step: none, one or two in 98 % of random insertions,
never more than five in 200 such edits, tests/test_studies.py); every other chunk keeps its points, its
id (a digest of its points, quantities and solver settings) and its file, and is not rerun. A study's chunks live
under ``results/studies/<name>/chunks/``, so editing one study never touches another.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from typing import Iterable, Mapping

import numpy as np

SWEEPABLE = ("alpha", "beta", "k", "l")

#: parameter -> (units, long_name), for the coordinates of a study dataset
PARAMETERS = {
    "alpha": ("1", "Mooney-Rivlin ratio C2/C1 (0 neo-Hookean)"),
    "beta": ("1", "pre-stretch Rf/R0"),
    "k": ("1", "substrate stiffness K Rf^2/(C1 h) (inf: rigid)"),
    "l": ("1", "substrate height L/Rf"),
}

#: point status codes and their meaning
STATUS_OK, STATUS_NOTE, STATUS_FAILED = 0, 1, 2
STATUS_MESSAGES = {
    STATUS_OK: "computed",
    STATUS_NOTE: "computed; a quantity does not exist at this point (see reason)",
    STATUS_FAILED: "failed: the solver stopped (see reason); values are NaN",
}

CONTACTS = ("frictionless", "adhesive")

#: quantity -> (description, {variable: long_name}); ``{c}`` expands to each contact model
QUANTITIES: dict[str, tuple[str, dict[str, str]]] = {
    "onset": ("contact-onset pressure", {
        "p_onset": "contact-onset pressure (pole reaches eta = l)"}),
    "indentation": ("indentation, contact radius and peak contact stress at a pressure", {
        "p_indentation": "pressure of the indentation states",
        "indentation_{c}": "indentation t0 - l at p ({c} contact; < 0: no contact)",
        "rho_star_{c}": "contact radius rho* at p ({c} contact)",
        "sigma_peak_{c}": "peak contact stress: most compressive sigma at p ({c} contact, eq. 26)",
        "indentation_excess": "indentation of adhesive minus frictionless contact at p",
    }),
    "pulloff": ("pull-off point of the G(rho*) curve at a deflation pressure", {
        "p_pulloff": "deflation pressure of the peel sweep",
        "G_q": "energy release rate at the pull-off point (min of G(rho*))",
        "rho_star_q": "contact radius of the pull-off point",
        "has_pulloff": "1 if G(rho*) has an interior minimum (pull-off point), else 0",
    }),
    "detachment": ("critical deflation pressure for a work of adhesion w", {
        "p_detach": "critical deflation pressure: min over rho* of G equals w",
        "rho_star_detach": "contact radius of the G minimum at p_detach",
    }),
}


class StudyError(ValueError):
    """A study specification is invalid (one line naming the key, as config errors)."""


# ----------------------------------------------------------------------------------------------
# the grid


def axis_values(spec) -> list[float]:
    """Values of one swept parameter: a list, or ``{start, stop, num, scale: linear|log}``."""
    if isinstance(spec, Mapping):
        start, stop, num = float(spec["start"]), float(spec["stop"]), int(spec["num"])
        if spec.get("scale", "linear") == "log":
            vals = np.geomspace(start, stop, num)
        else:
            vals = np.linspace(start, stop, num)
        return [float(v) for v in vals]
    return [float(v) for v in spec]


def grid(study: Mapping) -> tuple[list[str], dict[str, list[float]]]:
    """The swept dimensions (in config order) and their sorted, unique values."""
    dims = [d for d in study["sweep"]]
    coords = {d: sorted(set(axis_values(study["sweep"][d]))) for d in dims}
    return dims, coords


def points(study: Mapping) -> list[dict[str, float]]:
    """Every point of the grid, in canonical (row-major, sorted values) order, with the fixed
    parameters filled in."""
    dims, coords = grid(study)
    fixed = {k: float(v) for k, v in study.get("fixed", {}).items()}
    return [{**fixed, **dict(zip(dims, vals))}
            for vals in itertools.product(*(coords[d] for d in dims))]


def _key(point: Mapping) -> str:
    return json.dumps({k: repr(float(point[k])) for k in sorted(point)}, sort_keys=True)


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=repr).encode()).hexdigest()


def task(study: Mapping) -> dict:
    """What a chunk job computes besides its points: the quantities and the study's path step
    (a study needs only end states, so its continuation may be coarser than the figures'; every
    state is still solved to the solver's tolerance)."""
    return {"quantities": study["quantities"], "path_step": float(study.get("path_step", 0.1))}


def chunks(study: Mapping, solver: Mapping) -> dict[str, list[dict[str, float]]]:
    """Content-defined chunks of the study's points: chunk id -> points (module docstring)."""
    size = int(study.get("chunk_size", 25))
    out: dict[str, list[dict]] = {}
    cur: list[dict] = []

    def close():
        if cur:
            cid = _digest({"points": [_key(p) for p in cur], "task": task(study),
                           "solver": solver})[:16]
            out[cid] = list(cur)
            cur.clear()

    half = max(1, -(-size // 2))
    for pt in points(study):
        cur.append(pt)
        if len(cur) >= 2 * size or (len(cur) >= half and _point_hash(pt) % half == 0):
            close()
    close()
    return out


def _point_hash(pt) -> int:
    return int(hashlib.sha256(_key(pt).encode()).hexdigest(), 16)


# ----------------------------------------------------------------------------------------------
# the chunks' long-format datasets -> one dataset on the grid


def variables(quantities) -> dict[str, str]:
    """The variables (name -> long_name) the quantities produce, in a fixed order."""
    out: dict[str, str] = {}
    for q in quantities:
        for name, long in QUANTITIES[q["name"]][1].items():
            if "{c}" in name:
                for c in q.get("contacts", list(CONTACTS)):
                    out[name.format(c=c)] = long.format(c=c)
            elif name != "indentation_excess" or set(q.get("contacts", CONTACTS)) == set(CONTACTS):
                out[name] = long
    return out


def gather(name: str, study: Mapping, chunk_datasets: Iterable[xr.Dataset]) -> xr.Dataset:
    """One tidy dataset on the study's grid: dims = swept parameters (every grid point present,
    failed ones NaN with their status and reason)."""
    import xarray as xr  # here: the workflow reads this module when it parses the Snakefile

    dims, coords = grid(study)
    long = xr.concat(list(chunk_datasets), dim="point")
    shape = [len(coords[d]) for d in dims]
    index = {d: {v: i for i, v in enumerate(coords[d])} for d in dims}
    names = variables(study["quantities"])
    out = {n: np.full(shape, np.nan) for n in names}
    status = np.full(shape, -1, dtype=np.int8)
    reason = np.full(shape, "not computed", dtype=object)
    wall = np.full(shape, np.nan)
    for j in range(long.sizes["point"]):
        idx = tuple(index[d][float(long[d].values[j])] for d in dims)
        for n in names:
            out[n][idx] = long[n].values[j]
        status[idx] = long["status"].values[j]
        reason[idx] = long["reason"].values[j]
        wall[idx] = long["wall_time"].values[j]
    if (status < 0).any():
        raise ValueError(f"study {name}: {(status < 0).sum()} grid point(s) missing from chunks")
    ds = xr.Dataset({n: (dims, v, {"units": "1", "long_name": names[n]}) for n, v in out.items()},
                    coords={d: (d, coords[d], {"units": PARAMETERS[d][0],
                                               "long_name": PARAMETERS[d][1]}) for d in dims})
    ds["status"] = (dims, status, {"units": "1", "long_name": "point status: " + "; ".join(
        f"{k} {v}" for k, v in STATUS_MESSAGES.items()), "flag_values": list(STATUS_MESSAGES),
        "flag_meanings": "computed note failed"})
    ds["reason"] = (dims, reason.astype(str), {"units": "1",
                                               "long_name": "why a point failed or has a note"})
    ds["wall_time"] = (dims, wall, {"units": "s", "long_name": "wall time of the point"})
    ds.attrs.update(study=name, description=str(study.get("description", "")),
                    study_config=json.dumps(study, sort_keys=True, default=repr),
                    fixed=json.dumps(study.get("fixed", {}), sort_keys=True))
    for k, v in study.get("fixed", {}).items():
        ds.attrs[k] = float(v)
    return ds


# ----------------------------------------------------------------------------------------------
# validation beyond the schema (one-line errors naming the key)

FIXED_DEFAULTS = {"alpha": 0.1, "beta": 1.0}
_RANGES = {"alpha": (0.0, False), "beta": (1.0, False), "k": (0.0, False), "l": (0.0, True)}
MAX_POINTS = 100_000


def resolve(name: str, study: Mapping, defaults: Mapping) -> dict:
    """``study`` with its fixed parameters completed (``FIXED_DEFAULTS``, then the config's
    ``defaults`` for k and l) and cross-key checks; raises :class:`StudyError` (one line)."""
    from .config import key_error  # the config's one-line error format

    base = ["studies", name]
    st = json.loads(json.dumps(study))  # a plain copy
    fixed = dict(st.get("fixed", {}))
    for key, v in {**FIXED_DEFAULTS, **{k: defaults[k] for k in ("k", "l") if k in defaults}}.items():
        fixed.setdefault(key, v)
    for key in st["sweep"]:
        if key in study.get("fixed", {}):
            raise key_error(base + ["fixed", key], "is also swept (remove it from fixed or sweep)")
        fixed.pop(key, None)
    st["fixed"] = fixed
    for key, spec in st["sweep"].items():
        where = base + ["sweep", key]
        if isinstance(spec, Mapping) and spec.get("scale") == "log" and min(
                spec["start"], spec["stop"]) <= 0:
            raise key_error(where, "a log scale needs start and stop > 0", spec)
        lo, strict = _RANGES[key]
        for v in axis_values(spec):
            if math.isnan(v) or (v <= lo if strict else v < lo) or (
                    key != "k" and not math.isfinite(v)):
                rng = f"{'>' if strict else '>='} {lo:g}" + ("" if key == "k" else ", finite")
                raise key_error(where, f"value {v} out of range (must be {rng})", spec)
    n = math.prod(len(grid(st)[1][d]) for d in st["sweep"])
    if n > MAX_POINTS:
        raise key_error(base + ["sweep"], f"{n} points: at most {MAX_POINTS}")
    need = {"indentation": ("p",), "pulloff": ("p_inflate", "p"),
            "detachment": ("w", "p_inflate", "pressures")}
    for j, q in enumerate(st["quantities"]):
        where = base + ["quantities", j]
        for key in need.get(q["name"], ()):
            if key not in q:
                raise key_error(where + [key], f"required for quantity {q['name']}")
        if q["name"] == "pulloff" and q["p"] > q["p_inflate"]:
            raise key_error(where + ["p"], f"must be <= p_inflate = {q['p_inflate']} (deflation)",
                       q["p"])
        if q["name"] == "detachment" and max(axis_values(q["pressures"])) > q["p_inflate"]:
            raise key_error(where + ["pressures"], f"must be <= p_inflate = {q['p_inflate']}")
        names = [qq["name"] for qq in st["quantities"]]
        if names.count(q["name"]) > 1:
            raise key_error(where + ["name"], "each quantity at most once per study", q["name"])
    return st
