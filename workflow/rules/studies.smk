# Parameter studies (config `studies:`, membrane_contact.studies): `snakemake --cores 2 studies`,
# not part of `all`. Each study's points go to jobs in content-defined chunks
# (results/studies/{study}/chunks/{chunk}.nc: extending a sweep reruns only the chunks of the
# new points), gathered into one dataset on the grid and drawn. The resolved studies and their
# chunks (STUDIES, STUDY_CHUNKS, study_names) are in common.smk.


rule study_chunk:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/study_chunk.py",
        code=code_of("workflow/scripts/study_chunk.py"),
        compiled=expand("results/grid/numba-{part}.txt", part=["free", "adhesive"]),
    output:
        "results/studies/{study}/chunks/{chunk}.nc",
    wildcard_constraints:
        study=study_names(),
        chunk="[0-9a-f]{16}",
    params:
        # what the chunk computes, not the whole study: extending the sweep changes no chunk's
        # params (the chunk id is a digest of these, the points and the solver settings)
        task=lambda wc: json_arg(mcstudies.task(STUDIES[wc.study])),
        points=lambda wc: json_arg(STUDY_CHUNKS[wc.study][wc.chunk]),
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/studies/{study}/{chunk}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --task {params.task:q} --points {params.points:q}"
        " --solver {params.solver:q} --out {output:q} --log {log:q}"


rule study:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/study_gather.py",
        code=code_of("workflow/scripts/study_gather.py"),
        chunks=lambda wc: expand("results/studies/{study}/chunks/{chunk}.nc", study=wc.study,
                                 chunk=STUDY_CHUNKS[wc.study]),
    output:
        nc="results/studies/{study}.nc",
        pdf="results/studies/{study}.pdf",
        png=report("results/studies/{study}.png", category="Studies",
                   labels={"study": "{study}"}),
    wildcard_constraints:
        study=study_names(),
    params:
        study=lambda wc: json_arg(STUDIES[wc.study]),
    log:
        "results/logs/studies/{study}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --name {wildcards.study} --study {params.study:q}"
        " --chunks {input.chunks:q} --nc {output.nc:q} --pdf {output.pdf:q} --png {output.png:q}"
        " --log {log:q}"


rule studies:
    input:
        expand("results/studies/{study}.{ext}", study=list(STUDIES), ext=["nc", "pdf", "png"]),
