"""Command-line adapter (run by a shell rule): the runs of one figure at one stage.

    python run_stage.py STAGE --runs JSON --solver JSON --out DIR [--parents DIR] --log FILE

writes DIR/<run>.nc for each run of ``--runs`` (config.stage_runs) through the public API
(``membrane_contact.inflate``, ``deflate``, ``peel_sweep``), logging the per-run progress and a
job summary. Deflation and peel runs read their parent adhesive inflation from
``--parents``/<parent>.nc.
"""
import argparse
import json
import time
from pathlib import Path

from membrane_contact import Case, deflate, inflate, peel_sweep
from membrane_contact import datasets
from membrane_contact.config import settings_of
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("stage", choices=["inflation", "deflation", "peel"])
ap.add_argument("--runs", required=True, help="run specs as JSON (name -> spec)")
ap.add_argument("--solver", required=True, help="config solver section as JSON")
ap.add_argument("--out", required=True)
ap.add_argument("--parents", default=None, help="directory of the parent inflation datasets")
ap.add_argument("--log", required=True)
a = ap.parse_args()
specs, settings, out = json.loads(a.runs), settings_of(json.loads(a.solver)), Path(a.out)
with logger(a.log) as log:
    out.mkdir(parents=True, exist_ok=True)
    job_tic = time.perf_counter()
    log(f"{a.stage}: {len(specs)} run(s): {', '.join(specs)}")
    states, residuals = 0, []
    for name, spec in specs.items():
        tic = time.perf_counter()
        if a.stage == "inflation":
            ds = inflate(Case(**spec["case"]), settings, spec["pressures"], spec["p_end"], log=log)
        else:
            parent = datasets.read(Path(a.parents) / f"{spec['parent']}.nc")
            if a.stage == "deflation":
                ds = deflate(parent, settings, spec["pressures"], spec["p_start"],
                             peel_dx=spec.get("peel_dx"), name=name, log=log)
            else:
                ds = peel_sweep(parent, settings, spec["pressures"], spec["n_extent"], name=name,
                                log=log)
        datasets.write(ds, out / f"{name}.nc")
        log(f"[{name}] {a.stage} written ({time.perf_counter() - tic:.3f} s)")
        states += ds.sizes.get("step", ds.sizes.get("point", 0))
        if "residual" in ds:
            residuals.append(float(ds["residual"].max()))
    unit = "peel states" if a.stage == "peel" else "load steps"
    log(f"summary {a.stage}: {len(specs)} run(s), {states} {unit}, "
        f"{time.perf_counter() - job_tic:.2f} s, max residual "
        + (f"{max(residuals):.2e}" if residuals else "n/a (peel datasets carry G, not residuals)"))
