# Stage 3: peeling on deflation, energy release rate G(rho*), from the parent adhesive inflation.


rule peel:
    input:
        code=SOLVER_CODE,
        inflation=lambda wc: f"results/runs/{RUNS[wc.run]['parent']}.nc",
    output:
        "results/runs/{run}.nc",
    wildcard_constraints:
        run=runs_of_stage("peel"),
    params:
        run=lambda wc: RUNS[wc.run],
        solver=CFG["solver"],
    log:
        "results/logs/runs/{run}.log",
    script:
        "../scripts/peel.py"
