# Stage 2: adhesive deflation without peeling, from the end state of the parent adhesive inflation
# (same figure). Datasets: results/runs/{fig}/deflation/<run>.nc.


rule deflation:
    input:
        adapter=f"{SCRIPTS}/run_stage.py",
        code=code_of("workflow/scripts/run_stage.py"),
        parents="results/runs/{fig}/inflation",
    output:
        directory("results/runs/{fig}/deflation"),
    wildcard_constraints:
        fig=figures_with("deflation"),
    params:
        runs=lambda wc: json_arg(mcconfig.stage_runs(CFG, wc.fig, "deflation")),
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/runs/{fig}_deflation.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.adapter:q} deflation --runs {params.runs:q} --solver {params.solver:q}"
        " --out {output:q} --parents {input.parents:q} --log {log:q}"
