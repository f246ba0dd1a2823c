"""Command-line adapter (run by a shell rule): all runs of one figure, stage by stage.

    python run_figure.py --runs JSON --solver JSON --out DIR --log FILE

writes DIR/<stage>/<run>.nc for each run of ``--runs`` (config.figure_runs) through the public
API (``membrane_contact.inflate``, ``deflate``, ``peel_sweep``), the stages in pipeline order
(inflation, deflation, peel), logging the per-run progress and a summary per stage. Deflation
and peel runs read their parent adhesive inflation from DIR/inflation/<parent>.nc, written
earlier in the same job.
"""
import argparse
import json
import time
from pathlib import Path

from membrane_contact import Case, deflate, inflate, peel_sweep
from membrane_contact import datasets
from membrane_contact.config import STAGES, settings_of
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--runs", required=True, help="run specs as JSON (name -> spec)")
ap.add_argument("--solver", required=True, help="config solver section as JSON")
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
specs, settings, out = json.loads(a.runs), settings_of(json.loads(a.solver)), Path(a.out)


def run(stage, name, spec, log):
    """The dataset of one run."""
    if stage == "inflation":
        return inflate(Case(**spec["case"]), settings, spec["pressures"], spec["p_end"], log=log)
    parent = datasets.read(out / "inflation" / f"{spec['parent']}.nc")
    if stage == "deflation":
        return deflate(parent, settings, spec["pressures"], spec["p_start"],
                       peel_dx=spec.get("peel_dx"), name=name, log=log)
    return peel_sweep(parent, settings, spec["pressures"], spec["n_extent"], name=name, log=log)


with logger(a.log) as log:
    for stage in STAGES:
        names = [n for n, s in specs.items() if s["stage"] == stage]
        if not names:
            continue
        (out / stage).mkdir(parents=True, exist_ok=True)
        stage_tic = time.perf_counter()
        log(f"{stage}: {len(names)} run(s): {', '.join(names)}")
        states, residuals = 0, []
        for name in names:
            tic = time.perf_counter()
            ds = run(stage, name, specs[name], log)
            datasets.write(ds, out / stage / f"{name}.nc")
            log(f"[{name}] {stage} written ({time.perf_counter() - tic:.3f} s)")
            states += ds.sizes.get("step", ds.sizes.get("point", 0))
            if "residual" in ds:
                residuals.append(float(ds["residual"].max()))
        unit = "peel states" if stage == "peel" else "load steps"
        log(f"summary {stage}: {len(names)} run(s), {states} {unit}, "
            f"{time.perf_counter() - stage_tic:.2f} s, max residual "
            + (f"{max(residuals):.2e}" if residuals else "n/a (peel datasets carry G, not residuals)"))
