"""Thin adapter: draw one figure from its run datasets -> results/figures/{fig}.pdf, .png."""
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.plotting import make_figure, save
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log:
    runs = {f.stem: datasets.read(f) for d in sm.input.runs for f in sorted(Path(d).glob("*.nc"))}
    save(make_figure(sm.params.spec, runs), [sm.output.pdf, sm.output.png], log=log)
