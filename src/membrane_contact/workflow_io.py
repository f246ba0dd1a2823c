"""Small I/O helpers for the workflow scripts: a log-file logger and the run table."""
from __future__ import annotations

import contextlib
import json
import time
import traceback
from pathlib import Path


@contextlib.contextmanager
def logger(path):
    """Yield ``log(msg)`` writing time-stamped lines to ``path``; record a failure's traceback
    there too (and re-raise)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    with open(path, "w") as fh:
        def log(msg):
            fh.write(f"[{time.perf_counter() - tic:9.3f} s] {msg}\n")
            fh.flush()

        try:
            yield log
        except BaseException:
            fh.write(traceback.format_exc())
            raise
        log("done")


def write_run_table(runs: dict, out, log_path) -> None:
    """Write the runs the target figures need (name -> run spec) as JSON."""
    with logger(log_path) as log:
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(dict(runs), indent=1, sort_keys=True) + "\n")
        log(f"{len(runs)} runs -> {out}")
