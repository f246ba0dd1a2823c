"""Command-line adapter (run by a shell rule): draw one figure from its run datasets.

    python figure.py --spec JSON --runs DIR [DIR ...] --pdf FILE --png FILE --log FILE

(DIR: a figure's run directory, results/runs/{fig}, one subdirectory per stage)
"""
import argparse
import json

from membrane_contact import datasets
from membrane_contact.plotting import make_figure, save
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--spec", required=True, help="config.figure_spec as JSON")
ap.add_argument("--runs", nargs="+", required=True, help="run directories (results/runs/{fig})")
ap.add_argument("--pdf", required=True)
ap.add_argument("--png", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    runs = datasets.read_runs(a.runs)
    save(make_figure(json.loads(a.spec), runs), [a.pdf, a.png], log=log)
