"""Config validation: one-line errors naming the key path and the allowed range."""
import copy
from pathlib import Path

import pytest
import yaml

from membrane_contact import config as C

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _err(edit):
    cfg = copy.deepcopy(BASE)
    edit(cfg)
    with pytest.raises(C.ConfigError) as exc:
        C.validate(cfg, ROOT / "workflow" / "schemas" / "config.schema.yaml")
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("config error: ")
    return msg


def _panel(cfg, fig="fig03", panel="a"):
    return cfg["figures"][fig]["panels"][panel]


def test_repo_config_is_valid():
    cfg = C.load(ROOT / "config" / "config.yaml")
    assert cfg["solver"]["method"] == "fast"
    assert set(cfg["targets"]) == {f"fig{i:02d}" for i in range(1, 13)}


@pytest.mark.parametrize("key, value, expected", [
    ("beta", 0.5, "figures.fig03.panels.a.beta = 0.5: must be >= 1"),
    ("k", -1, "figures.fig03.panels.a.k = -1: must be >= 0"),
    ("l", 0, "figures.fig03.panels.a.l = 0: must be > 0"),
    ("l", -0.2, "figures.fig03.panels.a.l = -0.2: must be > 0"),
    ("alpha", -0.1, "figures.fig03.panels.a.alpha = -0.1: must be >= 0"),
])
def test_range_errors(key, value, expected):
    assert _err(lambda c: _panel(c).update({key: value})) == f"config error: {expected}"


def test_default_range_errors():
    assert _err(lambda c: c["defaults"].update(l=0)) == "config error: defaults.l = 0: must be > 0"
    assert _err(lambda c: c["defaults"].update(k=-3)) == \
        "config error: defaults.k = -3: must be >= 0"


def test_unknown_keys():
    msg = _err(lambda c: _panel(c).update(gamma=1))
    assert msg.startswith("config error: figures.fig03.panels.a.gamma: unknown key (allowed: ")
    assert "beta" in msg
    assert _err(lambda c: c.update(solvr={})).startswith("config error: solvr: unknown key")
    assert _err(lambda c: c["solver"].update(nn=3)).startswith("config error: solver.nn: unknown")


def test_curve_and_pressure_errors():
    assert _err(lambda c: c["figures"]["fig06"]["panels"]["a"]["curves"][1].update(beta=0.9)) \
        == "config error: figures.fig06.panels.a.curves.1.beta = 0.9: must be >= 1"
    assert _err(lambda c: _panel(c)["pressures"].append(-1)) == \
        "config error: figures.fig03.panels.a.pressures.4 = -1: must be >= 0"
    assert _err(lambda c: _panel(c, "fig05")["pressures"].append(3.5)) == (
        "config error: figures.fig05.panels.a.pressures.4 = 3.5: must be <= p_start = 3.477 "
        "(deflation lowers the pressure)")
    assert "must be adhesive" in _err(lambda c: _panel(c, "fig11").update(contact="frictionless"))
    assert "p_inflate: required" in _err(lambda c: _panel(c, "fig11").pop("p_inflate"))
    assert "only allowed with stage deflation" in _err(lambda c: _panel(c).update(p_start=3))
    assert "must be one of" in _err(lambda c: _panel(c).update(stage="peeling"))
    assert "must be of type number" in _err(lambda c: _panel(c).update(beta="two"))
    assert _err(lambda c: c["solver"].update(method="slow")).startswith(
        "config error: solver.method = 'slow': must be one of fast, paper")
    assert "targets.12 = 'fig13': no such figure" in _err(lambda c: c["targets"].append("fig13"))


def test_runs_for_fig07_and_parents():
    cfg = C.load(ROOT / "config" / "config.yaml")
    runs = C.runs_for(cfg, ["fig07"])
    assert sorted(runs) == ["fig07a", "fig07b"]
    assert all(r["case"]["beta"] == 1.0 for r in runs.values())
    assert runs["fig07b"]["p_end"] == 7.0 and runs["fig07b"]["pressures"] == []
    r5 = C.runs_for(cfg, ["fig05"])
    assert r5["fig05a"]["parent"] == "fig05a_inflation"
    assert r5["fig05a_inflation"] == {
        "case": {"alpha": 0.1, "beta": 1.0, "k": 50.0, "l": 0.5, "contact": "adhesive",
                 "name": "fig05a_inflation"},
        "stage": "inflation", "pressures": [3.477], "p_end": None, "parent": None}
    assert r5["fig05b"]["p_start"] == 8.49
    r11 = C.runs_for(cfg, ["fig11", "fig12"])
    assert r11["fig11a"]["parent"] == "fig11a_inflation" and r11["fig11a"]["n_extent"] >= 40
    assert r11["fig12a"]["case"]["k"] == 100.0 and r11["fig12b"]["case"]["beta"] == 2.0
    r6 = C.runs_for(cfg, ["fig06"])
    assert len(r6) == 8 and "fig06a_b1_adhesive" in r6 and "fig06b_b2_frictionless" in r6
    assert r6["fig06a_b2_adhesive"]["case"]["alpha"] == 0.0


def test_settings_ignore_unknown_keys():
    s = C.settings_of({"method": "paper", "n": 50, "residual_tol": 1e-10, "x0_frac": 0.01,
                       "newton_max_iter": 30, "some_future_key": 3})
    assert (s.method, s.n, s.residual_tol, s.newton_max_iter) == ("paper", 50, 1e-10, 30)


def test_default_settings_reproduce_the_former_tol_and_max_iter():
    """Former tol = 1e-12 (residual, bracket width, pressure landing) and max_iter = 40 (Newton
    iterations; bisections ran 4 * max_iter halvings)."""
    s = C.settings_of({})
    assert (s.residual_tol, s.bracket_rtol, s.pressure_rtol) == (1e-12, 1e-12, 1e-12)
    assert (s.newton_max_iter, s.max_halvings) == (40, 160)


@pytest.mark.parametrize("old, new", [("tol", "solver.residual_tol"),
                                      ("max_iter", "solver.newton_max_iter")])
def test_renamed_settings_name_their_successors(old, new):
    """An old config stops with one line naming the new keys; Settings(old=...) a TypeError."""
    def edit(cfg):
        cfg.setdefault("solver", {})[old] = 1
    msg = _err(edit)
    assert msg.startswith(f"config error: solver.{old}: renamed to {new} (") and "\n" not in msg
    from membrane_contact import Settings
    with pytest.raises(TypeError, match=f"Settings\\({old}=...\\): renamed to "):
        Settings(**{old: 1})


@pytest.mark.parametrize("key, value, expected", [
    ("n", 10_000_000, "solver.n = 10000000: must be <= 10000"),
    ("newton_max_iter", 10**6, "solver.newton_max_iter = 1000000: must be <= 1000"),
    ("max_halvings", 10**6, "solver.max_halvings = 1000000: must be <= 4000"),
    ("path_step", 1e-6, "solver.path_step = 1e-06: must be >= 0.002"),
])
def test_sizes_that_could_exhaust_memory_are_bounded(key, value, expected):
    """A grid or a path too fine for memory stops before any work, naming the key and bound."""
    def edit(cfg):
        cfg.setdefault("solver", {})[key] = value
    assert _err(edit) == "config error: " + expected


def test_peel_extents_and_pressure_lists_are_bounded():
    msg = _err(lambda cfg: _panel(cfg, "fig11", "a").update(n_extent=10**6))
    assert msg == "config error: figures.fig11.panels.a.n_extent = 1000000: must be <= 1000"
    msg = _err(lambda cfg: _panel(cfg).update(pressures=[1.0] * 1000))
    assert msg.startswith("config error: figures.fig03.panels.a.pressures: maxItems 200")
