# Closed-form limits beside the solver (part of `all`): Hencky's membrane, the small-gap onset,
# the pre-stretched linear membrane, the rigid limit k -> inf and the rigid edge G, a few states
# each (membrane_contact.validation) -> results/validation.md.


rule validation:
    input:
        launcher=LAUNCH,
        adapter=f"{SCRIPTS}/validation.py",
        code=code_of("workflow/scripts/validation.py"),
        compiled=expand("results/grid/numba-{part}.txt", part=["free", "adhesive"]),
    output:
        report("results/validation.md", caption="../report/validation.rst",
               category="Validation"),
    params:
        solver=json_arg(CFG["solver"]),
    log:
        "results/logs/validation.log",
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python {input.launcher:q} {input.adapter:q}"
        " --solver {params.solver:q} --out {output:q} --log {log:q}"
