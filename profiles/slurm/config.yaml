# SLURM profile, for sweeps beyond one machine:
#     pip install snakemake-executor-plugin-slurm
#     snakemake --profile profiles/slurm            (from a login node, inside tmux/screen)
# Needs a file system shared by the login and compute nodes (the repository, results/ and the
# numba cache in src/membrane_contact/__pycache__). Set the partition/account for your site.
executor: slurm
jobs: 50                    # at most 50 jobs queued or running at once
latency-wait: 60            # shared file systems can show outputs late
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
keep-going: false
default-resources:
  slurm_partition: "main"   # <- your partition
  # slurm_account: "myproject"
  runtime: 15               # minutes per job (a figure's runs at one stage take seconds to ~1 min)
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  numba_cache:
    runtime: 10             # compiles the kernels once into the shared cache (~15-20 s)
  work_precision:
    runtime: 60
    cpus_per_task: 2
