"""A fit's specification: the config entry ``fits.<name>`` (every key documented in
workflow/schemas/config.schema.yaml) as a checked object.

Parameters are the physical constants of units.PARAMETERS. Each is either fixed (a number) or
free (``{min, max, start}``, SI units). Free parameters are searched in internal coordinates:
``log`` of the scale parameters ``C1``, ``K``, ``w`` (positive, known only to an order of
magnitude; a relative step is the natural one) and the plain values of ``alpha`` and ``beta``.
Profile-likelihood intervals do not depend on this choice (a likelihood is invariant under a
change of coordinates); the Laplace standard errors and the correlation matrix are those of the
internal coordinates.

Cross-key checks the schema cannot express (bounds in order, start inside, ``w`` only with
adhesive contact, a deflation branch only with adhesive contact, the data file itself) stop with
one line naming the key, before any solve.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from . import data as fdata
from . import units

LOG_PARAMS = ("C1", "K", "w")
#: physical lower limit of each parameter (inclusive for alpha and beta)
LIMITS = {"C1": 0.0, "alpha": 0.0, "beta": 1.0, "K": 0.0, "w": 0.0}


class FitError(ValueError):
    """A bad fit specification: one line naming the key."""


def _err(name, key, value, msg) -> FitError:
    shown = "" if value is None else f" = {value!r}"
    return FitError(f"config error: fits.{name}.{key}{shown}: {msg}")


@dataclass(frozen=True)
class Parameter:
    """One physical parameter: fixed at ``value``, or free in ``[lo, hi]`` from ``start``."""

    name: str
    value: float | None = None
    lo: float | None = None
    hi: float | None = None
    start: float | None = None

    @property
    def free(self) -> bool:
        return self.value is None

    @property
    def log(self) -> bool:
        return self.name in LOG_PARAMS

    def to_internal(self, v):
        return np.log(v) if self.log else np.asarray(v, dtype=float)

    def to_physical(self, z):
        return np.exp(z) if self.log else np.asarray(z, dtype=float)


@dataclass(frozen=True)
class FitSpec:
    name: str
    data_path: str
    geometry: units.Geometry
    contact: str
    params: dict[str, Parameter]
    noise: str = "estimate"
    n: int = 40
    n_check: int = 160
    n_extent: int = 12
    samples: int = 60
    curve_points: int = 30
    description: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def free(self) -> list[str]:
        return [n for n in units.PARAM_ORDER if n in self.params and self.params[n].free]

    def physical(self, z) -> dict:
        """Internal vector of the free parameters -> every parameter's physical value."""
        out = {n: p.value for n, p in self.params.items() if not p.free}
        for name, zi in zip(self.free, np.atleast_1d(z)):
            out[name] = float(self.params[name].to_physical(zi))
        return out

    def internal(self, values: Mapping) -> np.ndarray:
        return np.array([float(self.params[n].to_internal(values[n])) for n in self.free])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo = [float(self.params[n].to_internal(self.params[n].lo)) for n in self.free]
        hi = [float(self.params[n].to_internal(self.params[n].hi)) for n in self.free]
        return np.array(lo), np.array(hi)


def _parameter(name, key, raw) -> Parameter:
    where = f"parameters.{key}"
    if isinstance(raw, (int, float)):
        v = float(raw)
        if v < LIMITS[key] or (key in LOG_PARAMS and v == 0 and key != "K"):
            raise _err(name, where, raw, f"must be >= {LIMITS[key]}" if key in ("alpha", "beta")
                       else "must be > 0")
        if math.isinf(v) and key != "K":
            raise _err(name, where, raw, "only K may be .inf (the rigid substrate)")
        return Parameter(key, value=v)
    lo, hi = float(raw["min"]), float(raw["max"])
    if not lo < hi:
        raise _err(name, where + ".max", hi, f"must be > min = {lo:g}")
    if lo < LIMITS[key] or (key in LOG_PARAMS and lo <= 0):
        raise _err(name, where + ".min", lo, f"must be {'>=' if key in ('alpha', 'beta') else '>'} "
                                            f"{LIMITS[key]:g}")
    if not math.isfinite(hi):
        raise _err(name, where + ".max", hi, "a free parameter needs a finite bound")
    start = float(raw.get("start", math.sqrt(lo * hi) if key in LOG_PARAMS else 0.5 * (lo + hi)))
    if not lo <= start <= hi:
        raise _err(name, where + ".start", start, f"must be in [{lo:g}, {hi:g}]")
    return Parameter(key, lo=lo, hi=hi, start=start)


def from_config(name: str, entry: Mapping, base: str | None = None) -> FitSpec:
    """The checked :class:`FitSpec` of ``fits.<name>`` (schema defaults filled or not);
    ``base``: directory the data path is relative to (default: the working directory)."""
    from pathlib import Path

    g = entry["geometry"]
    geom = units.Geometry(float(g["Rf"]), float(g["h"]), float(g["gap"]))
    for key in ("Rf", "h", "gap"):
        if not (math.isfinite(getattr(geom, key)) and getattr(geom, key) > 0):
            raise _err(name, f"geometry.{key}", g[key], "must be a finite length > 0 [m]")
    if geom.gap >= geom.Rf * 5:
        raise _err(name, "geometry.gap", geom.gap, f"a gap of more than 5 Rf ({5 * geom.Rf:g} m) "
                                                   "is beyond the model's range")
    raw = entry["parameters"]
    for key in ("C1", "alpha", "beta", "K"):
        if key not in raw:
            raise _err(name, f"parameters.{key}", None, "missing (a number: fixed; "
                                                        "{min, max[, start]}: free)")
    params = {k: _parameter(name, k, v) for k, v in raw.items()}
    contact = entry.get("contact", "frictionless")
    if "w" in params and contact != "adhesive":
        raise _err(name, "parameters.w", raw["w"], "the work of adhesion needs contact: adhesive")
    path = str(Path(base or ".") / entry["data"])
    s = entry.get("solver", {})
    spec = FitSpec(name, path, geom, contact, params, entry.get("noise", "estimate"),
                   int(s.get("n", 40)), int(s.get("n_check", 160)), int(s.get("n_extent", 12)),
                   int(entry.get("samples", 60)), int(entry.get("curve_points", 30)),
                   str(entry.get("description", "")))
    if not spec.free:
        raise _err(name, "parameters", None, "no free parameter to fit")
    return spec


def load(spec: FitSpec) -> fdata.Measurements:
    """Read the spec's data file and check it against the spec (one-line errors)."""
    m = fdata.read(spec.data_path)
    fdata.check_noise(m, spec.noise, spec.name)
    if spec.contact != "adhesive":
        for st in ("deflation", "detachment"):
            j = m.where(st)
            if j.size:
                raise _err(spec.name, "contact", spec.contact,
                           f"{m.path} row {m.row[j[0]]} is a {st}: needs contact: adhesive")
    if m.detach is not None and "w" not in spec.params:
        raise _err(spec.name, "parameters.w", None,
                   f"missing: {m.path} has a detachment row (row {m.row[m.detach]})")
    if np.nanmax(m.contact_radius, initial=0.0) >= spec.geometry.Rf:
        j = int(np.nanargmax(m.contact_radius))
        raise fdata.DataError(f"data error: {m.path}, row {m.row[j]}, column contact_radius: "
                              f"{m.contact_radius[j]:g} m is not inside the clamp radius "
                              f"Rf = {spec.geometry.Rf:g} m")
    return m
