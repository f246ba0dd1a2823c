"""Benchmark of the whole pipeline: cold and warm full runs and the single-figure rerun, beside a
baseline commit, each in a fresh clone.

    python benchmarks/pipeline.py BASELINE [--rev REV] [--repeat 3] [--runs cold,warm,rerun]
                                  [--figure fig07] [--readme]

For each of ``BASELINE`` and ``REV`` (default ``HEAD``) a fresh clone (``git clone --shared``,
detached at the commit) under a temporary directory, with its own kernel cache
(``MEMBRANE_CONTACT_CACHE_DIR``) and ``PYTHONPATH=<clone>/src``. Per repetition, alternating
between the two commits (so both see the same load of a shared machine):

    cold    empty kernel cache, empty results/: ``snakemake --cores 2``
    warm    kernel cache kept, empty results/:  ``snakemake --cores 2`` (a clone whose cache
            is not filled yet gets one full run first, unmeasured)
    rerun   after a full run, one pressure of ``--figure``'s first panel edited in
            config/config.yaml (alternately +0.01 and back): ``snakemake
            results/figures/<figure>.pdf --cores 2``

(a rerun in a clone with nothing built first builds that figure's target, unmeasured). Each
measurement is the wall time and the CPU time (user + sys of snakemake and all its jobs,
``resource.getrusage(RUSAGE_CHILDREN)``); the table gives the median of the repetitions and the
ratio REV / BASELINE of the medians. On a shared machine compare CPU seconds: wall time depends
on the other load. ``--readme`` also writes the table into benchmarks/README.md (between the
``pipeline-table`` markers). No solver imports.
"""
from __future__ import annotations

import argparse
import datetime as dt
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "benchmarks" / "README.md"
MARK_BEGIN, MARK_END = "<!-- pipeline-table begin -->", "<!-- pipeline-table end -->"
RUNS = ("cold", "warm", "rerun")


def git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                          text=True).stdout.strip()


def snakemake_exe() -> str:
    exe = Path(sys.executable).with_name("snakemake")
    return str(exe) if exe.exists() else "snakemake"


class Clone:
    """A fresh clone of one commit with its own kernel cache."""

    def __init__(self, rev: str, base: Path):
        self.commit = git("rev-parse", "--verify", f"{rev}^{{commit}}")
        self.short = self.commit[:7]
        self.dir = base / f"clone-{self.short}"
        self.cache = base / f"kernel-cache-{self.short}"
        subprocess.run(["git", "clone", "-q", "--shared", "--no-checkout", str(ROOT),
                        str(self.dir)], check=True)
        git("checkout", "-q", "--detach", self.commit, cwd=self.dir)
        self.built = False  # results/ holds a built workflow
        self.primed = False  # the kernel cache holds this commit's kernels
        self.toggle = False

    def env(self) -> dict:
        env = dict(os.environ, PYTHONPATH=str(self.dir / "src"),
                   MEMBRANE_CONTACT_CACHE_DIR=str(self.cache))
        env.pop("NUMBA_CACHE_DIR", None)
        return env

    def snakemake(self, *targets) -> tuple[float, float]:
        """``(wall, cpu)`` seconds of ``snakemake --cores 2 [targets]`` in the clone."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        tic = time.perf_counter()
        out = subprocess.run([snakemake_exe(), "--cores", "2", *targets], cwd=self.dir,
                             env=self.env(), capture_output=True, text=True)
        wall = time.perf_counter() - tic
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if out.returncode != 0:
            sys.exit(f"{self.short}: snakemake {' '.join(targets)} failed:\n{out.stderr[-3000:]}")
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, cpu

    def full(self, cold: bool) -> tuple[float, float]:
        if cold:
            shutil.rmtree(self.cache, ignore_errors=True)
        elif not self.primed:  # a warm run needs a filled kernel cache: one run first, unmeasured
            self.full(cold=True)
        shutil.rmtree(self.dir / "results", ignore_errors=True)
        res = self.snakemake()
        self.built = self.primed = True
        return res

    def edit_pressure(self, figure: str) -> None:
        """Move one pressure of ``figure``'s first panel by +0.01, or back (alternately)."""
        cfg = self.dir / "config" / "config.yaml"
        text = cfg.read_text()
        start = re.search(rf"^  {figure}:\s*$", text, re.M)
        if start is None:
            sys.exit(f"{self.short}: no figure {figure!r} in config/config.yaml")
        m = re.compile(r"pressures:\s*\[([^\]]*)\]").search(text, start.end())
        values = m.group(1).split(",")
        i = next(j for j, v in enumerate(values) if float(v) != 0.0)
        new = float(values[i]) + (-0.01 if self.toggle else 0.01)
        values[i] = f" {new:.10g}" if values[i].startswith(" ") else f"{new:.10g}"
        self.toggle = not self.toggle
        cfg.write_text(text[:m.start(1)] + ",".join(values) + text[m.end(1):])

    def rerun(self, figure: str) -> tuple[float, float]:
        if not self.built:  # the figure's own chain is enough to start from
            self.snakemake(f"results/figures/{figure}.pdf")
            self.built = True
        self.edit_pressure(figure)
        return self.snakemake(f"results/figures/{figure}.pdf")


def table(results: dict, clones: list[Clone], runs, figure: str) -> str:
    base, new = clones
    rows = ["| run | " + " | ".join(f"CPU s, {c.short}" for c in clones)
            + " | CPU ratio | " + " | ".join(f"wall s, {c.short}" for c in clones) + " |",
            "|---|" + "---|" * (2 * len(clones) + 1)]
    label = {"cold": "cold (empty kernel cache, empty results/)",
             "warm": "warm (kernel cache kept, empty results/)",
             "rerun": f"rerun {figure} after editing one pressure"}
    for run in runs:
        med = {c.short: [statistics.median(v) for v in zip(*results[c.short][run])]
               for c in clones}  # (wall, cpu) medians
        ratio = med[new.short][1] / med[base.short][1]
        rows.append(f"| {label[run]} | " + " | ".join(f"{med[c.short][1]:.1f}" for c in clones)
                    + f" | {ratio:.2f} | "
                    + " | ".join(f"{med[c.short][0]:.1f}" for c in clones) + " |")
    return "\n".join(rows)


def write_readme(text: str) -> None:
    body = README.read_text()
    block = f"{MARK_BEGIN}\n{text}\n{MARK_END}"
    if MARK_BEGIN in body and MARK_END in body:
        body = re.sub(re.escape(MARK_BEGIN) + r".*?" + re.escape(MARK_END), lambda _: block,
                      body, flags=re.S)
    else:
        body = body.rstrip() + "\n\n## Pipeline: cold, warm and single-figure rerun\n\n" + block + "\n"
    README.write_text(body)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline", help="the commit to compare with")
    ap.add_argument("--rev", default="HEAD", help="the commit measured (default HEAD)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--runs", default=",".join(RUNS), help=f"subset of {','.join(RUNS)}")
    ap.add_argument("--figure", default="fig07", help="the figure of the rerun")
    ap.add_argument("--readme", action="store_true", help="write the table into benchmarks/README.md")
    ap.add_argument("--keep", action="store_true", help="keep the clones (path printed)")
    a = ap.parse_args(argv)
    runs = [r for r in a.runs.split(",") if r]
    bad = sorted(set(runs) - set(RUNS))
    if bad:
        ap.error(f"--runs: unknown {', '.join(bad)} (allowed: {', '.join(RUNS)})")
    base = Path(tempfile.mkdtemp(prefix="pipeline-bench-"))
    try:
        clones = [Clone(a.baseline, base), Clone(a.rev, base)]
        results = {c.short: {r: [] for r in runs} for c in clones}
        load = os.getloadavg()
        for rep in range(a.repeat):
            for c in (clones if rep % 2 == 0 else clones[::-1]):
                for run in runs:
                    res = (c.full(cold=True) if run == "cold" else c.full(cold=False)
                           if run == "warm" else c.rerun(a.figure))
                    results[c.short][run].append(res)
                    print(f"  rep {rep + 1} {c.short} {run:5s}: wall {res[0]:6.1f} s, "
                          f"cpu {res[1]:6.1f} s", flush=True)
        text = table(results, clones, runs, a.figure)
        when = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        note = (f"`python benchmarks/pipeline.py {a.baseline} --rev {a.rev} --repeat {a.repeat}"
                f" --runs {','.join(runs)}` ({when}, {os.cpu_count()} cpus, load average at "
                f"start {load[0]:.1f}; medians of {a.repeat}):\n\n")
        print()
        print(note + text)
        if a.readme:
            write_readme(note + text)
    finally:
        if a.keep:
            print(f"clones kept in {base}")
        else:
            shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
