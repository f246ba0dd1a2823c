"""`snakemake --report` builds after a small run (Fig 7 only), one caption per figure naming the
paper's figure number, the runs and their parameters."""
import pytest
import yaml

from test_workflow import copy_built, smk

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("built_workflow")]


def test_report_builds_with_figure_captions(built_workflow, tmp_path):
    # from the session's complete run: Fig 7 is up to date, the run with targets [fig07] redoes
    # the bookkeeping (the run table, the paper comparison) and solves nothing
    wf = copy_built(built_workflow, tmp_path / "wf")
    (wf / "small.yaml").write_text(yaml.safe_dump({"targets": ["fig07"]}))
    res = smk(wf, "--configfile", "small.yaml")
    assert res.returncode == 0, res.stderr[-3000:]
    assert (wf / "results/paper_comparison.md").is_file()
    res = smk(wf, "--report", "results/report.html", "--configfile", "small.yaml")
    assert res.returncode == 0, res.stderr[-3000:]
    assert "Report created" in res.stderr + res.stdout
    assert "WARNING" not in res.stderr, res.stderr  # captions are valid reStructuredText
    html = (wf / "results/report.html").read_text()
    # the caption of Fig 7: paper figure number, what is plotted, the runs and their parameters
    for text in ("Fig. 7", "reproduced as", "fig07a", "fig07b", "listed pressures p = 0, 1.64, 4.82, 5.95",
                 "path to p = 7", "isotropic zone", "method fast"):
        assert text in html, text
