"""The compiled-kernel cache (membrane_contact.jit) never serves code older than the sources.

numba's own ``cache=True`` checks only the file of the function it compiles, so a kernel whose
callee in another file changed kept its old machine code (numba #1833). These tests run solves in
fresh processes on a temporary copy of the package (PYTHONPATH on the copy, cache root in tmp):
an edit of a *called* kernel (physics.dw_dlam1, called by the integrator kernels) must change the
result, exactly to what a cold compile of the edited copy gives; an unchanged tree must load every
kernel from the cache without rewriting it, also when the cache was filled by two processes at
once.
"""
from __future__ import annotations

import ast
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from membrane_contact import jit, sources

PKG = Path(__file__).resolve().parents[1] / "src" / "membrane_contact"

# frictionless state at p = 4.83 (Fig. 3, beta 1), small grid: only the free kernels compile
SOLVE = r"""
import json, sys
import numpy as np
import membrane_contact
from membrane_contact import jit
from membrane_contact import Case, Settings, inflate

ds = inflate(Case(0.1, 1.0, 50.0, 0.5, "frictionless", "cache"), Settings(n=16), [4.83],
             log=lambda *a: None)
t0 = float(ds["t0"].values[np.asarray(ds["kind"]) == 1][0])
disps = {id(d): d for name, m in list(sys.modules.items())
         if name.startswith("membrane_contact.") for d in vars(m).values()
         if hasattr(d, "stats") and hasattr(d, "py_func")}.values()
print(json.dumps({
    "file": membrane_contact.__file__,
    "cache_dir": str(jit.cache_dir()),
    "t0": t0.hex(),
    "hits": sum(sum(d.stats.cache_hits.values()) for d in disps),
    "misses": sum(sum(d.stats.cache_misses.values()) for d in disps),
}))
"""


def copy_package(dst: Path) -> Path:
    """``dst/src/membrane_contact``: the package's sources without any compiled caches."""
    shutil.copytree(PKG, dst / "src" / "membrane_contact",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    return dst / "src"


def start(src: Path, root: Path) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(PYTHONPATH=str(src), MEMBRANE_CONTACT_CACHE_DIR=str(root),
               PYTHONDONTWRITEBYTECODE="1")
    return subprocess.Popen([sys.executable, "-c", SOLVE], cwd=src.parent, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen, src: Path) -> dict:
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    res = json.loads(out.strip().splitlines()[-1])
    assert Path(res["file"]).resolve().is_relative_to(src.resolve())  # the copy, not the repo
    return res


def solve(src: Path, root: Path) -> dict:
    return finish(start(src, root), src)


def cache_files(root: Path) -> dict[str, tuple[int, bytes]]:
    return {str(f.relative_to(root)): (f.stat().st_mtime_ns, f.read_bytes())
            for f in root.rglob("*") if f.is_file()}


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    """A package copy and a cache root filled by two cold processes running at the same time."""
    base = tmp_path_factory.mktemp("kernel_cache")
    src, root = copy_package(base), base / "cache"
    a, b = start(src, root), start(src, root)
    ra, rb = finish(a, src), finish(b, src)
    assert ra["t0"] == rb["t0"]
    assert ra["misses"] > 0 and rb["misses"] > 0  # cold (each may load what the other saved)
    return base, src, root, ra


# The two tests below compile the kernels cold in fresh processes (four compiles, ~15-30 s of
# CPU each): slow. They share the module fixture ``filled``: one xdist worker for both.
@pytest.mark.slow
@pytest.mark.xdist_group("kernel_cache")
def test_unchanged_tree_loads_every_kernel_from_the_cache(filled):
    base, src, root, cold = filled
    before = cache_files(root)
    warm = solve(src, root)
    assert warm["cache_dir"] == cold["cache_dir"]
    assert Path(warm["cache_dir"]).is_relative_to(root)
    assert warm["hits"] > 0 and warm["misses"] == 0
    assert warm["t0"] == cold["t0"]
    assert cache_files(root) == before  # nothing rewritten
    assert not list(src.rglob("*.nb[ic]"))  # nothing cached next to the sources


@pytest.mark.slow
@pytest.mark.xdist_group("kernel_cache")
def test_edited_callee_is_never_served_from_the_cache(filled, tmp_path):
    base, _, _, before = filled
    src, root = tmp_path / "src", tmp_path / "cache"
    shutil.copytree(base / "src", src)
    if (base / "cache").exists():
        shutil.copytree(base / "cache", root)
    physics = src / "membrane_contact" / "physics.py"
    text = physics.read_text()
    # scale the alpha term of W1 = dw/dlam1 (called by the integrator's kernels) by 1.05 (the
    # other derivatives unchanged; doubling it leaves no path from the flat state at n = 16)
    head, sep, body = text.partition("def dw_dlam1(")
    new_body, count = re.subn(r"\+ alpha \* \(", "+ 1.05 * alpha * (", body, count=1)
    assert sep and count == 1
    physics.write_text(head + sep + new_body)

    edited = solve(src, root)
    fresh = tmp_path / "fresh" / "src"  # the edited copy compiled from nothing
    shutil.copytree(src, fresh, ignore=shutil.ignore_patterns("__pycache__"))
    cold = solve(fresh, tmp_path / "cold")
    assert edited["t0"] == cold["t0"]
    # far more than round-off (a Python-level caller of dw_dlam1 alone moves t0 by an ulp)
    t_before, t_edited = float.fromhex(before["t0"]), float.fromhex(edited["t0"])
    assert abs(t_edited - t_before) > 1e-6 * t_before
    assert edited["cache_dir"] != before["cache_dir"]
    assert edited["hits"] == 0 and cold["hits"] == 0


def _decorator_names(fn) -> set[str]:
    out = set()
    for d in fn.decorator_list:
        d = d.func if isinstance(d, ast.Call) else d
        out.add(d.attr if isinstance(d, ast.Attribute) else getattr(d, "id", ""))
    return out


def test_every_module_with_kernels_keys_the_cache():
    """Every package module that uses numba does so through jit, every module with a jitted
    function is a kernel module (so it is in the key), and the key covers what they import."""
    uses_numba, has_kernels = set(), set()
    for f in PKG.rglob("*.py"):
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level
                     else [])
            if any(n == "numba" or n.startswith("numba.") for n in names):
                uses_numba.add(f.resolve())
            if (isinstance(node, ast.FunctionDef)
                    and _decorator_names(node) & {"njit", "jit", "vectorize", "generated_jit"}):
                has_kernels.add(f.resolve())
    assert uses_numba == {(PKG / "jit.py").resolve()}, "use `from .jit import njit`"
    kernels = set(jit.kernel_modules())
    assert has_kernels and has_kernels - {(PKG / "jit.py").resolve()} <= kernels
    assert set(sources.closure(str(f) for f in kernels)) <= set(jit._kernel_files())
    assert (PKG / "physics.py").resolve() in kernels  # the callee the stale-code test edits


@pytest.mark.parametrize("line, kernel", [
    ("from ..jit import njit", True),          # a kernel module in a subpackage
    ("from .. import jit", True),
    ("from membrane_contact.jit import njit", True),
    ("from ..jit import cache_dir", False),    # a helper of jit, no kernel
    ("from .jit import njit", False),          # membrane_contact.sub.jit: not the decorator
])
def test_a_kernel_module_is_found_at_any_depth_of_relative_import(monkeypatch, tmp_path, line,
                                                                   kernel):
    pkg = tmp_path / sources.PACKAGE
    (pkg / "sub").mkdir(parents=True)
    for init in (pkg / "__init__.py", pkg / "sub" / "__init__.py"):
        init.write_text("")
    mod = pkg / "sub" / "kern.py"
    mod.write_text(line + "\n")
    monkeypatch.setattr(sources, "PKG_DIR", pkg.resolve())
    assert sources.absolute(mod, 2, "jit") == f"{sources.PACKAGE}.jit"
    assert jit._names_kernel_machinery(mod) is kernel


def test_cache_root_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv(jit.ENV_VAR, str(tmp_path / "c"))
    assert jit.cache_root() == tmp_path / "c"
    monkeypatch.delenv(jit.ENV_VAR)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setattr(jit.numba.config, "CACHE_DIR", "")
    assert jit.cache_root() == tmp_path / "xdg" / "membrane-contact" / "numba"


def test_warmup_marker_skips_only_a_part_already_warmed_into_this_cache(tmp_path, monkeypatch):
    """``warmup.compile_kernels`` runs its part (here: the free part's three inflations, recorded
    instead of solved) unless this cache directory (one per kernel-source digest) carries the
    part's marker; a new digest directory (edited kernels) runs it again, and a process whose
    sources changed while it ran leaves no marker (its kernels were not saved either)."""
    import membrane_contact
    from membrane_contact import warmup

    calls = []
    monkeypatch.setattr(membrane_contact, "inflate", lambda *a, **k: calls.append(a[0].k))
    digest_dir = {"now": tmp_path / "digest-a"}
    monkeypatch.setattr(jit, "cache_dir", lambda: digest_dir["now"])
    digest_dir["now"].mkdir()
    quiet = lambda *_: None  # noqa: E731

    warmup.compile_kernels("free", log=quiet)
    assert len(calls) == 3 and list(digest_dir["now"].glob("warm-free-*"))
    warmup.compile_kernels("free", log=quiet)  # marked: nothing called
    assert len(calls) == 3
    digest_dir["now"] = tmp_path / "digest-b"  # edited kernel sources: a new directory
    digest_dir["now"].mkdir()
    monkeypatch.setattr(jit, "sources_unchanged", lambda: False)  # ... edited again mid-run
    warmup.compile_kernels("free", log=quiet)
    assert len(calls) == 6 and not list(digest_dir["now"].glob("warm-*"))
    warmup.compile_kernels("free", log=quiet)  # still unmarked: runs again
    assert len(calls) == 9
    with pytest.raises(ValueError, match="unknown kernel part 'rigid'"):
        warmup.compile_kernels("rigid", log=quiet)
