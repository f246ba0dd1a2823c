# Stage 5: what the users take away. The paper comparison (part of `all`), the results archive
# (target `archive`) and its verification (target `archive_verify`). Nothing here solves.


rule paper_comparison:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/paper_comparison.py",
        code=code_of("workflow/scripts/paper_comparison.py"),
        runs=target_run_dirs(),
    output:
        report("results/paper_comparison.md", caption="../report/paper_comparison.rst",
               category="Paper comparison"),
    log:
        "results/logs/paper_comparison.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --runs {input.runs:q} --out {output:q} --log {log:q}"


rule archive:
    input:
        code=code_of("workflow/scripts/archive.py"),
        runs=target_run_dirs(),
        figures=target_figures(),
        comparison="results/paper_comparison.md",
        validation="results/validation.md",
        table="results/grid/runs.json",
        # every study that was built (results/studies/<name>.nc exists), with its figure; its
        # config is in the archived config and in the dataset's attributes
        studies=lambda wc: [f"results/studies/{n}.{ext}" for n in STUDIES
                            if Path(f"results/studies/{n}.nc").exists()
                            for ext in ("nc", "pdf", "png")],
    output:
        f"results/archive/{ARCHIVE}.tar.gz",
    params:
        config=CFG,  # the resolved configuration (defaults filled), archived as config/config.yaml
    log:
        "results/logs/archive.log",
    conda:
        "../envs/membrane-contact.yaml"
    script:
        "../scripts/archive.py"


rule archive_verify:
    input:
        code=code_of("workflow/scripts/archive_verify.py"),
        archive=f"results/archive/{ARCHIVE}.tar.gz",
    output:
        f"results/archive/{ARCHIVE}.verified.txt",
    log:
        "results/logs/archive_verify.log",
    conda:
        "../envs/membrane-contact.yaml"
    script:
        "../scripts/archive_verify.py"
