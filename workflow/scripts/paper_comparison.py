"""Thin adapter: the paper beside this reproduction -> results/paper_comparison.md."""
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.claims import paper_comparison, to_markdown
from membrane_contact.workflow_io import logger

sm = snakemake  # noqa: F821
with logger(sm.log[0]) as log:
    runs = {f.stem: datasets.read(f) for d in sm.input.runs for f in sorted(Path(d).glob("*.nc"))}
    rows = paper_comparison(runs)
    Path(sm.output[0]).write_text(to_markdown(rows))
    log(f"{len(runs)} datasets, {len(rows)} rows: "
        + ", ".join(f"{sum(r.verdict == v for r in rows)} {v}" for v in ("agrees", "differs", "n/a")))
