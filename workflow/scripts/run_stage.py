"""Command-line adapter (run by a shell rule): the runs of one figure at one stage.

    python run_stage.py STAGE --runs JSON --solver JSON --out DIR [--parents DIR] --log FILE

writes DIR/<run>.nc for each run of ``--runs`` (config.stage_runs) through
:func:`membrane_contact.runs.run_stage`, which also logs the per-run progress and a job summary.
"""
import argparse
import json

from membrane_contact.config import settings_of
from membrane_contact.runs import run_stage
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("stage", choices=["inflation", "deflation", "peel"])
ap.add_argument("--runs", required=True, help="run specs as JSON (name -> spec)")
ap.add_argument("--solver", required=True, help="config solver section as JSON")
ap.add_argument("--out", required=True)
ap.add_argument("--parents", default=None, help="directory of the parent inflation datasets")
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    run_stage(a.stage, json.loads(a.runs), settings_of(json.loads(a.solver)), a.out,
              parent_dir=a.parents, log=log)
