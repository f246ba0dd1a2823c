# Fits of measured data (config `fits:`, membrane_contact.fits): `snakemake --cores 2 fits`, not
# part of `all`. One job per fit: its dataset, the data against the fitted curves, the corner
# plot and a markdown table; `fits` also writes results/fits/summary.md (all tables).
FITS = fit_specs(CFG)


rule fit:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/fit.py",
        code=code_of("workflow/scripts/fit.py"),
        data=lambda wc: CFG["fits"][wc.fit]["data"],
        compiled=expand("results/grid/numba-{part}.txt", part=["free", "adhesive"]),
    output:
        nc="results/fits/{fit}.nc",
        pdf="results/fits/{fit}.pdf",
        png=report("results/fits/{fit}.png", category="Fits", labels={"fit": "{fit}"}),
        corner_pdf="results/fits/{fit}_corner.pdf",
        corner_png="results/fits/{fit}_corner.png",
        md="results/fits/{fit}.md",
    wildcard_constraints:
        fit=names_pattern(FITS),
    params:
        spec=lambda wc: json_arg(CFG["fits"][wc.fit]),
    log:
        "results/logs/fits/{fit}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --name {wildcards.fit} --spec {params.spec:q} --nc {output.nc:q}"
        " --pdf {output.pdf:q} --png {output.png:q} --corner {output.corner_pdf:q}"
        " {output.corner_png:q} --md {output.md:q} --log {log:q}"


rule fits:
    input:
        md=expand("results/fits/{fit}.md", fit=list(FITS)),
        figures=expand("results/fits/{fit}{part}.{ext}", fit=list(FITS), part=["", "_corner"],
                       ext=["pdf", "png"]),
    output:
        "results/fits/summary.md",
    log:
        "results/logs/fits/summary.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "cat {input.md:q} > {output:q} 2> {log:q}"
