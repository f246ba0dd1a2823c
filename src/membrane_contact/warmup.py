"""Compile every numba kernel once, so that parallel workflow jobs load them from the cache.

Without this, the first jobs of a fresh clone each compile the same kernels at the same time
(tens of seconds of duplicated work on two cores). The workflow's ``numba_cache`` rule runs
:func:`compile_kernels` once per part before any solve; the two parts compile side by side.
"""
from __future__ import annotations

import time

PARTS = ("free", "adhesive")


def compile_kernels(part: str, log=print) -> float:
    """Tiny solves that compile one part: ``free`` (free and frictionless shooting) or
    ``adhesive`` (adhesive inflation, deflation and peeling). The paper method compiles on its
    first use (it is not the default)."""
    from .runs import run_inflation
    from .solvers import Case, Settings

    tic = time.perf_counter()
    quiet = lambda *_: None  # noqa: E731
    s = Settings(n=16)
    if part == "free":
        run_inflation(Case(0.1, 1.0, 50.0, 0.5, "frictionless", "warm"), s, [2.5], log=quiet)
    elif part == "adhesive":
        from .adhesive import run_deflation
        from .peel import run_peel

        ds = run_inflation(Case(0.1, 1.0, 50.0, 0.5, "adhesive", "warm"), s, [2.5], log=quiet)
        run_deflation(ds, s, [2.0], 2.5, log=quiet)
        run_peel(ds, s, [1.5], 3, log=quiet)
    else:
        raise ValueError(f"unknown kernel part {part!r} (known: {', '.join(PARTS)})")
    wall = time.perf_counter() - tic
    log(f"numba kernels ({part}) compiled or loaded in {wall:.2f} s")
    return wall
