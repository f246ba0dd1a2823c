"""Parameter studies: the grid, content-defined chunks, validation, reruns, and a small real study."""
import copy
import math
import re

import numpy as np
import pytest
import yaml

from membrane_contact import config as C
from membrane_contact import studies as S
from test_workflow import ROOT, _fake_complete_run, copy_built, copy_workflow, planned, smk

SOLVER = {"method": "fast", "n": 100}


def _study(**sweep):
    sweep = sweep or {"beta": [1, 2], "k": [10, 100]}
    fixed = {k: v for k, v in {"alpha": 0.1, "l": 0.5}.items() if k not in sweep}
    return {"sweep": sweep, "fixed": fixed, "quantities": [{"name": "onset"}], "chunk_size": 4}


def test_axis_values_lists_and_ranges():
    assert S.axis_values([3, 1]) == [3.0, 1.0]
    assert S.axis_values({"start": 1, "stop": 3, "num": 5}) == [1.0, 1.5, 2.0, 2.5, 3.0]
    v = S.axis_values({"start": 10, "stop": 1000, "num": 3, "scale": "log"})
    assert np.allclose(v, [10, 100, 1000], rtol=1e-12)
    dims, coords = S.grid(_study(k=[math.inf, 10, 10], beta=[2, 1]))
    assert dims == ["k", "beta"] and coords["k"] == [10.0, math.inf] and coords["beta"] == [1, 2]


def test_points_cover_the_grid_once_with_fixed_values():
    st = _study(beta=[1, 2, 3], k=[10, 100])
    pts = S.points(st)
    assert len(pts) == 6 and len({S._key(p) for p in pts}) == 6
    assert all(p["alpha"] == 0.1 and p["l"] == 0.5 for p in pts)


def _rerun(old, new):
    """Chunk ids of ``new`` that ``old`` does not have (the jobs an edit plans)."""
    return set(S.chunks(new, SOLVER)) - set(S.chunks(old, SOLVER))


def _lags(old, new):
    """Walk the chunks of ``new`` in order: ``(lags, strays)``. A chunk reruns if ``old`` has no
    chunk of its id. ``lags``: for each run of consecutive chunks holding new points, the number
    of chunks of old points only right after it that rerun before the first reused chunk (the
    boundaries falling back in step); ``strays``: old-only chunks that rerun anywhere else."""
    old_chunks, new_chunks = set(S.chunks(old, SOLVER)), S.chunks(new, SOLVER)
    old_keys = {S._key(p) for p in S.points(old)}
    assert old_keys <= {S._key(p) for p in S.points(new)}
    lags, strays, lag = [], 0, None  # lag None: in step (before any new point or resynced)
    for cid, pts in new_chunks.items():
        if any(S._key(p) not in old_keys for p in pts):
            if lag:
                lags.append(lag)
            lag = 0
        elif cid not in old_chunks:
            if lag is None:
                strays += 1
            else:
                lag += 1
        elif lag is not None:
            lags.append(lag)
            lag = None
    if lag is not None:
        lags.append(lag)
    return lags, strays


def _st(sweep, size):
    fixed = {k: v for k, v in {"alpha": 0.1, "beta": 1.0, "l": 0.5}.items() if k not in sweep}
    return {"sweep": sweep, "fixed": fixed, "quantities": [{"name": "onset"}], "chunk_size": size}


KS = [float(v) for v in np.geomspace(10, 1e4, 60)]
BETA, K5 = {"start": 1, "stop": 3, "num": 9}, [10, 30, 100, 300, 1000]
EDITS = {  # name: (old sweep, new sweep); every old point is kept
    "one value in the middle of a 1-d sweep": ({"k": KS}, {"k": sorted(KS + [0.5 * (KS[29] + KS[30])])}),
    "prepend one value": ({"k": KS}, {"k": [5.0] + KS}),
    "prepend three values": ({"k": KS}, {"k": [2.0, 3.0, 5.0] + KS}),
    "a row in the middle (outer dim)": ({"beta": BETA, "k": K5},
                                        {"beta": [1, 1.25, 1.5, 1.75, 1.9, 2, 2.25, 2.5, 2.75, 3], "k": K5}),
    "a column in the middle (inner dim)": ({"beta": BETA, "k": K5}, {"beta": BETA, "k": [10, 30, 50, 100, 300, 1000]}),
    "prepend a row": ({"beta": {"start": 1.25, "stop": 3, "num": 8}, "k": K5}, {"beta": BETA, "k": K5}),
    "prepend a column": ({"beta": BETA, "k": K5}, {"beta": BETA, "k": [3] + K5}),
    "append rows": ({"beta": BETA, "k": K5}, {"beta": {"start": 1, "stop": 4, "num": 13}, "k": K5}),
    "append columns": ({"beta": BETA, "k": K5}, {"beta": BETA, "k": K5 + [3000, math.inf]}),
}


@pytest.mark.parametrize("size", [4, 5, 6])
@pytest.mark.parametrize("edit", list(EDITS))
def test_inserting_points_reruns_only_their_chunks_and_two_neighbours(edit, size):
    """Content-defined chunks (module docstring of studies): after inserting values in the middle
    of a sweep, prepending or appending, the chunks that rerun are those holding new points and
    at most two chunks right after each run of them; every other chunk keeps its id. Chunks cut
    by position would shift every chunk after the first insertion."""
    old, new = (_st(copy.deepcopy(sw), size) for sw in EDITS[edit])
    lags, strays = _lags(old, new)
    assert strays == 0 and lags and max(lags) <= 2, (lags, strays)


def test_chunk_resync_over_many_random_insertions():
    """Over 200 seeded random edits of 1-d sweeps (1-10 values inserted anywhere, prepending
    included; chunk sizes 2-25) no old-only chunk reruns once the boundaries are back in step,
    and the number that rerun right after a run of new points is 0, 1 or 2 in at least 95 % of
    the runs (measured: 98 %; the lag is geometric: a shifted chunk start moves the next cut
    only where a boundary point falls within h points of it) and never more than 8."""
    rng = np.random.default_rng(25)
    all_lags, strays = [], 0
    for _ in range(200):
        size = int(rng.choice([2, 3, 4, 5, 6, 8, 10, 25]))
        vals = np.sort(rng.choice(np.arange(1, 100_000), int(rng.integers(30, 200)),
                                  replace=False)).astype(float)
        ins = set(rng.choice(vals.size, int(rng.integers(1, 11)), replace=False).tolist())
        old = _st({"k": [v for i, v in enumerate(vals) if i not in ins]}, size)
        new = _st({"k": vals.tolist()}, size)
        lags, s = _lags(old, new)
        all_lags += lags
        strays += s
    all_lags = np.array(all_lags)
    assert strays == 0
    assert np.mean(all_lags <= 2) >= 0.95 and all_lags.max() <= 8, np.bincount(all_lags)


def test_chunk_ids_depend_on_quantities_and_solver():
    st = _study()
    a = set(S.chunks(st, SOLVER))
    st2 = copy.deepcopy(st)
    st2["quantities"] = [{"name": "onset"}, {"name": "indentation", "p": 3.0}]
    assert a.isdisjoint(S.chunks(st2, SOLVER))
    assert a.isdisjoint(S.chunks(st, {**SOLVER, "n": 200}))
    assert a == set(S.chunks(copy.deepcopy(st), dict(SOLVER)))


@pytest.mark.parametrize("edit, expected", [
    (lambda s: s["sweep"].update(beta=[0.5, 1]),
     "config error: studies.s.sweep.beta = [0.5, 1]: value 0.5 out of range (must be >= 1, finite)"),
    (lambda s: (s["fixed"].pop("l"), s["sweep"].update(l={"start": 0, "stop": 1, "num": 3,
                                                           "scale": "log"})),
     "config error: studies.s.sweep.l = {'start': 0, 'stop': 1, 'num': 3, 'scale': 'log'}: a log scale needs start and stop > 0"),
    (lambda s: s["fixed"].update(beta=2.0),
     "config error: studies.s.fixed.beta: is also swept (remove it from fixed or sweep)"),
    (lambda s: s["quantities"].append({"name": "pulloff", "p_inflate": 2.0}),
     "config error: studies.s.quantities.1.p: required for quantity pulloff"),
    (lambda s: s["quantities"].append({"name": "pulloff", "p_inflate": 2.0, "p": 3.0}),
     "config error: studies.s.quantities.1.p = 3.0: must be <= p_inflate = 2.0 (deflation)"),
])
def test_study_errors_are_one_line_naming_the_key(edit, expected):
    st = _study()
    edit(st)
    with pytest.raises(C.ConfigError) as exc:
        S.resolve("s", st, {"k": 50, "l": 0.5})
    assert str(exc.value) == expected


@pytest.mark.parametrize("edit, expected", [
    (lambda s: s.update(colour="red"), "config error: studies.s.colour: unknown key"),
    (lambda s: s["sweep"].update(gamma=[1]), "config error: studies.s.sweep.gamma: unknown key"),
    (lambda s: s["quantities"].append({"name": "stiffness"}),
     "config error: studies.s.quantities.1.name = 'stiffness': must be one of onset"),
])
def test_study_schema_errors(edit, expected):
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    st = _study()
    edit(st)
    cfg["studies"] = {"s": st}
    with pytest.raises(C.ConfigError) as exc:
        C.validate(cfg)
    assert str(exc.value).startswith(expected), str(exc.value)


def test_k_may_be_infinite_in_a_study():
    st = S.resolve("s", _study(k=[10, math.inf]), {"k": 50, "l": 0.5})
    assert math.inf in S.grid(st)[1]["k"]


# ----------------------------------------------------------------------------------------------
# the workflow: what an edit of a study reruns


def _with_studies(wf, studies):
    cfg = yaml.safe_load((wf / "config" / "config.yaml").read_text())
    cfg["studies"] = studies
    (wf / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))


def _chunk_ids(wf, name):
    cfg = C.load(wf / "config" / "config.yaml")  # as the Snakefile resolves it (defaults filled)
    return set(S.chunks(S.resolve(name, cfg["studies"][name], cfg["defaults"]), cfg["solver"]))


@pytest.mark.slow
def test_extension_reruns_only_new_chunks_and_other_studies_stay(tmp_path):
    wf = copy_workflow(tmp_path)
    a = _study(beta={"start": 1, "stop": 3, "num": 5}, k=[10, 100, 1000])
    b = _study(alpha=[0, 0.1, 0.2])
    _with_studies(wf, {"a": a, "b": b})
    _fake_complete_run(wf, "studies")
    before = _chunk_ids(wf, "a")
    a2 = copy.deepcopy(a)
    a2["sweep"]["beta"] = {"start": 1, "stop": 4, "num": 7}
    _with_studies(wf, {"a": a2, "b": b})
    jobs = planned(smk(wf, "-n", "studies").stdout)
    chunks_planned = {re.search(r"chunks/(\w+)\.nc", o).group(1) for o in jobs["study_chunk"]}
    want = _chunk_ids(wf, "a") - before
    assert chunks_planned == want and want
    assert len(want) < len(_chunk_ids(wf, "a"))  # old chunks are reused
    assert all("/a/" in o for o in jobs["study_chunk"])  # study b untouched
    assert jobs["study"] == ["results/studies/a.nc"]
    assert set(jobs) <= {"study_chunk", "study", "studies"}


@pytest.mark.slow
@pytest.mark.xdist_group("built_workflow")
def test_a_small_study_end_to_end(built_workflow, tmp_path):
    """A 2 x 2 study through the workflow: the dataset is on the grid, every point equals a direct
    evaluation of that point, failed points keep their place with a reason, and the figure is
    drawn; the indentation's sign follows the onset (no contact below it)."""
    import xarray as xr

    from membrane_contact import Settings
    from membrane_contact.quantities import evaluate

    wf = copy_built(built_workflow, tmp_path / "wf")  # its kernels are built: the study solves
    st = {"sweep": {"beta": [1.0, 2.0], "k": [50.0, math.inf]}, "fixed": {"alpha": 0.1, "l": 0.5},
          "quantities": [{"name": "onset"}, {"name": "indentation", "p": 3.0}],
          "chunk_size": 2}
    _with_studies(wf, {"tiny": st})
    res = smk(wf, "studies")
    assert res.returncode == 0, res.stderr
    ds = xr.open_dataset(wf / "results/studies/tiny.nc")
    assert ds["indentation_adhesive"].dims == ("beta", "k")
    assert ds.attrs["study"] == "tiny" and "git_commit" in ds.attrs
    assert (wf / "results/studies/tiny.png").stat().st_size > 10_000
    cfg = C.load(wf / "config" / "config.yaml")
    task = S.task(S.resolve("tiny", cfg["studies"]["tiny"], cfg["defaults"]))
    from dataclasses import replace
    settings = replace(Settings(), path_step=task["path_step"])
    for beta in (1.0, 2.0):
        pt = {"alpha": 0.1, "l": 0.5, "beta": beta, "k": 50.0}
        want = evaluate(pt, task["quantities"], settings)
        got = ds.sel(beta=beta, k=50.0)
        assert int(got["status"]) == 0
        for name in ("p_onset", "indentation_frictionless", "indentation_adhesive",
                     "rho_star_frictionless"):
            assert float(got[name]) == pytest.approx(want[name], rel=1e-12, abs=1e-14)
        below = 3.0 < want["p_onset"]
        assert (want["indentation_frictionless"] < 0) == below
        assert (want["rho_star_frictionless"] == 0.0) == below
    for beta in (1.0, 2.0):  # k = inf: a computed state or a failure with its reason, in place
        got = ds.sel(beta=beta, k=math.inf)
        assert int(got["status"]) in (0, 2)
        if int(got["status"]) == 2:
            assert str(got["reason"].values) and np.isnan(float(got["indentation_adhesive"]))


def test_a_failed_quantity_keeps_the_others(monkeypatch):
    """A solve that fails in one quantity leaves the point's other quantities computed, the
    failed ones NaN, status 2 and the solver's message as the reason."""
    import membrane_contact
    from membrane_contact import Settings, SolveError
    from membrane_contact.quantities import run_chunk

    def broken(*a, **k):
        raise SolveError("peel sweep broke (test)")

    monkeypatch.setattr(membrane_contact, "peel_sweep", broken, raising=False)
    task = {"quantities": [{"name": "onset"},
                           {"name": "pulloff", "relative_to": "onset", "p_inflate": 1.5,
                            "p": 0.7, "n_extent": 8}], "path_step": 0.1}
    pt = {"alpha": 0.1, "beta": 1.0, "k": 50.0, "l": 0.5}
    ds = run_chunk(task, [pt], Settings(n=40), log=lambda *_: None)
    assert int(ds["status"][0]) == S.STATUS_FAILED
    assert "pulloff: SolveError: peel sweep broke" in str(ds["reason"].values[0])
    assert np.isfinite(float(ds["p_onset"][0])) and np.isnan(float(ds["G_q"][0]))
