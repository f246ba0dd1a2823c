"""Which of the package's own source files a piece of code depends on, read from its imports.

Two consumers need the same answer and must never keep it by hand:

- the workflow: each rule's ``code`` input is the closure of the package modules its adapter
  script imports (so editing ``analysis.py`` reruns the figures that import it and nothing else);
- the compiled-kernel cache (:mod:`membrane_contact.jit`): its key is a digest of every module a
  kernel module imports, so an edited callee can never be served from an old cache.

The closure follows every ``import`` / ``from ... import`` statement anywhere in a module (also
the lazy ones inside functions), resolves relative imports, counts a package's ``__init__`` for
each of its submodules (Python runs it first), and adds the package-data files (``*.mplstyle``)
of every package directory it visits. Imports of other distributions are ignored.
"""
from __future__ import annotations

import ast
import hashlib
import os
import re
from pathlib import Path
from typing import Iterable

PACKAGE = __name__.rpartition(".")[0]  # "membrane_contact"
PKG_DIR = Path(__file__).resolve().parent
DATA_SUFFIXES = (".mplstyle",)


def module_file(name: str) -> Path | None:
    """The source file of package module ``name`` (dotted, absolute), or None if not ours."""
    if name != PACKAGE and not name.startswith(PACKAGE + "."):
        return None
    rel = Path(*name.split(".")[1:])
    for cand in (PKG_DIR / rel / "__init__.py", (PKG_DIR / rel).with_suffix(".py")):
        if cand.is_file():
            return cand
    return None


def module_name(path: Path) -> str | None:
    """The dotted name of a package source file, or None for a file outside the package."""
    path = Path(path).resolve()
    try:
        rel = path.relative_to(PKG_DIR)
    except ValueError:
        return None
    parts = [PACKAGE, *rel.with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


_STATEMENTS: dict[Path, tuple[tuple[int, int], list]] = {}
# an import statement anywhere in a line (lazy imports inside functions included); string
# literals (docstrings with examples) are blanked first, backslash continuations joined
_STRINGS = re.compile(r'(?s)("""|\'\'\').*?\1|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'')
_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+(\.*)([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#;]+)"
                     r"|import[ \t]+([^\n#;]+))", re.M)


def import_statements(path: os.PathLike) -> list[tuple[int, str, list[str]]]:
    """The import statements of ``path`` as ``(level, module, names)``: ``from ..a.b import c, d``
    is ``(2, "a.b", ["c", "d"])``, ``import x.y as z`` is ``(0, "x.y", [])``. Read from the text
    (comments and string literals ignored), cached per file version: every workflow job computes
    closures at start-up, and a full syntax-tree walk of the package would cost it ~0.3 s."""
    path = Path(path).resolve()
    st = path.stat()
    key = (st.st_mtime_ns, st.st_size)
    hit = _STATEMENTS.get(path)
    if hit is not None and hit[0] == key:
        return hit[1]
    text = path.read_text().replace("\\\n", " ")
    text = _STRINGS.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    text = re.sub(r"#[^\n]*", "", text)
    out = []
    for level, mod, names, plain in _IMPORT.findall(text):
        if plain:
            out.extend((0, m.split()[0], []) for m in plain.split(",") if m.strip())
        else:
            names = [n.split()[0] for n in names.strip("()").replace("\n", " ").split(",")
                     if n.strip()]
            out.append((len(level), mod, names))
    _STATEMENTS[path] = (key, out)
    return out


def _lazy_table() -> dict[str, str]:
    """The package's lazily imported public names: the literal dict ``_LAZY`` (name -> module,
    relative to the package) of its ``__init__.py``, read without importing it (PEP 562
    ``__getattr__``: ``from membrane_contact import inflate`` imports only what ``inflate``
    needs, so a figure job does not import, or track, the solver)."""
    init = PKG_DIR / "__init__.py"
    if not init.is_file():
        return {}
    for node in ast.parse(init.read_text()).body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == "_LAZY" for t in targets):
                return {k: f"{PACKAGE}.{v}" for k, v in ast.literal_eval(node.value).items()}
    return {}


def absolute(path: Path, level: int, mod: str) -> str:
    """The absolute dotted name of module ``mod`` imported ``level`` dots deep in package file
    ``path`` (``from ..jit import njit`` in ``membrane_contact/rigid/free_zone.py``:
    ``membrane_contact.jit``); ``mod`` itself for an absolute import or a file outside the package."""
    me = module_name(path)
    if not level or me is None:
        return mod
    base = me.split(".") if Path(path).name == "__init__.py" else me.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([mod] if mod else []))


def _imports(path: Path) -> set[str]:
    """Package modules named by the import statements of ``path`` (absolute dotted names)."""
    path = Path(path)
    me = module_name(path)
    is_pkg = path.name == "__init__.py"
    found: set[str] = set()
    for level, mod, names in import_statements(path):
        if not names:  # import a.b.c
            found.add(mod)
            continue
        if level:
            if me is None:
                continue
            mod = absolute(path, level, mod)
        found.add(mod)
        # ``from pkg import sub``: ``sub`` may be a submodule
        found.update(f"{mod}.{n}" for n in names)
        if mod == PACKAGE:  # ``from membrane_contact import inflate``: a lazy public name
            lazy = _lazy_table()
            found.update(lazy[n] for n in names if n in lazy)
    out = set()
    for name in found:
        # every parent package's __init__ runs before the module itself
        parts = name.split(".")
        for i in range(1, len(parts) + 1):
            sub = ".".join(parts[:i])
            if module_file(sub) is not None:
                out.add(sub)
    return out


_DEPS: dict[Path, tuple[tuple[int, int], frozenset[Path]]] = {}  # file -> (stat key, deps)
_LISTING: dict[str, frozenset[Path]] = {}  # "files": the package tree the _DEPS were read in


def _listing() -> frozenset[Path]:
    """Every source and package-data file of the package (``__pycache__`` left out): one walk
    of its directories per :func:`closure`. A file added or removed clears the cached
    dependencies (an import that named no file may name one now)."""
    out = []
    for root, dirs, names in os.walk(PKG_DIR):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        out.extend(Path(root, n) for n in names if n.endswith((".py", *DATA_SUFFIXES)))
    return frozenset(out)


def _deps(f: Path) -> frozenset[Path]:
    """The package files ``f``'s import statements name (resolved), cached per file version:
    the workflow computes the closure of every rule's script when it parses the Snakefile
    (~14 closures over the same modules)."""
    st = f.stat()
    key = (st.st_mtime_ns, st.st_size)
    hit = _DEPS.get(f)
    if hit is not None and hit[0] == key:
        return hit[1]
    deps = frozenset(g.resolve() for g in map(module_file, _imports(f)) if g is not None)
    _DEPS[f] = (key, deps)
    return deps


def closure(entries: Iterable[str | os.PathLike]) -> list[Path]:
    """Every package source file (and package-data file) that ``entries`` import, transitively.

    ``entries``: dotted module names of this package, or paths of scripts (e.g. the workflow's
    adapters; the script itself is not in the result unless it is a package module).
    """
    listing = _listing()
    if _LISTING.get("files") != listing:
        _DEPS.clear()
        _LISTING["files"] = listing
    data = {}  # directory -> its package-data files
    for g in listing:
        if g.suffix in DATA_SUFFIXES:
            data.setdefault(g.parent, []).append(g)
    todo: list[Path] = []
    for e in entries:
        f = module_file(e) if isinstance(e, str) and not e.endswith(".py") else Path(e)
        if f is None:
            raise ValueError(f"{e!r} is neither a {PACKAGE} module nor a file")
        todo.append(Path(f).resolve())
        name = module_name(f)
        while name and "." in name:  # the parent packages' __init__ run first
            name = name.rpartition(".")[0]
            todo.append(module_file(name).resolve())
    seen: set[Path] = set()
    files: set[Path] = set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        if f.parent == PKG_DIR or PKG_DIR in f.parents:  # a package module
            files.add(f)
            files.update(p.resolve() for p in data.get(f.parent, ()))
        todo.extend(_deps(f))
    return sorted(files)


def digest(files: Iterable[os.PathLike]) -> str:
    """SHA-256 over the package-relative names and bytes of ``files`` (order independent)."""
    h = hashlib.sha256()
    for f in sorted(Path(p).resolve() for p in files):
        try:
            name = f.relative_to(PKG_DIR).as_posix()
        except ValueError:
            name = f.name
        h.update(name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def relative(files: Iterable[os.PathLike], start: os.PathLike) -> list[str]:
    """``files`` as paths relative to ``start`` (the workflow's directory: a moved checkout keeps
    the same code inputs)."""
    return [os.path.relpath(Path(f).resolve(), Path(start).resolve()) for f in files]
