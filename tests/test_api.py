"""The public Python API: the README example runs, the package import stays light, the lazy names
resolve and are followed by the workflow's code tracking."""
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow  # a fresh interpreter loading every kernel (~10 s on 2 cores)
def test_readme_example_runs():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Use the solver from Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert abs(float(lines[0]) - 2.03) < 5e-3  # the onset pressure
    assert "demo (contact=frictionless" in lines[-1]  # the SolveError names the case


def test_package_import_is_light_and_names_are_lazy():
    code = ("import sys, membrane_contact as m\n"
            "assert 'numba' not in sys.modules and 'membrane_contact.runs' not in sys.modules\n"
            "assert set(m.__all__) <= set(dir(m))\n"
            "from membrane_contact import Case, Settings, SolveError\n"
            "assert 'numba' not in sys.modules, 'types imported the solver'\n"
            "from membrane_contact import contact_onset, inflate, deflate, peel_sweep\n"
            "assert 'numba' in sys.modules\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr


def test_lazy_table_is_followed_by_the_code_tracking():
    import membrane_contact
    from membrane_contact import sources

    assert set(membrane_contact.__all__) == set(membrane_contact._LAZY)
    files = {p.name for p in sources.closure([ROOT / "workflow" / "scripts" / "run_figure.py"])}
    assert {"runs.py", "types.py", "adhesive.py", "newton.py", "locked.py"} <= files
    for name, module in membrane_contact._LAZY.items():
        assert getattr(membrane_contact, name).__module__ == f"membrane_contact.{module}"


def test_contact_onset_is_the_onset_state_of_a_run():
    from membrane_contact import Case, Settings, contact_onset, inflate

    c = Case(0.1, 1.0, 50.0, 0.5, "frictionless", "onset")
    ds = inflate(c, Settings(n=32), [3.0])
    onset = float(ds["p"].values[ds["kind"].values == 2][0])
    assert np.isclose(contact_onset(c, Settings(n=32)), onset, rtol=1e-10)
    assert np.isclose(ds.attrs["p_onset"], onset, rtol=0)
