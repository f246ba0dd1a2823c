"""The paper's printed values and claims beside ours: a table computed from the run datasets.

Every row is (figure or section, what the paper prints or claims, what we compute, verdict). The
verdicts are ``agrees``, ``differs`` or ``n/a`` (the run is not in the results). Nothing here
solves: rows are read off the run datasets the pipeline wrote.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import xarray as xr

from . import analysis, datasets


@dataclass
class Row:
    where: str
    paper: str
    ours: str
    verdict: str


def _listed(ds, p):
    return datasets.at_pressure(ds, p)


def _one_sided(x, f, x_e, side, deg=3):
    """Value and slope at ``x_e`` of the polynomial through the ``deg + 1`` nodes on one side."""
    idx = np.flatnonzero(x <= x_e * (1 + 1e-12)) if side < 0 else np.flatnonzero(x > x_e * (1 + 1e-12))
    idx = idx[-(deg + 1):] if side < 0 else idx[:deg + 1]
    c = np.polyfit(x[idx] - x_e, f[idx], deg)
    return c[-1], c[-2]


def edge_jumps(state: xr.Dataset) -> dict:
    """Jumps of ``lam1``, ``lam2`` and of their slopes across the contact edge of one state."""
    x = state["x"].values
    xe = float(state["x_star"])
    out = {}
    for name in ("lam1", "lam2"):
        f = state[name].values
        vm, dm = _one_sided(x, f, xe, -1)
        vp, dp = _one_sided(x, f, xe, +1)
        out[name] = (abs(vp - vm), abs(dp - dm), abs(dm) + abs(dp))
    return out


# ----------------------------------------------------------------------------------------------
# verdict rules: one small function per claim (unit-tested in tests/test_claims.py)

AXIS_SLACK = 1e-9  # an axis range check lets values this far outside the printed axis pass


def verdict(ok) -> str:
    """``agrees`` if ``ok``, else ``differs``."""
    return "agrees" if ok else "differs"


def free_profile_agrees(t0, rho_star, l, t0_paper=0.25, tol=0.01) -> bool:
    """Fig. 3/4: the first listed pressure is free (pole below ``l``, no contact) and its pole
    height is within ``tol`` of the paper's ``t0_paper``."""
    return float(t0) < l and float(rho_star) == 0.0 and abs(float(t0) - t0_paper) < tol


def range_within_axis(vmin, vmax, lo, hi, slack=AXIS_SLACK) -> bool:
    """Axis check: the computed range ``[vmin, vmax]`` lies inside the paper's axis ``[lo, hi]``."""
    return lo - slack <= vmin and vmax <= hi + slack


def G_within_axis(g_min, g_max, G_max) -> bool:
    """Figs. 11-12: ``G`` is non-negative (to 1e-10) and below the top of the paper's axis."""
    return g_min >= -1e-10 and g_max <= G_max


def stretch_locked(max_change) -> bool:
    """Sec. 5.2: ``lam2`` of a locked point does not change (to 1e-12) as the zone grows."""
    return max_change < 1e-12


def inflation_edge_smoothness(j) -> bool:
    """Inflation: ``lam1`` C0 (jump < 1e-4) and ``lam2`` C1 (slope jump < 1e-3) at the edge, while
    ``lam1'`` does jump (by more than ten times the ``lam2'`` jump). ``j`` as :func:`edge_jumps`."""
    return j["lam1"][0] < 1e-4 and j["lam2"][1] < 1e-3 and j["lam1"][1] > 10 * j["lam2"][1]


def deflation_edge_smoothness(j) -> bool:
    """Deflation: ``lam1`` jumps (> 1e-2), ``lam2`` is C0 (jump < 1e-4) but not C1 (slope jump
    > 1e-2) at the edge. ``j`` as :func:`edge_jumps`."""
    return j["lam1"][0] > 1e-2 and j["lam2"][0] < 1e-4 and j["lam2"][1] > 1e-2


def adhesive_indents_more(vals, betas=(1, 2)) -> bool:
    """Fig. 6: adhesive pole height above the frictionless one for every ``beta``;
    ``vals[(beta, contact)] = t0``."""
    return all(vals[(b, "adhesive")] > vals[(b, "frictionless")] for b in betas)


def tensile_from_edge(sigma_inside) -> bool:
    """Fig. 10c: the tensile (``sigma > 0``) nodes of the contact zone, if any, are one contiguous
    run ending at the contact edge (the last node)."""
    tens = np.flatnonzero(np.asarray(sigma_inside) > 0)
    return bool(tens.size == 0 or (tens[-1] == len(sigma_inside) - 1
                                   and np.all(np.diff(tens) == 1)))


def G_vanishes(max_abs_G) -> bool:
    """Sec. 5.4: ``|G|`` at the inflation contact radius is zero (to 1e-8)."""
    return max_abs_G < 1e-8


def _fmt(v, n=4):
    return f"{v:.{n}g}"


def _rows_profiles(runs, rows):
    for run, l, first in (("fig03a", 0.5, 0.409), ("fig03b", 0.5, 2.66), ("fig04a", 0.5, 0.408),
                          ("fig04b", 0.5, 2.66)):
        ds = runs.get(run)
        if ds is None:
            rows.append(Row(run, f"first pressure {first} is a free profile", "run missing", "n/a"))
            continue
        st = _listed(ds, first)
        t0s = ", ".join(f"{float(s.p):g}: {float(s.t0):.4f}" for s in
                        (datasets.listed(ds).isel(step=i) for i in range(datasets.listed(ds).sizes["step"])))
        rows.append(Row(f"Fig. {run[3:5].lstrip('0')}{run[-1]}",
                        f"p = {first} is the farthest (free) profile, pole near eta = 0.25",
                        f"t0 = {float(st.t0):.4f}, no contact; onset at p = "
                        f"{float(ds.attrs['p_onset']):.4f}; pole heights (p: t0) {t0s}",
                        verdict(free_profile_agrees(st.t0, st.rho_star, l))))


def _rows_axes(runs, rows):
    checks = [
        ("Fig. 7a", "fig07a", ("lam1", "lam2"), (0.8, 1.6)),
        ("Fig. 8a", "fig08a", ("lam1",), (1.0, 1.6)),
        ("Fig. 8b", "fig08b", ("lam2",), (1.0, 1.3)),
        ("Fig. 9a", "fig09a", ("lam1",), (0.6, 1.8)),
        ("Fig. 9b", "fig09b", ("lam2",), (1.0, 1.3)),
        ("Fig. 10a", "fig10a", ("sigma",), (-8.0, 0.0)),
        ("Fig. 10b", "fig10b", ("sigma",), (-6.0, 0.0)),
        ("Fig. 10c", "fig10c", ("sigma",), (-10.0, 15.0)),
    ]
    for where, run, names, (lo, hi) in checks:
        ds = runs.get(run)
        if ds is None:
            rows.append(Row(where, f"axis {lo} .. {hi}", "run missing", "n/a"))
            continue
        sel = datasets.listed(ds)
        vals = np.concatenate([sel[nm].values.ravel() for nm in names])
        if names == ("sigma",):  # the contact zone only
            inside = sel["x"].values[None, :] <= sel["x_star"].values[:, None] * (1 + 1e-12)
            vals = sel["sigma"].values[inside & (sel["x_star"].values[:, None] > 0)]
        vmin, vmax = float(vals.min()), float(vals.max())
        ok = range_within_axis(vmin, vmax, lo, hi)
        rows.append(Row(where, f"{'/'.join(names)} axis {lo} .. {hi} (pressures "
                        f"{', '.join(f'{p:g}' for p in sel['p'].values)})",
                        f"range {vmin:.3f} .. {vmax:.3f}", verdict(ok)))
    for where, run, Gmax in (("Fig. 11a", "fig11a", 0.4), ("Fig. 11b", "fig11b", 0.4),
                             ("Fig. 12a", "fig12a", 0.5), ("Fig. 12b", "fig12b", 0.4)):
        ds = runs.get(run)
        if ds is None:
            rows.append(Row(where, f"G axis 0 .. {Gmax}, rho* 0 .. 0.6", "run missing", "n/a"))
            continue
        m = ds["rho_star"].values <= 0.6
        g = ds["G"].values[m]
        q = [f"p={p:g}: ({r:.3f}, {G:.4f})" for p, r, G, h in
             zip(ds["pressure"].values, ds["q_rho_star"].values, ds["q_G"].values,
                 ds["has_pulloff"].values) if h]
        rows.append(Row(where, f"G axis 0 .. {Gmax} over rho* 0 .. 0.6, pull-off points q marked",
                        f"G {g.min():.3g} .. {g.max():.3f} for rho* <= 0.6; q (rho*, G) "
                        + ("; ".join(q) if q else "none"),
                        verdict(G_within_axis(g.min(), g.max(), Gmax))))


def _rows_adhesive(runs, rows):
    ds = runs.get("fig08a") or runs.get("fig04a")
    if ds is not None:
        x = ds["x"].values
        xs = ds["x_star"].values
        adh = np.flatnonzero(xs > 0)
        d1 = d2 = 0.0
        for a, b in zip(adh[:-1], adh[1:]):
            inside = (x <= xs[a]) & (x > 0)
            d2 = max(d2, float(np.max(np.abs(ds["lam2"].values[b, inside] - ds["lam2"].values[a, inside]), initial=0)))
            d1 = max(d1, float(np.max(np.abs(ds["lam1"].values[b, inside] - ds["lam1"].values[a, inside]), initial=0)))
        rows.append(Row("Sec. 5.2 / Fig. 8", "stretches are locked in the contact zone",
                        f"lam2 unchanged once locked (max change {d2:.1e}); lam1 = r'/cos(th) "
                        f"changes only through the slope, max step change {d1:.1e}",
                        verdict(stretch_locked(d2))))
        # smoothness at the edge of a node state during inflation
        i = adh[len(adh) // 2]
        j = edge_jumps(ds.isel(step=i))
        rows.append(Row("Sec. 5.2 / Fig. 8", "inflation: lam1 C0 and lam2 C1 at the contact edge",
                        f"at x* = {float(xs[i]):.3f}: jump lam1 {j['lam1'][0]:.1e}, jump lam1' "
                        f"{j['lam1'][1]:.2g} (|lam1'| ~ {j['lam1'][2] / 2:.2g}); jump lam2 "
                        f"{j['lam2'][0]:.1e}, jump lam2' {j['lam2'][1]:.1e}",
                        verdict(inflation_edge_smoothness(j))))
    dd = runs.get("fig09a") or runs.get("fig05a")
    if dd is not None:
        st = dd.isel(step=-1)
        j = edge_jumps(st)
        rows.append(Row("Sec. 5.2 / Fig. 9", "deflation: lam1 jumps and lam2 is C0 at the edge",
                        f"p = {float(st.p):g}: jump lam1 {j['lam1'][0]:.3f}; jump lam2 "
                        f"{j['lam2'][0]:.1e}, jump lam2' {j['lam2'][1]:.3f}",
                        verdict(deflation_edge_smoothness(j))))
    for panel, p in (("a", 4.0), ("b", 6.0)):
        vals = {}
        for beta in (1, 2):
            for c in ("frictionless", "adhesive"):
                ds = runs.get(f"fig06{panel}_b{beta}_{c}")
                if ds is not None:
                    vals[(beta, c)] = float(_listed(ds, p).t0)
        if len(vals) < 4:
            rows.append(Row(f"Fig. 6{panel}", "adhesive indentation higher than frictionless",
                            "runs missing", "n/a"))
            continue
        txt = "; ".join(f"beta={b}: t0 - l adhesive {vals[(b, 'adhesive')] - 0.5:.5f}, "
                        f"frictionless {vals[(b, 'frictionless')] - 0.5:.5f}" for b in (1, 2))
        ok = adhesive_indents_more(vals)
        rows.append(Row(f"Fig. 6{panel} (p = {p:g})",
                        "adhesive indentation higher than frictionless at the same pressure",
                        txt, verdict(ok)))
    dd = runs.get("fig10c")
    if dd is not None:
        sel = datasets.listed(dd)
        parts, ok = [], True
        for i in range(sel.sizes["step"]):
            st = sel.isel(step=i)
            x, xs = st["x"].values, float(st["x_star"])
            inside = (x <= xs * (1 + 1e-12))
            sg = st["sigma"].values[inside]
            tens = np.flatnonzero(sg > 0)
            ok &= tensile_from_edge(sg)
            parts.append(f"p={float(st.p):g}: tensile on X in [{st['X'].values[inside][tens[0]]:.3f}, "
                         f"{float(st.x_star) * float(dd.attrs['beta']):.3f}]" if tens.size else
                         f"p={float(st.p):g}: compressive")
        rows.append(Row("Fig. 10c", "on deflation the contact stress turns tensile, starting from "
                        "the contact boundary", "; ".join(parts), verdict(ok)))


def _rows_peel(runs, rows):
    for run in ("fig11a", "fig11b", "fig12a", "fig12b"):
        ds = runs.get(run)
        if ds is None:
            continue
        above = ds["above_onset"].values == 1
        if above.any():
            g = np.abs(ds["G_at_inflation"].values[above]).max()
            rows.append(Row(f"Sec. 5.4 ({run})", "above onset G = 0 at the contact radius of the "
                            "adhesive inflation at that pressure",
                            f"max |G| there {g:.1e} (p = "
                            f"{', '.join(f'{p:g}' for p in ds['pressure'].values[above])})",
                            verdict(G_vanishes(g))))


# ----------------------------------------------------------------------------------------------
# axis ranges: what each figure draws (as membrane_contact.plotting draws it), through the same rule


def _profile_curves(ds, edge=False):
    out = [(ds["rho"].values[:, i], ds["eta"].values[:, i]) for i in analysis.material_points(ds)]
    for st in analysis.listed_states(ds):
        out.append((st["rho"].values, st["eta"].values))
        if edge and float(st["rho_star"]) > 0:
            out.append(tuple(np.array([v]) for v in analysis.edge_point(st)))
    return out


def _field_curves(*names):
    def curves(ds):
        return [(st["X"].values, st[nm].values) for st in analysis.listed_states(ds)
                for nm in names]
    return curves


def _sigma_curves(ds):
    return [c for c in (analysis.contact_stress(st) for st in analysis.listed_states(ds))
            if c[0].size]


def _x_iso_curves(ds):
    p, xi = analysis.x_iso_path(ds)
    out = [(p, xi)]
    p_on = float(ds.attrs.get("p_onset", -1.0))
    if p_on > 0:
        out.append((np.array([p_on]), np.array([np.interp(p_on, p, xi)])))
    return out


def _peel_lines(ds):
    out = []
    for cv in analysis.peel_curves(ds):
        out.append((cv["rho_star"], cv["G"]))
        if cv["q"] is not None:
            out.append((np.array([cv["q"][0]]), np.array([cv["q"][1]])))
    return out


# (figure, panel) -> (runs of the panel, curves of one run): the curves the figure draws
_PROFILES = {(f, c): ([f"{f}{c}"], lambda ds, e=(f == "fig05"): _profile_curves(ds, e))
             for f in ("fig03", "fig04", "fig05") for c in "ab"}
PANEL_CURVES = {
    **_PROFILES,
    **{("fig06", c): ([f"fig06{c}_b{b}_{m}" for b in (1, 2) for m in ("frictionless", "adhesive")],
                      lambda ds: [(st["rho"].values, st["eta"].values)
                                  for st in analysis.listed_states(ds)])
       for c in "ab"},
    ("fig07", "a"): (["fig07a"], _field_curves("lam1", "lam2")),
    ("fig07", "b"): (["fig07b"], _x_iso_curves),
    ("fig08", "a"): (["fig08a"], _field_curves("lam1")),
    ("fig08", "b"): (["fig08b"], _field_curves("lam2")),
    ("fig09", "a"): (["fig09a"], _field_curves("lam1")),
    ("fig09", "b"): (["fig09b"], _field_curves("lam2")),
    **{("fig10", c): ([f"fig10{c}"], _sigma_curves) for c in "abc"},
    **{(f, c): ([f"{f}{c}"], _peel_lines) for f in ("fig11", "fig12") for c in "ab"},
}
AXIS_NAMES = {"fig03": ("rho", "eta"), "fig04": ("rho", "eta"), "fig05": ("rho", "eta"),
              "fig06": ("rho", "eta"), "fig07": ("X", "lam"), ("fig07", "b"): ("p", "X_iso"),
              "fig08": ("X", "lam"), "fig09": ("X", "lam"), "fig10": ("X", "sigma"),
              "fig11": ("rho*", "G"), "fig12": ("rho*", "G")}


def panel_views(runs, fig: str, letter: str):
    """``(x, y)`` views (:func:`membrane_contact.analysis.view_range`) of a panel from the curves
    its figure draws, or None if a run is missing."""
    names, curves = PANEL_CURVES[(fig, letter)]
    if any(n not in runs for n in names):
        return None
    cs = [c for n in names for c in curves(runs[n])]
    xl, yl = analysis.printed_axes(fig, letter)
    return (analysis.view_range(xl, [c[0] for c in cs]),
            analysis.view_range(yl, [c[1] for c in cs]))


def _rows_views(runs, rows):
    """One row per axis whose range the data decide (the printed range does not fit them)."""
    for (fig, letter) in PANEL_CURVES:
        v = panel_views(runs, fig, letter)
        if v is None:
            continue
        names = AXIS_NAMES.get((fig, letter), AXIS_NAMES[fig])
        for nm, view in zip(names, v):
            if not view.fitted:
                continue
            rows.append(Row(f"Fig. {int(fig[3:])}{letter} ({nm} axis)",
                            f"{nm} axis printed {view.printed[0]:g} .. {view.printed[1]:g}",
                            f"{nm} of our data {view.data[0]:.3g} .. {view.data[1]:.3g} "
                            f"({view.reason}); the figure shows {view.lo:.3g} .. {view.hi:.3g}",
                            "differs"))


def _G_range(ds, rho_max=0.6):
    m = ds["rho_star"].values <= rho_max + 1e-12
    return float(ds["G"].values[m].min()), float(ds["G"].values[m].max())


def _rows_fig12b(runs, rows):
    """Fig. 12b: legend (alpha = 0, beta = 1) or caption and text (pre-stretched, MR)?"""
    ds = runs.get("fig12b")
    if ds is None:
        rows.append(Row("Fig. 12b (reading)", "printed axis G 0 .. 0.4", "run missing", "n/a"))
        return
    (_, g_hi), = [analysis.printed_axes("fig12", "b")[1]]
    lo, hi = _G_range(ds)
    a, b = float(ds.attrs["alpha"]), float(ds.attrs["beta"])
    fits = lambda rng: rng[0] >= -1e-9 and rng[1] <= g_hi  # noqa: E731
    parts = [f"drawn (caption, text): alpha = {a:g}, beta = {b:g}: G {lo:.3g} .. {hi:.3g} over "
             f"rho* <= 0.6, {'inside' if fits((lo, hi)) else 'outside'} 0 .. {g_hi:g}"]
    same = []
    for run in ("fig11a", "fig11b"):
        d = runs.get(run)
        if d is None:
            continue
        rng = _G_range(d)
        same_p = np.allclose(np.sort(d["pressure"].values), np.sort(ds["pressure"].values))
        same.append((run, fits(rng)))
        parts.append(f"alpha = {float(d.attrs['alpha']):g}, beta = {float(d.attrs['beta']):g} "
                     f"(the {run[:5].replace('fig', 'Fig. ')}{run[-1]} run"
                     f"{', same pressures' if same_p else ''}): G {rng[0]:.3g} .. {rng[1]:.3g}, "
                     f"{'inside' if fits(rng) else 'outside'} 0 .. {g_hi:g}")
    only_beta1 = not fits((lo, hi)) and any(f for r, f in same if r == "fig11a")
    rows.append(Row("Fig. 12b (reading)",
                    "legend alpha = 0, beta = 1; caption and text: pre-stretched membrane (MR); "
                    f"printed axes rho* 0 .. 0.6, G 0 .. {g_hi:g}",
                    "; ".join(parts) + (". The printed axis fits only beta = 1: alpha = 0, "
                                        "beta = 1 reproduces it (it repeats Fig. 11a)"
                                        if only_beta1 else ""),
                    "differs" if only_beta1 else "agrees" if fits((lo, hi)) else "differs"))


def paper_comparison(runs: Mapping[str, xr.Dataset]) -> list[Row]:
    rows: list[Row] = []
    _rows_profiles(runs, rows)
    _rows_adhesive(runs, rows)
    _rows_peel(runs, rows)
    _rows_axes(runs, rows)
    _rows_fig12b(runs, rows)
    _rows_views(runs, rows)
    return rows


def to_markdown(rows: list[Row]) -> str:
    lines = ["# The paper beside this reproduction", "",
             "Generated from the run datasets by `membrane_contact.claims`. Verdicts: agrees / "
             "differs / n/a.", "", "| where | paper | ours | verdict |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.where} | {r.paper} | {r.ours} | **{r.verdict}** |")
    n = {v: sum(r.verdict == v for r in rows) for v in ("agrees", "differs", "n/a")}
    lines += ["", f"{n['agrees']} agree, {n['differs']} differ, {n['n/a']} not available."]
    return "\n".join(lines) + "\n"
