"""Thin adapter: compile one part of the numba kernels (results/grid/numba-{part}.txt)."""
from pathlib import Path

from membrane_contact.warmup import compile_kernels
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log:
    wall = compile_kernels(sm.wildcards.part, log=log)
    Path(sm.output[0]).write_text(f"numba kernels ({sm.wildcards.part}) ready in {wall:.2f} s\n")
