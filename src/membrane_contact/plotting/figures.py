"""One function per figure of the paper: ``figNN(runs, spec) -> Figure``. They only draw.

``runs`` maps run names to datasets (:mod:`membrane_contact.datasets` schema), ``spec`` is the
resolved figure entry (:func:`membrane_contact.config.figure_spec`): ``spec['panels'][letter]`` has
the panel's config keys plus ``run`` (or ``curves``, each with ``run``). Axis ranges follow one rule,
:func:`membrane_contact.analysis.view_range`: the range printed in the paper (:data:`AXES`) unless
our data fill less than half of it or leave it; then our data's range. A panel's ``xlim`` /
``ylim`` overrides the rule.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from .. import analysis
from .style import label, panels, style

# (xlim, ylim) as printed in the paper's figures; per figure, or per (figure, panel)
AXES = analysis.PRINTED_AXES

LINESTYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2))]
MODEL = {0.0: "NH", 0.1: "MR"}


def data_lines(ax):
    """The lines of ``ax`` that carry data (both coordinates in data units): not the reference
    lines ``axhline`` / ``axvline`` draw."""
    return [ln for ln in ax.lines if ln.get_transform() == ax.transData]


def views(ax, spec, letter):
    """``(x, y)`` :class:`membrane_contact.analysis.View` of a panel from the data drawn on it."""
    lines = data_lines(ax)
    xl, yl = analysis.printed_axes(spec["name"], letter)
    return (analysis.view_range(xl, [ln.get_xdata() for ln in lines]),
            analysis.view_range(yl, [ln.get_ydata() for ln in lines]))


def _axes(ax, spec, letter, panel):
    """Axis ranges by the rule (:func:`views`); a panel's ``xlim`` / ``ylim`` overrides it."""
    vx, vy = views(ax, spec, letter)
    ax.set_xlim(*panel.get("xlim", (vx.lo, vx.hi)))
    ax.set_ylim(*panel.get("ylim", (vy.lo, vy.hi)))


def _params(panel) -> str:
    a = panel.get("alpha")
    model = MODEL.get(float(a), f"alpha = {a}") if a is not None else ""
    bits = [f"{model} ($\\alpha$ = {a:g})" if a is not None else None,
            f"$\\beta$ = {panel['beta']:g}" if "beta" in panel else None]
    return ", ".join(b for b in bits if b)


def _p(p) -> str:
    return f"p = {float(p):g}"


def _colors(ax, n):
    """``n`` colours of the style's colour cycle (repeating)."""
    cyc = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return [cyc[i % len(cyc)] for i in range(n)]


# ----------------------------------------------------------------------------------------------
# profiles: figs 3, 4, 5, 6


def _profiles(ax, ds, panel, mark_edge=False):
    states = analysis.listed_states(ds, panel["pressures"])
    cols = _colors(ax, len(states))
    # dotted paths of material points through every step of the run
    for i in analysis.material_points(ds):
        ax.plot(ds["rho"].values[:, i], ds["eta"].values[:, i], ls=":", lw=0.6, color="0.45")
    for st, c, ls in zip(states, cols, LINESTYLES):
        ax.plot(st["rho"].values, st["eta"].values, color=c, ls=ls, label=_p(st["p"]))
        if mark_edge and float(st["rho_star"]) > 0:
            ax.plot(*analysis.edge_point(st), "o", color=c, ms=3.5)
    ax.axhline(ds.attrs["l"], color="0.3", ls="--", lw=0.7)
    ax.set_xlabel(r"$\rho$")
    ax.set_ylabel(r"$\eta$")
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], ls=":", lw=0.6, color="0.45"))
    labels.append("material points")
    ax.legend(handles, labels, loc="upper right")


def _panel_figure(spec, draw, title=None):
    """One axes per panel: ``draw(ax, letter, panel)``, then the shared axes and the label
    ``title(letter, panel)`` (default: the panel's parameters)."""
    with style():
        letters = list(spec["panels"])
        fig, axes = panels(len(letters))
        for ax, letter in zip(axes, letters):
            panel = spec["panels"][letter]
            draw(ax, letter, panel)
            _axes(ax, spec, letter, panel)
            label(ax, letter, (title or (lambda _, pn: _params(pn)))(letter, panel))
    return fig


def _profile_figure(runs, spec, mark_edge=False):
    return _panel_figure(spec, lambda ax, letter, panel: _profiles(
        ax, runs[panel["run"]], panel, mark_edge))


def fig03(runs, spec):
    """Frictionless inflation: profiles, material point paths, substrate."""
    return _profile_figure(runs, spec)


def fig04(runs, spec):
    """Adhesive inflation: profiles, material point paths, substrate."""
    return _profile_figure(runs, spec)


def fig05(runs, spec):
    """Adhesive deflation: profiles, material point paths, contact boundary marked."""
    return _profile_figure(runs, spec, mark_edge=True)


def fig06(runs, spec):
    """Four profiles per panel at one pressure: beta 1/2 x frictionless/adhesive."""
    def draw(ax, letter, panel):
        p = panel["pressures"][0]
        for curve in panel["curves"]:
            st = analysis.listed_states(runs[curve["run"]], [p])[0]
            adh = curve["contact"] == "adhesive"
            ax.plot(st["rho"].values, st["eta"].values,
                    color="k" if adh else "#c0392b", ls="-" if curve["beta"] == 1 else "--",
                    label=curve.get("label") or f"$\\beta$ = {curve['beta']:g}, {curve['contact']}")
        ax.axhline(runs[panel["curves"][0]["run"]].attrs["l"], color="0.3", ls=":", lw=0.7)
        ax.set_xlabel(r"$\rho$")
        ax.set_ylabel(r"$\eta$")
        ax.legend(loc="upper right")

    def title(letter, panel):
        a = panel["alpha"]
        return f"{MODEL.get(float(a), '')} ($\\alpha$ = {a:g}), {_p(panel['pressures'][0])}"
    return _panel_figure(spec, draw, title)


# ----------------------------------------------------------------------------------------------
# stretches and stresses along X: figs 7a, 8, 9, 10


def _along_X(ax, ds, panel, names, ylabel, contact_only=False):
    """Fields along X at the listed pressures; ``contact_only``: the contact stress over the
    contact zone, to the contact edge (:func:`membrane_contact.analysis.contact_stress`)."""
    states = analysis.listed_states(ds, panel["pressures"])
    cols = _colors(ax, len(states))
    for st, c in zip(states, cols):
        for name, ls in zip(names, ("-", "--")):
            if contact_only:
                X_, y = analysis.contact_stress(st)
                if not X_.size:
                    continue
            else:
                X_, y = st["X"].values, st[name].values
            ax.plot(X_, y, color=c, ls=ls, label=_p(st["p"]) if ls == "-" else None)
    ax.set_xlabel(r"$X = \beta x$")
    ax.set_ylabel(ylabel)
    handles, labels = ax.get_legend_handles_labels()
    if len(names) == 2:
        handles += [Line2D([], [], color="k", ls="-"), Line2D([], [], color="k", ls="--")]
        labels += [r"$\lambda_1$", r"$\lambda_2$"]
    ax.legend(handles, labels, loc="best")


def fig07(runs, spec):
    """(a) lam1, lam2 vs X at listed pressures; (b) X_iso vs p with the contact onset marked."""
    with style():
        fig, (ax_a, ax_b) = panels(2)
        pa, pb = spec["panels"]["a"], spec["panels"]["b"]
        _along_X(ax_a, runs[pa["run"]], pa, ("lam1", "lam2"), r"$\lambda_1,\ \lambda_2$")
        _axes(ax_a, spec, "a", pa)
        label(ax_a, "a", _params(pa))
        ds = runs[pb["run"]]
        p, xi = analysis.x_iso_path(ds)
        ax_b.plot(p, xi, color="k")
        p_on = float(ds.attrs.get("p_onset", -1.0))
        if p_on > 0:
            xi_on = np.interp(p_on, p, xi)
            ax_b.axvline(p_on, color="0.4", ls=":", lw=0.7)
            ax_b.plot([p_on], [xi_on], "o", color="#c0392b", ms=4,
                      label=f"contact onset, p = {p_on:.3f}")
            ax_b.legend(loc="upper right")
        ax_b.set_xlabel("p")
        ax_b.set_ylabel(r"$X_{iso}$")
        _axes(ax_b, spec, "b", pb)
        label(ax_b, "b", _params(pb) + r", $|\lambda_1-\lambda_2| \leq 10^{-4}$")
    return fig


def _stretch_pair(runs, spec):
    """(a) lam1 and (b) lam2 along X."""
    which = {"a": ("lam1", r"$\lambda_1$"), "b": ("lam2", r"$\lambda_2$")}
    return _panel_figure(spec, lambda ax, letter, panel: _along_X(
        ax, runs[panel["run"]], panel, (which[letter][0],), which[letter][1]))


def fig08(runs, spec):
    """Adhesive inflation: (a) lam1, (b) lam2 vs X."""
    return _stretch_pair(runs, spec)


def fig09(runs, spec):
    """Adhesive deflation: (a) lam1, (b) lam2 vs X."""
    return _stretch_pair(runs, spec)


def fig10(runs, spec):
    """Contact stress sigma vs X over the contact zone, one panel per contact model/stage."""
    titles = {"a": "frictionless inflation", "b": "adhesive inflation",
              "c": "adhesive deflation"}

    def draw(ax, letter, panel):
        _along_X(ax, runs[panel["run"]], panel, ("sigma",), r"$\sigma$", contact_only=True)
        ax.axhline(0.0, color="0.5", lw=0.5)
    return _panel_figure(spec, draw, lambda letter, panel: titles.get(letter, panel["stage"]))


# ----------------------------------------------------------------------------------------------
# energy release rate: figs 11, 12


def _peel_figure(runs, spec):
    def draw(ax, letter, panel):
        curves = analysis.peel_curves(runs[panel["run"]])
        cols = _colors(ax, len(curves))
        for cv, c, ls in zip(curves, cols, LINESTYLES):
            ax.plot(cv["rho_star"], cv["G"], color=c, ls=ls, label=_p(cv["p"]))
            if cv["q"] is not None:
                ax.plot(*cv["q"], "o", color=c, ms=4)
                ax.annotate("q", cv["q"], textcoords="offset points", xytext=(3, 3), fontsize=7)
        ax.set_xlabel(r"$\rho^*$")
        ax.set_ylabel("G")
        ax.legend(loc="upper center")  # G(rho*) is U-shaped: the top middle is free

    def title(letter, panel):
        return _params(panel) + (f", k = {panel['k']:g}" if panel.get("k", 50) != 50 else "")
    return _panel_figure(spec, draw, title)


def fig11(runs, spec):
    """G vs rho* on deflation, NH (a) and MR (b); pull-off points marked."""
    return _peel_figure(runs, spec)


def fig12(runs, spec):
    """G vs rho*: stiffer substrate (a), pre-stretched membrane (b)."""
    return _peel_figure(runs, spec)


# ----------------------------------------------------------------------------------------------
# schematics from computed profiles: figs 1, 2


def _substrate(ax, l, x0, x1, depth=0.12, state=None):
    """The substrate layer above ``eta = l``; with a ``state`` its lower surface follows the
    membrane over the contact zone (compressed, or pulled down where the contact is tensile)."""
    if state is None or float(state["x_star"]) <= 0:
        ax.add_patch(Rectangle((x0, l), x1 - x0, depth, facecolor="0.85", edgecolor="0.3",
                               hatch="////", lw=0.6))
        return
    r = np.linspace(x0, x1, 801)
    rho, eta = state["rho"].values, state["eta"].values
    inside = np.abs(r) <= float(state["rho_star"])
    surf = np.where(inside, np.interp(np.abs(r), rho, eta), l)
    ax.fill_between(r, surf, l + depth, facecolor="0.85", edgecolor="0.3", hatch="////",
                    lw=0.6)


def _clamps(ax, r):
    for s in (-1, 1):
        ax.add_patch(Rectangle((s * r - 0.03, -0.06), 0.06, 0.06, facecolor="0.4",
                               edgecolor="none"))


def _mirror(ax, st, **kw):
    rho, eta = st["rho"].values, st["eta"].values
    ax.plot(np.concatenate([-rho[::-1], rho]), np.concatenate([eta[::-1], eta]), **kw)


def fig01(runs, spec):
    """(a) undeformed, (b) pre-stretched, (c) inflated against the substrate, (d) deflated.

    (c), (d) are the listed states of the runs of panels ``c`` and ``d``; (a), (b) follow from
    ``beta`` (flat membrane of radius ``1/beta``, then ``1``).
    """
    pc, pd = spec["panels"]["c"], spec["panels"]["d"]
    dc, dd = runs[pc["run"]], runs[pd["run"]]
    beta, l = float(dc.attrs["beta"]), float(dc.attrs["l"])
    with style():
        fig, axes = panels(4, ncols=2, width=3.0, height=1.7)
        flat = [(r"undeformed, radius $R_0 = R_f/\beta$", 1.0 / beta),
                (r"pre-stretched to $R_f$", 1.0)]
        for ax, (title, r) in zip(axes[:2], flat):
            ax.plot([-r, r], [0, 0], color="k", lw=1.4)
            _clamps(ax, r)
            ax.set_title(title, fontsize=7)
        for ax, panel, ds in ((axes[2], pc, dc), (axes[3], pd, dd)):
            st = analysis.listed_states(ds, panel["pressures"])[-1]
            _mirror(ax, st, color="k", lw=1.2)
            rs, es = analysis.edge_point(st)
            if rs > 0:
                ax.plot([-rs, rs], [es, es], "o", color="#c0392b", ms=3)
            _clamps(ax, 1.0)
            stage = "inflated" if ds.attrs.get("stage") == "inflation" else "deflated"
            ax.set_title(f"{stage}, {_p(st['p'])}, contact radius $\\rho^*$ = {rs:.3f}",
                         fontsize=7)
        states = [None, None] + [analysis.listed_states(ds, panel["pressures"])[-1]
                                 for panel, ds in ((pc, dc), (pd, dd))]
        for ax, letter, st in zip(axes, "abcd", states):
            _substrate(ax, l, -1.25, 1.25, state=st)
            ax.set_xlim(-1.3, 1.3)
            ax.set_ylim(-0.1, l + 0.15)
            ax.set_aspect("equal")
            ax.set_axis_off()
            ax.text(-1.28, l + 0.05, f"({letter})", fontsize=8)
    return fig


def fig02(runs, spec):
    """Zoom at the contact edge: section OABC before a peel, O'A'B'C after (both computed).

    Before: the listed deflation state of panel ``a``; after: its peeled partner (``kind`` 4, the
    contact zone shortened by ``peel_dx``). O, A, B, C are material points: O inside the contact
    zone, A the new edge ``x* - dx``, B the old edge ``x*``, C on the free part; primes mark their
    positions after peeling. ``Delta S`` is the deformed length AB while still in contact.
    """
    pa = spec["panels"]["a"]
    ds = runs[pa["run"]]
    before = analysis.listed_states(ds, pa["pressures"])[-1]
    after = analysis.peeled_state(ds, float(before["p"]))
    l = float(ds.attrs["l"])
    with style():
        fig, (ax,) = panels(1, width=3.6, height=2.6)
        if after is None or float(before["x_star"]) <= 0:
            ax.plot(before["rho"].values, before["eta"].values, color="k")
            ax.set_title("no peel pair in this run (set peel_dx)", fontsize=7)
            return fig
        xs, xa = float(before["x_star"]), float(after["x_star"])
        dx = xs - xa
        mats = {"O": xs - 3.0 * dx, "A": xa, "B": xs, "C": xs + 2.5 * dx}
        dense = np.linspace(mats["O"] - dx, mats["C"] + dx, 400)
        for st, c, ls, name in ((before, "k", "-", "before peeling (OABC)"),
                                (after, "#c0392b", "--", "after peeling (O'A'B'C)")):
            r, e = analysis.at_material(st, dense)
            ax.plot(r, e, color=c, ls=ls, lw=1.1, label=name)
        # the substrate surface: the stuck zone of the state before peeling, l beyond
        r_b, e_b = analysis.at_material(before, dense)
        top = np.where(dense <= xs, e_b, l)
        ax.fill_between(r_b, top, top + 0.6 * (r_b[-1] - r_b[0]) * 0.2, facecolor="0.88",
                        edgecolor="0.4", hatch="////", lw=0.5)
        for st, c, prime, dy in ((before, "k", "", -11), (after, "#c0392b", "'", 6)):
            for nm, xm in mats.items():
                if prime and nm == "C":
                    continue  # C is the far part: the paper keeps its label
                r, e = analysis.at_material(st, xm)
                ax.plot([r], [e], "o", color=c, ms=3)
                ax.annotate(nm + prime, (r, e), textcoords="offset points", xytext=(-3, dy),
                            color=c)
        rA, eA = analysis.at_material(before, mats["A"])
        rB, eB = analysis.at_material(before, mats["B"])
        ax.annotate(r"$\Delta S$", ((rA + rB) / 2, (eA + eB) / 2), textcoords="offset points",
                    xytext=(-4, -20))
        ax.set_xlabel(r"$\rho$")
        ax.set_ylabel(r"$\eta$")
        ax.legend(loc="lower left")
        label(ax, "a", f"{_p(before['p'])}, $\\rho^*$ = {float(before['rho_star']):.3f} "
                       f"$\\to$ {float(after['rho_star']):.3f}")
    return fig


FIGURES = {f"fig{i:02d}": globals()[f"fig{i:02d}"] for i in range(1, 13)}
