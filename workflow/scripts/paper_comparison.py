"""Command-line adapter (run by a shell rule): the paper beside this reproduction.

    python paper_comparison.py --runs DIR [DIR ...] --out FILE --log FILE
"""
import argparse
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.claims import paper_comparison, to_markdown
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--runs", nargs="+", required=True, help="run directories (results/runs/{fig})")
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    runs = datasets.read_runs(a.runs)
    rows = paper_comparison(runs)
    Path(a.out).write_text(to_markdown(rows))
    log(f"{len(runs)} datasets, {len(rows)} rows: "
        + ", ".join(f"{sum(r.verdict == v for r in rows)} {v}" for v in ("agrees", "differs", "n/a")))
