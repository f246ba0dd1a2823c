"""Thin adapter: one inflation run -> results/runs/{run}.nc."""
from membrane_contact import datasets
from membrane_contact.config import case_of, settings_of
from membrane_contact.runs import run_inflation
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
run = sm.params.run
with logger(sm.log[0]) as log:
    ds = run_inflation(case_of(run), settings_of(sm.params.solver), run["pressures"],
                       p_end=run["p_end"], log=log)
    datasets.write(ds, sm.output[0])
