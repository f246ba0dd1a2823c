"""Compare two trees of netCDF datasets (the refactor equality check).

    python benchmarks/compare_datasets.py BASE NEW [--rtol 1e-12] [--changes-only]

Pairs every ``*.nc`` under BASE and NEW by relative path and compares, per file, every data
variable and coordinate: floats by ``max|a-b| <= rtol * max|b|`` (NaN/inf at the same places with
the same values), integers and booleans exactly, strings exactly except the numbers printed in
them (within rtol or one unit of the last printed decimal); dims and shapes must match (a mismatch
is reported, not raised). Global and per-variable attributes are compared too (strings the same
way, numbers with the same rtol); only those that differ (or are exempt) get a row.

Exempt (reported as ``exempt``, never failing), because they legitimately change from run to
run or from revision to revision without the physics changing:

- variables ``iterations`` and ``residual`` (solver effort and the residual at convergence);
- variables and attributes that are times (name contains ``time`` or ``seconds``: the
  robustness map's per-case ``time`` and ``wall_time_s``, the studies' ``wall_time``);
- attributes ``shooting`` (which shooting variant solved) and provenance (``git_commit``,
  ``parent_git_commit``, ``package_version``, ``created``, names with ``date``/``version``/
  ``history``).

Prints a markdown table (file, variable, max|a-b|, max|b|, relative, verdict: ``equal bitwise`` /
``within rtol`` / ``DIFFERS`` / ``missing`` / ``exempt``) and a summary line. Exit status 1 if
anything differs or is missing on either side. xarray/netCDF only, no solver imports.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import xarray as xr

EXEMPT_VARS = {"iterations", "residual"}
EXEMPT_ATTRS = {"shooting", "git_commit", "parent_git_commit", "package_version", "created"}
TIME_LIKE = re.compile(r"time|seconds", re.I)
PROVENANCE = re.compile(r"(^|_)(date|created|modified|version|history|git_commit)($|_)", re.I)
EQUAL, WITHIN, DIFFERS, MISSING, EXEMPT = ("equal bitwise", "within rtol", "DIFFERS", "missing",
                                           "exempt")


def exempt_var(name: str) -> bool:
    return name in EXEMPT_VARS or bool(TIME_LIKE.search(name))


def exempt_attr(name: str) -> bool:
    return name in EXEMPT_ATTRS or bool(TIME_LIKE.search(name) or PROVENANCE.search(name))


def fmt(x) -> str:
    return x if isinstance(x, str) else f"{x:.3g}"


def compare_arrays(a: np.ndarray, b: np.ndarray, rtol: float):
    """(max|a-b|, max|b|, relative, verdict, note) of two arrays; never raises."""
    if a.shape != b.shape:
        return "-", "-", "-", DIFFERS, f"shape {a.shape} vs {b.shape}"
    if a.dtype.kind != b.dtype.kind and not {a.dtype.kind, b.dtype.kind} <= set("OUS"):
        return "-", "-", "-", DIFFERS, f"dtype {a.dtype} vs {b.dtype}"
    kind = a.dtype.kind
    if kind in "fc":
        same_bits = a.dtype == b.dtype and a.tobytes() == b.tobytes()
        fa, fb = np.isfinite(a), np.isfinite(b)
        if not np.array_equal(fa, fb):
            return "-", "-", "-", DIFFERS, f"non-finite at {int(np.sum(fa != fb))} other place(s)"
        if not np.array_equal(a[~fa], b[~fb], equal_nan=True):
            return "-", "-", "-", DIFFERS, "different inf values"
        diff = float(np.max(np.abs(a[fa] - b[fb]), initial=0.0))
        scale = float(np.max(np.abs(b[fb]), initial=0.0))
        rel = diff / scale if scale > 0 else (0.0 if diff == 0 else float("inf"))
        if same_bits:
            return diff, scale, rel, EQUAL, ""
        return diff, scale, rel, (WITHIN if diff <= rtol * scale else DIFFERS), ""
    if kind in "iub":  # integers and flags: exactly
        ia, ib = a.astype(np.int64), b.astype(np.int64)
        diff = float(np.max(np.abs(ia - ib), initial=0))
        scale = float(np.max(np.abs(ib), initial=0))
        ok = np.array_equal(a, b)
        return diff, scale, (diff / scale if scale else 0.0), (EQUAL if ok else DIFFERS), ""
    # strings (e.g. the robustness map's messages), objects: elementwise, numbers in them by rtol
    sa, sb = a.astype(str).ravel(), b.astype(str).ravel()
    idx = np.flatnonzero(sa != sb)
    bad = sum(compare_text(sa[i], sb[i], rtol) == DIFFERS for i in idx)
    verdict = EQUAL if not idx.size else (DIFFERS if bad else WITHIN)
    return "-", "-", "-", verdict, (f"{bad or idx.size} of {sa.size} element(s) differ"
                                    if idx.size else "")


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def compare_text(x: str, y: str, rtol: float) -> str:
    """Strings exactly, except the numbers printed in them (e.g. ``parent_state``, 'p=3.477
    t0=0.552183652346'): within rtol, or one unit of the last printed decimal (integers exactly)."""
    if x == y:
        return EQUAL
    if NUMBER.split(x) != NUMBER.split(y):
        return DIFFERS
    for u, v in zip(NUMBER.findall(x), NUMBER.findall(y)):
        mant, _, exp = v.lower().partition("e")
        last = 10.0 ** (int(exp or 0) - len(mant.partition(".")[2])) if "." in mant else 0.0
        if abs(float(u) - float(v)) > rtol * abs(float(v)) + last:
            return DIFFERS
    return WITHIN


def compare_attr(x, y, rtol: float) -> str:
    """Verdict for two attribute values: strings exactly (but their numbers within rtol),
    numbers (arrays) with rtol."""
    if isinstance(x, str) or isinstance(y, str):
        return compare_text(str(x), str(y), rtol)
    ax, ay = np.atleast_1d(np.asarray(x)), np.atleast_1d(np.asarray(y))
    if ax.dtype.kind not in "iufcb" or ay.dtype.kind not in "iufcb":
        return EQUAL if np.array_equal(ax, ay) else DIFFERS
    if ax.dtype.kind in "fc" or ay.dtype.kind in "fc":
        return compare_arrays(ax.astype(float), ay.astype(float), rtol)[3]
    return EQUAL if ax.shape == ay.shape and np.array_equal(ax, ay) else DIFFERS


def compare_attrs(rel: str, where: str, aa: dict, ab: dict, rtol: float, rows: list, count: dict):
    for key in sorted(set(aa) | set(ab)):
        label = f"{where}@{key}" if where else f"@{key}"
        if exempt_attr(key):
            rows.append((rel, label, "-", "-", "-", EXEMPT, ""))
            continue
        if key not in aa or key not in ab:
            rows.append((rel, label, "-", "-", "-", MISSING, "only in " +
                         ("NEW" if key not in aa else "BASE")))
            count["attr_missing"] += 1
            continue
        verdict = compare_attr(aa[key], ab[key], rtol)
        count["attrs"] += 1
        if verdict == DIFFERS:
            count["attr_differ"] += 1
            rows.append((rel, label, "-", "-", "-", DIFFERS, f"{aa[key]!r} vs {ab[key]!r}"[:120]))


def open_nc(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, decode_times=False, decode_timedelta=False) as ds:
        return ds.load()


def compare_files(rel: str, pa: Path, pb: Path, rtol: float, rows: list, count: dict):
    try:
        da, db = open_nc(pa), open_nc(pb)
    except Exception as err:  # an unreadable file is a difference, not a crash
        rows.append((rel, "(file)", "-", "-", "-", DIFFERS, f"unreadable: {err}"[:120]))
        count["differ"] += 1
        return
    for name in sorted(set(da.variables) | set(db.variables), key=str):
        name = str(name)
        if name not in da.variables or name not in db.variables:
            side = "NEW" if name not in da.variables else "BASE"
            verdict = EXEMPT if exempt_var(name) else MISSING
            rows.append((rel, name, "-", "-", "-", verdict, f"only in {side}"))
            count["missing" if verdict == MISSING else "exempt"] += 1
            continue
        va, vb = da.variables[name], db.variables[name]
        if va.dims != vb.dims:
            res = ("-", "-", "-", DIFFERS, f"dims {va.dims} vs {vb.dims}")
        else:
            res = compare_arrays(np.asarray(va.values), np.asarray(vb.values), rtol)
        if exempt_var(name):
            rows.append((rel, name, *res[:3], EXEMPT, res[4]))
            count["exempt"] += 1
            continue
        rows.append((rel, name, *res))
        count["vars"] += 1
        count[{EQUAL: "equal", WITHIN: "within", DIFFERS: "differ"}[res[3]]] += 1
        compare_attrs(rel, name, dict(va.attrs), dict(vb.attrs), rtol, rows, count)
    compare_attrs(rel, "", dict(da.attrs), dict(db.attrs), rtol, rows, count)


def compare_trees(base: Path, new: Path, rtol: float):
    fa = {str(p.relative_to(base)) for p in base.rglob("*.nc")}
    fb = {str(p.relative_to(new)) for p in new.rglob("*.nc")}
    rows: list = []
    count = dict.fromkeys(["files", "vars", "equal", "within", "differ", "missing", "exempt",
                           "attrs", "attr_differ", "attr_missing", "files_missing"], 0)
    for rel in sorted(fa | fb):
        if rel not in fa or rel not in fb:
            rows.append((rel, "(file)", "-", "-", "-", MISSING,
                         "only in " + ("NEW" if rel not in fa else "BASE")))
            count["files_missing"] += 1
            continue
        count["files"] += 1
        compare_files(rel, base / rel, new / rel, rtol, rows, count)
    return rows, count


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rtol", type=float, default=1e-12)
    ap.add_argument("--changes-only", action="store_true",
                    help="leave the bitwise-equal rows out of the table")
    a = ap.parse_args(argv)
    for d in (a.base, a.new):
        if not d.is_dir():
            ap.error(f"{d} is not a directory")
    rows, c = compare_trees(a.base, a.new, a.rtol)
    print(f"Comparing {a.base} (BASE) with {a.new} (NEW), rtol {a.rtol:g}\n")
    print("| file | variable | max\\|a-b\\| | max\\|b\\| | relative | verdict | note |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        if a.changes_only and row[5] == EQUAL:
            continue
        cells = [fmt(x) for x in row[:5]] + [row[5], str(row[6]).replace("|", "\\|")]
        print("| " + " | ".join(cells) + " |")
    failed = c["differ"] + c["missing"] + c["files_missing"] + c["attr_differ"] + c["attr_missing"]
    print(f"\nSummary: {c['files']} files paired, {c['files_missing']} missing on either side; "
          f"{c['vars']} variables compared: {c['equal']} equal bitwise, {c['within']} within "
          f"rtol, {c['differ']} differing, {c['missing']} missing on either side; "
          f"{c['exempt']} exempt; {c['attrs']} attributes compared, {c['attr_differ']} "
          f"differing, {c['attr_missing']} missing. "
          f"{'FAIL' if failed else 'OK'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
