"""The Snakemake workflow: dry-run plans, config errors before any work, exact incremental reruns.

Every test works on a temporary copy of the repository's Snakefile, workflow/, config/ and src/ so
the repository's results/ is never touched.
"""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def copy_workflow(dst: Path) -> Path:
    """A self-contained copy of the workflow in ``dst`` (the bytecode caches come along with
    src/; not the temporary files a concurrent import writes them through, ``*.pyc.<id>``, which
    may vanish mid-copy under ``pytest -n 2``)."""
    dst.mkdir(parents=True, exist_ok=True)
    for name in ("Snakefile", "workflow", "config", "src"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name,
                            ignore=shutil.ignore_patterns("*.egg-info", "*.pyc.*"))
        else:
            shutil.copy2(src, dst / name)
    return dst


def copy_built(built: Path, dst: Path) -> Path:
    """A copy at ``dst`` of the session's built workflow (conftest ``built_workflow``) with its
    results and Snakemake metadata, times preserved: up to date there
    (:func:`test_moved_or_copied_checkout_plans_nothing`), so a test starts from a complete run
    without solving it again."""
    shutil.copytree(built, dst, symlinks=True)
    return dst


@pytest.fixture
def wf(tmp_path):
    return copy_workflow(tmp_path)


def smk(wf, *args, timeout=600):
    return subprocess.run([*SNAKEMAKE, "--cores", "2", *args], cwd=wf, capture_output=True,
                          text=True, timeout=timeout)


def planned(out: str) -> dict[str, list[str]]:
    """Jobs of a dry run: rule -> outputs (first output of each job)."""
    jobs: dict[str, list[str]] = {}
    for rule, outputs in re.findall(r"^rule (\w+):\n(?:    .*\n)*?    output: (.*)$", out,
                                    flags=re.M):
        jobs.setdefault(rule, []).append(outputs.split(",")[0].strip())
    return jobs


def runs_of(jobs) -> set[str]:
    """Solve jobs of a plan as '<figure>' (one job computes all runs of a figure, every stage)."""
    return {Path(o).name for o in jobs.get("solve", [])}


def test_dry_run_fig07_plans_only_fig07_runs(wf):
    res = smk(wf, "-n", "results/figures/fig07.pdf")
    assert res.returncode == 0, res.stderr
    jobs = planned(res.stdout)
    assert runs_of(jobs) == {"fig07"}
    assert jobs["figure"] == ["results/figures/fig07.pdf"]
    assert set(jobs) == {"numba_cache", "solve", "figure"}
    assert jobs["numba_cache"] == ["results/grid/numba-free.txt"]  # no adhesive kernels needed
    # the runs of that job: Fig 7's two panels, both beta = 1 (no beta = 2 run)
    sys.path.insert(0, str(wf / "src"))
    from membrane_contact import config as mcconfig

    cfg = mcconfig.validate(yaml.safe_load((wf / "config" / "config.yaml").read_text()),
                            wf / "workflow/schemas/config.schema.yaml")
    runs = mcconfig.stage_runs(cfg, "fig07", "inflation")
    assert set(runs) == {"fig07a", "fig07b"}
    assert {r["case"]["beta"] for r in runs.values()} == {1.0}


@pytest.mark.slow
def test_dry_run_all_plans_every_figure(wf):
    res = smk(wf, "-n")
    assert res.returncode == 0, res.stderr
    jobs = planned(res.stdout)
    assert len(jobs["figure"]) == 12 and jobs["grid"] == ["results/grid/runs.json"]
    assert runs_of(jobs) == {f"fig{i:02d}" for i in range(1, 13)}  # inflation, deflation, peel
    assert jobs["solve"].count("results/runs/fig05") == 1
    assert sorted(jobs["numba_cache"]) == ["results/grid/numba-adhesive.txt",
                                           "results/grid/numba-free.txt"]
    assert jobs["paper_comparison"] == ["results/paper_comparison.md"]
    assert "archive" not in jobs  # a separate target


@pytest.mark.slow
def test_dry_run_archive_target(wf):
    jobs = planned(smk(wf, "-n", "archive_verify").stdout)
    sys.path.insert(0, str(wf / "src"))
    from membrane_contact.archive import archive_name

    assert jobs["archive"] == [f"results/archive/{archive_name()}.tar.gz"]
    assert jobs["archive_verify"][0].endswith(".verified.txt")
    assert len(jobs["figure"]) == 12 and jobs["paper_comparison"]


@pytest.mark.slow
def test_profiles(wf):
    """The default profile is picked up automatically; the SLURM profile parses and plans (with
    the executor overridden: the tests do not need snakemake-executor-plugin-slurm)."""
    shutil.copytree(ROOT / "profiles", wf / "profiles")
    for name in ("default", "slurm"):
        prof = yaml.safe_load((wf / "profiles" / name / "config.yaml").read_text())
        assert isinstance(prof, dict) and prof
    res = smk(wf, "-n", "results/figures/fig07.pdf")
    assert res.returncode == 0, res.stderr
    assert "workflow specific profile profiles/default" in res.stderr
    assert runs_of(planned(res.stdout)) == {"fig07"}
    res = smk(wf, "-n", "--profile", "profiles/slurm", "--executor", "local",
              "results/figures/fig07.pdf")
    assert res.returncode == 0, res.stderr
    assert runs_of(planned(res.stdout)) == {"fig07"}


# the first case in the fast loop (the workflow's config-error path); the others are the same
# path with other messages (in-process: tests/test_config.py), so they run with the slow tests
@pytest.mark.parametrize("where, key, value, expected", [
    (("figures", "fig03", "panels", "a"), "beta", 0.5,
     "config error: figures.fig03.panels.a.beta = 0.5: must be >= 1"),
    pytest.param(("figures", "fig07", "panels", "b"), "k", -1,
                 "config error: figures.fig07.panels.b.k = -1: must be >= 0",
                 marks=pytest.mark.slow),
    pytest.param(("defaults",), "l", 0.0, "config error: defaults.l = 0.0: must be > 0",
                 marks=pytest.mark.slow),
    pytest.param(("figures", "fig07", "panels", "a"), "alpha", -0.5,
                 "config error: figures.fig07.panels.a.alpha = -0.5: must be >= 0",
                 marks=pytest.mark.slow),
    pytest.param(("figures", "fig07", "panels", "a"), "colour", "red",
                 "config error: figures.fig07.panels.a.colour: unknown key (allowed: ",
                 marks=pytest.mark.slow),
])
def test_bad_config_fails_before_any_work(wf, where, key, value, expected):
    cfg = yaml.safe_load((wf / "config" / "config.yaml").read_text())
    node = cfg
    for w in where:
        node = node[w]
    node[key] = value
    (wf / "bad.yaml").write_text(yaml.safe_dump(cfg))
    for args in (["-n", "results/figures/fig07.pdf"], ["results/figures/fig07.pdf"]):
        res = smk(wf, *args, "--configfile", "bad.yaml")
        assert res.returncode != 0
        lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
        # snakemake itself may note that --configfile extends config/config.yaml; then our line
        errors = [ln for ln in lines if "error" in ln.lower()]
        assert len(errors) == 1 and errors[0] == lines[-1], res.stderr
        assert errors[0].startswith(expected), res.stderr
        assert "Traceback" not in res.stderr + res.stdout
    assert not (wf / "results").exists()


@pytest.mark.slow
@pytest.mark.xdist_group("built_workflow")
def test_edit_fig07_entry_reruns_only_fig07(built_workflow, tmp_path):
    # a copy of the session's complete run (the same runs and figures of Fig 3 and Fig 7 as a
    # fresh run of the two targets), up to date there
    wf = copy_built(built_workflow, tmp_path / "wf")
    assert (wf / "results/runs/fig07/inflation/fig07a.nc").is_file()
    assert (wf / "results/figures/fig07.png").is_file()
    res = smk(wf, "-n", "results/figures/fig07.pdf", "results/figures/fig03.pdf")
    assert res.returncode == 0, res.stderr
    assert planned(res.stdout) == {}

    cfg = yaml.safe_load((wf / "config" / "config.yaml").read_text())
    cfg["figures"]["fig07"]["panels"]["a"]["pressures"][-1] = 5.9
    (wf / "edited.yaml").write_text(yaml.safe_dump(cfg))
    res = smk(wf, "-n", "results/figures/fig07.pdf", "results/figures/fig03.pdf",
              "--configfile", "edited.yaml")
    assert res.returncode == 0, res.stderr
    jobs = planned(res.stdout)
    assert runs_of(jobs) == {"fig07"}  # Fig 7's runs only; Fig 3 untouched
    assert jobs["figure"] == ["results/figures/fig07.pdf"]

    # a caption (plotting-only) edit reruns the figure, no solve
    cfg = yaml.safe_load((wf / "config" / "config.yaml").read_text())
    cfg["figures"]["fig07"]["caption"] += " Edited."
    (wf / "caption.yaml").write_text(yaml.safe_dump(cfg))
    jobs = planned(smk(wf, "-n", "results/figures/fig07.pdf", "--configfile",
                       "caption.yaml").stdout)
    assert jobs == {"figure": ["results/figures/fig07.pdf"]}

    # editing plotting code reruns figures only (snakemake compares checksums: edit, not touch)
    with open(wf / "src/membrane_contact/plotting/figures.py", "a") as fh:
        fh.write("# edited\n")
    jobs = planned(smk(wf, "-n", "results/figures/fig07.pdf", "results/figures/fig03.pdf").stdout)
    assert set(jobs) == {"figure"} and len(jobs["figure"]) == 2

    # editing solver code reruns the solves
    with open(wf / "src/membrane_contact/solvers.py", "a") as fh:
        fh.write("# edited\n")
    jobs = planned(smk(wf, "-n", "results/figures/fig07.pdf").stdout)
    assert runs_of(jobs) == {"fig07"}


@pytest.mark.slow
def test_lint_is_clean(wf):
    """`snakemake --lint` reports nothing (rules only in the stage files, helpers in common.smk)."""
    res = smk(wf, "--lint")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Congratulations, your workflow is in a good condition!" in res.stdout + res.stderr


def test_readme_schema_is_generated():
    """The README's dataset-schema section equals `python -m membrane_contact.archive schema`."""
    from membrane_contact.archive import schema_tables

    text = (ROOT / "README.md").read_text()
    section = text.split("<!-- schema:begin -->\n", 1)[1].split("<!-- schema:end -->", 1)[0]
    assert section == schema_tables(), "regenerate: python -m membrane_contact.archive schema"


# ----------------------------------------------------------------------------------------------
# what reruns: code inputs derived from the imports, relative paths


def _fake_complete_run(wf, *targets):
    """Every output of ``targets`` (default: all) present and recorded as up to date, without
    solving: empty stand-ins, then ``--touch`` (which stores Snakemake's metadata: inputs, code,
    params), so that rerun plans can be tested in seconds."""
    res = smk(wf, "-n", *targets)
    assert res.returncode == 0, res.stderr
    outs = [o.strip() for line in re.findall(r"^    output: (.*)$", res.stdout, flags=re.M)
            for o in line.split(",")]
    assert outs
    for o in outs:
        p = wf / o
        if re.fullmatch(r"results/runs/\w+", o):
            p.mkdir(parents=True, exist_ok=True)
        else:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text("stand-in\n")
    res = smk(wf, "--touch", "--forceall", *targets)  # forced: records every job's metadata
    assert res.returncode == 0, res.stderr
    res = smk(wf, "-n", *targets)
    assert planned(res.stdout) == {} and "missing provenance" not in res.stdout, res.stdout


def _edit(path: Path):
    with open(path, "a") as fh:
        fh.write("# edited\n")


@pytest.mark.slow
def test_code_inputs_follow_the_imports(wf):
    """An edit to a module reruns exactly the jobs whose scripts import it (directly or not)."""
    _fake_complete_run(wf)
    n_fig = len(yaml.safe_load((wf / "config" / "config.yaml").read_text())["targets"])
    pkg = wf / "src" / "membrane_contact"

    _edit(pkg / "analysis.py")  # imported by plotting and the paper comparison, not the solver
    jobs = planned(smk(wf, "-n").stdout)
    assert set(jobs) == {"figure", "paper_comparison"} and len(jobs["figure"]) == n_fig
    smk(wf, "--touch")

    _edit(pkg / "plotting" / "figures.py")  # the figures only
    jobs = planned(smk(wf, "-n").stdout)
    assert set(jobs) == {"figure"} and len(jobs["figure"]) == n_fig
    smk(wf, "--touch")

    _edit(pkg / "claims.py")  # the paper comparison only
    assert planned(smk(wf, "-n").stdout) == {"paper_comparison": ["results/paper_comparison.md"]}
    smk(wf, "--touch")

    _edit(pkg / "physics.py")  # every solve, the kernels, and what reads the runs
    jobs = planned(smk(wf, "-n").stdout)
    assert {"numba_cache", "solve", "figure", "paper_comparison"} <= set(jobs)
    assert len(jobs["solve"]) == n_fig
    assert "grid" not in jobs  # the run table imports no solver code


@pytest.mark.slow
def test_moved_or_copied_checkout_plans_nothing(wf, tmp_path_factory):
    """Code inputs are relative paths: a checkout moved (or copied with its metadata and times)
    to another folder is up to date there."""
    _fake_complete_run(wf)
    moved = tmp_path_factory.mktemp("elsewhere") / "checkout"
    shutil.move(wf, moved)
    res = smk(moved, "-n")
    assert res.returncode == 0, res.stderr
    assert planned(res.stdout) == {} and "missing provenance" not in res.stdout, res.stdout
    copied = tmp_path_factory.mktemp("copy") / "checkout"
    shutil.copytree(moved, copied)  # copy2: times preserved
    assert planned(smk(copied, "-n").stdout) == {}


# ----------------------------------------------------------------------------------------------
# an interrupted run


def _datasets(wf, fig="*"):
    import xarray as xr

    out = {}
    for f in sorted((wf / "results" / "runs").glob(f"{fig}/*/*.nc")):
        with xr.open_dataset(f) as ds:
            out[str(f.relative_to(wf))] = ds.load()
    return out


@pytest.mark.slow
@pytest.mark.xdist_group("built_workflow")
def test_killed_run_unlock_and_rerun_equals_an_uninterrupted_run(built_workflow, tmp_path):
    """kill -9 mid-run: the next run stops on Snakemake's lock, ``--unlock`` clears it, and the
    rerun finishes with datasets equal to those of a run that was never interrupted (README,
    "After an interrupted run"): the session's complete run (its Fig 5 datasets)."""
    import os
    import signal
    import time

    target = "results/figures/fig05.pdf"
    ref = built_workflow
    assert (ref / target).is_file()

    wf = copy_workflow(tmp_path / "killed")
    shutil.copytree(ROOT / "profiles", wf / "profiles")  # as a user runs it: rerun-incomplete
    proc = subprocess.Popen([*SNAKEMAKE, "--cores", "2", target], cwd=wf,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    first = wf / "results" / "runs" / "fig05" / "inflation"
    deadline = time.monotonic() + 300
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # kill while the solve jobs run
    assert proc.poll() is None, "the run finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # the run and every job it started
    proc.wait()

    res = smk(wf, target)
    assert res.returncode != 0 and "locked" in res.stderr + res.stdout
    assert smk(wf, "--unlock").returncode == 0
    res = smk(wf, target)
    assert res.returncode == 0, res.stderr
    got, want = _datasets(wf), _datasets(ref, "fig05")
    assert set(got) == set(want) and got
    for name, ds in want.items():
        for var in ds.variables:
            a, b = got[name][var].values, ds[var].values
            assert a.shape == b.shape and (a.tobytes() == b.tobytes()), (name, var)
