"""Thin adapter: the runs of one figure at one stage -> results/runs/{fig}/{stage}/<run>.nc."""
from pathlib import Path

from membrane_contact.config import settings_of
from membrane_contact.runs import run_stage
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
stage = Path(sm.output[0]).name
with logger(sm.log[0]) as log:
    run_stage(stage, sm.params.runs, settings_of(sm.params.solver), sm.output[0],
              parent_dir=sm.input.get("parents"), log=log)
