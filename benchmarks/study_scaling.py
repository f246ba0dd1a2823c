"""Benchmark: a 400-point onset-and-indentation study through the workflow on this machine.

    python benchmarks/study_scaling.py [--repeats 3] [--cores 2] [--chunk-size 25 50]

For each chunk size: a fresh copy of the workflow in a temporary directory whose config holds one
study (alpha 20 values x beta 20 values, onset + indentation at p = 6, k = 50, l = 0.5), then
``snakemake --cores N results/studies/bench400.nc`` timed end to end (planning, the chunk jobs,
the gather and its figure). The kernel cache is warmed first (one untimed run of the
``numba_cache`` jobs), as on any machine after the first run; the cold compile is reported once
separately. Prints a markdown table: median and spread of the wall time over the repeats, jobs,
points per second, and the per-point solve time (median, max) from the dataset's ``wall_time``.
"""
from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
STUDY = {
    "description": "benchmark: 400 points, onset and indentation",
    "sweep": {"alpha": {"start": 0.0, "stop": 0.3, "num": 20},
              "beta": {"start": 1.0, "stop": 2.0, "num": 20}},
    "fixed": {"k": 50, "l": 0.5},
    "quantities": [{"name": "onset"}, {"name": "indentation", "p": 6}],
}


def copy_workflow(dst: Path, chunk_size: int) -> Path:
    dst.mkdir(parents=True)
    for name in ("Snakefile", "workflow", "config", "src"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("*.egg-info",
                                                                           "__pycache__"))
        else:
            shutil.copy2(src, dst / name)
    cfg = yaml.safe_load((dst / "config" / "config.yaml").read_text())
    cfg["studies"] = {"bench400": {**STUDY, "chunk_size": chunk_size}}
    (dst / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return dst


def smk(wf: Path, cores: int, *targets) -> float:
    tic = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(cores), *targets, "--quiet", "all"], cwd=wf, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(res.stderr[-3000:])
    return time.perf_counter() - tic


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--chunk-size", type=int, nargs="+", default=[25, 50])
    a = ap.parse_args()
    import xarray as xr

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        warm = copy_workflow(Path(tmp) / "warm", 25)
        compile_s = smk(warm, a.cores, "results/grid/numba-free.txt",
                        "results/grid/numba-adhesive.txt")
        for size in a.chunk_size:
            walls, per_point, jobs = [], [], 0
            for r in range(a.repeats):
                wf = copy_workflow(Path(tmp) / f"c{size}_{r}", size)
                # the kernel markers are the one-time compile (cache warm): not timed
                smk(wf, a.cores, "results/grid/numba-free.txt", "results/grid/numba-adhesive.txt")
                walls.append(smk(wf, a.cores, "results/studies/bench400.nc"))
                with xr.open_dataset(wf / "results/studies/bench400.nc") as ds:
                    per_point = ds["wall_time"].values.ravel()
                    n_fail = int((ds["status"].values == 2).sum())
                jobs = len(list((wf / "results/studies/bench400/chunks").glob("*.nc")))
            med = statistics.median(walls)
            rows.append((size, jobs, med, min(walls), max(walls), 400 / med,
                         statistics.median(per_point) * 1e3, per_point.max() * 1e3, n_fail))
    print(f"kernel compile or cache load (first run, untimed below): {compile_s:.1f} s\n")
    print("| chunk_size | jobs | wall median [s] | min | max | points/s | per point median [ms] "
          "| per point max [ms] | failed |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[3]:.1f} | {r[4]:.1f} | {r[5]:.1f} | "
              f"{r[6]:.0f} | {r[7]:.0f} | {r[8]} |")


if __name__ == "__main__":
    main()
