# Stage 0: the set of runs the target figures need (a record; no rule reads it).
# Helpers shared by the run rules: which runs belong to which stage, and the solver code they track.
import membrane_contact

SOLVER_MODULES = ["physics", "integrator", "solvers", "paths", "runs", "datasets", "adhesive",
                  "peel"]
SOLVER_CODE = [str(Path(membrane_contact.__file__).parent / f"{m}.py") for m in SOLVER_MODULES
               if (Path(membrane_contact.__file__).parent / f"{m}.py").exists()]


def runs_of_stage(stage):
    """Wildcard constraint matching exactly the run names of one stage."""
    names = [n for n, r in RUNS.items() if r["stage"] == stage]
    return "|".join(names) if names else "(?!x)x"


rule grid:
    output:
        "results/grid/runs.json",
    params:
        runs=mcconfig.runs_for(CFG),
    log:
        "results/logs/grid.log",
    script:
        "../scripts/grid.py"
