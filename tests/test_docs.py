"""The project's physics document is its own, and references to it cannot rot.

``docs/physics.md`` is the project's account of its physics. Code and tests cite a section of it
as the path, a comma and the heading in single quotes (one heading, or several joined by ``,`` /
``and``), for example ``docs/physics.md, 'The locked map'``. These tests fail when

- a file under ``src/``, ``workflow/`` or ``docs/`` mentions a formulation file other than
  ``docs/physics.md`` (``PHYSICS.md``, any ``physics.md`` not under ``docs/``) or a path under
  ``shared/`` (material outside the repository that the code must not cite); ``tests/`` and the
  README are checked for the former (the README legitimately shows a ``/shared/...`` cache path);
- a reference names a heading that ``docs/physics.md`` does not have, or points at a section by
  number instead of by heading.

The checks are functions of a tree root so that the tests below can show that each one fails on
a tree that breaks it.
"""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = Path("docs") / "physics.md"
THIS = Path("tests") / "test_docs.py"

# PHYSICS.md, FIGURES.md and the like: the background notes outside the repository
OLD_NOTES = re.compile(r"(?<!docs/)\b(?:physics|figures)\.md", re.IGNORECASE)
SHARED = re.compile(r"shared/")
_PATH = r"docs/physics\.md"
_NAME = r"'[^'\n]*'"
REF = re.compile(_PATH + r",\s*(" + _NAME + r"(?:\s*(?:,\s*and|,|and)\s*" + _NAME + r")*)")
UNQUOTED = re.compile(_PATH + r"(?:,(?!\s*')|\s+(?:sec\b|section|§))", re.IGNORECASE)
BINARY = {".png", ".pdf", ".nc", ".pyc", ".nbi", ".nbc", ".gz", ".zip", ".jpg", ".svg"}


def _text_files(root: Path, *tops: str):
    """``(relative path, text)`` of the text files under ``tops`` (directories or files)."""
    for top in tops:
        base = root / top
        paths = [base] if base.is_file() else sorted(base.rglob("*")) if base.is_dir() else []
        for f in paths:
            rel = f.relative_to(root)
            # generated, untracked: bytecode, the egg-info of an editable install (its PKG-INFO
            # copies the README)
            if (not f.is_file() or f.suffix in BINARY or "__pycache__" in rel.parts
                    or any(part.endswith(".egg-info") for part in rel.parts) or rel == THIS):
                continue
            try:
                yield rel.as_posix(), f.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def foreign_mentions(root: Path, allowed=frozenset()):
    """``[(file, line, what)]``: mentions of formulation notes other than docs/physics.md and of
    paths under ``shared/`` (see the module docstring for which files are checked for which)."""
    found = []
    for rel, text in _text_files(root, "src", "workflow", "docs", "tests", "README.md"):
        pats = [OLD_NOTES] if rel.startswith("tests/") or rel == "README.md" else [OLD_NOTES,
                                                                                   SHARED]
        for pat in pats:
            if pat is OLD_NOTES and rel in allowed:
                continue
            found += [(rel, _line(text, m.start()), m.group(0)) for m in pat.finditer(text)]
    return found


def headings(doc_text: str) -> set[str]:
    """The headings of a markdown document (outside fenced code blocks), whitespace-normalised."""
    out, fenced = set(), False
    for line in doc_text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"#{1,6}\s+(.+?)\s*#*\s*$", line)):
            out.add(" ".join(m.group(1).split()))
    return out


def _joined(text: str) -> str:
    """The text with line breaks (and a comment's ``#`` on the continuation line) joined to single
    spaces, so that a reference wrapped over lines reads as one."""
    return re.sub(r"[ \t]*\n[ \t]*(?:#[ \t]*)?", " ", text)


def broken_references(root: Path):
    """``[(file, reference, problem)]`` for every reference to docs/physics.md that names no
    heading of it, or points at a section by number."""
    known = headings((root / DOC).read_text(encoding="utf-8"))
    bad = []
    for rel, text in _text_files(root, "src", "workflow", "tests", "benchmarks", "README.md"):
        flat = _joined(text)
        for m in REF.finditer(flat):
            for name in re.findall(r"'([^']*)'", m.group(1)):
                if " ".join(name.split()) not in known:
                    bad.append((rel, m.group(0), f"no heading {name!r} in {DOC.as_posix()}"))
        for m in UNQUOTED.finditer(flat):
            bad.append((rel, flat[m.start():m.start() + 60], "not a quoted heading"))
    return bad


# ----------------------------------------------------------------------------------------------
# the repository


def test_no_file_cites_notes_outside_the_repository():
    found = foreign_mentions(ROOT)
    assert not found, ("cite docs/physics.md, '<heading>' instead (the material outside the "
                       f"repository is background, never a reference): {found}")


def test_every_reference_names_a_heading_of_the_physics_document():
    bad = broken_references(ROOT)
    assert not bad, f"references to missing sections of {DOC.as_posix()}: {bad}"


def test_the_references_are_found():
    """The reference pattern sees the references the code makes (a pattern that matched nothing
    would pass the test above vacuously)."""
    flat = _joined((ROOT / "src/membrane_contact/locked.py").read_text(encoding="utf-8"))
    names = [n for m in REF.finditer(flat) for n in re.findall(r"'([^']*)'", m.group(1))]
    assert "The locked map" in names and "Winkler contact: adhesive" in names, names
    assert {"The locked map", "The x-form", "Physical stops and reason codes"} <= headings(
        (ROOT / DOC).read_text(encoding="utf-8"))


# ----------------------------------------------------------------------------------------------
# the checks fail where they should (synthetic trees)


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in {DOC.as_posix(): "# Doc\n\n## The locked map\n\n```\n# not a heading\n```\n",
                      **files}.items():
        f = tmp_path / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text, encoding="utf-8")
    return tmp_path


def test_foreign_mentions_are_caught(tmp_path):
    root = _tree(tmp_path, {
        "src/pkg/a.py": '"""See PHYSICS.md sec. 4."""\n',
        "src/pkg/b.py": "# from /work/shared/paper/x.txt\n",
        "workflow/rules/c.smk": "# Physics.md, section 2\n",
        "tests/test_x.py": '"""PHYSICS.md sec. 1"""\n',
        "README.md": "cache at /shared/path (allowed here)\n",
        "src/pkg/ok.py": "\"\"\"docs/physics.md, 'The locked map'.\"\"\"\n",
    })
    found = foreign_mentions(root)
    assert sorted((f, line) for f, line, _ in found) == [
        ("src/pkg/a.py", 1), ("src/pkg/b.py", 1), ("tests/test_x.py", 1),
        ("workflow/rules/c.smk", 1)]
    assert [f for f, _, _ in foreign_mentions(root, {"src/pkg/a.py"})].count("src/pkg/a.py") == 0


def test_broken_references_are_caught(tmp_path):
    root = _tree(tmp_path, {
        "src/pkg/good.py": "\"\"\"As in docs/physics.md, 'The locked\n    map' and so on.\"\"\"\n",
        "src/pkg/list.py": "# docs/physics.md, 'The locked map' and 'The lock map'\n",
        "src/pkg/rot.py": "\"\"\"docs/physics.md, 'Not a heading'\"\"\"\n",
        "src/pkg/num.py": "\"\"\"docs/physics.md sec. 4\"\"\"\n",
        "src/pkg/fenced.py": "\"\"\"docs/physics.md, 'not a heading'\"\"\"\n",
        "workflow/w.smk": "# docs/physics.md, section 2\n",
    })
    bad = broken_references(root)
    assert sorted({f for f, _, _ in bad}) == ["src/pkg/fenced.py", "src/pkg/list.py",
                                              "src/pkg/num.py", "src/pkg/rot.py",
                                              "workflow/w.smk"]
    assert any("'The lock map'" in why for f, _, why in bad if f == "src/pkg/list.py")
