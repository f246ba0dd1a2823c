"""Command-line adapter (run by a shell rule): one fit -> dataset, figures, markdown table.

    python fit.py --name NAME --spec JSON --nc FILE --pdf FILE --png FILE --corner PDF PNG
        --md FILE --log FILE
"""
import argparse
import json
from pathlib import Path

from membrane_contact import datasets
from membrane_contact.fits.results import markdown
from membrane_contact.fits.steps import fit
from membrane_contact.plotting.fits import corner_figure, fit_figure
from membrane_contact.plotting.style import save
from membrane_contact.workflow_io import logger

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--name", required=True)
ap.add_argument("--spec", required=True, help="the fits.<name> config entry as JSON")
ap.add_argument("--nc", required=True)
ap.add_argument("--pdf", required=True)
ap.add_argument("--png", required=True)
ap.add_argument("--corner", nargs=2, required=True)
ap.add_argument("--md", required=True)
ap.add_argument("--log", required=True)
a = ap.parse_args()
with logger(a.log) as log:
    ds = fit(json.loads(a.spec), a.name, log=log)
    datasets.write(ds, a.nc)
    save(fit_figure(ds), [a.pdf, a.png], log=log)
    save(corner_figure(ds), a.corner, log=log)
    Path(a.md).write_text(markdown(ds))
    log(f"fit {a.name}: {ds.attrs['timing_total_s']} s")
