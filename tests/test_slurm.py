"""The SLURM profile for real: a small target built through snakemake-executor-plugin-slurm on a
running cluster gives exactly the datasets of a local run.

Opt-in (it needs a cluster and the plugin; plain ``pytest -q`` skips it)::

    pip install -e ".[slurm]"
    scripts/slurm-local up                      # or any real cluster (login node)
    eval "$(scripts/slurm-local env)"
    MC_SLURM=1 pytest -q -m slurm tests/test_slurm.py
    scripts/slurm-local down

Settings (environment):

- ``MC_SLURM=1``: run the test (otherwise skipped);
- ``MC_SLURM_WORKDIR``: where the two workflow copies go; on a real cluster a directory on the file
  system shared with the compute nodes (default: pytest's tmp_path, node-local ``/tmp``, which is
  fine for the single-node cluster of ``scripts/slurm-local``);
- ``MC_SLURM_ARGS``: extra snakemake arguments for the SLURM run, e.g.
  ``--default-resources slurm_partition=short slurm_account=proj runtime=15 mem_mb=2000``;
- ``MC_SLURM_TIMEOUT``: seconds for the SLURM run (default 600).

The SLURM run uses ``--workflow-profile profiles/slurm`` (as the README says) with job states
from squeue (works with and without an accounting database, if MinJobAge >= 120 s) and a 5 s
first status check (the plugin's default is 40 s), so a two-job target takes 45-80 s here. The
local run is a plain ``snakemake --cores 2`` (without ``$SNAKEMAKE_PROFILE``).
"""
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from test_workflow import ROOT, copy_workflow

# The target built both ways: a small parameter study (two chunk jobs, the kernel compiles and
# the gather with its figure go through the queue).
STUDY = {"tiny": {"sweep": {"beta": [1.0, 2.0]}, "fixed": {"alpha": 0.1, "k": 50, "l": 0.5},
                  "quantities": [{"name": "onset"}, {"name": "indentation", "p": 5.0}],
                  "chunk_size": 1}}
TARGET = "results/studies/tiny.nc"

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
ENABLED = os.environ.get("MC_SLURM") == "1"

pytestmark = [
    pytest.mark.slurm,
    pytest.mark.skipif(not ENABLED, reason="needs a SLURM cluster and the slurm extra: "
                       "scripts/slurm-local up, then MC_SLURM=1 pytest -m slurm"),
]


def _check_prerequisites():
    """With MC_SLURM=1 a missing plugin or an unreachable cluster is a failure, not a skip."""
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        pytest.fail("MC_SLURM=1 but snakemake-executor-plugin-slurm is not installed: "
                    "pip install -e '.[slurm]'")
    if shutil.which("sinfo") is None:
        pytest.fail("MC_SLURM=1 but there is no sinfo on PATH (no SLURM client tools)")
    res = subprocess.run(["sinfo", "-h", "-o", "%P %a %D %T"], capture_output=True, text=True,
                         timeout=30)
    if res.returncode != 0 or not res.stdout.strip():
        pytest.fail(f"MC_SLURM=1 but no SLURM cluster answers (sinfo: {res.stderr.strip()}); "
                    "scripts/slurm-local up, and export SLURM_CONF as it prints")


@pytest.fixture
def workdir(tmp_path):
    base = os.environ.get("MC_SLURM_WORKDIR")
    if not base:
        yield tmp_path
        return
    Path(base).mkdir(parents=True, exist_ok=True)
    path = Path(tempfile.mkdtemp(prefix="test_slurm-", dir=base))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def _copy(dst: Path) -> Path:
    import yaml

    dst.mkdir()
    copy_workflow(dst)
    shutil.copytree(ROOT / "profiles", dst / "profiles")
    cfg = yaml.safe_load((dst / "config" / "config.yaml").read_text())
    cfg["studies"] = STUDY
    (dst / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return dst


def _datasets(wf: Path) -> dict[str, Path]:
    out = wf / TARGET
    files = [out] if out.is_file() else sorted(out.rglob("*.nc"))
    return {str(f.relative_to(wf)): f for f in files}


# what records when or how long, not what: the write time, a study point's wall time
VOLATILE_ATTRS = {"created"}
VOLATILE_VARS = {"wall_time"}


def _attr_diff(x: dict, y: dict) -> list[str]:
    """Attribute names whose values differ (values may be arrays)."""
    return sorted(k for k in (set(x) | set(y)) - VOLATILE_ATTRS
                  if k not in x or k not in y or not np.array_equal(x[k], y[k]))


def _differences(a, b) -> list[str]:
    """What differs between two datasets (names, values bit for bit, dims, attributes)."""
    diffs = []
    if keys := _attr_diff(a.attrs, b.attrs):
        diffs.append(f"attributes {keys}")
    names_a, names_b = set(a.variables) - VOLATILE_VARS, set(b.variables) - VOLATILE_VARS
    if names_a != names_b:
        diffs.append(f"variables only in one: {sorted(names_a ^ names_b)}")
    for name in sorted(names_a & names_b):
        va, vb = a[name], b[name]
        if va.dims != vb.dims or va.shape != vb.shape:
            diffs.append(f"{name}: dims {va.dims}{va.shape} vs {vb.dims}{vb.shape}")
        elif not np.array_equal(va.values, vb.values,
                                equal_nan=va.dtype.kind in "fc"):
            diffs.append(f"{name}: values differ")
        elif keys := _attr_diff(va.attrs, vb.attrs):
            diffs.append(f"{name}: attributes {keys}")
    return diffs


def test_slurm_run_equals_local_run(workdir):
    import xarray as xr

    _check_prerequisites()
    slurm_wf, local_wf = _copy(workdir / "slurm"), _copy(workdir / "local")
    timeout = float(os.environ.get("MC_SLURM_TIMEOUT", "600"))
    # (the target first: --default-resources in MC_SLURM_ARGS would swallow what follows it)
    slurm_cmd = [*SNAKEMAKE, TARGET, "--workflow-profile", "profiles/slurm",
                 "--slurm-status-command", "squeue",
                 "--slurm-init-seconds-before-status-checks", "5",
                 *shlex.split(os.environ.get("MC_SLURM_ARGS", ""))]
    local_env = {k: v for k, v in os.environ.items() if k != "SNAKEMAKE_PROFILE"}

    # the SLURM run mostly waits for the queue: run the local one meanwhile
    tic = time.perf_counter()
    with open(workdir / "slurm.log", "w") as log:
        proc = subprocess.Popen(slurm_cmd, cwd=slurm_wf, stdout=log, stderr=subprocess.STDOUT,
                                text=True)
    try:
        local = subprocess.run([*SNAKEMAKE, "--cores", "2", TARGET], cwd=local_wf,
                               capture_output=True, text=True, timeout=timeout, env=local_env)
        assert local.returncode == 0, local.stderr[-3000:]
        proc.wait(timeout=max(timeout - (time.perf_counter() - tic), 1))
    finally:
        if proc.poll() is None:  # the plugin cancels its SLURM jobs on SIGINT/SIGTERM
            proc.terminate()
            proc.wait(timeout=60)
    elapsed = time.perf_counter() - tic
    out = (workdir / "slurm.log").read_text()
    assert proc.returncode == 0, f"SLURM run failed ({' '.join(slurm_cmd)}):\n{out[-5000:]}"
    print(f"SLURM run of {TARGET}: {elapsed:.1f} s")

    # every job of the SLURM run went through the queue (none ran on this host)
    submitted, finished = out.count("has been submitted with SLURM jobid"), \
        out.count("Finished jobid")
    assert 1 <= finished <= submitted, out[-3000:]  # (more submissions: a retried job)
    assert "SLURM jobid" not in local.stdout + local.stderr

    got, expected = _datasets(slurm_wf), _datasets(local_wf)
    assert expected, f"the local run wrote no dataset under {TARGET}"
    assert sorted(got) == sorted(expected)
    for name in expected:
        with xr.open_dataset(got[name]) as a, xr.open_dataset(expected[name]) as b:
            a.load()
            b.load()
            diffs = _differences(a, b)
            assert not diffs, f"{name}: SLURM and local runs differ: {diffs}"
            a, b = a.drop_vars(VOLATILE_VARS, errors="ignore"), \
                b.drop_vars(VOLATILE_VARS, errors="ignore")
            for ds in (a, b):
                for key in VOLATILE_ATTRS:
                    ds.attrs.pop(key, None)
            assert a.identical(b), name
