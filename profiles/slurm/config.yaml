# SLURM profile: every solve and figure job is one SLURM job (snakemake-executor-plugin-slurm).
#     pip install -e ".[slurm]"
#     snakemake --workflow-profile profiles/slurm          (login node, inside tmux/screen)
# --workflow-profile (not --profile) so that it replaces profiles/default instead of being
# overridden by it. Needs a file system shared by the login and compute nodes: the workflow
# directory (results/, .snakemake/) and the numba kernel cache ($MEMBRANE_CONTACT_CACHE_DIR).
# README, "Running on a SLURM cluster". Single-node test cluster: scripts/slurm-local up.
executor: slurm
jobs: 50                    # at most 50 jobs queued or running at once
cores: 2                    # workflow.cores, for rules sized by it (work_precision: 2 threads);
                            # does not limit the cluster jobs (`jobs` does)
latency-wait: 60            # shared file systems can show outputs late
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
keep-going: false
# Job states: the plugin asks sacct if it exists, else squeue. A cluster WITHOUT an accounting
# database (sacct exists but cannot answer; the workflow would wait forever) needs
#     --slurm-status-command squeue
# (fine wherever finished jobs stay in squeue for MinJobAge >= 120 s; SLURM's default is 300 s),
# on the command line or in a site profile (`--profile`, or $SNAKEMAKE_PROFILE: scripts/slurm-local
# writes one for its cluster). Not set here: plugin options in this file would make it unreadable
# without the plugin (the dry-run check `-n --profile profiles/slurm --executor local`).
# Small targets: --slurm-init-seconds-before-status-checks 5 (the first check comes after 40 s).
default-resources:
  # Partition and account of your site. Unset: the cluster's default partition (sinfo's `*`),
  # and the plugin guesses the account from your recent jobs (sacct). Set them here, or per run:
  #     --default-resources slurm_partition=<p> slurm_account=<a> runtime=15 mem_mb=2000
  # (a command-line --default-resources replaces this whole list, so repeat the others).
  # slurm_partition: "<partition>"
  # slurm_account: "<account>"
  runtime: 15               # minutes per job (a figure's runs at one stage take seconds to ~1 min)
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  numba_cache:
    runtime: 10             # compiles the kernels once into the shared cache (~15-20 s)
  work_precision:
    runtime: 60
    cpus_per_task: 2
# all, grid, paper_comparison, archive and archive_verify run on the submitting host: the
# Snakefile declares them `localrules` (seconds of bookkeeping, not worth a queue wait).
