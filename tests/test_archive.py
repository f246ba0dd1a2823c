"""The results archive, end to end on a small run (Fig 3 and Fig 7 only): build it with the
workflow, unpack, verify, detect a corrupted byte, and re-render figures from it without solving.
"""
import subprocess
import sys
import tarfile

import numpy as np
import pytest
import yaml

from test_workflow import ROOT, copy_built, smk

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("built_workflow")]

SMALL = {"targets": ["fig03", "fig07"],
         "studies": {"tiny": {"sweep": {"beta": [1.0, 2.0]}, "quantities": [{"name": "onset"}],
                              "chunk_size": 2}}}


@pytest.fixture(scope="module")
def built(built_workflow, tmp_path_factory):
    """A workflow copy with the archive of Fig 3 + Fig 7 built, and the archive unpacked (from
    the session's complete run: the runs and figures of Fig 3 and Fig 7 are up to date there)."""
    root = copy_built(built_workflow, tmp_path_factory.mktemp("wf") / "wf")
    # (the config itself is edited: --configfile merges, it could not remove the shipped studies)
    cfg = yaml.safe_load((root / "config" / "config.yaml").read_text())
    cfg.update(SMALL)
    (root / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = smk(root, "studies")  # a built study is archived
    assert res.returncode == 0, res.stderr[-3000:]
    res = smk(root, "archive", "archive_verify")
    assert res.returncode == 0, res.stderr[-3000:]
    tarballs = sorted((root / "results/archive").glob("membrane-contact-*.tar.gz"))
    assert len(tarballs) == 1
    dest = tmp_path_factory.mktemp("unpacked")
    with tarfile.open(tarballs[0]) as tar:
        tar.extractall(dest, filter="data")
    (top,) = list(dest.iterdir())
    return root, tarballs[0], top


def cli(*args, block_numba=False):
    """``python -m membrane_contact.archive ...``, optionally with numba made unimportable."""
    code = ("import sys\n"
            + ("sys.modules['numba'] = None\n" if block_numba else "")
            + "from membrane_contact.archive import main\n"
            "rc = main(sys.argv[1:])\n"
            "assert 'membrane_contact.solvers' not in sys.modules, 'solver imported'\n"
            "sys.exit(rc)\n")
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)


def test_archive_contents(built):
    root, tarball, top = built
    assert top.name == tarball.name.removesuffix(".tar.gz")
    assert top.name.startswith("membrane-contact-")
    names = {str(f.relative_to(top)) for f in top.rglob("*") if f.is_file()}
    assert {"README.md", "CITATION.cff", "MANIFEST.sha256", "config/config.yaml",
            "results/paper_comparison.md", "results/grid/runs.json"} <= names
    assert {f"results/figures/{f}.{e}" for f in SMALL["targets"] for e in ("pdf", "png")} <= names
    datasets = {n for n in names if n.endswith(".nc")}
    assert datasets == {f"results/runs/{f}" for f in ("fig03/inflation/fig03a.nc",
                        "fig03/inflation/fig03b.nc", "fig07/inflation/fig07a.nc",
                        "fig07/inflation/fig07b.nc")} | {"results/studies/tiny.nc"}
    # every file is in the manifest
    manifest = dict(line.split("  ")[::-1] for line in
                    (top / "MANIFEST.sha256").read_text().splitlines())
    assert set(manifest) == names - {"MANIFEST.sha256"}
    # the resolved config: defaults filled in
    cfg = yaml.safe_load((top / "config/config.yaml").read_text())
    assert cfg["targets"] == SMALL["targets"]
    assert cfg["solver"]["method"] == "fast" and "n_extent" in cfg["figures"]["fig11"]["panels"]["a"]
    cff = yaml.safe_load((top / "CITATION.cff").read_text())
    pref = cff["preferred-citation"]
    assert pref["journal"] == "International Journal of Solids and Structures"
    assert pref["year"] == 2015 and [a["family-names"] for a in pref["authors"]] == \
        ["Patil", "DasGupta", "Eriksson"]
    assert cff["version"] in top.name
    # the workflow's own verification target passed
    assert (root / "results/archive" / f"{top.name}.verified.txt").is_file()


def test_archive_holds_the_built_study_with_its_config(built):
    import xarray as xr

    root, tarball, top = built
    for ext in ("nc", "pdf", "png"):
        assert (top / f"results/studies/tiny.{ext}").is_file()
    with xr.open_dataset(top / "results/studies/tiny.nc") as ds:
        assert ds.attrs["study"] == "tiny" and "onset" in ds.attrs["study_config"]
    cfg = yaml.safe_load((top / "config/config.yaml").read_text())
    assert "tiny" in cfg["studies"]


def test_verify_ok_and_detects_corruption(built, tmp_path):
    import shutil

    _root, tarball, top = built
    res = cli("verify", top)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "OK" in res.stdout
    assert cli("verify", tarball).returncode == 0  # the .tar.gz directly

    bad = tmp_path / top.name
    shutil.copytree(top, bad)
    target = bad / "results/runs/fig07/inflation/fig07a.nc"
    data = bytearray(target.read_bytes())
    data[len(data) // 2] ^= 0x01
    target.write_bytes(bytes(data))
    res = cli("verify", bad)
    assert res.returncode != 0
    assert "results/runs/fig07/inflation/fig07a.nc: sha256 mismatch" in res.stdout

    # an extra, unlisted file and a missing file are problems too
    shutil.copy2(top / "results/runs/fig07/inflation/fig07a.nc", target)
    (bad / "results/extra.txt").write_text("x")
    (bad / "results/figures/fig03.png").unlink()
    res = cli("verify", bad)
    assert res.returncode != 0
    assert "results/extra.txt: present but not listed" in res.stdout
    assert "results/figures/fig03.png: listed in MANIFEST.sha256 but missing" in res.stdout


def test_render_from_archive_without_solving(built, tmp_path):
    """Figures re-render from the unpacked archive alone, with numba unimportable."""
    import matplotlib.image as mpimg

    _root, _tarball, top = built
    res = cli("render", top, "fig07", "fig03", "--out", tmp_path, block_numba=True)
    assert res.returncode == 0, res.stdout + res.stderr
    for fig in ("fig03", "fig07"):
        assert (tmp_path / f"{fig}.pdf").stat().st_size > 1000
        # same pixels as the figure the workflow drew
        new, old = mpimg.imread(tmp_path / f"{fig}.png"), mpimg.imread(top / f"results/figures/{fig}.png")
        assert new.shape == old.shape and np.array_equal(new, old)
