"""Run functions: one load path in, one dataset out. The workflow scripts call these."""
from __future__ import annotations

import time

import numpy as np

from . import datasets
from .paths import KIND_ONSET, trace_inflation
from .solvers import Case, MembraneSolver, Settings


def _stack_profiles(profiles) -> dict[str, np.ndarray]:
    return {name: np.stack([getattr(pr, name) for pr in profiles])
            for name in ("rho", "eta", "lam1", "lam2", "t1", "t2", "sigma")}


def run_inflation(case: Case, settings: Settings, pressures, p_end: float | None = None,
                  log=print):
    """Inflation path of a free or frictionless ``case`` through ``pressures`` up to ``p_end``.

    Returns the run dataset (schema in :mod:`membrane_contact.datasets`). The contact onset
    (pole at ``eta = l``) is one of the steps, and ``p_onset`` an attribute (NaN-free: if the path
    ends before onset it is recorded as ``-1``).
    """
    if case.contact == "adhesive":
        from .adhesive import run_adhesive_inflation

        return run_adhesive_inflation(case, settings, pressures, p_end, log=log)
    tic = time.perf_counter()
    solver = MembraneSolver(case, settings)

    def progress(n, st):
        if n % 50 == 0:
            log(f"[{case.name}] step {n}: t0={st.t0:.5f} p={st.p:.5f}")

    pts = trace_inflation(solver, pressures, p_end, progress=progress,
                          ds=min(0.03, settings.path_step), ds_max=settings.path_step)
    profiles = [solver.profile(pp.state) for pp in pts]
    onset = [pp.state.p for pp in pts if pp.kind == KIND_ONSET]
    x = profiles[0].x
    data = {
        "p": [pp.state.p for pp in pts],
        "t0": [pp.state.t0 for pp in pts],
        "lam0": [pp.state.lam0 for pp in pts],
        "rho_star": [pr.rho_star for pr in profiles],
        "x_star": [pr.x_star for pr in profiles],
        "eta_star": [case.l if pr.x_star > 0 else 0.0 for pr in profiles],  # edge at eta = l
        "kind": np.array([pp.kind for pp in pts], dtype=np.int8),
        "iterations": np.array([pp.state.iterations for pp in pts], dtype=np.int32),
        "residual": [pp.state.residual for pp in pts],
    }
    data.update(_stack_profiles(profiles))
    attrs = dict(alpha=case.alpha, beta=case.beta, k=case.k, l=case.l, contact=case.contact,
                 stage="inflation", run=case.name, p_onset=onset[0] if onset else -1.0,
                 listed_pressures=list(map(float, pressures)),
                 p_end=float(max(pressures) if p_end is None else p_end),
                 **settings.as_attrs())
    ds = datasets.build(data, {"step": np.arange(len(pts)), "x": x, "X": case.beta * x}, attrs)
    wall = time.perf_counter() - tic
    log(f"[{case.name}] inflation done: {len(pts)} steps, {wall:.3f} s, "
        f"max residual {max(pp.state.residual for pp in pts):.2e}")
    return ds


def run_stage(stage: str, specs: dict, settings: Settings, out_dir, parent_dir=None, log=print):
    """All runs of one figure and one stage: ``specs`` maps run name -> run spec (config.runs_for).

    Writes ``out_dir/<run>.nc`` for each run. Deflation and peel runs read their parent adhesive
    inflation from ``parent_dir/<parent>.nc``.
    """
    from pathlib import Path

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    job_tic = time.perf_counter()
    log(f"{stage}: {len(specs)} run(s): {', '.join(specs)}")
    states, residuals = 0, []
    for name, spec in specs.items():
        tic = time.perf_counter()
        if stage == "inflation":
            ds = run_inflation(Case(**spec["case"]), settings, spec["pressures"], spec["p_end"],
                               log=log)
        else:
            parent = datasets.read(Path(parent_dir) / f"{spec['parent']}.nc")
            if stage == "deflation":
                from .adhesive import run_deflation

                ds = run_deflation(parent, settings, spec["pressures"], spec["p_start"], log=log,
                                   name=name, peel_dx=spec.get("peel_dx"))
            elif stage == "peel":
                from .peel import run_peel

                ds = run_peel(parent, settings, spec["pressures"], spec["n_extent"], log=log,
                              name=name)
            else:
                raise ValueError(f"unknown stage {stage!r}")
        datasets.write(ds, out_dir / f"{name}.nc")
        log(f"[{name}] {stage} written ({time.perf_counter() - tic:.3f} s)")
        states += ds.sizes.get("step", ds.sizes.get("point", 0))
        if "residual" in ds:
            residuals.append(float(ds["residual"].max()))
    unit = "peel states" if stage == "peel" else "load steps"
    log(f"summary {stage}: {len(specs)} run(s), {states} {unit}, "
        f"{time.perf_counter() - job_tic:.2f} s, max residual "
        + (f"{max(residuals):.2e}" if residuals else "n/a (peel datasets carry G, not residuals)"))
