"""The run datasets: every variable declared once, stamped on write. Only this module writes netCDF.

Schema (one netCDF file per run, CF-style attributes)
-----------------------------------------------------
Dimensions: ``step`` (load steps in path order), ``x`` (material grid ``x_i = i/(beta n)``).
Coordinates: ``step``, ``x``, ``X = beta x``.

See :data:`VARIABLES` for names, dims, units and long names. Global attributes: :data:`REQUIRED_ATTRS`.
"""
from __future__ import annotations

import datetime as _dt
import functools
import subprocess
from importlib import metadata
from pathlib import Path

import numpy as np
import xarray as xr

from .types import KIND_NAMES, Kind

# name -> (dims, units, long_name). Units "1" means non-dimensional (eq. 14 of the paper).
VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    # coordinates
    "x": (("x",), "1", "material radius in the stretched-flat reference, r/Rf"),
    "X": (("x",), "1", "stretched material radius X = beta x"),
    "step": (("step",), "1", "load step index along the path"),
    # per load step
    "p": (("step",), "1", "pressure P Rf/(C1 h)"),
    "t0": (("step",), "1", "pole height eta(0)"),
    "lam0": (("step",), "1", "pole stretch lam1(0) = lam2(0)"),
    "rho_star": (("step",), "1", "contact radius (0 before contact)"),
    "x_star": (("step",), "1", "material radius of the contact edge (0 before contact)"),
    "eta_star": (("step",), "1", "height eta(x*) of the contact edge (0 before contact)"),
    "kind": (("step",), "1", "state kind (types.Kind): 0 path, 1 listed pressure, 2 contact "
                             "onset, 3 flat, 4 peeled by peel_dx at a listed pressure"),
    "iterations": (("step",), "1", "solver iterations (Newton) or outer halvings (paper)"),
    "residual": (("step",), "1", "max-norm of the edge residual at convergence"),
    "t_min": (("step",), "1", "smallest principal stress resultant min(t1, t2) over the membrane "
                              "(< 0: compressive, membrane theory invalid, the sheet would wrinkle; "
                              "flagged, not stopped)"),
    # per (step, x)
    "rho": (("step", "x"), "1", "deformed radius rho/Rf"),
    "eta": (("step", "x"), "1", "deformed height eta/Rf"),
    "lam1": (("step", "x"), "1", "meridional principal stretch"),
    "lam2": (("step", "x"), "1", "circumferential principal stretch"),
    "t1": (("step", "x"), "1", "meridional stress resultant T1/(C1 h)"),
    "t2": (("step", "x"), "1", "circumferential stress resultant T2/(C1 h)"),
    "sigma": (("step", "x"), "1", "contact stress -k (eta - l) on the contact zone (eq. 26); "
                                  "-p on a rigid (k = inf) zone"),
    "edge_line_force": (("step",), "1", "rigid substrate (k = inf) only: line force per unit "
                                        "deformed edge length at the contact edge, -t1+ sin th+ "
                                        "(tensile > 0; rigid.py)"),
    # adhesive runs: the locked map of the end state (deflation and peeling start from it)
    "lock_x": (("lock",), "1", "material radius of the locked-map nodes"),
    "lock_s": (("lock",), "1", "slope d rho_lock/dx at the locked-map nodes"),
    "rho_lock": (("lock",), "1", "locked deformed radius rho_lock at the nodes"),
}

# peel-energy sweeps (stage = peel): long format over ``point`` plus one row per ``pressure``
PEEL_VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "pressure": (("pressure",), "1", "pressure of the sweep"),
    "point": (("point",), "1", "index of an admissible (pressure, contact extent) state"),
    "p": (("point",), "1", "pressure P Rf/(C1 h)"),
    "x_star": (("point",), "1", "material radius of the contact edge"),
    "rho_star": (("point",), "1", "contact radius rho_lock(x*)"),
    "t0": (("point",), "1", "pole height eta(0)"),
    "s_plus": (("point",), "1", "outer meridian slope d rho/dx at x*+"),
    "lam1_contact": (("point",), "1", "meridional stretch on the contact side of the edge"),
    "Pi": (("point",), "1", "total potential energy / (2 pi C1 h Rf^2) (eqs. 9, 10)"),
    "G": (("point",), "1", "energy release rate per deformed area / (C1 h), edge formula (eq. 25, dS -> 0)"),
    "G_fd": (("point",), "1", "energy release rate from energy differences, Richardson in dS (eq. 25)"),
    "t_min": (("point",), "1", "smallest principal stress resultant min(t1, t2) over the membrane "
                               "(< 0: compressive, the sheet would wrinkle; flagged, not stopped)"),
    "edge_line_force": (("point",), "1", "rigid substrate (k = inf) only: edge line force per "
                                         "unit deformed length, -t1+ sin th+ (tensile > 0)"),
    "q_x_star": (("pressure",), "1", "material radius of the pull-off point (min of G)"),
    "q_rho_star": (("pressure",), "1", "contact radius of the pull-off point (min of G)"),
    "q_G": (("pressure",), "1", "energy release rate at the pull-off point"),
    "has_pulloff": (("pressure",), "1", "1 if G(rho*) has an interior minimum at this pressure"),
    "above_onset": (("pressure",), "1", "1 if the pressure exceeds the contact-onset pressure"),
    "rho_star_inflation": (("pressure",), "1", "contact radius adhesive inflation reaches at p (0 below onset)"),
    "G_at_inflation": (("pressure",), "1", "G at rho_star_inflation (0 below onset; should vanish)"),
    "sweep_stopped": (("pressure",), "1", "1 if the sweep towards the pole met a physical stop (the "
                                          "fold of the held edge) before its last extent: its "
                                          "points are the extents passed, the reason in the "
                                          "attribute sweep_stops"),
}

REQUIRED_ATTRS = ("alpha", "beta", "k", "l", "contact", "stage", "method", "residual_tol",
                  "n_grid", "package_version", "git_commit", "Conventions", "p_onset", "run")

__all__ = ["VARIABLES", "PEEL_VARIABLES", "REQUIRED_ATTRS", "KIND_NAMES", "Kind", "build",
           "check", "write", "read", "listed", "at_pressure", "stamp"]


@functools.lru_cache(maxsize=1)
def package_version() -> str:
    try:
        return metadata.version("membrane-contact")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10)
        commit = out.stdout.strip() if out.returncode == 0 else "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return commit + ("-dirty" if dirty and commit != "unknown" else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def stamp(ds: xr.Dataset, registry=None) -> xr.Dataset:
    """Attach units and long_name from ``registry`` (default :data:`VARIABLES`) to its variables."""
    registry = VARIABLES if registry is None else registry
    for name in list(ds.variables):
        if name in registry:
            dims, units, long_name = registry[name]
            if tuple(ds[name].dims) != dims:
                raise ValueError(f"variable {name!r} has dims {ds[name].dims}, declared {dims}")
            ds[name].attrs.update(units=units, long_name=long_name)
        elif "units" not in ds[name].attrs or "long_name" not in ds[name].attrs:
            raise ValueError(f"variable {name!r} is not declared in datasets.VARIABLES")
    return ds


def build(data: dict[str, np.ndarray], coords: dict[str, np.ndarray], attrs: dict,
          registry=None) -> xr.Dataset:
    """Assemble a dataset from declared variables, stamped with units and long names.

    ``registry`` is :data:`VARIABLES` (runs) or :data:`PEEL_VARIABLES` (peel sweeps).
    """
    reg = VARIABLES if registry is None else registry
    data_vars = {name: (reg[name][0], np.asarray(v)) for name, v in data.items()}
    crd = {name: (reg[name][0], np.asarray(v)) for name, v in coords.items()}
    ds = xr.Dataset(data_vars, coords=crd)
    base = {
        "Conventions": "CF-1.10",
        "title": "Membrane inflated against a Winkler substrate (Patil, DasGupta & Eriksson 2015)",
        "package_version": package_version(),
        "git_commit": git_commit(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    base.update(attrs)
    ds.attrs.update({k: _attr(v) for k, v in base.items()})
    return stamp(ds, reg)


def _attr(v):
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, (list, tuple)):
        return np.asarray(v, dtype=float)
    if v is None:
        return "none"
    return v


def check(ds: xr.Dataset) -> None:
    """Raise ``ValueError`` unless ``ds`` follows the schema (declared vars, units, attributes)."""
    missing = [a for a in REQUIRED_ATTRS if a not in ds.attrs]
    if missing:
        raise ValueError(f"dataset lacks attributes {missing}")
    for name in ds.variables:
        if "units" not in ds[name].attrs or "long_name" not in ds[name].attrs:
            raise ValueError(f"variable {name!r} lacks units/long_name")
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f" and not np.all(np.isfinite(var.values)):
            raise ValueError(f"variable {name!r} has non-finite values")


def write(ds: xr.Dataset, path) -> Path:
    """Check and write ``ds`` to netCDF (atomically: a failed write leaves no file)."""
    check(ds)
    return _write_atomic(ds, path)


def _write_atomic(ds: xr.Dataset, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    ds.to_netcdf(tmp, engine="netcdf4")
    tmp.replace(path)
    return path


#: per-pressure columns of a peel sweep (after the pressure itself), in row order
PEEL_PRESSURE_COLUMNS = ("q_x_star", "q_rho_star", "q_G", "has_pulloff", "above_onset",
                         "rho_star_inflation", "G_at_inflation", "sweep_stopped")


def peel_columns(rows, prow, point_names) -> tuple[dict, dict]:
    """``(data, coords)`` of a peel dataset from its rows: ``rows`` one tuple per (pressure,
    extent) point with the values of ``point_names``; ``prow`` one tuple per pressure,
    ``(pressure, *PEEL_PRESSURE_COLUMNS)``. Both sorted here (by pressure, then extent)."""
    rows = sorted(rows, key=lambda r: (r[0], r[1]))
    prow = sorted(prow)
    data = {nm: np.array([r[j] for r in rows]) for j, nm in enumerate(point_names)
            if nm in PEEL_VARIABLES}
    for j, nm in enumerate(PEEL_PRESSURE_COLUMNS, start=1):
        data[nm] = np.array([r[j] for r in prow])
    for nm in ("has_pulloff", "above_onset", "sweep_stopped"):
        data[nm] = data[nm].astype(np.int8)
    coords = {"pressure": np.array([r[0] for r in prow]), "point": np.arange(len(rows))}
    return data, coords


def read(path) -> xr.Dataset:
    """Open a run dataset fully into memory."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def read_runs(dirs) -> dict[str, xr.Dataset]:
    """The run datasets under each figure's run directory (``results/runs/{fig}``, one
    subdirectory per stage), by run name."""
    return {f.stem: read(f) for d in dirs for f in sorted(Path(d).glob("*/*.nc"))}


def listed(ds: xr.Dataset) -> xr.Dataset:
    """The states at the listed pressures (``kind == Kind.LISTED``), in path order."""
    return ds.isel(step=np.flatnonzero(ds["kind"].values == Kind.LISTED))


def at_pressure(ds: xr.Dataset, p: float, rtol: float = 1e-4) -> xr.Dataset:
    """The listed state at pressure ``p`` (raises ``KeyError`` if the run did not list it).

    ``rtol`` allows for the paper method, which lands on a pressure to its bisection tolerance.
    """
    sel = listed(ds)
    i = np.flatnonzero(np.isclose(sel["p"].values, p, rtol=rtol, atol=0.0))
    if i.size == 0:
        raise KeyError(f"run {ds.attrs.get('run')!r} has no listed state at p={p}; "
                       f"listed: {sel['p'].values.tolist()}")
    return sel.isel(step=int(i[0]))


def write_study(ds: xr.Dataset, path) -> Path:
    """Write a parameter-study dataset (:mod:`membrane_contact.studies`) atomically, with the
    provenance attributes of every dataset.

    Unlike a run, a study may hold NaN, but only where a point did not produce the value: every
    non-finite value must sit at a point whose ``status`` is not 0 (failed, or a quantity that
    does not exist there), never at a point reported as computed.
    """
    if "status" not in ds:
        raise ValueError("a study dataset needs a per-point 'status'")
    ok = ds["status"].values == 0
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f" and var.dims == ds["status"].dims:
            bad = ~np.isfinite(var.values) & ok
            if bad.any():
                raise ValueError(f"variable {name!r} is non-finite at {int(bad.sum())} point(s) "
                                 f"reported as computed (status 0)")
    ds = ds.copy()
    ds.attrs.update({"Conventions": "CF-1.10", "package_version": package_version(),
                     "git_commit": git_commit(),
                     "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                     **ds.attrs})
    return _write_atomic(ds, path)
