"""Thin adapter: one adhesive deflation run (from its parent inflation) -> results/runs/{run}.nc."""
from membrane_contact import datasets
from membrane_contact.adhesive import run_deflation
from membrane_contact.config import settings_of
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
run = sm.params.run
with logger(sm.log[0]) as log:
    ds = run_deflation(datasets.read(sm.input.inflation), settings_of(sm.params.solver),
                       run["pressures"], run["p_start"], log=log)
    datasets.write(ds, sm.output[0])
