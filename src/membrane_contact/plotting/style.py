"""The shared style and figure helpers (layout, panel labels, saving)."""
from __future__ import annotations

import contextlib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = Path(__file__).with_name("paper.mplstyle")


@contextlib.contextmanager
def style():
    """Context in which every figure of the project is created."""
    with plt.style.context(str(STYLE)):
        yield


def panels(n: int, ncols: int | None = None, width: float = 3.2, height: float = 2.7):
    """A figure with ``n`` panel axes in one row (or ``ncols`` columns)."""
    ncols = ncols or n
    nrows = -(-n // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows),
                             squeeze=False, layout="constrained")
    axes = axes.ravel()
    for ax in axes[n:]:
        ax.remove()
    return fig, list(axes[:n])


def label(ax, letter: str, title: str | None = None):
    """Panel label ``(a)`` below the axes, as the paper prints it, plus an optional title."""
    ax.set_title(f"({letter})" + (f"  {title}" if title else ""), loc="left")


def save(fig, paths, log=None):
    """Save ``fig`` to every path in ``paths`` (format from the suffix) and close it."""
    for p in paths:
        p = Path(p)
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p)
        if log is not None:
            log(f"wrote {p}")
    plt.close(fig)
