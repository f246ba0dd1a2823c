"""Thin adapter: draw one figure from its run datasets -> results/figures/{fig}.pdf, .png."""
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.plotting import make_figure, save
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log:
    runs = {Path(p).stem: datasets.read(p) for p in sm.input.runs}
    save(make_figure(sm.params.spec, runs), [sm.output.pdf, sm.output.png], log=log)
