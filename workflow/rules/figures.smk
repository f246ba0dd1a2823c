# Stage 4: figures. Plotting only reads run datasets; editing plotting code reruns no solve (the
# plotting modules and style are inputs here, not of the run rules). The PNG of each figure goes
# into the report (`snakemake --report results/report.html`) with a caption generated from the
# figure's config entry (workflow/report/figure.rst).


rule figure:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/figure.py",
        code=code_of("workflow/scripts/figure.py"),
        runs="results/runs/{fig}",
    output:
        pdf="results/figures/{fig}.pdf",
        png=report("results/figures/{fig}.png", caption="../report/figure.rst",
                   category="Figures", labels={"figure": "{fig}"}),
    wildcard_constraints:
        fig="|".join(CFG["figures"]),
    params:
        spec=lambda wc: json_arg(mcconfig.figure_spec(CFG, wc.fig)),  # for the command line
        figure=lambda wc: mcconfig.figure_spec(CFG, wc.fig),  # the same, for the report caption
    log:
        "results/logs/figures/{fig}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --spec {params.spec:q} --runs {input.runs:q}"
        " --pdf {output.pdf:q} --png {output.png:q} --log {log:q}"
