"""Command-line adapter (run by a shell rule): the points of one chunk of a parameter study.

    python study_chunk.py --task JSON --points JSON --solver JSON --out FILE --log FILE
"""
import argparse
import json

from membrane_contact import datasets
from membrane_contact.config import settings_of
from membrane_contact.quantities import run_chunk
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--task", required=True, help="studies.task of the study as JSON")
ap.add_argument("--points", required=True, help="the chunk's points as JSON")
ap.add_argument("--solver", required=True, help="config solver section as JSON")
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    points = json.loads(a.points)
    ds = run_chunk(json.loads(a.task), points, settings_of(json.loads(a.solver)), log=log)
    datasets.write_study(ds, a.out)
    log(f"{len(points)} points: " + ", ".join(
        f"{int((ds['status'] == s).sum())} status {s}" for s in (0, 1, 2)))
