# Stage 4: figures. Plotting only reads run datasets; editing plotting code reruns no solve (the
# plotting modules and style are inputs here, not of the run rules).
PLOTTING_CODE = sorted(str(f) for f in (Path(membrane_contact.__file__).parent / "plotting").glob("*")
                       if f.suffix in (".py", ".mplstyle"))


rule figure:
    input:
        code=PLOTTING_CODE,
        runs=lambda wc: expand("results/runs/{fig}/{stage}", fig=wc.fig,
                               stage=mcconfig.figure_stages(CFG, wc.fig)),
    output:
        pdf="results/figures/{fig}.pdf",
        png="results/figures/{fig}.png",
    wildcard_constraints:
        fig="|".join(CFG["figures"]),
    params:
        spec=lambda wc: mcconfig.figure_spec(CFG, wc.fig),
    log:
        "results/logs/figures/{fig}.log",
    script:
        "../scripts/figure.py"
