# Stages 1-3: one job per figure computes all of that figure's runs, in pipeline order: inflation
# from the flat state (free, frictionless or adhesive contact), then adhesive deflation without
# peeling and peeling on deflation (G(rho*)), each from its parent adhesive inflation of the same
# figure. One dataset per run: results/runs/{fig}/{stage}/<run>.nc. (One job, not one per stage:
# every job pays its interpreter, imports and numba target set-up, ~2 s of CPU.)


rule solve:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/run_figure.py",
        code=code_of("workflow/scripts/run_figure.py"),
        compiled=lambda wc: expand("results/grid/numba-{part}.txt",
                                   part=mcconfig.kernel_parts(CFG, wc.fig)),
    output:
        directory("results/runs/{fig}"),
    wildcard_constraints:
        fig="|".join(CFG["figures"]),
    params:
        runs=lambda wc: json_arg(mcconfig.figure_runs(CFG, wc.fig)),
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/runs/{fig}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --runs {params.runs:q} --solver {params.solver:q}"
        " --out {output:q} --log {log:q}"
