# Helpers shared by the rules: the code each stage tracks (editing solver code reruns the solves,
# editing plotting code reruns the figures only), which figures have runs at a stage, the archive
# name. No rules here.
import json

import membrane_contact
from membrane_contact.archive import archive_name

PKG = Path(membrane_contact.__file__).parent
SOLVER_MODULES = ["physics", "integrator", "solvers", "paths", "runs", "datasets", "adhesive",
                  "peel", "bisection", "warmup"]
SOLVER_CODE = [str(PKG / f"{m}.py") for m in SOLVER_MODULES]
PLOTTING_CODE = sorted(str(f) for f in (PKG / "plotting").glob("*")
                       if f.suffix in (".py", ".mplstyle"))
ARCHIVE = archive_name()  # membrane-contact-<version>

# The solve and figure jobs are shell jobs running the command-line adapters in workflow/scripts:
# Snakemake 9 starts a fresh Snakemake process (which re-parses this workflow) for every script:
# or run: job, ~1.3 s each measured here, which doubled the full run; a shell job costs only the
# interpreter it starts.
SCRIPTS = str(Path(workflow.basedir) / "workflow" / "scripts")


def json_arg(obj):
    """A rule parameter as canonical JSON (for the command line; stable for rerun detection)."""
    return json.dumps(mcconfig.canonical(obj), sort_keys=True)


def figures_with(stage):
    """Wildcard constraint matching exactly the figures that have runs at ``stage``."""
    figs = mcconfig.figures_with_stage(CFG, stage)
    return "|".join(figs) if figs else "(?!x)x"


def target_run_dirs():
    """The run-dataset directories of the default targets (results/runs/{fig}/{stage})."""
    return [f"results/runs/{fig}/{stage}" for fig in CFG["targets"]
            for stage in mcconfig.figure_stages(CFG, fig)]


def target_figures():
    return expand("results/figures/{fig}.{ext}", fig=CFG["targets"], ext=["pdf", "png"])
