"""Figures of the paper, drawn from run datasets (never solving).

``make_figure(spec, runs)`` dispatches to ``figNN(runs, spec)``; ``runs`` maps run names to
datasets, ``spec`` is :func:`membrane_contact.config.figure_spec` (panels with their run names).
All figures share one style, :data:`STYLE` (``paper.mplstyle``).
"""
from __future__ import annotations

from .figures import FIGURES, fig01, fig02, fig03, fig04, fig05, fig06, fig07, fig08, fig09, \
    fig10, fig11, fig12
from .style import STYLE, save, style

__all__ = ["FIGURES", "STYLE", "make_figure", "save", "style"] + [f"fig{i:02d}" for i in
                                                                   range(1, 13)]


def make_figure(spec, runs):
    """Draw figure ``spec['name']`` from ``runs`` (run name -> dataset)."""
    try:
        fn = FIGURES[spec["name"]]
    except KeyError:
        raise KeyError(f"no plotting function for figure {spec['name']!r} "
                       f"(known: {', '.join(sorted(FIGURES))})") from None
    return fn(runs, spec)
