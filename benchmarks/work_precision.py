"""Work-precision benchmark: error against time for every solver method on five fixed states.

    PYTHONPATH=src python benchmarks/work_precision.py OUTDIR [--quick]

writes ``OUTDIR/work_precision.nc`` (tables), ``.pdf``/``.png`` (plot) and ``summary.md``.

Cases (alpha 0.1, beta 1, k 50, l 0.5)
    free          contact none, p = 0.409                      quantity t0
    frictionless  p = 4.83                                     t0, rho_star
    adhesive      adhesive inflation end state p = 3.477       t0, rho_star
    deflation     p = 1.4 from that end state                  t0
    peel          G at p = 1.2, contact extent x* = 0.3         G
Every time is "from scratch": the path from the flat state (and, for deflation and peel, the
parent adhesive inflation) - what the data of one figure costs. Median of >= 5 repeats after a
warm-up (numba compiled and cached before any timing). The compile cost is measured apart, in a
fresh subprocess with ``NUMBA_CACHE_DIR`` pointed at an empty directory.

Methods
    fast       Newton-Broyden shooting (Settings(method="fast")), settings n (residual_tol
               1e-12) and the residual tolerance residual_tol (at fixed n)
    paper      the paper's nested bisection (Settings(method="paper")), settings n
               (bracket_rtol = pressure_rtol = 1e-12) and both of them (at fixed n): bisection.paper_free on the free path (sec. 3.1),
               bisection.paper_locked for the locked-zone states (secs. 3.2, 3.3) - the same
               discrete equations as "fast", another root finder.
    bvp        scipy solve_bvp collocation (membrane_contact.collocation), setting tol. For the
               adhesive cases it solves the state given the reference locked map (the history is
               an ODE in x* that only the march computes), so its time excludes the history.
    energy-fd  peel only: G by energy differences (Richardson in dS) instead of the edge formula.

Reference: fast at the finest n (free/frictionless 3200, adhesive 1600, residual_tol 1e-13),
confirmed by the next-coarser n and by a second method (bvp at tol 1e-10; energy-fd for G).

Scaling: cost against path length (load steps), grid n, peel sweep size; peak memory (maxrss) of
the largest job in a subprocess.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from membrane_contact import collocation as col  # noqa: E402

from membrane_contact import datasets  # noqa: E402
from membrane_contact import Case, Settings, SolveError, deflate, inflate, peel_sweep  # noqa: E402
from membrane_contact.continuation import trace_inflation  # noqa: E402
from membrane_contact.locked import LockedMap  # noqa: E402
from membrane_contact import fixed_zone  # noqa: E402
from membrane_contact.peel import WinklerLockedZone  # noqa: E402
from membrane_contact.solvers import MembraneSolver  # noqa: E402
from membrane_contact.types import Kind  # noqa: E402

ALPHA, BETA, K, L = 0.1, 1.0, 50.0, 0.5
P_FREE, P_FRIC, P_ADH, P_DEF, P_PEEL, X_PEEL = 0.409, 4.83, 3.477, 1.4, 1.2, 0.3
CASES = ["free", "frictionless", "adhesive", "deflation", "peel"]
QUANTITIES = {"free": ["t0"], "frictionless": ["t0", "rho_star"], "adhesive": ["t0", "rho_star"],
              "deflation": ["t0"], "peel": ["G"]}
LOCKED = {"adhesive", "deflation", "peel"}  # cases with a locked zone (adhesive history)


def quiet(*_):
    pass


def case(contact, name):
    return Case(ALPHA, BETA, K, L, contact, name)


# ------------------------------------------------------------------------------------------------
# the computations (each from scratch)


def free_like(kind, settings):
    c = case("none" if kind == "free" else "frictionless", kind)
    p = P_FREE if kind == "free" else P_FRIC
    solver = MembraneSolver(c, settings)
    pts = trace_inflation(solver, [p])
    st = next(pp.state for pp in pts if pp.kind == Kind.LISTED)
    out = {"t0": st.t0}
    if kind == "frictionless":
        out["rho_star"] = solver.profile(st).rho_star
    return out


def adhesive_inflation(settings):
    return inflate(case("adhesive", "adhesive"), settings, [P_ADH], log=quiet)


def adhesive_end(settings, ds=None):
    ds = adhesive_inflation(settings) if ds is None else ds
    return {"t0": float(ds["t0"].values[-1]), "rho_star": float(ds["rho_star"].values[-1])}


def deflation(settings, ds=None):
    ds = adhesive_inflation(settings) if ds is None else ds
    dd = deflate(ds, settings, [P_DEF], P_ADH, log=quiet)
    st = datasets.at_pressure(dd, P_DEF)
    return {"t0": float(st["t0"]), "s_plus": math.nan}


def peel_state(settings, ds=None, fd=False):
    """G at (p = 1.2, x* = 0.3): deflate the full zone (dp <= 0.1, as peel_sweep), walk x* down."""
    ds = adhesive_inflation(settings) if ds is None else ds
    ps = WinklerLockedZone(ds, settings)
    x_end = ps.x_end
    st = fixed_zone.FixedState(P_ADH, x_end, ps.start_guess(), float("nan"), 0, 0.0)
    nsub = int(math.ceil((P_ADH - P_PEEL) / 0.1 - 1e-12))
    for pp in np.linspace(P_ADH, P_PEEL, nsub + 1)[1:]:
        st = ps.solve(pp, x_end, st.z)
    for xe in np.linspace(x_end, X_PEEL, 9)[1:]:
        st = ps.solve(P_PEEL, xe, st.z)
    e = ps.edge(st)
    out = {"G": e.G}
    if fd:
        out["G_fd"] = fixed_zone.G_by_energy(ps, st, e)[0]
    return out


def run_case(name, settings):
    if name in ("free", "frictionless"):
        return free_like(name, settings)
    if name == "adhesive":
        return adhesive_end(settings)
    if name == "deflation":
        return deflation(settings)
    return peel_state(settings)


def peel_fd(settings):
    v = peel_state(settings, fd=True)
    return {"G": v["G_fd"]}


# collocation -------------------------------------------------------------------------------------


class BVP:
    """Collocation solves; guesses and the locked map come from a coarse / the reference run."""

    def __init__(self, ref_inflation):
        self.guess = {}
        for kind, p in (("free", P_FREE), ("frictionless", P_FRIC)):
            c = case("none" if kind == "free" else "frictionless", kind)
            s = MembraneSolver(c, Settings(n=20))
            st = next(pp.state for pp in trace_inflation(s, [p]) if pp.kind == Kind.LISTED)
            self.guess[kind] = (c, p, s.profile(st))
        self.ds = ref_inflation
        self.lm = LockedMap.from_dataset(ref_inflation)
        self.c_adh = case("adhesive", "adhesive")
        end = ref_inflation.isel(step=-1)
        self.t0_end, self.p_end = float(end.t0), float(end.p)
        dd = deflate(ref_inflation, Settings(n=ref_inflation.attrs["n_grid"]), [P_DEF],
                           P_ADH, log=quiet)
        st = datasets.at_pressure(dd, P_DEF)
        self.t0_def = float(st.t0)
        self.s_def = float(self.lm.slope(self.lm.x_end)[0])

    def run(self, name, tol):
        if name in ("free", "frictionless"):
            c, p, g = self.guess[name]
            r = col.free_state(c, p, g, tol=tol)
            out = {"t0": r["t0"]}
            if name == "frictionless":
                out["rho_star"] = r["rho_star"]
            return out, r["nodes"]
        if name == "adhesive":
            # unknowns (t0, p) with eta(x*) = l at the reference x*: the state's p must be 3.477
            t0, p, nodes = col.locked_state(self.c_adh, self.lm, self.lm.x_end, 0, self.p_end * 1.02,
                                            self.t0_end + 0.005, tol=tol)
            return {"t0": t0, "p": p}, nodes
        if name == "deflation":
            t0, s, nodes = col.locked_state(self.c_adh, self.lm, self.lm.x_end, 1, P_DEF,
                                            self.t0_def + 0.005, self.s_def, tol=tol)
            return {"t0": t0}, nodes
        raise KeyError(name)


# ------------------------------------------------------------------------------------------------
# timing


def timed(fn, repeats=5, warmup=True):
    """(result, median, min, repeats) of fn(); one warm-up unless it is slow (> 2 s)."""
    t = time.perf_counter()
    res = fn()
    first = time.perf_counter() - t
    ts = [] if warmup and first < 2.0 else [first]
    while len(ts) < repeats:
        t = time.perf_counter()
        res = fn()
        ts.append(time.perf_counter() - t)
    return res, statistics.median(ts), min(ts), len(ts)


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count()
    import numba
    import scipy
    return {"platform": platform.platform(), "cpu": cpu, "cores": int(cores),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__}


_COMPILE = textwrap.dedent("""
    import json, sys, time
    sys.path.insert(0, {src!r}); sys.path.insert(0, {bench!r})
    t = time.perf_counter()
    import work_precision as wp
    from membrane_contact import Settings
    out = {{"import": time.perf_counter() - t}}
    def twice(label, fn):
        t = time.perf_counter(); fn(); a = time.perf_counter() - t
        t = time.perf_counter(); fn(); b = time.perf_counter() - t
        out[label] = [a, b]
    twice("fast free/frictionless", lambda: (wp.free_like("free", Settings(n=50)),
                                             wp.free_like("frictionless", Settings(n=50))))
    twice("paper free/frictionless", lambda: (wp.free_like("free", Settings("paper", n=25)),
                                              wp.free_like("frictionless", Settings("paper", n=25))))
    twice("adhesive + deflation", lambda: wp.deflation(Settings(n=50)))
    twice("paper adhesive + deflation", lambda: wp.deflation(Settings("paper", n=16)))
    twice("peel", lambda: wp.peel_state(Settings(n=50), fd=True))
    print(json.dumps(out))
""")


def compile_costs():
    """First call (compiles, or loads the on-disk cache) and second call, in fresh subprocesses."""
    res = {}
    with tempfile.TemporaryDirectory() as cache:
        for label in ("cold", "warm"):
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            code = _COMPILE.format(src=str(ROOT / "src"), bench=str(Path(__file__).parent))
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                 text=True, check=True)
            res[label] = json.loads(out.stdout.strip().splitlines()[-1])
    return res


_MEMORY = textwrap.dedent("""
    import json, resource, sys, time
    sys.path.insert(0, {src!r}); sys.path.insert(0, {bench!r})
    import work_precision as wp
    from membrane_contact import Settings, peel_sweep
    wp.free_like("free", Settings(n=20))
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    s = Settings(n={n})
    ds = wp.adhesive_inflation(s)
    wp.deflation(s, ds)
    peel_sweep(ds, s, [1.2, 2.4], n_extent={ne}, log=wp.quiet)
    wall = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({{"base_kib": base, "peak_kib": peak, "wall_s": wall}}))
""")


def peak_memory(n, n_extent):
    code = _MEMORY.format(src=str(ROOT / "src"), bench=str(Path(__file__).parent), n=n,
                          ne=n_extent)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


# ------------------------------------------------------------------------------------------------
# the benchmark


def plan(quick):
    if quick:
        return dict(fast_n=[25, 50, 100], fast_tol=[1e-6], fast_tol_n=25,
                    paper_n=[12, 25], paper_tol=[1e-6, 1e-10], paper_tol_n=50,
                    adh_fast_n=[25, 50, 100], adh_paper_n=[25], adh_paper_tol=[],
                    adh_paper_tol_n=25, bvp_tol=[1e-5, 1e-8],
                    ref_n=800, ref_adh_n=400, ref_bvp_tol=1e-9, repeats=5,
                    steps_ds=[0.06, 0.03, 0.015], peel_sizes=[5, 10, 20], mem=(200, 10))
    return dict(fast_n=[12, 25, 50, 100, 200, 400, 800], fast_tol=[1e-4, 1e-6, 1e-8],
                fast_tol_n=25, paper_n=[12, 25, 50, 100, 200],
                paper_tol=[1e-5, 1e-6, 1e-7, 1e-8, 1e-10], paper_tol_n=50,
                adh_fast_n=[25, 50, 100, 200, 400, 800], adh_paper_n=[25, 50, 100],
                adh_paper_tol=[1e-6, 1e-9], adh_paper_tol_n=50,
                bvp_tol=[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9], ref_n=3200, ref_adh_n=1600,
                ref_bvp_tol=1e-10, repeats=5,
                steps_ds=[0.06, 0.03, 0.015, 0.0075, 0.00375], peel_sizes=[5, 10, 20, 40, 80],
                mem=(1600, 40))


def references(P, log):
    """Reference values, the next-coarser n and an independent method, with their agreement."""
    refs, checks = {}, []
    tight = dict(residual_tol=1e-13)
    for name in ("free", "frictionless"):
        refs[name] = free_like(name, Settings(n=P["ref_n"], **tight))
        half = free_like(name, Settings(n=P["ref_n"] // 2, **tight))
        for q, v in refs[name].items():
            checks.append((name, q, v, "fast n/2", half[q]))
    ds_ref = adhesive_inflation(Settings(n=P["ref_adh_n"], **tight))
    ds_half = adhesive_inflation(Settings(n=P["ref_adh_n"] // 2, **tight))
    s_ref, s_half = Settings(n=P["ref_adh_n"], **tight), Settings(n=P["ref_adh_n"] // 2, **tight)
    refs["adhesive"], half = adhesive_end(s_ref, ds_ref), adhesive_end(s_half, ds_half)
    checks += [("adhesive", q, v, "fast n/2", half[q]) for q, v in refs["adhesive"].items()]
    refs["deflation"] = {"t0": deflation(s_ref, ds_ref)["t0"]}
    checks.append(("deflation", "t0", refs["deflation"]["t0"], "fast n/2",
                   deflation(s_half, ds_half)["t0"]))
    pr = peel_state(s_ref, ds_ref, fd=True)
    refs["peel"] = {"G": pr["G"]}
    checks.append(("peel", "G", pr["G"], "energy-fd (same n)", pr["G_fd"]))
    checks.append(("peel", "G", pr["G"], "fast n/2", peel_state(s_half, ds_half)["G"]))
    bvp = BVP(ds_ref)
    for name in ("free", "frictionless", "adhesive", "deflation"):
        v, nodes = bvp.run(name, P["ref_bvp_tol"])
        for q in QUANTITIES[name]:
            if q in v:
                checks.append((name, q, refs[name][q],
                               f"bvp tol {P['ref_bvp_tol']:g} ({nodes} nodes)", v[q]))
        if name == "adhesive":  # the collocation's p at the reference edge is the listed 3.477
            checks.append((name, "p", P_ADH, "bvp: p at the reference x*", v["p"]))
    refs["adhesive"]["p"] = P_ADH
    for c in checks:
        log(f"  ref {c[0]:12s} {c[1]:8s} {c[2]:.15g}  vs {c[3]}: rel diff "
            f"{abs(c[4] - c[2]) / abs(c[2]):.2e}")
    return refs, checks, bvp


def relerr(v, ref):
    return abs(v - ref) / abs(ref)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir", type=Path)
    ap.add_argument("--quick", action="store_true", help="few settings (a smoke run, ~2 min)")
    ap.add_argument("--skip-compile", action="store_true")
    a = ap.parse_args(argv)
    out = a.outdir
    out.mkdir(parents=True, exist_ok=True)
    P = plan(a.quick)
    tic = time.perf_counter()

    def log(msg):
        print(f"[{time.perf_counter() - tic:7.1f}s] {msg}", flush=True)

    mach = machine()
    log(f"machine: {mach}")
    comp = {} if a.skip_compile else compile_costs()
    log(f"compile: {comp}")
    # warm everything up in this process (compile / load cache) before any timing
    for nm in CASES:
        run_case(nm, Settings(n=25))
    free_like("free", Settings("paper", n=12))

    refs, checks, bvp = references(P, log)

    rows = []  # (method, case, setting_name, setting, n, tol, quantity, value, error, t_med, t_min, reps, extra)

    def record(method, name, sname, sval, n, tol, vals, tmed, tmin, reps, extra=0):
        qs = [q for q in QUANTITIES[name] + ["p"] if q in vals and q in refs[name]]
        for q in qs:
            rows.append((method, name, sname, float(sval), int(n), float(tol), q, float(vals[q]),
                         relerr(vals[q], refs[name][q]), tmed, tmin, reps, int(extra)))
        e = max(rows[-i - 1][8] for i in range(len(qs)))
        log(f"  {method:9s} {name:12s} {sname}={sval:<8g} err {e:.2e}  time {tmed * 1e3:9.2f} ms")

    R = P["repeats"]
    failures = []

    def attempt(method, name, sname, sval, fn):
        try:
            return timed(fn, R)
        except (SolveError, RuntimeError, ValueError) as err:
            failures.append((method, name, f"{sname}={sval:g}", str(err)))
            log(f"  {method:9s} {name:12s} {sname}={sval:<8g} FAILED: {err}")
            return None

    for name in CASES:
        adh = name in LOCKED
        for n in (P["adh_fast_n"] if adh else P["fast_n"]):
            s = Settings(n=n)
            got = attempt("fast", name, "n", n, lambda: run_case(name, s))
            if got:
                record("fast", name, "n", n, n, s.residual_tol, *got)
        for tol in P["fast_tol"]:
            s = Settings(n=P["fast_tol_n"], residual_tol=tol)
            got = attempt("fast", name, "tol", tol, lambda: run_case(name, s))
            if got:
                record("fast", name, "tol", tol, s.n, tol, *got)
        for n in (P["adh_paper_n"] if adh else P["paper_n"]):
            s = Settings("paper", n=n)
            got = attempt("paper", name, "n", n, lambda: run_case(name, s))
            if got:
                record("paper", name, "n", n, n, s.bracket_rtol, *got)
        for tol in P["adh_paper_tol" if adh else "paper_tol"]:
            s = Settings("paper", n=P["adh_paper_tol_n" if adh else "paper_tol_n"],
                         bracket_rtol=tol, pressure_rtol=tol)
            got = attempt("paper", name, "tol", tol, lambda: run_case(name, s))
            if got:
                record("paper", name, "tol", tol, s.n, tol, *got)
        if name == "peel":
            for n in P["adh_fast_n"]:
                s = Settings(n=n)
                got = attempt("energy-fd", name, "n", n, lambda: peel_fd(s))
                if got:
                    record("energy-fd", name, "n", n, n, s.residual_tol, *got)
        else:
            for tol in P["bvp_tol"]:
                holder = {}

                def go():
                    holder["v"], holder["nodes"] = bvp.run(name, tol)
                    return holder["v"]
                got = attempt("bvp", name, "tol", tol, go)
                if got:
                    record("bvp", name, "tol", tol, holder["nodes"], tol, *got, holder["nodes"])

    # scaling -----------------------------------------------------------------------------------
    log("scaling")
    scal = []  # (kind, param, states, time)
    c = case("frictionless", "frictionless")
    for dsv in P["steps_ds"]:
        solver = MembraneSolver(c, Settings())
        pts, tm, _, _ = timed(lambda: trace_inflation(solver, [], p_end=7.0, ds=dsv, ds_max=dsv), R)
        scal.append(("path_length", dsv, len(pts), tm))
        log(f"  path ds={dsv:g}: {len(pts)} states, {tm * 1e3:.2f} ms")
    for n in P["adh_fast_n"]:
        for nm, fn in (("grid_frictionless_path", lambda: free_like("frictionless", Settings(n=n))),
                       ("grid_adhesive_inflation", lambda: adhesive_inflation(Settings(n=n)))):
            res, tm, _, _ = timed(fn, R)
            states = res.sizes["step"] if nm == "grid_adhesive_inflation" else 0
            scal.append((nm, n, states, tm))
            log(f"  {nm} n={n}: {tm * 1e3:.2f} ms")
    ds100 = adhesive_inflation(Settings())
    for ne in P["peel_sizes"]:
        res, tm, _, _ = timed(lambda: peel_sweep(ds100, Settings(), [P_PEEL], n_extent=ne,
                                                 log=quiet), R)
        scal.append(("peel_sweep", ne, res.sizes["point"], tm))
        log(f"  peel sweep n_extent={ne}: {tm * 1e3:.2f} ms")
    mem = peak_memory(*P["mem"])
    log(f"  memory: {mem}")

    mach["git_commit"] = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                        capture_output=True, text=True).stdout.strip()
    write_outputs(out, rows, scal, refs, checks, comp, mem, mach, P, time.perf_counter() - tic,
                  failures)
    log(f"done -> {out}")


# ------------------------------------------------------------------------------------------------
# outputs


def write_outputs(out, rows, scal, refs, checks, comp, mem, mach, P, wall, failures):
    import xarray as xr

    cols = list(zip(*rows))
    names = ["method", "case", "setting_name", "setting", "n", "tol", "quantity", "value", "error",
             "time", "time_min", "repeats", "bvp_nodes"]
    units = {"time": "s", "time_min": "s", "error": "1 (relative to the reference)"}
    data = {}
    for nm, col_ in zip(names, cols):
        arr = np.array(col_)
        data[nm] = (("row",), arr.astype(str) if arr.dtype.kind in "US" else arr,
                    {"units": units.get(nm, "1")})
    sc = list(zip(*scal))
    for nm, col_ in zip(["scaling_kind", "scaling_param", "scaling_states", "scaling_time"], sc):
        arr = np.array(col_)
        data[nm] = (("srow",), arr.astype(str) if arr.dtype.kind in "US" else arr)
    ck = list(zip(*checks))
    for nm, col_ in zip(["ref_case", "ref_quantity", "ref_value", "check_method", "check_value"],
                        ck):
        arr = np.array(col_)
        data[nm] = (("crow",), arr.astype(str) if arr.dtype.kind in "US" else arr)
    attrs = {f"machine_{k}": str(v) for k, v in mach.items()}
    attrs.update(compile_json=json.dumps(comp), memory_json=json.dumps(mem),
                 plan_json=json.dumps(P), wall_s=wall, failures_json=json.dumps(failures),
                 timing="median of >= 5 repeats after a warm-up; each from the flat state",
                 description=__doc__.split("\n\n")[0])
    ds = xr.Dataset(data, attrs=attrs)
    ds.to_netcdf(out / "work_precision.nc")
    plot(out, rows, scal, mach)
    (out / "summary.md").write_text(summary(rows, scal, refs, checks, comp, mem, mach, P, wall,
                                              failures))


STYLE = {"fast": ("C0", "o"), "paper": ("C3", "s"), "bvp": ("C2", "^"), "energy-fd": ("C1", "d")}


def _curves(rows):
    """{(case, method, setting_name): [(time, max error over quantities, setting)]}."""
    agg = {}
    for r in rows:
        key = (r[1], r[0], r[2], r[3])
        e, t = agg.get(key, (0.0, r[9]))
        agg[key] = (max(e, r[8]), t)
    cur = {}
    for (cs, m, sn, sv), (e, t) in agg.items():
        cur.setdefault((cs, m, sn), []).append((t, e, sv))
    return {k: sorted(v, key=lambda a: a[2]) for k, v in cur.items()}


def plot(out, rows, scal, mach):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401

    cur = _curves(rows)
    fig, axs = plt.subplots(2, 4, figsize=(15, 7.5))
    for ax, cs in zip(axs.flat, CASES):
        for (c2, m, sn), pts in sorted(cur.items()):
            if c2 != cs:
                continue
            t, e, sv = map(np.array, zip(*pts))
            color, marker = STYLE[m]
            ls = "--" if sn == "tol" else "-"
            ax.loglog(t, np.maximum(e, 1e-16), marker=marker, color=color, ms=4, ls=ls,
                      label=f"{m} ({sn})")
        ax.axhline(1e-6, color="0.6", lw=0.8, ls=":")
        q = "/".join(QUANTITIES[cs])
        ax.set_title(f"{cs}: rel. error in {q}", fontsize=10)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("relative error")
        ax.legend(fontsize=7)
        ax.grid(True, which="major", alpha=0.3)
    # scaling panels
    ax = axs.flat[5]
    sel = [s for s in scal if s[0] == "path_length"]
    ax.loglog([s[2] for s in sel], [s[3] for s in sel], "o-", label="frictionless path to p=7")
    sel = [s for s in scal if s[0] == "peel_sweep"]
    ax.loglog([s[2] for s in sel], [s[3] for s in sel], "s-", label="peel sweep (states)")
    ax.set_xlabel("states (load steps / peel extents)")
    ax.set_ylabel("time [s]")
    ax.set_title("scaling: path length, peel sweep", fontsize=10)
    ax.legend(fontsize=7)
    ax = axs.flat[6]
    for kind, fmt in (("grid_frictionless_path", "o-"), ("grid_adhesive_inflation", "s-")):
        sel = [s for s in scal if s[0] == kind]
        ax.loglog([s[1] for s in sel], [s[3] for s in sel], fmt, label=kind[5:])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("grid n")
    ax.set_ylabel("time [s]")
    ax.set_title("scaling: grid size (fast)", fontsize=10)
    ax.legend(fontsize=7)
    axs.flat[7].axis("off")
    axs.flat[7].text(0.0, 0.9, "paper: nested bisection (secs. 3.1-3.3) of the\n"
                     "  same discrete equations as fast\n\n"
                     "bvp on adhesive cases: state given the\n"
                     "  reference locked map (no history cost)\n\n"
                     "dotted: 1e-6", fontsize=8, va="top")
    fig.text(0.01, 0.005, f"{mach['platform']} | {mach['cpu']} | {mach['cores']} cores | "
             f"python {mach['python']}, numba {mach['numba']}, scipy {mach['scipy']} | "
             f"git {mach.get('git_commit', '?')}",
             fontsize=7, color="0.3")
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    fig.savefig(out / "work_precision.pdf")
    fig.savefig(out / "work_precision.png", dpi=120)
    plt.close(fig)


def front(pts):
    """Work-precision front ``[(time, error)]``: the runs no cheaper run is more accurate than."""
    out = []
    for t, e, _ in sorted(pts):
        if not out or e < out[-1][1]:
            out.append((t, e))
    return out


def time_at_error(fr, err):
    """Time the front ``fr`` needs for relative error ``err``: log-log interpolation between its
    runs; the cheapest run's time where even that is more accurate; None beyond its best."""
    if err >= fr[0][1]:
        return fr[0][0]
    for (t1, e1), (t2, e2) in zip(fr, fr[1:]):
        if e2 <= err <= e1:
            f = math.log(err / e1) / math.log(e2 / e1)
            return math.exp(math.log(t1) + f * math.log(t2 / t1))
    return None


def speedups(rows):
    """Per case, for each paper-method run: its time over the time the fast method needs for the
    same error (log-log interpolation on the fast front). ``[(error, ratio, paper setting)]``."""
    cur = _curves(rows)
    res = {}
    for cs in CASES:
        fast = front([p for (c2, m, sn), v in cur.items() if c2 == cs and m == "fast" for p in v])
        paper = [(tp, ep, f"{sn}={sv:g}") for (c2, m, sn), v in cur.items()
                 if c2 == cs and m == "paper" for tp, ep, sv in v]
        ratios = []
        for tp, ep, label in paper:
            tf = time_at_error(fast, ep)
            if tf is not None:
                ratios.append((ep, tp / tf, label))
        res[cs] = sorted(ratios)
    return res


def summary(rows, scal, refs, checks, comp, mem, mach, P, wall, failures):
    L_ = []
    w = L_.append
    w("# Work-precision benchmark\n")
    w(f"Machine: `{mach['platform']}`, {mach['cpu']}, {mach['cores']} cores; python "
      f"{mach['python']}, numpy {mach['numpy']}, scipy {mach['scipy']}, numba {mach['numba']}. "
      f"Wall time of the benchmark {wall:.0f} s.\n")
    w("Times: median of >= 5 repeats after a warm-up, each from the flat state (deflation and "
      "peel include their parent adhesive inflation). Errors: relative, against the reference.\n")
    w("## References and their confirmation\n")
    w("| case | quantity | reference | checked against | rel. difference |")
    w("|---|---|---|---|---|")
    for c in checks:
        w(f"| {c[0]} | {c[1]} | {c[2]:.14g} | {c[3]} | {abs(c[4] - c[2]) / abs(c[2]):.1e} |")
    w("")
    w("## Error and time per method\n")
    w("Max relative error over the case's quantities; time in ms.\n")
    cur = _curves(rows)
    for cs in CASES:
        w(f"**{cs}** ({', '.join(QUANTITIES[cs])})\n")
        w("| method | setting | error | time [ms] |")
        w("|---|---|---|---|")
        for (c2, m, sn), pts in sorted(cur.items()):
            if c2 != cs:
                continue
            for t, e, sv in pts:
                w(f"| {m} | {sn}={sv:g} | {e:.1e} | {t * 1e3:.2f} |")
        w("")
    w("## fast vs paper at equal error\n")
    w("For each paper-method run: its time over the time the fast method needs for the same "
      "error (log-log interpolation between fast runs; the cheapest fast run where that is "
      "already more accurate). Both methods solve the same discrete equations.\n")
    w("| case | min speed-up | max speed-up | over errors | slowest-ratio paper run |")
    w("|---|---|---|---|---|")
    for cs, rat in speedups(rows).items():
        if rat:
            worst = min(rat, key=lambda x: x[1])
            w(f"| {cs} | {worst[1]:.0f}x | {max(x[1] for x in rat):.0f}x | "
              f"{min(x[0] for x in rat):.0e} .. {max(x[0] for x in rat):.0e} | {worst[2]} |")
    w("")
    w("## Default settings (n = 100, tol = 1e-12, fast)\n")
    w("| case | quantity | rel. error at n=100 |")
    w("|---|---|---|")
    for r in rows:
        if r[0] == "fast" and r[2] == "n" and r[4] == 100:
            w(f"| {r[1]} | {r[6]} | {r[8]:.1e} |")
    w("")
    if comp:
        w("## One-time costs (fresh subprocess, empty NUMBA_CACHE_DIR)\n")
        w("| step | cold: 1st call [s] | cold: 2nd call [s] | warm cache: 1st call [s] |")
        w("|---|---|---|---|")
        for k in comp["cold"]:
            if k == "import":
                w(f"| import | {comp['cold'][k]:.2f} | | {comp['warm'][k]:.2f} |")
            else:
                w(f"| {k} | {comp['cold'][k][0]:.2f} | {comp['cold'][k][1]:.3f} | "
                  f"{comp['warm'][k][0]:.2f} |")
        w("")
    if failures:
        w("## Settings that failed (SolveError / RuntimeError)\n")
        w("| method | case | setting | message |")
        w("|---|---|---|---|")
        for m, cs, st, msg in failures:
            w(f"| {m} | {cs} | {st} | {msg[:160]} |")
        w("")
    w("## Scaling (fast)\n")
    w("| what | parameter | states | time [ms] | time/state [ms] |")
    w("|---|---|---|---|---|")
    for kind, prm, st, t in scal:
        per = f"{t / st * 1e3:.3f}" if st else ""
        w(f"| {kind} | {prm:g} | {st or ''} | {t * 1e3:.2f} | {per} |")
    w("")
    for kind in ("grid_frictionless_path", "grid_adhesive_inflation"):
        sel = [(prm, t) for k, prm, st, t in scal if k == kind]
        if len(sel) > 2:
            x, y = np.log([s[0] for s in sel[-3:]]), np.log([s[1] for s in sel[-3:]])
            w(f"- {kind}: time ~ n^{np.polyfit(x, y, 1)[0]:.2f} over the largest three n")
    w(f"- peak memory (maxrss) of the largest job (adhesive inflation + deflation + peel sweep "
      f"2 pressures x {P['mem'][1]} extents at n = {P['mem'][0]}, {mem['wall_s']:.1f} s): "
      f"{mem['peak_kib'] / 1024:.0f} MiB (process after imports and a small solve: "
      f"{mem['base_kib'] / 1024:.0f} MiB)\n")
    return "\n".join(L_) + "\n"


if __name__ == "__main__":
    main()
