"""Run datasets: schema, round trip through netCDF, and the physics of the Fig 3 runs (item 7)."""
from __future__ import annotations

import numpy as np
import pytest
from conftest import FIG3_PRESSURES, case

from membrane_contact import datasets
from membrane_contact import Settings, inflate

REQUIRED = ("alpha", "beta", "k", "l", "contact", "stage", "method", "residual_tol", "package_version",
            "git_commit", "Conventions", "p_onset")


@pytest.fixture(scope="module")
def fig3_runs(tmp_path_factory):
    """The Fig 3 runs, written to netCDF and read back: {beta: (in-memory ds, read-back ds)}."""
    out = {}
    d = tmp_path_factory.mktemp("runs")
    for beta, ps in FIG3_PRESSURES.items():
        c = case(0.1, beta, "frictionless", name=f"fig3_beta{beta:g}")
        ds = inflate(c, Settings(n=100), list(ps), log=lambda *a: None)
        path = datasets.write(ds, d / f"fig3_beta{beta:g}.nc")
        out[beta] = (ds, datasets.read(path))
    return out


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_schema_units_and_attributes(fig3_runs, beta):
    _, ds = fig3_runs[beta]
    for name in ds.variables:
        assert ds[name].attrs.get("units"), name
        assert ds[name].attrs.get("long_name"), name
    for a in REQUIRED:
        assert a in ds.attrs, a
    assert ds.attrs["alpha"] == 0.1 and ds.attrs["beta"] == beta
    assert ds.attrs["k"] == 50.0 and ds.attrs["l"] == 0.5
    assert ds.attrs["contact"] == "frictionless" and ds.attrs["stage"] == "inflation"
    assert ds.attrs["method"] == "fast"
    datasets.check(ds)


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_round_trip_preserves_values(fig3_runs, beta):
    mem, ds = fig3_runs[beta]
    for name in mem.data_vars:
        np.testing.assert_array_equal(mem[name].values, ds[name].values, err_msg=name)


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_listed_states_at_requested_pressures(fig3_runs, beta):
    _, ds = fig3_runs[beta]
    ps = np.array(FIG3_PRESSURES[beta])
    sel = datasets.listed(ds)
    np.testing.assert_allclose(sel["p"].values, ps, rtol=1e-10, atol=0)
    for p in ps:
        st = datasets.at_pressure(ds, p)
        assert abs(float(st["p"]) - p) <= 1e-10 * p
    # path order: t0 increases along the inflation path and p ends at the last listed pressure
    assert np.all(np.diff(ds["t0"].values) > 0)
    assert float(ds["p"].values[-1]) == pytest.approx(ps.max(), rel=1e-10)
    # the profiles satisfy the edge conditions
    np.testing.assert_allclose(ds["rho"].values[:, -1], 1.0, atol=1e-10)
    np.testing.assert_allclose(ds["eta"].values[:, -1], 0.0, atol=1e-10)


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_first_listed_state_is_free_membrane_before_contact(fig3_runs, beta):
    _, ds = fig3_runs[beta]
    first = datasets.listed(ds).isel(step=0)
    assert float(first["t0"]) < ds.attrs["l"]
    assert float(first["rho_star"]) == 0.0
    assert float(first["t0"]) == pytest.approx(0.25, abs=0.01)  # the paper's Fig. 3: pole near 0.25
    assert np.all(first["sigma"].values == 0.0)
    # contact onset recorded at t0 = l, above the first listed pressure and below the first
    # listed state in contact (p = 1.659 (beta 1) and 4.49 (beta 2) are still free: t0 ~ 0.45)
    lst = datasets.listed(ds)
    in_contact = lst["t0"].values > ds.attrs["l"]
    p_on = float(ds.attrs["p_onset"])
    assert FIG3_PRESSURES[beta][0] < p_on < lst["p"].values[in_contact].min(), p_on
    onset = ds.isel(step=np.flatnonzero(ds["kind"].values == 2))
    assert onset.sizes["step"] == 1
    assert float(onset["t0"][0]) == pytest.approx(ds.attrs["l"], abs=1e-12)
    assert float(onset["p"][0]) == p_on
    assert np.all(lst["rho_star"].values[in_contact] > 0)
    assert np.all(lst["rho_star"].values[~in_contact] == 0)
    assert in_contact.sum() >= 2


@pytest.mark.parametrize("beta", [1.0, 2.0])
def test_contact_stress_sign_and_support(fig3_runs, beta):
    _, ds = fig3_runs[beta]
    sigma, eta, rho = ds["sigma"].values, ds["eta"].values, ds["rho"].values
    rho_star = ds["rho_star"].values
    assert np.all(sigma <= 0.0)
    l, k = ds.attrs["l"], ds.attrs["k"]
    # zero outside the contact zone (rho > rho_star, or no contact at all), compressive inside
    outside = rho > rho_star[:, None] + 1e-12
    assert np.all(sigma[outside] == 0.0)
    inside = (rho < rho_star[:, None] - 1e-12) & (rho_star[:, None] > 0)
    assert inside.any()
    assert np.all(sigma[inside] < 0.0)
    np.testing.assert_allclose(sigma[inside], -k * (eta[inside] - l), rtol=1e-12)
    # the contact radius is where eta crosses l
    for i in np.flatnonzero(rho_star > 0):
        assert np.interp(rho_star[i], rho[i], eta[i]) == pytest.approx(l, abs=1e-3)


def test_write_refuses_nan(fig3_runs, tmp_path):
    mem, _ = fig3_runs[1.0]
    bad = mem.copy(deep=True)
    bad["eta"].values[3, 5] = np.nan
    target = tmp_path / "bad.nc"
    with pytest.raises(ValueError, match="eta"):
        datasets.write(bad, target)
    assert not target.exists()
    assert not list(tmp_path.iterdir())  # no partial file either


def test_write_refuses_missing_units_and_attrs(fig3_runs, tmp_path):
    mem, _ = fig3_runs[1.0]
    bad = mem.copy(deep=True)
    del bad["p"].attrs["units"]
    with pytest.raises(ValueError, match="p"):
        datasets.write(bad, tmp_path / "a.nc")
    bad = mem.copy(deep=True)
    del bad.attrs["p_onset"]
    with pytest.raises(ValueError, match="p_onset"):
        datasets.write(bad, tmp_path / "b.nc")


def test_small_free_run(tmp_path):
    """A small free (no contact) run: onset still recorded (t0 crosses l) and sigma all zero."""
    c = case(0.0, 1.0, "none", name="small")
    ds = inflate(c, Settings(n=32), [1.0, 2.0], log=lambda *a: None)
    back = datasets.read(datasets.write(ds, tmp_path / "small.nc"))
    assert np.all(back["sigma"].values == 0.0)
    np.testing.assert_allclose(datasets.listed(back)["p"].values, [1.0, 2.0], rtol=1e-10)
    assert back.sizes["x"] == 33
    assert back.attrs["n_grid"] == 32
