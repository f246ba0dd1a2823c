"""The results archive: build, verify, and re-render figures from it without solving.

Layout of ``results/archive/membrane-contact-<version>.tar.gz`` (one top-level directory
``membrane-contact-<version>/``)::

    README.md                       what is in the archive and how to use it
    CITATION.cff                    how to cite the paper and this software
    MANIFEST.sha256                 sha256 of every other file (``sha256sum -c`` format)
    config/config.yaml              the resolved configuration (schema defaults filled in)
    results/runs/{fig}/{stage}/<run>.nc
    results/figures/figNN.pdf, .png
    results/paper_comparison.md     (when built by the workflow)
    results/validation.md           (when built by the workflow)
    results/grid/runs.json

Command line (no Snakemake, no solver, no numba needed)::

    python -m membrane_contact.archive verify  <unpacked dir | .tar.gz>
    python -m membrane_contact.archive render  <unpacked dir> fig07 [--out DIR]
    python -m membrane_contact.archive build   <results dir> <resolved config.yaml> <out.tar.gz>
    python -m membrane_contact.archive schema  (the dataset schema as markdown, as in the README)

``verify`` recomputes every checksum, rejects files missing from or absent in the manifest, and
opens every dataset checking the schema's required attributes; it exits non-zero on any problem.
``render`` draws figures with :mod:`membrane_contact.plotting` from the archived datasets and the
archived config: nothing is solved (this module never imports the numerics).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import gzip
import hashlib
import io
import sys
import tarfile
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Iterable

import yaml

NAME = "membrane-contact"
MANIFEST = "MANIFEST.sha256"
CONFIG = "config/config.yaml"

PAPER = {
    "authors": [("Patil", "Amit"), ("DasGupta", "Anirvan"), ("Eriksson", "Anders")],
    "title": "Contact mechanics of a circular membrane inflated against a deformable substrate",
    "journal": "International Journal of Solids and Structures",
    "year": 2015,
}


def version() -> str:
    """Package version: installed metadata, else ``pyproject.toml`` of the source tree."""
    try:
        return metadata.version(NAME)
    except metadata.PackageNotFoundError:
        pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
        try:
            import tomllib

            return tomllib.loads(pyproject.read_text())["project"]["version"]
        except (OSError, KeyError, ValueError):
            return "0+unknown"


def archive_name(ver: str | None = None) -> str:
    return f"{NAME}-{ver or version()}"


# ----------------------------------------------------------------------------------------------
# contents


def citation_cff(ver: str, commit: str = "unknown", date: str | None = None) -> str:
    """CITATION.cff: the software, with the reproduced paper as the preferred citation."""
    date = date or _dt.date.today().isoformat()
    authors = "".join(f"    - family-names: {f}\n      given-names: {g}\n"
                      for f, g in PAPER["authors"])
    return (
        "cff-version: 1.2.0\n"
        "message: >-\n"
        "  If you use these results, please cite the paper they reproduce (preferred-citation)\n"
        "  and this software.\n"
        "type: software\n"
        f"title: \"{NAME}: a reproduction of Patil, DasGupta & Eriksson (2015)\"\n"
        "abstract: >-\n"
        "  Snakemake pipeline and Python package reproducing the figures of Patil, DasGupta and\n"
        "  Eriksson (2015): a circular Mooney-Rivlin membrane inflated against a Winkler\n"
        "  substrate, frictionless and adhesive contact, deflation and peeling.\n"
        "authors:\n"
        f"  - name: \"{NAME} contributors\"\n"
        f"version: \"{ver}\"\n"
        f"commit: \"{commit}\"\n"
        f"date-released: \"{date}\"\n"
        "license: MIT\n"
        "preferred-citation:\n"
        "  type: article\n"
        "  authors:\n"
        f"{authors}"
        f"  title: \"{PAPER['title']}\"\n"
        f"  journal: \"{PAPER['journal']}\"\n"
        f"  year: {PAPER['year']}\n"
    )


def readme(ver: str, commit: str, files: Iterable[str]) -> str:
    files = sorted(files)
    runs = [f for f in files if f.startswith("results/runs/") and f.endswith(".nc")]
    figs = sorted({Path(f).stem for f in files if f.startswith("results/figures/")})
    return f"""# {NAME} {ver}: results archive

Datasets and figures of a reproduction of A. Patil, A. DasGupta and A. Eriksson (2015),
*{PAPER['title']}*, {PAPER['journal']}. Built from git commit `{commit}`.

Contents:

- `results/runs/{{fig}}/{{stage}}/<run>.nc`: {len(runs)} netCDF run datasets (stage inflation,
  deflation or peel); schema in the package README (`membrane_contact.datasets.VARIABLES`,
  `PEEL_VARIABLES`), every dataset carries `membrane_contact.datasets.REQUIRED_ATTRS`.
- `results/figures/figNN.pdf`, `.png`: {len(figs)} figures ({', '.join(figs)}).
- `results/paper_comparison.md`: the paper's printed values and claims beside ours (if present).
- `results/validation.md`: closed-form limits beside our values (if present).
- `results/grid/runs.json`: every run with its parameters, stage and parent run.
- `config/config.yaml`: the resolved configuration the results were computed with (defaults
  filled in).
- `CITATION.cff`: how to cite the paper and this software.
- `{MANIFEST}`: sha256 of every other file.

Verify (checksums, every dataset opens and carries the required attributes; non-zero exit on any
mismatch):

    python -m membrane_contact.archive verify .     # or: sha256sum -c {MANIFEST}

Re-render a figure from the archived datasets, without solving anything:

    python -m membrane_contact.archive render . fig07 --out redrawn/

(needs the `{NAME}` package, version {ver}, e.g. `pip install {NAME}=={ver}` or `pip install -e .`
in a checkout of that version).
"""


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def build(files: dict[str, str | Path], config: dict, out, commit: str | None = None) -> Path:
    """Write the archive ``out`` (.tar.gz): ``files`` maps archive path -> source file.

    ``config`` is the resolved configuration (written as ``config/config.yaml``). README.md,
    CITATION.cff and MANIFEST.sha256 are generated. Members are sorted, owned by 0:0, and the
    gzip header carries no time stamp; file mtimes are kept.
    """
    ver = version()
    if commit is None:
        from .datasets import git_commit

        commit = git_commit()
    out = Path(out)
    top = archive_name(ver)
    blobs: dict[str, tuple[bytes | Path, float]] = {}
    for arc, src in files.items():
        src = Path(src)
        blobs[arc] = (src, src.stat().st_mtime)
    now = _dt.datetime.now(_dt.timezone.utc).timestamp()
    blobs[CONFIG] = (yaml.safe_dump(config, sort_keys=True, width=100).encode(), now)
    blobs["CITATION.cff"] = (citation_cff(ver, commit).encode(), now)
    blobs["README.md"] = (readme(ver, commit, files).encode(), now)
    lines = []
    for arc in sorted(blobs):
        data, _ = blobs[arc]
        digest = (hashlib.sha256(data).hexdigest() if isinstance(data, bytes) else sha256(data))
        lines.append(f"{digest}  {arc}\n")
    blobs[MANIFEST] = ("".join(lines).encode(), now)

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    with open(tmp, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as gz, \
            tarfile.open(fileobj=gz, mode="w", format=tarfile.PAX_FORMAT) as tar:
        for arc in sorted(blobs):
            data, mtime = blobs[arc]
            info = tarfile.TarInfo(f"{top}/{arc}")
            payload = data if isinstance(data, bytes) else Path(data).read_bytes()
            info.size, info.mtime, info.mode = len(payload), int(mtime), 0o644
            info.uid = info.gid = 0
            info.uname = info.gname = ""
            tar.addfile(info, io.BytesIO(payload))
    tmp.replace(out)
    return out


def results_files(results: Path, figures: Iterable[str] | None = None) -> dict[str, Path]:
    """The archivable files under ``results`` (archive path -> file): datasets, figures, the
    paper comparison, the closed-form validation and the run table. ``figures`` limits the
    figures (default: all)."""
    results = Path(results)
    root = results.parent
    found = sorted(results.glob("runs/*/*/*.nc"))
    figs = sorted(results.glob("figures/fig*.p*"))
    if figures is not None:
        keep = set(figures)
        found = [f for f in found if f.parts[-3] in keep]
        figs = [f for f in figs if f.stem in keep]
    extra = [results / "paper_comparison.md", results / "validation.md",
             results / "grid" / "runs.json"]
    out = {str(f.relative_to(root)): f for f in [*found, *figs] if f.suffix in (".nc", ".pdf", ".png")}
    out.update({str(f.relative_to(root)): f for f in extra if f.is_file()})
    return out


# ----------------------------------------------------------------------------------------------
# verify and render


def _root(path) -> Path:
    """The archive directory: ``path`` itself or its one top-level subdirectory."""
    path = Path(path)
    if (path / MANIFEST).is_file():
        return path
    subs = [d for d in path.iterdir() if d.is_dir() and (d / MANIFEST).is_file()]
    if len(subs) == 1:
        return subs[0]
    raise FileNotFoundError(f"no {MANIFEST} in {path} or in one directory below it")


#: attributes every archived study dataset (results/studies/<name>.nc) carries
STUDY_ATTRS = ("study", "study_config", "package_version", "git_commit", "Conventions")


def verify(path, log=print) -> list[str]:
    """Problems found in an unpacked archive (empty: it verifies). See the module docstring."""
    from . import datasets

    root = _root(path)
    problems: list[str] = []
    listed: dict[str, str] = {}
    for n, line in enumerate((root / MANIFEST).read_text().splitlines(), 1):
        digest, sep, name = line.partition("  ")
        if not sep or len(digest) != 64:
            problems.append(f"{MANIFEST}:{n}: malformed line {line!r}")
            continue
        listed[name] = digest
    present = {str(f.relative_to(root)) for f in root.rglob("*") if f.is_file()} - {MANIFEST}
    for name in sorted(set(listed) - present):
        problems.append(f"{name}: listed in {MANIFEST} but missing")
    for name in sorted(present - set(listed)):
        problems.append(f"{name}: present but not listed in {MANIFEST}")
    for name in sorted(set(listed) & present):
        if sha256(root / name) != listed[name]:
            problems.append(f"{name}: sha256 mismatch")
    n_ds = 0
    for name in sorted(n for n in present if n.endswith(".nc")):
        try:
            ds = datasets.read(root / name)
        except Exception as exc:  # noqa: BLE001 - any failure to open is a problem to report
            problems.append(f"{name}: cannot open ({' '.join(str(exc).split())[:120]})")
            continue
        study = name.startswith("results/studies/")
        required = STUDY_ATTRS if study else datasets.REQUIRED_ATTRS
        missing = [a for a in required if a not in ds.attrs]
        if missing:
            problems.append(f"{name}: lacks attributes {missing}")
        key = "study" if study else "run"
        if str(ds.attrs.get(key, "")) != Path(name).stem:
            problems.append(f"{name}: attribute {key} = {ds.attrs.get(key)!r} does not match")
        n_ds += 1
    try:
        cfg = yaml.safe_load((root / CONFIG).read_text())
        for fig in cfg.get("targets", []):
            for ext in ("pdf", "png"):
                if f"results/figures/{fig}.{ext}" not in present:
                    problems.append(f"results/figures/{fig}.{ext}: target figure missing")
    except (OSError, yaml.YAMLError, AttributeError) as exc:
        problems.append(f"{CONFIG}: cannot read ({exc})")
    log(f"{root}: {len(listed)} files in {MANIFEST}, {n_ds} datasets opened; "
        + ("OK" if not problems else f"{len(problems)} problem(s)"))
    for p in problems:
        log(f"  {p}")
    return problems


def archived_runs(root, fig: str) -> dict:
    """Run name -> dataset for every archived dataset of figure ``fig``."""
    from . import datasets

    return datasets.read_runs([Path(root) / "results/runs" / fig])


def render(path, figures: Iterable[str] | None = None, out=None, exts=("pdf", "png"),
           log=print) -> list[Path]:
    """Draw ``figures`` (default: the archived config's targets) from the archived datasets into
    ``out`` (default ``<archive>/rerendered/``). No solve: only datasets and plotting are used."""
    from . import config as mcconfig
    from .plotting import make_figure, save

    root = _root(path)
    cfg = yaml.safe_load((root / CONFIG).read_text())
    out = Path(out) if out is not None else root / "rerendered"
    written = []
    for fig in figures or cfg["targets"]:
        if fig not in cfg["figures"]:
            raise KeyError(f"no figure {fig!r} in the archived config "
                           f"(defined: {', '.join(sorted(cfg['figures']))})")
        runs = archived_runs(root, fig)
        if not runs:
            raise FileNotFoundError(f"no archived datasets for {fig} under {root}/results/runs/{fig}")
        paths = [out / f"{fig}.{e}" for e in exts]
        save(make_figure(mcconfig.figure_spec(cfg, fig), runs), paths, log=log)
        written += paths
    return written


def extract(tarball, dest) -> Path:
    """Unpack ``tarball`` into ``dest``; return the archive directory."""
    dest = Path(dest)
    with tarfile.open(tarball) as tar:
        tar.extractall(dest, filter="data")
    return _root(dest)


def schema_tables() -> str:
    """Markdown tables of the dataset schema (:data:`datasets.VARIABLES`, ``PEEL_VARIABLES``),
    as printed in the README (``python -m membrane_contact.archive schema``)."""
    from . import datasets

    out = []
    for title, reg in (("Inflation and deflation runs (`datasets.VARIABLES`)", datasets.VARIABLES),
                       ("Peel runs (`datasets.PEEL_VARIABLES`)", datasets.PEEL_VARIABLES)):
        out += [f"{title}:", "", "| name | dims | units | meaning |", "|---|---|---|---|"]
        out += [f"| `{n}` | {', '.join(d)} | {u} | {m} |" for n, (d, u, m) in reg.items()]
        out.append("")
    out.append("Global attributes of every dataset (`datasets.REQUIRED_ATTRS`): "
               + ", ".join(f"`{a}`" for a in datasets.REQUIRED_ATTRS) + ".")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m membrane_contact.archive",
                                 description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    v = sub.add_parser("verify", help="verify an unpacked archive (or a .tar.gz)")
    v.add_argument("path")
    r = sub.add_parser("render", help="re-render figures from an unpacked archive (no solve)")
    r.add_argument("path")
    r.add_argument("figures", nargs="*", help="figNN ... (default: the archived targets)")
    r.add_argument("--out", default=None, help="output directory (default <archive>/rerendered)")
    b = sub.add_parser("build", help="build an archive from a results directory")
    b.add_argument("results")
    b.add_argument("config", help="resolved config YAML")
    b.add_argument("out")
    sub.add_parser("schema", help="print the dataset schema as markdown tables")
    args = ap.parse_args(argv)
    if args.cmd == "schema":
        print(schema_tables(), end="")
        return 0
    if args.cmd == "verify":
        p = Path(args.path)
        if p.is_file():
            with tempfile.TemporaryDirectory() as tmp:
                return 1 if verify(extract(p, tmp)) else 0
        return 1 if verify(p) else 0
    if args.cmd == "render":
        render(args.path, args.figures or None, args.out)
        return 0
    cfg = yaml.safe_load(Path(args.config).read_text())
    build(results_files(Path(args.results), cfg.get("targets")), cfg, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
