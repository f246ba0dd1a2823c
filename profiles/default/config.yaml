# Default profile: Snakemake >= 8 reads profiles/default/ (next to the Snakefile) automatically.
# Command-line options override these; `--workflow-profile none` disables it.
cores: all                  # `snakemake` alone uses every core (`--cores 2` to limit)
scheduler: greedy           # measured faster than the ILP scheduler for this DAG (~60 small jobs)
printshellcmds: true
show-failed-logs: true      # print the log of a failed job (every rule logs to results/logs/)
keep-going: false           # stop at the first failure: later jobs depend on earlier ones
rerun-incomplete: true
latency-wait: 5
