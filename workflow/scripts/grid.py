"""Thin adapter: write the run table (results/grid/runs.json)."""
from membrane_contact.workflow_io import write_run_table

write_run_table(snakemake.params.runs, snakemake.output[0], snakemake.log[0])  # noqa: F821
