"""Thin adapter: the runs of one figure at one stage -> results/runs/{fig}/{stage}/<run>.nc.

The run functions log progress lines and a "done: N steps, T s, max residual R" line per run; this
adapter adds one summary line for the whole job (runs, load steps or peel states, wall time, max
residual over the job's datasets).
"""
import time
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.config import settings_of
from membrane_contact.runs import run_stage
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
stage = Path(sm.output[0]).name
with logger(sm.log[0]) as log:
    tic = time.perf_counter()
    log(f"{sm.wildcards.fig}/{stage}: {len(sm.params.runs)} run(s): {', '.join(sm.params.runs)}")
    run_stage(stage, sm.params.runs, settings_of(sm.params.solver), sm.output[0],
              parent_dir=sm.input.get("parents"), log=log)
    steps, res = 0, []
    for name in sm.params.runs:
        ds = datasets.read(Path(sm.output[0]) / f"{name}.nc")
        steps += ds.sizes.get("step", ds.sizes.get("point", 0))
        if "residual" in ds:
            res.append(float(ds["residual"].max()))
    unit = "peel states" if stage == "peel" else "load steps"
    log(f"summary {sm.wildcards.fig}/{stage}: {len(sm.params.runs)} run(s), {steps} {unit}, "
        f"{time.perf_counter() - tic:.2f} s, max residual "
        + (f"{max(res):.2e}" if res else "n/a (peel datasets carry G, not residuals)"))
