"""Command-line adapter (run by a shell rule): write the run table (results/grid/runs.json).

    python grid.py --runs JSON --out FILE --log FILE
"""
import argparse
import json

from membrane_contact.workflow_io import write_run_table

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--runs", required=True, help="config.runs_for as JSON (name -> run spec)")
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
write_run_table(json.loads(a.runs), a.out, a.log)
