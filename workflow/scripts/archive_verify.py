"""Thin adapter: unpack the archive in a temporary directory and verify it (fails on a mismatch)."""
import tempfile
from pathlib import Path

from membrane_contact import archive
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log, tempfile.TemporaryDirectory() as tmp:
    problems = archive.verify(archive.extract(sm.input.archive, tmp), log=log)
    if problems:
        raise SystemExit(f"archive {sm.input.archive} does not verify: {len(problems)} problem(s), "
                         f"see {sm.log[0]}")
    Path(sm.output[0]).write_text(f"{sm.input.archive}: verified\n")
