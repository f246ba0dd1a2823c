# Stage 3: peeling on deflation, energy release rate G(rho*), from the parent adhesive inflation
# (same figure). Datasets: results/runs/{fig}/peel/<run>.nc.


rule peel:
    input:
        adapter=f"{SCRIPTS}/run_stage.py",
        code=code_of("workflow/scripts/run_stage.py"),
        parents="results/runs/{fig}/inflation",
    output:
        directory("results/runs/{fig}/peel"),
    wildcard_constraints:
        fig=figures_with("peel"),
    params:
        runs=lambda wc: json_arg(mcconfig.stage_runs(CFG, wc.fig, "peel")),
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/runs/{fig}_peel.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.adapter:q} peel --runs {params.runs:q} --solver {params.solver:q}"
        " --out {output:q} --parents {input.parents:q} --log {log:q}"
