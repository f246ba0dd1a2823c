"""The archive's manifest against an independent checksum (fast: no workflow, no datasets).

``archive.build`` writes MANIFEST.sha256 and ``archive.verify`` re-checks it with the same
module's ``sha256``: a wrong digest in both would still verify. Here the manifest is checked
against coreutils ``sha256sum -c`` (the format the module docstring promises) and hashlib's
SHA-256 computed in the test, on files smaller and larger than the 1 MiB read block.
"""
from __future__ import annotations

import hashlib
import shutil
import subprocess
import tarfile

import pytest

from membrane_contact import archive


@pytest.fixture()
def unpacked(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    small = src / "paper_comparison.md"
    small.write_text("| a | b |\n")
    big = src / "big.png"
    big.write_bytes(bytes(range(256)) * (5 * 4096 + 7))  # 5 MiB + 1792 bytes: several blocks
    files = {"results/paper_comparison.md": small, "results/figures/big.png": big}
    tarball = archive.build(files, {"targets": []}, tmp_path / "a.tar.gz", commit="abc")
    dest = tmp_path / "out"
    with tarfile.open(tarball) as tar:
        tar.extractall(dest, filter="data")
    (top,) = list(dest.iterdir())
    return top, files


def test_manifest_is_sha256_of_every_file(unpacked):
    top, files = unpacked
    lines = (top / archive.MANIFEST).read_text().splitlines()
    manifest = {name: digest for digest, name in (ln.split("  ", 1) for ln in lines)}
    on_disk = {str(f.relative_to(top)) for f in top.rglob("*") if f.is_file()}
    assert set(manifest) == on_disk - {archive.MANIFEST}
    for name, digest in manifest.items():
        assert digest == hashlib.sha256((top / name).read_bytes()).hexdigest(), name
    for arc, src in files.items():  # the archived bytes are the source's
        assert (top / arc).read_bytes() == src.read_bytes()
    if shutil.which("sha256sum"):
        res = subprocess.run(["sha256sum", "-c", "--strict", archive.MANIFEST], cwd=top,
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stdout + res.stderr
    assert archive.verify(top, log=lambda *_: None) == []


def test_a_flipped_byte_past_the_first_block_fails_both_checks(unpacked):
    top, _ = unpacked
    target = top / "results/figures/big.png"
    data = bytearray(target.read_bytes())
    data[3 * (1 << 20) + 11] ^= 0x40
    target.write_bytes(bytes(data))
    assert archive.verify(top, log=lambda *_: None) == ["results/figures/big.png: sha256 mismatch"]
    if shutil.which("sha256sum"):
        res = subprocess.run(["sha256sum", "-c", "--quiet", archive.MANIFEST], cwd=top,
                             capture_output=True, text=True)
        assert res.returncode != 0 and "results/figures/big.png: FAILED" in res.stdout
