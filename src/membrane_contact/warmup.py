"""Compile every numba kernel once, so that parallel workflow jobs load them from the cache.

Without this, the first jobs of a fresh clone each compile the same kernels at the same time
(tens of seconds of duplicated work on two cores). The workflow's ``numba_cache`` rule runs
:func:`compile_kernels` once per part before any solve; the two parts compile side by side.

The cache is :mod:`membrane_contact.jit`'s: one directory per digest of the kernel sources
(``python -m membrane_contact.jit`` prints it), so after any edit of them this compiles into a new
directory, and with unchanged sources it only loads. A part that compiled (or loaded) completely
leaves a marker ``warm-<part>-<hash of this file>`` in that directory (keyed, like the kernels,
by the digest of the kernel sources and the numba version, and by what this module warms); with
the marker present the part is done without calling
any kernel (a warm cache and an empty ``results/`` cost the job its imports only, not the
numba target set-up and the loading of every kernel of the part, ~1.7 s of CPU each). A kernel
missing from a marked cache (files deleted by hand, or a cluster node of another CPU type sharing
the cache) is compiled by the first job that calls it.
"""
from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

PARTS = ("free", "adhesive")


def _adhesive_kernels():
    """Call each adhesive kernel once with the argument types the runs use, without a free path
    (so this part compiles beside the ``free`` part instead of after it)."""
    import numpy as np

    from .locked import LockedMap, shoot_locked
    from .newton import PLAIN_INFLATION, newton_contact, newton_inflation

    h, n, x0 = 0.1, 10, 1e-3
    lm = LockedMap(h, 1.1, 4)
    lm.freeze(h, 1.1)
    lm(np.array([0.05]))
    lm.slope(np.array([0.05]))
    mat = (0.1, 1.0, 50.0, 0.5)
    txs, tss, npts = lm.stencil(0.0)
    calls = [
        lambda: shoot_locked(0.55, 2.0, h, 1, 1.0, *mat, h, lm.coef, lm.R, lm.xa, lm.m, n, x0,
                             np.zeros((n + 1, 4))),
        lambda: newton_contact(np.array([0.55, 1.1]), 2.0, 0.1, *mat, h, lm.coef, lm.R, lm.xa,
                               lm.m, n, x0, 1e-12, 2),
    ] + [
        lambda fx=fix_x: newton_inflation(np.array([0.55, 2.0, 1.1]), fx, 0.2, 2.0, *mat, h,
                                          lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts, n, x0,
                                          1e-12, 2, np.eye(3), False, PLAIN_INFLATION)
        for fix_x in (True, False)
    ]
    # multiple shooting of stiff locked zones (ms_locked.py): also a retry of a failed single
    # shot at moderate k, so the paper's k = 100 run meets it too
    from . import ms_locked

    arrays = (lm.coef, lm.R, lm.xa, lm.m, txs, tss, npts)
    prev = np.full((n + 1, 2), 0.5)
    calls += [
        lambda kind=kind, S=S: ms_locked.solve_locked(kind, S, 2.0, 2 * h, arrays, mat, h, n,
                                                      x0, 1, 1, prev, 1e-12, 1)
        for kind, S in ((ms_locked.NODE, np.array([0.55, 2.0, 1.1])),
                        (ms_locked.FIXED, np.array([0.55, 1.1])))
    ]
    for call in calls:
        try:  # compiled on the call; the dummy state itself may divide by zero
            call()
        except ArithmeticError:
            pass


def compile_kernels(part: str, log=print) -> float:
    """Tiny solves that compile one part: ``free`` (free and frictionless shooting, single and
    multiple, and the rigid frictionless model) or
    ``adhesive`` (adhesive inflation, deflation and peeling). The paper method compiles on its
    first use (it is not the default)."""
    from .jit import cache_dir, sources_unchanged

    if part not in PARTS:
        raise ValueError(f"unknown kernel part {part!r} (known: {', '.join(PARTS)})")
    tic = time.perf_counter()
    what = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]  # what this warms
    marker = cache_dir() / f"warm-{part}-{what}"
    if marker.is_file():
        wall = time.perf_counter() - tic
        log(f"numba kernels ({part}) already in the cache ({wall:.2f} s; cache {cache_dir()})")
        return wall
    _compile(part)
    wall = time.perf_counter() - tic
    log(f"numba kernels ({part}) compiled or loaded in {wall:.2f} s (cache {cache_dir()})")
    if sources_unchanged():  # else nothing was saved (membrane_contact.jit): no marker
        try:
            marker.write_text(f"{part} kernels compiled or loaded in {wall:.2f} s\n")
        except OSError:  # a read-only cache: the jobs load what is there
            pass
    return wall


def _compile(part: str) -> None:
    from . import Case, Settings, inflate

    quiet = lambda *_: None  # noqa: E731
    s = Settings(n=16)
    if part == "free":
        # a moderate, a stiff (multiple shooting) and a rigid substrate
        for k in (50.0, 1e5, math.inf):
            inflate(Case(0.1, 1.0, k, 0.5, "frictionless", "warm"), s, [2.5], log=quiet)
    else:
        _adhesive_kernels()
