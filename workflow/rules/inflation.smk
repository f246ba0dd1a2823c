# Stage 1: inflation from the flat state (free, frictionless or adhesive contact). One job per
# figure computes that figure's inflation runs, one dataset per run: results/runs/{fig}/inflation/.


rule inflation:
    input:
        adapter=f"{SCRIPTS}/run_stage.py",
        code=code_of("workflow/scripts/run_stage.py"),
        compiled=lambda wc: expand("results/grid/numba-{part}.txt",
                                   part=mcconfig.kernel_parts(CFG, wc.fig)),
    output:
        directory("results/runs/{fig}/inflation"),
    wildcard_constraints:
        fig=figures_with("inflation"),
    params:
        runs=lambda wc: json_arg(mcconfig.stage_runs(CFG, wc.fig, "inflation")),
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/runs/{fig}_inflation.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.adapter:q} inflation --runs {params.runs:q} --solver {params.solver:q}"
        " --out {output:q} --log {log:q}"
