"""Recovery benchmark of membrane_contact.fits (issue 24): not a test, a measurement.

For each worked example of membrane_contact.fits.synthetic.EXAMPLES (the config entries
`fits.prestretched_stiff` and `fits.adhesive_beta1`), the noise-free rows are made once (by
collocation, or for the adhesive case the shooting at n = 400) and R noise replicas are drawn
(seeds 1000..1000+R-1); each is fitted with the config entry (samples: 0, the intervals are the
profile ones). Reported per parameter: coverage of the 95 % intervals, median bias and median
half-width; pooled coverage over all intervals. Acceptance (issue 24): pooled coverage in
90-98 % over >= 200 intervals, |median bias| < 1/3 of the median half-width.

    PYTHONPATH=src python benchmarks/fit_recovery.py [--replicas 30] [--cases A B] [--jobs 2]
        [--out results/benchmarks/fit_recovery]
    PYTHONPATH=src python benchmarks/fit_recovery.py --from-log LOG [LOG ...]   # partial runs

Writes <out>.json (every replica) and <out>.md (the table). A 30-replica run costs about
30 x 25 s (frictionless) + 30 x 75 s (adhesive with w) of single-core time on an idle machine.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))


def _one(args):
    name, entry, rows, seed, tmp = args
    from membrane_contact.fits import synthetic
    from membrane_contact.fits.steps import fit

    f = Path(tmp) / f"{name}_{seed}.csv"
    synthetic.make(name, f, seed, rows=rows)
    cfg = {**entry, "data": str(f), "samples": 0, "curve_points": 4}
    tic = time.perf_counter()
    try:
        ds = fit(cfg, name, log=lambda *_: None, seed=seed)
    except Exception as err:  # noqa: BLE001 - a failed replica is recorded, not fatal
        return {"case": name, "seed": seed, "error": str(err)}
    out = {"case": name, "seed": seed, "seconds": time.perf_counter() - tic, "params": {}}
    for i, p in enumerate(ds["param"].values):
        out["params"][str(p)] = dict(est=float(ds["estimate"][i]), lo=float(ds["ci95_low"][i]),
                                     hi=float(ds["ci95_high"][i]),
                                     true=float(ds.attrs[f"true_{p}"]), flag=int(ds["flag"][i]))
    return out


def summary(results) -> tuple[str, dict]:
    lines = ["| case | parameter | intervals | coverage | median bias | median half-width | "
             "bias/half-width |", "|---|---|---|---|---|---|---|"]
    pooled = []
    stats = {}
    for case in sorted({r["case"] for r in results}):
        rs = [r for r in results if r["case"] == case and "params" in r]
        for p in rs[0]["params"] if rs else []:
            v = [r["params"][p] for r in rs]
            cover = [x["lo"] <= x["true"] <= x["hi"] for x in v]
            pooled += cover
            bias = float(np.median([x["est"] - x["true"] for x in v]))
            half = float(np.median([(x["hi"] - x["lo"]) / 2 for x in v]))
            stats[f"{case}.{p}"] = dict(coverage=float(np.mean(cover)), bias=bias, half=half)
            lines.append(f"| {case} | {p} | {len(v)} | {np.mean(cover):.0%} | {bias:.4g} | "
                         f"{half:.4g} | {abs(bias) / half:.2f} |")
    failed = sum("error" in r for r in results)
    lines += ["", f"Pooled coverage: {np.mean(pooled):.1%} of {len(pooled)} intervals "
                  f"(acceptance 90-98 %, >= 200); failed replicas: {failed}."]
    return "\n".join(lines), stats


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replicas", type=int, default=30)
    ap.add_argument("--cases", nargs="+", default=["prestretched_stiff", "adhesive_beta1"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="results/benchmarks/fit_recovery")
    ap.add_argument("--from-log", nargs="+", help="only summarise the JSON lines of earlier runs")
    a = ap.parse_args()
    if a.from_log:
        rows = [json.loads(ln) for f in a.from_log for ln in Path(f).read_text().splitlines()
                if ln.startswith("{")]
        print(summary(rows)[0])
        return
    from membrane_contact.fits import synthetic

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["fits"]
    tasks = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.cases:
            rows = synthetic.exact(synthetic.EXAMPLES[name])
            tasks += [(name, cfg[name], rows, 1000 + i, tmp) for i in range(a.replicas)]
        with ProcessPoolExecutor(a.jobs) as pool:
            results = []
            for r in pool.map(_one, tasks):
                results.append(r)
                print(json.dumps(r), flush=True)
    table, _ = summary(results)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(results, indent=1))
    out.with_suffix(".md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
