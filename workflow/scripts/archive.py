"""Thin adapter: datasets, figures, resolved config, manifest, citation -> results/archive/*.tar.gz."""
from pathlib import Path

from membrane_contact import archive
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log:
    files = {str(f): f for d in sm.input.runs for f in sorted(Path(d).glob("*/*.nc"))}
    files.update({f: f for f in [*sm.input.figures, sm.input.comparison,
                                 sm.input.validation, sm.input.table,
                                 *sm.input.studies]})
    out = archive.build(files, sm.params.config, sm.output[0])
    log(f"{len(files)} files (+ config, README, CITATION.cff, MANIFEST) -> {out} "
        f"({out.stat().st_size / 1e6:.2f} MB)")
