"""The approach k -> inf of the Winkler solver to the rigid substrate (README, "The rigid
substrate (k = inf)"): prints the markdown table of fixed states at k = 1e2 ... and k = inf, with
the measured orders, and the check of the rigid G against energy differences.

    python benchmarks/rigid_limit.py [--n 200] [--ks 1e2,3e2,1e3,3e3,1e4,1e5,1e6]

Everything through the public API (membrane_contact.inflate / peel_sweep), Mooney-Rivlin
alpha = 0.1, beta = 1, l = 0.5; Winkler n = 200, residual 1e-10. A k at which the Winkler solver
does not converge is shown as "n.c." (no convergence; left out of the orders, reason printed).
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from membrane_contact import Case, Settings, SolveError, inflate, peel_sweep
from membrane_contact import fixed_zone, rigid

ALPHA, BETA, L = 0.1, 1.0, 0.5
P_FRIC, P_END, P_DEF = 4.0, 3.477, 1.4

ROWS = [("f_t0", "frictionless p = 4: t0"), ("f_rho", "frictionless p = 4: rho*"),
        ("a_t0", "adhesive inflation p = 3.477: t0"),
        ("a_rho", "adhesive inflation p = 3.477: rho*"),
        ("d_t0", "deflated to p = 1.4: t0"),
        ("dPi", "deflated p = 1.4: dPi/dx* / rho* (G lam1-)"),
        ("lam1", "deflated p = 1.4: lam1 at x*-"), ("G", "deflated p = 1.4: G (eq. 25)")]


def states(k, settings, notes):
    """The fixed states at stiffness ``k`` (``math.inf``: the rigid substrate); a stage that does
    not converge leaves its rows out (named in ``notes``)."""
    out = {}
    tic = time.perf_counter()
    try:
        f = inflate(Case(ALPHA, BETA, k, L, "frictionless", f"fric k={k:g}"), settings,
                    [P_FRIC]).isel(step=-1)
        out.update(f_t0=float(f.t0), f_rho=float(f.rho_star))
    except (SolveError, ValueError, ArithmeticError) as exc:
        notes.append(f"k = {k:g} frictionless: no convergence ({' '.join(str(exc).split())[:120]})")
    try:
        a_ds = inflate(Case(ALPHA, BETA, k, L, "adhesive", f"adh k={k:g}"), settings, [P_END])
        a = a_ds.isel(step=-1)
        out.update(a_t0=float(a.t0), a_rho=float(a.rho_star), _a=a_ds)
        pk = peel_sweep(a_ds, settings, [P_DEF], n_extent=2, x_min_frac=0.98)
        i = int(np.argmax(pk.x_star.values))
        out.update(d_t0=float(pk.t0[i]), dPi=float(pk.G[i] * pk.lam1_contact[i]),
                   lam1=float(pk.lam1_contact[i]), G=float(pk.G[i]), G_fd=float(pk.G_fd[i]),
                   _peel=pk, _i=i)
    except (SolveError, ValueError, ArithmeticError) as exc:
        notes.append(f"k = {k:g} adhesive: no convergence ({' '.join(str(exc).split())[:120]})")
    notes.append(f"k = {k:g}: {time.perf_counter() - tic:.1f} s")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--ks", default="1e2,3e2,1e3,3e3,1e4,1e5,1e6")
    args = ap.parse_args()
    st = Settings(n=args.n, residual_tol=1e-10)
    cols, notes = {}, []
    for k in [float(v) for v in args.ks.split(",")]:
        c = states(k, st, notes)
        if any(key in c for key, _ in ROWS):
            cols[k] = c
    rig = states(math.inf, st, notes)
    # the rigid edge state and the k -> inf limit of the Winkler edge (layer tilt th^-)
    lm = rigid.RigidLockedMap.from_dataset(rig["_a"], Case(ALPHA, BETA, math.inf, L, "adhesive"),
                                           st)
    pk, i = rig["_peel"], rig["_i"]
    fz = rigid.fixed_zone_state(lm, P_DEF, (float(pk.s_plus[i]) / math.cos(-0.5), -0.5))
    th_m, lam1_layer, G_lim = rigid.winkler_edge_limit(ALPHA, fz.edge, fz.G)
    limit = dict(rig, lam1=lam1_layer, G=G_lim)
    ks = sorted(cols)
    head = ["quantity"] + [f"k = {k:g}" for k in ks] + ["k = inf", "orders"]
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join(["---"] * len(head)) + "|")
    for key, label in ROWS:
        have = [k for k in ks if key in cols[k]]
        d = [cols[k][key] - limit[key] for k in have]
        orders = [math.log(abs(d[j]) / abs(d[j + 1])) / math.log(have[j + 1] / have[j])
                  for j in range(len(have) - 1) if d[j] != 0 and d[j + 1] != 0]
        cells = [f"{cols[k][key]:.6f}" if key in cols[k] else "n.c." for k in ks]
        print("| " + " | ".join([label] + cells
                                + [f"{limit[key]:.6f}", ", ".join(f"{o:.2f}" for o in orders)])
              + " |")
    print()
    print(f"k = inf of the last two rows: the Winkler layer limit r'/cos th^- and G_rigid cos th^-"
          f" with th^- = {th_m:.4f}; the rigid model itself has lam1^- = r' = {rig['lam1']:.6f},"
          f" G_rigid = {rig['G']:.6f} (eq. 25 per deformed contact length, the value peel_sweep"
          f" reports at k = inf).")
    model = rigid.RigidLockedZone.from_dataset(rig["_a"], st)
    G_fd, raw = fixed_zone.G_by_energy(model, model.solve(P_DEF, fz.x_star,
                                                          (fz.lam1_plus, fz.th_plus)))
    print(f"rigid G check at p = {P_DEF}, x* = {fz.x_star:.6f}: closed form (rigid.edge_G) "
          f"{fz.G:.10f}, energy differences (fixed_zone.G_by_energy, Richardson) {G_fd:.10f}, "
          f"difference {abs(G_fd - fz.G):.2e}; peel_sweep G_fd {rig['G_fd']:.10f}")
    print("timings: " + "; ".join(notes))


if __name__ == "__main__":
    main()
