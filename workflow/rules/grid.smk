# Stage 0: the set of runs the target figures need (a record), and the one-time numba compile.
# Helpers shared by the run rules: which figures have runs at a stage, and the solver code they
# track (editing it reruns the solves; plotting code is tracked by the figure rule only).
import membrane_contact

SOLVER_MODULES = ["physics", "integrator", "solvers", "paths", "runs", "datasets", "adhesive",
                  "peel", "warmup"]
SOLVER_CODE = [str(Path(membrane_contact.__file__).parent / f"{m}.py") for m in SOLVER_MODULES]


def figures_with(stage):
    """Wildcard constraint matching exactly the figures that have runs at ``stage``."""
    figs = mcconfig.figures_with_stage(CFG, stage)
    return "|".join(figs) if figs else "(?!x)x"


rule grid:
    output:
        "results/grid/runs.json",
    params:
        runs=mcconfig.runs_for(CFG),
    log:
        "results/logs/grid.log",
    script:
        "../scripts/grid.py"


rule numba_cache:
    input:
        code=SOLVER_CODE,
        # the adhesive kernels call the free ones: compile those once, first
        free=lambda wc: ["results/grid/numba-free.txt"] if wc.part == "adhesive" else [],
    output:
        "results/grid/numba-{part}.txt",
    wildcard_constraints:
        part="free|adhesive",
    log:
        "results/logs/numba_cache_{part}.log",
    script:
        "../scripts/numba_cache.py"
