"""Command-line adapter (run by a shell rule): a study's chunks -> one dataset and its figure.

    python study_gather.py --name NAME --study JSON --chunks FILE [FILE ...] --nc FILE --pdf FILE
        --png FILE --log FILE
"""
import argparse
import json

from membrane_contact import datasets
from membrane_contact.plotting import save
from membrane_contact.plotting.studies import study_figure
from membrane_contact.studies import gather
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--name", required=True)
ap.add_argument("--study", required=True, help="resolved study spec as JSON")
ap.add_argument("--chunks", nargs="+", required=True)
ap.add_argument("--nc", required=True)
ap.add_argument("--pdf", required=True)
ap.add_argument("--png", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    ds = gather(a.name, json.loads(a.study), [datasets.read(f) for f in a.chunks])
    datasets.write_study(ds, a.nc)
    save(study_figure(ds), [a.pdf, a.png], log=log)
    log(f"study {a.name}: {ds['status'].size} points, "
        f"{int((ds['status'] == 2).sum())} failed")
