"""Command-line adapter (run by a shell rule): compile one part of the numba kernels.

    python numba_cache.py PART --out FILE --log FILE
"""
import argparse
from pathlib import Path

from membrane_contact.warmup import PARTS, compile_kernels
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("part", choices=PARTS)
ap.add_argument("--out", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    wall = compile_kernels(a.part, log=log)
    Path(a.out).write_text(f"numba kernels ({a.part}) ready in {wall:.2f} s\n")
