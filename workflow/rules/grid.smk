# Stage 0: the set of runs the target figures need (a record), and the one-time numba compile.
rule grid:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/grid.py",
        code=code_of("workflow/scripts/grid.py"),
    output:
        "results/grid/runs.json",
    params:
        runs=json_arg(mcconfig.runs_for(CFG)),
    log:
        "results/logs/grid.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --runs {params.runs:q} --out {output:q} --log {log:q}"


rule numba_cache:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/numba_cache.py",
        code=code_of("workflow/scripts/numba_cache.py"),
    output:
        "results/grid/numba-{part}.txt",
    wildcard_constraints:
        part="free|adhesive",
    params:
        # the kernel cache lives outside results/ (membrane_contact.jit): pointing the jobs at
        # another cache root recompiles into it once (a source edit reruns through `code`)
        cache_root=os.environ.get("MEMBRANE_CONTACT_CACHE_DIR", "(default)"),
    log:
        "results/logs/numba_cache_{part}.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " {wildcards.part} --out {output:q} --log {log:q}"
