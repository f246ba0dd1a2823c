# Patil, DasGupta & Eriksson (2015), "Contact mechanics of a circular membrane inflated against a
# deformable substrate": every figure, from config/config.yaml. Table of contents only; the stages
# are in workflow/rules/, the work in src/membrane_contact/.
import os
import sys
from pathlib import Path

# run from a source tree without install (the scripts' interpreters inherit PYTHONPATH)
SRC = str(Path(workflow.basedir) / "src")
sys.path.insert(0, SRC)
os.environ.update(PYTHONPATH=os.pathsep.join([SRC, *filter(None, [os.environ.get("PYTHONPATH")])]))
from membrane_contact import config as mcconfig
from membrane_contact import jobserver

# One pre-imported job server per local run (membrane_contact.jobserver, README "Job server"):
# started now, so that its imports overlap the parse and the planning, in the main process
# (Snakemake 9: `workflow.is_main_process`, not a job's own Snakemake) of a run that executes
# (not `-n`: `output_settings.dryrun`; not `--lint`, the one parse without `check_envvars`);
# given to the jobs (MC_JOBSERVER) in onstart once the executor is known to be local (a cluster
# executor gets none). MC_JOBSERVER=0 turns it off.
JOBSERVER = None
if (os.environ.get(jobserver.ENV_VAR) != "0" and workflow.is_main_process
        and not workflow.output_settings.dryrun and getattr(workflow, "check_envvars", False)):
    try:
        JOBSERVER = jobserver.start()
    except OSError as err:  # e.g. a $TMPDIR too long for a socket's path: every job on its own
        print(f"job server not started ({err}); the jobs run without it", file=sys.stderr)
    else:
        import atexit

        atexit.register(jobserver.stop, JOBSERVER)  # a run that never starts (nothing to do)

configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"

# Schema + physics validation, before any rule runs: one line, non-zero exit, nothing written.
try:
    CFG = mcconfig.validate(config, Path(workflow.basedir) / "workflow/schemas/config.schema.yaml")
    mcconfig.runs_for(CFG, list(CFG["figures"]))  # every figure's runs resolve (any can be targeted)
except mcconfig.ConfigError as err:
    print(err, file=sys.stderr)
    sys.exit(1)


include: "workflow/rules/common.smk"
include: "workflow/rules/grid.smk"
include: "workflow/rules/solve.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/products.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/fits.smk"
include: "workflow/rules/validation.smk"


# cheap bookkeeping jobs run on the submitting host under a cluster executor (profiles/slurm)
localrules: all, grid, paper_comparison, archive, archive_verify, fits


onstart:
    # Snakemake's job-rate limiter (--max-jobs-per-timespan, default 100/1s) re-evaluates the
    # scheduling one timespan after every scheduling pass, also after the passes that these
    # re-evaluations and every finished job start: one more chain of passes per finished job,
    # each pass checking the whole DAG, and the last timer holds the process up to 1 s after the
    # last job. A local run starts at most --cores jobs at once, far below the limit: off there
    # (Snakemake's own state for dry runs and --touch), kept for the cluster executors
    # (profiles/slurm). Measured: Snakemake's own CPU in a warm full run 5.0 -> 2.7 s, the
    # single-figure rerun 1.2 s less wall time (benchmarks/README.md, issue 23).
    # (an undocumented attribute of Snakemake 9's scheduler: looked up defensively, so that a
    # Snakemake without it runs with its limiter rather than failing)
    scheduler = getattr(workflow, "scheduler", None)
    if getattr(workflow, "local_exec", False) and hasattr(scheduler, "job_rate_limiter"):
        scheduler.job_rate_limiter = None
    if JOBSERVER is not None and getattr(workflow, "local_exec", False):
        os.environ[jobserver.ENV_VAR] = JOBSERVER.address  # the shell jobs inherit it
    elif JOBSERVER is not None:
        jobserver.stop(JOBSERVER)
        os.environ[jobserver.ENV_VAR] = "0"


onsuccess:
    if JOBSERVER is not None:
        jobserver.stop(JOBSERVER)


onerror:
    if JOBSERVER is not None:
        jobserver.stop(JOBSERVER)


rule all:
    input:
        "results/grid/runs.json",
        target_figures(),
        "results/paper_comparison.md",
        "results/validation.md",
