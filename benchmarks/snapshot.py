"""Snapshot the datasets a revision produces, for the refactor equality check.

    python benchmarks/snapshot.py REV OUT [--parts full,studies,robustness] [--keep-checkout]

Makes a clean ``git worktree`` of REV (detached, under a temporary directory; or reuses
``OUT/src-checkout`` if it exists), and runs there, with ``PYTHONPATH=<checkout>/src`` and
``MEMBRANE_CONTACT_CACHE_DIR=OUT/kernel-cache`` (kernel caches of different revisions never mix):

    full        snakemake --cores 2                                   (the reproduction)
    studies     snakemake --cores 2 studies                           (results/studies/*.nc)
    robustness  snakemake --cores 2 results/benchmarks/robustness.nc  (the robustness map)

Each part starts from an empty ``results/`` (a part never reuses another part's outputs; the
kernel cache is shared by the parts of one snapshot). After each part every ``results/**.nc``
(and ``results/paper_comparison.md``) is copied to ``OUT/<part>/`` (same relative paths), the
Snakemake output to ``OUT/logs/<part>.log``; ``OUT/info.txt`` gets the revision, the commands, the
wall and CPU (user + sys of the children, ``resource.getrusage``) time of each part. The temporary
worktree is removed afterwards (``git worktree remove --force``). Compare two snapshots with
``benchmarks/compare_datasets.py``. No solver imports.
"""
from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {"full": [], "studies": ["studies"], "robustness": ["results/benchmarks/robustness.nc"]}
EXTRA = ("paper_comparison.md",)  # copied besides the .nc files (relative to results/)


def git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                          text=True).stdout.strip()


def snakemake_cmd() -> list[str]:
    exe = Path(sys.executable).with_name("snakemake")
    return [str(exe) if exe.exists() else "snakemake", "--cores", "2"]


def checkout(rev: str, out: Path, keep: bool) -> tuple[Path, bool]:
    """The checkout to run in and whether it is ours to remove."""
    reuse = out / "src-checkout"
    commit = git("rev-parse", "--verify", f"{rev}^{{commit}}")
    if reuse.exists():
        head = git("rev-parse", "HEAD", cwd=reuse)
        if head != commit:
            sys.exit(f"{reuse} is at {head}, not {rev} ({commit})")
        if git("status", "--porcelain", "--untracked-files=no", cwd=reuse):
            sys.exit(f"{reuse} has local changes")
        return reuse, False
    where = reuse if keep else Path(tempfile.mkdtemp(prefix="snapshot-")) / "checkout"
    git("worktree", "add", "--detach", str(where), commit)
    return where, not keep


def run_part(part: str, wt: Path, out: Path, env: dict) -> dict:
    shutil.rmtree(wt / "results", ignore_errors=True)  # every part from scratch
    cmd = snakemake_cmd() + TARGETS[part]
    (out / "logs").mkdir(parents=True, exist_ok=True)
    log = out / "logs" / f"{part}.log"
    print(f"[{part}] {' '.join(cmd)}  (cwd {wt}, log {log})", flush=True)
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    with open(log, "w") as fh:
        rc = subprocess.run(cmd, cwd=wt, env=env, stdout=fh, stderr=subprocess.STDOUT).returncode
    wall, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    dest = out / part
    shutil.rmtree(dest, ignore_errors=True)
    res = wt / "results"
    files = sorted(res.rglob("*.nc")) + [res / e for e in EXTRA if (res / e).exists()]
    for f in files:
        target = dest / f.relative_to(res)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, target)
    print(f"[{part}] rc {rc}, wall {wall:.1f} s, cpu {cpu:.1f} s, {len(files)} files -> {dest}",
          flush=True)
    return dict(part=part, cmd=" ".join(cmd), rc=rc, wall=wall, cpu=cpu, files=len(files))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev")
    ap.add_argument("out")
    ap.add_argument("--parts", default="full,studies,robustness")
    ap.add_argument("--keep-checkout", action="store_true",
                    help="make the worktree at OUT/src-checkout and leave it there")
    a = ap.parse_args(argv)
    parts = [p.strip() for p in a.parts.split(",") if p.strip()]
    if bad := [p for p in parts if p not in TARGETS]:
        ap.error(f"unknown part(s) {bad}; choose from {list(TARGETS)}")
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    wt, ours = checkout(a.rev, out, a.keep_checkout)
    rows = []
    try:
        commit = git("rev-parse", "HEAD", cwd=wt)
        env = dict(os.environ, PYTHONPATH=str(wt / "src"),
                   MEMBRANE_CONTACT_CACHE_DIR=str(out / "kernel-cache"))
        probe = subprocess.run([sys.executable, "-c", "import membrane_contact as m; "
                                "print(m.__file__)"], env=env, cwd=wt, capture_output=True,
                               text=True).stdout.strip()
        if not probe.startswith(str(wt)):
            sys.exit(f"membrane_contact imports from {probe!r}, not from {wt}")
        started = dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")
        load = os.getloadavg()
        for part in parts:
            rows.append(run_part(part, wt, out, env))
    finally:
        if ours:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT)
            shutil.rmtree(wt.parent, ignore_errors=True)
            subprocess.run(["git", "worktree", "prune"], cwd=ROOT)
    lines = [f"# snapshot {a.rev} ({commit})", f"started: {started}",
             f"host: {platform.node()} {platform.platform()}, {os.cpu_count()} cpus, "
             f"load average at start {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}",
             f"python: {sys.executable} {platform.python_version()}",
             f"checkout: {wt}{' (removed)' if ours else ''}",
             f"env: PYTHONPATH={wt / 'src'} MEMBRANE_CONTACT_CACHE_DIR={out / 'kernel-cache'}",
             f"membrane_contact imported from: {probe}", ""]
    for r in rows:
        lines += [f"[{r['part']}] command: {r['cmd']}",
                  f"[{r['part']}] exit {r['rc']}, wall {r['wall']:.1f} s, cpu {r['cpu']:.1f} s "
                  f"(user+sys of children), {r['files']} files in {r['part']}/", ""]
    with open(out / "info.txt", "a") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return int(any(r["rc"] for r in rows))


if __name__ == "__main__":
    sys.exit(main())
