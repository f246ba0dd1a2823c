# Helpers shared by the rules: the code each job tracks (derived from its script's imports:
# editing solver code reruns the solves, editing plotting code the figures only), which figures
# have runs at a stage, the archive name, the resolved parameter studies and their chunks. No
# rules here.
import json
import os

import membrane_contact
from membrane_contact import sources
from membrane_contact import studies as mcstudies
from membrane_contact.archive import archive_name

PKG = Path(membrane_contact.__file__).parent
ARCHIVE = archive_name()  # membrane-contact-<version>

# The solve, figure, run-table and paper-comparison jobs are shell jobs running the command-line
# adapters in workflow/scripts:
# Snakemake 9 starts a fresh Snakemake process (which re-parses this workflow) for every script:
# or run: job, ~1.3 s each measured here, which doubled the full run; a shell job costs only the
# interpreter it starts.
SCRIPTS = os.path.relpath(Path(workflow.basedir) / "workflow" / "scripts")
# every adapter runs through the launcher: in a process forked from the run's job server
# (membrane_contact.jobserver) when there is one, else in the launcher's own process
LAUNCH = f"{SCRIPTS}/launch.py"


def code_of(*entries):
    """The package source files a job's script imports (transitively, read from its import
    statements by :func:`membrane_contact.sources.closure`), relative to the working directory:
    an edit to any of them reruns the job, an edit to any other module does not, and a moved or
    copied checkout has the same code inputs (plans nothing). A missing script tracks nothing
    (the rule's own input on it reports it missing when the rule is asked for)."""
    scripts = [Path(workflow.basedir) / e for e in entries]
    files = sources.closure(f for f in scripts if f.is_file())
    return sources.relative(files, os.getcwd())



def json_arg(obj):
    """A rule parameter as canonical JSON (for the command line; stable for rerun detection)."""
    return json.dumps(mcconfig.canonical(obj), sort_keys=True)


def target_run_dirs():
    """The run directories of the default targets (results/runs/{fig}, one job each)."""
    return [f"results/runs/{fig}" for fig in CFG["targets"]]


def target_figures():
    return expand("results/figures/{fig}.{ext}", fig=CFG["targets"], ext=["pdf", "png"])


# Parameter studies (config `studies:`, rules in studies.smk): each study resolved against the
# defaults, and its points in content-defined chunks ({chunk id: points}).
try:
    STUDIES = {name: mcstudies.resolve(name, st, CFG["defaults"])
               for name, st in CFG.get("studies", {}).items()}
except mcconfig.ConfigError as err:
    print(err, file=sys.stderr)
    sys.exit(1)
STUDY_CHUNKS = {name: mcstudies.chunks(st, CFG["solver"]) for name, st in STUDIES.items()}


def study_names():
    return "|".join(STUDIES) if STUDIES else "(?!x)x"


def fit_specs(cfg):
    """The checked spec of every `fits:` entry, data files read and checked too: a bad key or a
    bad row stops the workflow here, with one line, before any job runs."""
    from membrane_contact.fits import spec as fitspec
    from membrane_contact.fits.data import DataError

    try:
        specs = {name: fitspec.from_config(name, entry) for name, entry in
                 cfg.get("fits", {}).items()}
        for s in specs.values():
            fitspec.load(s)
    except (fitspec.FitError, DataError) as err:
        print(err, file=sys.stderr)
        sys.exit(1)
    return specs


def names_pattern(names):
    """A wildcard constraint matching exactly ``names`` (nothing if empty)."""
    return "|".join(names) if names else "(?!x)x"
