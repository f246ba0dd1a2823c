# Stage 1: inflation from the flat state (free, frictionless or adhesive contact).


rule inflation:
    input:
        code=SOLVER_CODE,
    output:
        "results/runs/{run}.nc",
    wildcard_constraints:
        run=runs_of_stage("inflation"),
    params:
        run=lambda wc: RUNS[wc.run],
        solver=CFG["solver"],
    log:
        "results/logs/runs/{run}.log",
    script:
        "../scripts/inflation.py"
