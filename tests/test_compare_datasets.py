"""benchmarks/compare_datasets.py on tiny trees of datasets (no solver)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

_SPEC = importlib.util.spec_from_file_location(
    "compare_datasets", Path(__file__).resolve().parents[1] / "benchmarks/compare_datasets.py")
cmp = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(cmp)


def dataset(commit="aaaa", created="2025-01-01T00:00:00+00:00"):
    p = np.linspace(0.5, 4.0, 6)
    return xr.Dataset(
        {"t0": ("pressure", 1.0 + np.sqrt(p)), "rho_star": ("pressure", [0, 0, .1, .2, np.nan, .4]),
         "iterations": ("pressure", np.array([3, 4, 4, 5, 6, 7])),
         "status": ("pressure", np.array([0, 0, 0, 0, 1, 0], dtype=np.int8)),
         "wall_time": ("pressure", np.full(6, 0.01)),
         "message": ("pressure", np.array(["", "", "", "", "x*=0.5858 at step 38", ""]))},
        coords={"pressure": p},
        attrs={"alpha": 0.1, "contact": "adhesive", "shooting": "single", "p_onset": 1.234,
               "parent_state": "p=3.477 t0=0.552183652346",
               "git_commit": commit, "package_version": "0.1.0", "created": created})


def tree(root: Path, edit=None, drop=None) -> Path:
    """Two files, runs/a.nc and studies/b.nc; ``edit(ds)`` is applied to runs/a.nc only."""
    for rel in ("runs/a.nc", "studies/b.nc"):
        if rel == drop:
            continue
        ds = dataset(commit=root.name, created=f"2025-01-0{len(root.name) % 9 + 1}")
        if edit is not None and rel == "runs/a.nc":
            edit(ds)
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        ds.to_netcdf(root / rel)
    return root


def run(tmp_path, capsys, edit=None, drop=None, rtol=1e-12):
    base, new = tree(tmp_path / "base"), tree(tmp_path / "new-tree", edit, drop)
    rc = cmp.main([str(base), str(new), "--rtol", str(rtol)])
    out = capsys.readouterr().out
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip("|").split(" | ")]
        if len(cells) == 7 and cells[0] not in ("file", "---|---"):
            rows[(cells[0], cells[1])] = cells
    return rc, rows, out


def scale(name, factor):
    def edit(ds):
        ds[name] = ds[name] * factor if ds[name].dtype.kind == "f" else ds[name] + 1
    return edit


def test_identical_trees_are_bitwise_equal(tmp_path, capsys):
    rc, rows, out = run(tmp_path, capsys)
    assert rc == 0
    assert rows[("runs/a.nc", "t0")][5] == "equal bitwise"
    assert rows[("studies/b.nc", "rho_star")][5] == "equal bitwise"  # NaN at the same place
    assert rows[("runs/a.nc", "@git_commit")][5] == "exempt"         # differs, but provenance
    assert "2 files paired" in out and " 0 differing" in out and "OK" in out


def test_relative_change_above_rtol_differs(tmp_path, capsys):
    rc, rows, out = run(tmp_path, capsys, edit=scale("t0", 1 + 1e-11))
    assert rc == 1
    row = rows[("runs/a.nc", "t0")]
    assert row[5] == "DIFFERS" and 5e-12 < float(row[4]) < 2e-11
    assert rows[("studies/b.nc", "t0")][5] == "equal bitwise"
    assert "1 differing" in out and "FAIL" in out


def test_relative_change_below_rtol_is_within(tmp_path, capsys):
    rc, rows, _ = run(tmp_path, capsys, edit=scale("t0", 1 + 1e-13))
    assert rc == 0 and rows[("runs/a.nc", "t0")][5] == "within rtol"


@pytest.mark.parametrize("name", ["iterations", "wall_time"])
def test_change_in_exempt_variable_passes(tmp_path, capsys, name):
    rc, rows, out = run(tmp_path, capsys, edit=scale(name, 1 + 1e-11))
    assert rows[("runs/a.nc", name)][5] == "exempt"
    assert rc == 0 and "FAIL" not in out


def test_change_in_shooting_attribute_is_exempt(tmp_path, capsys):
    rc, rows, _ = run(tmp_path, capsys, edit=lambda ds: ds.attrs.update(shooting="multiple(3)"))
    assert rc == 0 and rows[("runs/a.nc", "@shooting")][5] == "exempt"


def test_change_in_other_attribute_differs(tmp_path, capsys):
    rc, rows, _ = run(tmp_path, capsys, edit=lambda ds: ds.attrs.update(contact="frictionless"))
    assert rc == 1 and rows[("runs/a.nc", "@contact")][5] == "DIFFERS"
    rc, rows, _ = run(tmp_path / "2", capsys, edit=lambda ds: ds.attrs.update(p_onset=1.2341))
    assert rc == 1 and rows[("runs/a.nc", "@p_onset")][5] == "DIFFERS"
    state = lambda t0: (lambda ds: ds.attrs.update(parent_state=f"p=3.477 t0={t0}"))
    rc, rows, _ = run(tmp_path / "3", capsys, edit=state("0.552183652347"))  # last digit
    assert rc == 0 and ("runs/a.nc", "@parent_state") not in rows
    rc, rows, _ = run(tmp_path / "4", capsys, edit=state("0.552183652446"))
    assert rc == 1 and rows[("runs/a.nc", "@parent_state")][5] == "DIFFERS"


def test_missing_file_fails(tmp_path, capsys):
    rc, rows, out = run(tmp_path, capsys, drop="studies/b.nc")
    assert rc == 1
    assert rows[("studies/b.nc", "(file)")][5] == "missing"
    assert "1 missing on either side" in out


def test_missing_variable_fails(tmp_path, capsys):
    rc, rows, _ = run(tmp_path, capsys, edit=lambda ds: ds.__delitem__("status"))
    assert rc == 1 and rows[("runs/a.nc", "status")][5] == "missing"


def test_nan_placement_mismatch_differs(tmp_path, capsys):
    def move_nan(ds):
        v = ds["rho_star"].values.copy()
        v[4], v[5] = v[5], np.nan  # the finite values, in order, are unchanged
        ds["rho_star"] = ("pressure", v)
    rc, rows, _ = run(tmp_path, capsys, edit=move_nan)
    assert rc == 1 and rows[("runs/a.nc", "rho_star")][5] == "DIFFERS"


def test_integer_flags_compared_exactly(tmp_path, capsys):
    rc, rows, _ = run(tmp_path, capsys, edit=scale("status", None), rtol=1.0)
    assert rc == 1 and rows[("runs/a.nc", "status")][5] == "DIFFERS"


def test_shape_mismatch_is_reported_not_raised(tmp_path, capsys):
    def longer(ds):
        ds["extra"] = ("x", np.arange(3.0))
    rc, rows, _ = run(tmp_path / "a", capsys, edit=longer)  # 'extra' only in NEW: missing
    assert rc == 1 and rows[("runs/a.nc", "extra")][5] == "missing"
    base, new = tmp_path / "s" / "base", tmp_path / "s" / "new"
    for root, n in ((base, 3), (new, 4)):
        root.mkdir(parents=True)
        xr.Dataset({"v": ("x", np.arange(float(n)))}).to_netcdf(root / "f.nc")
    assert cmp.main([str(base), str(new)]) == 1
    assert "shape (3,) vs (4,)" in capsys.readouterr().out


@pytest.mark.parametrize("text, verdict", [("x*=0.5859 at step 38", "within rtol"),
                                           ("x*=0.5868 at step 38", "DIFFERS"),
                                           ("x*=0.5858 at step 39", "DIFFERS"),
                                           ("x*=0.5858 at load 38", "DIFFERS")])
def test_string_variables_exact_but_printed_numbers(tmp_path, capsys, text, verdict):
    def edit(ds):
        v = ds["message"].values.copy()
        v[4] = text
        ds["message"] = ("pressure", v)
    rc, rows, _ = run(tmp_path, capsys, edit=edit)
    assert rows[("runs/a.nc", "message")][5] == verdict and rc == (verdict == "DIFFERS")
