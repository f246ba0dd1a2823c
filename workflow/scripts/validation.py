"""Command-line adapter (run by a shell rule): closed-form limits beside the solver.

    python validation.py --solver JSON --out FILE --log FILE

writes the table of :func:`membrane_contact.validation.validation` (the config's solver
settings) as markdown to FILE and its CPU time to the log.
"""
import argparse
import json
import time
from pathlib import Path

from membrane_contact.config import settings_of
from membrane_contact.validation import to_markdown, validation
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--solver", required=True, help="config solver section as JSON")
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    tic = time.process_time()
    settings = settings_of(json.loads(a.solver))
    rows = validation(settings, log=log)
    Path(a.out).write_text(to_markdown(rows, settings))
    log(f"{len(rows)} rows: " + ", ".join(f"{sum(r.verdict == v for r in rows)} {v}"
                                          for v in ("agrees", "differs"))
        + f"; {time.process_time() - tic:.2f} s CPU in the checks")
