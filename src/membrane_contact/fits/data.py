"""Measured data of one fit: a CSV file read, checked and converted to SI.

Format: comment lines ``# key: value`` (free metadata; a synthetic file records its generating
constants as ``# true_C1: 4e5``), then one header line, then one row per measurement::

    stage,pressure_Pa,pole_height_m,contact_radius_m,sigma_pole_height_m,sigma_contact_radius_m
    inflation,1500,0.00321,0,1e-5,1e-5
    deflation,900,0.00402,0.00213,1e-5,1e-5
    detachment,310,,,,
    # or sigma_pressure_Pa on the detachment row

Every column but ``stage`` names its unit as a suffix (``pressure_kPa``, ``pole_height_mm``;
units.PRESSURE_UNITS, units.LENGTH_UNITS). ``stage`` is ``inflation`` (loading, in any order),
``deflation`` (unloading from the highest inflation pressure, contact zone held) or
``detachment`` (the one pressure at which the membrane lets go; pressure only). An empty cell
means "not measured"; a written ``nan``, a negative or a non-numeric value, an unknown column or
a column without unit stops with one line naming the file, the row (line number) and the
column, before any solve.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import units

STAGES = ("inflation", "deflation", "detachment")
MEASURED = ("pole_height", "contact_radius")  # lengths measured at a given pressure
KNOWN = ("pressure", "pole_height", "contact_radius", "sigma_pressure", "sigma_pole_height",
         "sigma_contact_radius")


class DataError(ValueError):
    """Bad data: the message is one line naming the file, row and column."""


class Measurements(NamedTuple):
    """One data file in SI units; NaN where a quantity was not measured or has no sigma."""

    path: str
    stage: np.ndarray  # str
    row: np.ndarray  # line number in the file of each measurement
    pressure: np.ndarray  # Pa
    pole_height: np.ndarray  # m
    contact_radius: np.ndarray  # m
    sigma_pressure: np.ndarray  # Pa (detachment row)
    sigma_pole_height: np.ndarray  # m
    sigma_contact_radius: np.ndarray  # m
    meta: dict

    def where(self, stage: str) -> np.ndarray:
        return np.flatnonzero(self.stage == stage)

    @property
    def detach(self) -> int | None:
        """Index of the detachment row, or None."""
        i = self.where("detachment")
        return int(i[0]) if i.size else None


def _fail(path, row, column, msg) -> DataError:
    return DataError(f"data error: {path}, row {row}, column {column}: {msg}")


def _columns(path, header, row) -> dict[str, tuple[str, float]]:
    """Header -> {column name: (quantity, SI factor)}."""
    cols = {}
    for name in header:
        name = name.strip()
        if name == "stage":
            cols[name] = ("stage", 1.0)
            continue
        quantity, _, unit = name.rpartition("_")
        if name in KNOWN or quantity not in KNOWN:
            if name in KNOWN:
                what = "pressure: Pa, kPa, MPa, mbar" if "pressure" in name else "length: m, mm, um"
                raise _fail(path, row, name, f"no unit (name it {name}_<unit>, {what})")
            raise _fail(path, row, name, f"unknown column (known: stage, "
                                         f"{', '.join(k + '_<unit>' for k in KNOWN)})")
        try:
            cols[name] = (quantity, units.unit_factor(quantity, unit))
        except KeyError:
            raise _fail(path, row, name, f"unknown unit {unit!r}") from None
    quantities = [q for q, _ in cols.values()]
    for need in ("stage", "pressure"):
        if need not in quantities:
            raise _fail(path, row, need + ("" if need == "stage" else "_Pa"),
                        "the column is not there")
    if not any(q in quantities for q in MEASURED):
        raise _fail(path, row, "pole_height_m", "the column is not there (and no contact_radius)")
    dup = {q for q in quantities if quantities.count(q) > 1}
    if dup:
        raise _fail(path, row, sorted(dup)[0], "given twice")
    return cols


def _number(path, row, col, text, positive=False):
    text = text.strip()
    if text == "":
        return math.nan
    try:
        v = float(text)
    except ValueError:
        raise _fail(path, row, col, f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise _fail(path, row, col, f"{text} (leave the cell empty for 'not measured')")
    if v < 0 or (positive and v == 0):
        raise _fail(path, row, col, f"{text}: must be {'> 0' if positive else '>= 0'}")
    return v


def _meta(line: str) -> tuple[str, object] | None:
    key, sep, value = line.lstrip("#").partition(":")
    if not sep:
        return None
    try:
        return key.strip(), float(value)
    except ValueError:
        return key.strip(), value.strip()


def _rows(path):
    """(meta, header line number, header, [(line number, cells)])."""
    meta, header, hrow, rows = {}, None, 0, []
    with open(path, newline="") as fh:
        for i, cells in enumerate(csv.reader(fh), start=1):
            if not cells or all(c.strip() == "" for c in cells):
                continue
            if cells[0].lstrip().startswith("#"):
                kv = _meta(",".join(cells))
                if kv:
                    meta[kv[0]] = kv[1]
                continue
            if header is None:
                header, hrow = cells, i
            else:
                rows.append((i, cells))
    if header is None:
        raise _fail(path, 1, "-", "no header line")
    return meta, hrow, header, rows


def read(path) -> Measurements:
    """Read and check a data file (module docstring); raise :class:`DataError` on bad data."""
    path = str(path)
    if not Path(path).is_file():
        raise DataError(f"data error: {path}: no such file")
    meta, hrow, header, rows = _rows(path)
    cols = _columns(path, header, hrow)
    names = [h.strip() for h in header]
    out = {q: [] for q in KNOWN}
    stage, lines = [], []
    for i, cells in rows:
        if len(cells) != len(names):
            raise _fail(path, i, names[min(len(cells), len(names) - 1)],
                        f"{len(cells)} cells, the header has {len(names)}")
        got = {q: math.nan for q in KNOWN}
        for name, text in zip(names, cells):
            q, factor = cols[name]
            if q == "stage":
                if text.strip() not in STAGES:
                    raise _fail(path, i, name, f"{text.strip()!r} not in {list(STAGES)}")
                st = text.strip()
            else:
                got[q] = _number(path, i, name, text, positive=q != "contact_radius") * factor
        _check_row(path, i, st, got, cols)
        stage.append(st)
        lines.append(i)
        for q in KNOWN:
            out[q].append(got[q])
    m = Measurements(path, np.array(stage), np.array(lines, dtype=int),
                     *(np.array(out[q], dtype=float) for q in KNOWN), meta)
    _check_branches(m, cols)
    return m


def _colname(cols, quantity):
    return next((n for n, (q, _) in cols.items() if q == quantity), quantity)


def _check_row(path, i, stage, got, cols):
    if math.isnan(got["pressure"]):
        raise _fail(path, i, _colname(cols, "pressure"), "empty (every row needs its pressure)")
    if stage == "detachment":
        for q in MEASURED:
            if not math.isnan(got[q]):
                raise _fail(path, i, _colname(cols, q), "a detachment row has a pressure only")
    elif all(math.isnan(got[q]) for q in MEASURED):
        raise _fail(path, i, _colname(cols, "pole_height"), "empty, and no contact radius either")


def _check_branches(m: Measurements, cols):
    inf, dfl, det = m.where("inflation"), m.where("deflation"), m.where("detachment")
    if inf.size == 0:
        raise _fail(m.path, m.row[0] if m.row.size else 1, "stage", "no inflation row")
    if det.size > 1:
        raise _fail(m.path, m.row[det[1]], "stage", "a second detachment row (one is allowed)")
    top = m.pressure[inf].max()
    for j in np.concatenate([dfl, det]):
        if m.pressure[j] >= top:
            raise _fail(m.path, m.row[j], _colname(cols, "pressure"),
                        f"{m.stage[j]} at {m.pressure[j]:g} Pa: must be below the highest "
                        f"inflation pressure {top:g} Pa (where the deflation starts)")


def check_noise(m: Measurements, noise: str, fit_name: str) -> None:
    """``noise: given``: every measured value needs its ``sigma_*``; the detachment pressure
    always does (one value cannot estimate its own scatter)."""
    need = list(MEASURED) if noise == "given" else []
    for q in need:
        for j in np.flatnonzero(np.isfinite(getattr(m, q))):
            if not np.isfinite(getattr(m, "sigma_" + q)[j]):
                raise _fail(m.path, m.row[j], f"sigma_{q}",
                            f"missing (fits.{fit_name}.noise = given)")
    j = m.detach
    if j is not None and not np.isfinite(m.sigma_pressure[j]):
        raise _fail(m.path, m.row[j], "sigma_pressure_Pa",
                    "missing (the detachment pressure needs its sigma)")
