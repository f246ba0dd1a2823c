# Stage 3: peeling on deflation, energy release rate G(rho*), from the parent adhesive inflation
# (same figure). Datasets: results/runs/{fig}/peel/<run>.nc.


rule peel:
    input:
        code=SOLVER_CODE,
        parents="results/runs/{fig}/inflation",
    output:
        directory("results/runs/{fig}/peel"),
    wildcard_constraints:
        fig=figures_with("peel"),
    params:
        runs=lambda wc: mcconfig.stage_runs(CFG, wc.fig, "peel"),
        solver=CFG["solver"],
    log:
        "results/logs/runs/{fig}_peel.log",
    conda:
        "../envs/membrane-contact.yaml"
    script:
        "../scripts/run_stage.py"
