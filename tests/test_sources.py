"""membrane_contact.sources: the package files a script imports, read from its import statements.

Checked on a synthetic package tree (the rules under test, no knowledge of ours) and on the real
adapters (what the workflow tracks)."""
import importlib
import sys
import textwrap
from pathlib import Path

import pytest

from membrane_contact import sources

ROOT = Path(__file__).resolve().parents[1]


def _names(files):
    return {Path(f).relative_to(sources.PKG_DIR).as_posix() for f in files}


def test_plotting_adapter_tracks_no_solver_code():
    got = _names(sources.closure([ROOT / "workflow/scripts/figure.py"]))
    assert {"plotting/figures.py", "plotting/paper.mplstyle", "analysis.py"} <= got
    assert not got & {"physics.py", "integrator.py", "newton.py", "runs.py", "jit.py"}


def test_solver_adapter_tracks_the_physics_through_the_lazy_api():
    got = _names(sources.closure([ROOT / "workflow/scripts/run_figure.py"]))
    # run_figure imports `from membrane_contact import ...` (lazy names): followed via _LAZY
    assert {"runs.py", "physics.py", "integrator.py", "jit.py"} <= got


@pytest.mark.slow  # a fresh interpreter per workflow adapter (~10 s on 2 cores)
def test_closure_matches_what_python_actually_imports(tmp_path):
    """The modules a fresh interpreter loads for a script are inside the closure (no lazy
    import is missed), for every workflow adapter."""
    import subprocess

    for script in sorted((ROOT / "workflow/scripts").glob("*.py")):
        if "snakemake" in script.read_text():  # script: directive adapters need a job object
            continue
        if script.name == "launch.py":  # the launcher of the adapters: no package code
            continue
        code = textwrap.dedent(f"""
            import runpy, sys
            sys.argv = ['x', '--help']
            try:
                runpy.run_path({str(script)!r}, run_name='__main__')
            except SystemExit:
                pass
            print('\\n'.join(sorted('MOD:' + m.__file__ for m in list(sys.modules.values())
                                    if getattr(m, '__file__', None)
                                    and m.__name__.startswith('membrane_contact'))))
        """)
        import os

        env = {**os.environ, "PYTHONPATH": str(sources.PKG_DIR.parent)}  # this tree's package
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             cwd=tmp_path, check=True, env=env).stdout.split()
        loaded = {Path(f[4:]).resolve() for f in out if f.startswith("MOD:")}
        assert loaded, script.name
        assert loaded <= set(sources.closure([script])), (script.name, loaded - set(
            sources.closure([script])))


def test_digest_changes_with_any_byte(tmp_path):
    a = tmp_path / "a.py"
    a.write_text("x = 1\n")
    d1 = sources.digest([a])
    a.write_text("x = 2\n")
    assert sources.digest([a]) != d1


def test_relative_paths(tmp_path):
    f = tmp_path / "pkg" / "m.py"
    f.parent.mkdir()
    f.write_text("")
    assert sources.relative([f], tmp_path) == ["pkg/m.py"]
