# Work-precision benchmark (issue 5): error against time of the fast, paper and collocation
# methods on five fixed states, compile cost, scaling and peak memory. Not part of `rule all`:
#     snakemake -c1 results/benchmarks/work_precision.nc      (about 12 min on 2 cores)
# Runs alone (all cores reserved) so the timings are not disturbed by other jobs.


rule work_precision:
    input:
        code=code_of("benchmarks/work_precision.py"),
        bench="benchmarks/work_precision.py",
    output:
        nc="results/benchmarks/work_precision.nc",
        pdf="results/benchmarks/work_precision.pdf",
        png="results/benchmarks/work_precision.png",
        summary="results/benchmarks/summary.md",
    log:
        "results/logs/benchmarks/work_precision.log",
    threads: workflow.cores
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python benchmarks/work_precision.py results/benchmarks > {log} 2>&1"


# Robustness map (issue 12): outcome (ok / stopped with a physical reason / failed), reason and
# time of every stage (frictionless and adhesive inflation, deflation, peel) over a grid of the
# box (benchmarks/robustness.py). Not part of `rule all`:
#     snakemake -c2 results/benchmarks/robustness.nc      (about 3 min on 2 cores)


rule robustness:
    input:
        code=code_of("benchmarks/robustness.py"),
        bench="benchmarks/robustness.py",
    output:
        nc="results/benchmarks/robustness.nc",
        pdf="results/benchmarks/robustness.pdf",
        png="results/benchmarks/robustness.png",
        summary="results/benchmarks/robustness.md",
    log:
        "results/logs/benchmarks/robustness.log",
    threads: workflow.cores
    conda:
        "../envs/membrane-contact.yaml"
    shell:
        "python benchmarks/robustness.py results/benchmarks --jobs {threads} > {log} 2>&1"
