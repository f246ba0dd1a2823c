"""membrane_contact.fits: units, data checks, the estimator against the independent
collocation route, identifiability flags (issue 24). Every test < 10 s on 2 cores."""
from __future__ import annotations

import math

import numpy as np
import pytest

from membrane_contact.fits import data as fdata
from membrane_contact.fits import spec as fspec
from membrane_contact.fits import units

GEOM = dict(Rf=0.01, h=1e-4, gap=0.005)
G = units.Geometry(0.01, 1e-4, 0.005)
HEADER = "stage,pressure_Pa,pole_height_m,contact_radius_m\n"


# ---------------------------------------------------------------------------------- units

def test_units_by_hand_and_round_trip():
    # eq. 14 by hand: C1 h/Rf = 2e5 * 1e-4 / 1e-2 = 2000 Pa; C1 h/Rf^2 = 2e5 Pa/m
    assert units.to_p(3000.0, 2e5, G) == pytest.approx(1.5, rel=1e-15)
    assert units.to_k(4e7, 2e5, G) == pytest.approx(200.0, rel=1e-15)
    assert units.to_w(5.0, 2e5, G) == pytest.approx(0.25, rel=1e-15)  # W/(C1 h) = 5/20
    assert units.to_length(0.004, G) == pytest.approx(0.4)
    assert units.model_case({"C1": 2e5, "alpha": 0.1, "beta": 1.1, "K": 4e7}, G)["l"] == 0.5
    assert math.isinf(units.to_k(math.inf, 2e5, G)) and math.isinf(units.from_k(math.inf, 1, G))
    rng = np.random.default_rng(3)
    for C1 in rng.uniform(1e4, 1e7, 5):
        P, K, W, Z = rng.uniform(1, 1e5), rng.uniform(1e3, 1e10), rng.uniform(0.01, 50), 0.003
        assert units.from_p(units.to_p(P, C1, G), C1, G) == pytest.approx(P, rel=1e-14)
        assert units.from_k(units.to_k(K, C1, G), C1, G) == pytest.approx(K, rel=1e-14)
        assert units.from_w(units.to_w(W, C1, G), C1, G) == pytest.approx(W, rel=1e-14)
        assert units.from_length(units.to_length(Z, G), G) == pytest.approx(Z, rel=1e-15)


def test_column_units_are_converted(tmp_path):
    f = tmp_path / "kpa.csv"
    f.write_text("stage,pressure_kPa,pole_height_mm\ninflation,1.5,2.5\n")
    m = fdata.read(f)
    assert m.pressure[0] == pytest.approx(1500.0) and m.pole_height[0] == pytest.approx(2.5e-3)
    assert np.isnan(m.contact_radius[0])


# ------------------------------------------------------------------------------- bad data

BAD = {
    "nan": (HEADER + "inflation,1000,0.001,\ninflation,1200,nan,\n",
            r"bad\.csv, row 3, column pole_height_m: nan"),
    "negative_pressure": (HEADER + "inflation,-5,0.001,\n",
                          r"bad\.csv, row 2, column pressure_Pa: -5: must be > 0"),
    "missing_unit": ("stage,pressure,pole_height_m\ninflation,1,0.001\n",
                     r"bad\.csv, row 1, column pressure: no unit"),
    "column_not_there": ("stage,pole_height_m\ninflation,0.001\n",
                         r"bad\.csv, row 1, column pressure_Pa: the column is not there"),
    "unknown_column": ("stage,pressure_Pa,height_m\ninflation,1,0.001\n",
                       r"bad\.csv, row 1, column height_m: unknown column"),
    "unknown_unit": ("stage,pressure_psi,pole_height_m\ninflation,1,0.001\n",
                     r"row 1, column pressure_psi: unknown unit 'psi'"),
    "bad_stage": (HEADER + "inflating,1000,0.001,\n", r"row 2, column stage: 'inflating'"),
    "text": (HEADER + "inflation,1000,abc,\n", r"row 2, column pole_height_m: 'abc' is not"),
    "short_row": (HEADER + "inflation,1000\n", r"row 2, column .*: 2 cells, the header has 4"),
    "deflation_above_top": (HEADER + "inflation,1000,0.001,0\ndeflation,1100,0.001,0\n",
                            r"row 3, column pressure_Pa: deflation at 1100 Pa: must be below"),
    "detachment_with_height": (HEADER + "inflation,1000,0.001,0\ndetachment,500,0.001,\n",
                               r"row 3, column pole_height_m: a detachment row has a pressure"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_data_one_line_naming_file_row_column(tmp_path, case):
    text, pattern = BAD[case]
    f = tmp_path / "bad.csv"
    f.write_text("# a comment line\n" * 0 + text)
    with pytest.raises(fdata.DataError, match=pattern) as err:
        fdata.read(f)
    assert "\n" not in str(err.value) and str(err.value).startswith("data error: ")


def test_sigma_required_by_noise_given_and_detachment(tmp_path):
    f = tmp_path / "s.csv"
    f.write_text("stage,pressure_Pa,pole_height_m,sigma_pole_height_m\ninflation,1000,0.001,"
                 "1e-5\ninflation,1200,0.0011,\n")
    m = fdata.read(f)
    with pytest.raises(fdata.DataError, match=r"row 3, column sigma_pole_height: missing"):
        fdata.check_noise(m, "given", "x")
    fdata.check_noise(m, "estimate", "x")
    f.write_text(HEADER + "inflation,1000,0.001,0\ndetachment,500,,\n")
    with pytest.raises(fdata.DataError, match=r"row 3, column sigma_pressure_Pa: missing"):
        fdata.check_noise(fdata.read(f), "estimate", "x")


def test_spec_errors_name_the_key(tmp_path):
    f = tmp_path / "d.csv"
    f.write_text(HEADER + "inflation,1000,0.001,0\n")
    base = dict(data=str(f), geometry=GEOM, parameters=dict(C1={"min": 1e4, "max": 1e6},
                                                             alpha=0.1, beta=1.0, K=1e7))
    with pytest.raises(fspec.FitError, match=r"fits\.x\.parameters\.C1\.max = 1000\.0: must be >"):
        fspec.from_config("x", {**base, "parameters": {**base["parameters"],
                                                        "C1": {"min": 1e4, "max": 1e3}}})
    with pytest.raises(fspec.FitError, match=r"fits\.x\.parameters\.w .*needs contact: adhesive"):
        fspec.from_config("x", {**base, "parameters": {**base["parameters"], "w": 1.0}})
    with pytest.raises(fspec.FitError, match=r"fits\.x\.parameters\.beta = 0\.5: must be >= 1"):
        fspec.from_config("x", {**base, "parameters": {**base["parameters"], "beta": 0.5}})
    f.write_text(HEADER + "inflation,1000,0.001,0.02\n")
    with pytest.raises(fdata.DataError, match=r"row 2, column contact_radius: .*inside the clamp"):
        fspec.load(fspec.from_config("x", base))


# ------------------------------------------------------------------- small-strain limits

def test_small_strain_limits_against_collocation():
    """Hencky (beta = 1) and the pre-tension paraboloid (beta > 1) at small p, checked by the
    collocation route (no shooting): the formulas are the limits the fit is compared with."""
    from membrane_contact import Case
    from membrane_contact.fits import smallstrain
    from membrane_contact.fits.synthetic import collocation_path

    for beta, p, rtol in ((1.0, 2e-4, 0.02), (1.2, 1e-3, 0.01)):
        case = Case(0.1, beta, 50.0, 0.5, contact="none")
        t0, _ = collocation_path(case, [p])
        assert t0[0] == pytest.approx(float(smallstrain.pole_height(p, 0.1, beta)), rel=rtol)


def test_invert_gmin_linear():
    from membrane_contact.fits.forward import invert_gmin

    P = np.array([100.0, 110.0, 120.0, 130.0])
    Gm = 2.0 - 0.01 * P  # G_min falls with pressure
    assert invert_gmin(P, Gm, 0.85) == pytest.approx(115.0)
    assert invert_gmin(P, Gm, 1.05) == pytest.approx(95.0)  # extrapolated
    assert math.isnan(invert_gmin(P, np.full(4, np.nan), 1.0))


# ------------------------------------------------- the estimator on independent data

TRUTH = {"C1": 2.0e5, "alpha": 0.15, "beta": 1.2, "K": 2.0e7}


def _collocation_file(path, truth, pressures, sigma):
    from membrane_contact import Case
    from membrane_contact.fits.synthetic import collocation_path

    case = Case(**units.model_case(truth, G), contact="frictionless")
    pc = units.pressure_scale(truth["C1"], G)
    t0, rs = collocation_path(case, pressures)
    lines = [f"# true_{k}: {v}" for k, v in truth.items()]
    lines.append("stage,pressure_Pa,pole_height_m,contact_radius_m,sigma_pole_height_m,"
                 "sigma_contact_radius_m")
    for p, z, a in zip(pressures, t0, rs):
        a_cell = "" if a == 0 else repr(float(a * G.Rf))
        lines.append(f"inflation,{float(p * pc)!r},{float(z * G.Rf)!r},{a_cell},{sigma},"
                     f"{'' if a == 0 else sigma}")
    path.write_text("\n".join(lines) + "\n")


def test_noise_free_recovery_from_collocation_data(tmp_path):
    """Data by collocation (tol 1e-9: ~1e-10 m) fitted by the shooting on n = 40 (its grid error
    3e-8 m, README 'Fits'): with sigma = 1e-6 m, far above both, the constants must come back
    to within 0.1 of their standard error; a model error of the size of sigma would move them
    by ~1 standard error."""
    from membrane_contact.fits.estimate import best_fit, laplace
    from membrane_contact.fits.objective import Objective

    f = tmp_path / "col.csv"
    _collocation_file(f, TRUTH, np.linspace(0.5, 5.0, 9), 1e-6)
    cfg = dict(data=str(f), geometry=GEOM, contact="frictionless", noise="given",
               parameters={n: {"min": v / 3 if n in ("C1", "K") else (0.0 if n == "alpha" else 1.0),
                               "max": v * 3 if n in ("C1", "K") else (0.5 if n == "alpha" else 2.0),
                               "start": v * (1.05 if n != "beta" else 1.01)}
                           for n, v in TRUTH.items()})
    sp = fspec.from_config("col", cfg)
    obj = Objective(sp, fspec.load(sp))
    best = best_fit(obj, sp.internal({n: sp.params[n].start for n in sp.free}))
    lap = laplace(obj, best)
    err = (best.z - sp.internal(TRUTH)) / lap.se
    assert np.all(np.abs(err) < 0.1), (err, sp.physical(best.z))
    assert best.deviance < 0.01 * best.z.size  # residuals far below sigma
    # and the fit would notice a wrong model: 5 % stiffer data is off by many sigma
    assert obj.deviance(sp.internal({**TRUTH, "C1": 1.05e5 * 2})) > 100


def test_w_without_detachment_is_flagged(tmp_path):
    """w free but no detachment row: the Jacobian column of w is zero (found from the model
    values, not from the data layout), so w is flagged 2 (not determined) while C1 is
    determined and recovered."""
    from membrane_contact.fits.estimate import best_fit, laplace
    from membrane_contact.fits.objective import Objective
    from membrane_contact.fits.steps import _flags

    f = tmp_path / "c.csv"
    _collocation_file(f, {"C1": 2.0e5, "alpha": 0.15, "beta": 1.2, "K": 2.0e7},
                      np.linspace(1.0, 4.0, 5), 1e-5)
    cfg = dict(data=str(f), geometry=GEOM, contact="adhesive", noise="given",
               solver={"n": 30},
               parameters=dict(C1={"min": 1e5, "max": 4e5, "start": 2.1e5}, alpha=0.15,
                               beta=1.2, K=2.0e7, w={"min": 0.1, "max": 10.0}))
    sp = fspec.from_config("flag", cfg)
    obj = Objective(sp, fspec.load(sp))
    best = best_fit(obj, sp.internal({n: sp.params[n].start for n in sp.free}), active=[0])
    lap = laplace(obj, best)
    assert sp.free == ["C1", "w"] and list(lap.insensitive) == [False, True]
    flags = _flags(sp, lap, {"C1": None}, active=[0, 1])
    assert flags["w"][0] == 2 and "do not depend" in flags["w"][1]
    # adhesive inflation vs the frictionless collocation data: close, not equal (~1e-3 in C1)
    assert sp.physical(best.z)["C1"] == pytest.approx(2.0e5, rel=0.01)


def test_correlated_pair_is_flagged():
    """|correlation| > 0.98 flags both parameters as determined only in combination."""
    from membrane_contact.fits.estimate import Laplace, correlated_pairs

    cov = np.array([[1.0, 0.99, 0.0], [0.99, 1.0, 0.1], [0.0, 0.1, 1.0]])
    lap = Laplace(None, cov, np.ones(3), cov, np.zeros(3, bool))
    pairs = correlated_pairs(lap, ["alpha", "beta", "K"])
    assert [b for b, _ in pairs["alpha"]] == ["beta"] and [b for b, _ in pairs["beta"]] == ["alpha"]
    assert pairs["K"] == []


def test_config_fits_section_is_valid_and_its_data_load():
    """The worked examples of config/config.yaml pass the schema, the spec checks and the data
    checks (what `snakemake fits` runs before any job), and carry their generating constants."""
    from pathlib import Path

    from membrane_contact import config as mcconfig

    root = Path(__file__).resolve().parents[1]
    cfg = mcconfig.validate(mcconfig.load(root / "config/config.yaml"),
                            root / "workflow/schemas/config.schema.yaml")
    assert set(cfg["fits"]) == {"prestretched_stiff", "adhesive_beta1"}
    for name, entry in cfg["fits"].items():
        m = fspec.load(fspec.from_config(name, entry, base=root))
        assert {"true_C1", "true_alpha", "true_beta", "true_K"} <= set(m.meta)
    bad = {**cfg["fits"]["adhesive_beta1"], "noise": "sometimes"}
    with pytest.raises(mcconfig.ConfigError, match=r"fits\.adhesive_beta1\.noise"):
        mcconfig.validate({**cfg, "fits": {"adhesive_beta1": bad}},
                          root / "workflow/schemas/config.schema.yaml")


def test_workflow_stops_on_bad_data_before_any_job(tmp_path):
    """`snakemake -n fits` with a fit whose data file has a NaN: one line naming file, row and
    column on stderr, non-zero exit, no job planned."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    bad = tmp_path / "bad.csv"
    bad.write_text(HEADER + "inflation,1000,0.001,\ninflation,1200,NaN,\n")
    cfg = tmp_path / "c.yaml"
    cfg.write_text("fits:\n  bad:\n    data: " + str(bad) + "\n    geometry: {Rf: 0.01, h: 1.0e-4, "
                   "gap: 0.005}\n    parameters: {C1: {min: 1.0e+4, max: 1.0e+6}, alpha: 0.1, "
                   "beta: 1.0, K: 1.0e+7}\n")
    out = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--cores", "1", "fits",
                          "--configfile", str(cfg), "--workflow-profile", "none"], cwd=root,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode != 0
    lines = [ln for ln in out.stderr.splitlines() if ln.startswith("data error")]
    assert lines == [f"data error: {bad}, row 3, column pole_height_m: NaN (leave the cell "
                     f"empty for 'not measured')"]
