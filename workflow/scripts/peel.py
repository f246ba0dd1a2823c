"""Thin adapter: one peeling run (from its parent adhesive inflation) -> results/runs/{run}.nc."""
from membrane_contact import datasets
from membrane_contact.config import settings_of
from membrane_contact.peel import run_peel
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
run = sm.params.run
with logger(sm.log[0]) as log:
    ds = run_peel(datasets.read(sm.input.inflation), settings_of(sm.params.solver),
                  run["pressures"], run["n_extent"], log=log)
    datasets.write(ds, sm.output[0])
