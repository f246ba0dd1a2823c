# Stage 2: adhesive deflation without peeling, from the state of the parent inflation run.


rule deflation:
    input:
        code=SOLVER_CODE,
        inflation=lambda wc: f"results/runs/{RUNS[wc.run]['parent']}.nc",
    output:
        "results/runs/{run}.nc",
    wildcard_constraints:
        run=runs_of_stage("deflation"),
    params:
        run=lambda wc: RUNS[wc.run],
        solver=CFG["solver"],
    log:
        "results/logs/runs/{run}.log",
    script:
        "../scripts/deflation.py"
