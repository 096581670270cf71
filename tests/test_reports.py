"""The HTML reports as a reader sees them: each page of the small run laid out by headless Chromium at laptop
width (1280 px) loads every figure, links only to what exists, fits every table on the screen, and names
whose participants the study has; the summary's verdict rules; screenshots for the documentation."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ergimit.evaluation import stays, success_intervals
from ergimit.reports.html import banner, format_column, number, subject_page
from ergimit.reports.summary import PAPER_CLAIMS, arm_failures
from ergimit.study.select import Attempt, Selection
from ergimit.trajectories import Trajectory

import browser
from small_pipeline import small_run

INTERNAL = ("What the issue asks", "ergimit/", "method.md", "issue", "/work/", "shared/")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return small_run(tmp_path_factory) / "results" / "report"


@pytest.fixture(scope="module")
def layouts(report, tmp_path_factory):
    """Every page's layout at 1280 px, measured once."""
    if browser.CHROMIUM is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium; .ci/setup.sh does it)")
    work = tmp_path_factory.mktemp("chromium")
    return {p.name: browser.measure(p, work) for p in sorted(report.glob("*.html"))}


def test_every_page_loads_its_figures_and_links_only_what_exists(report, layouts):
    assert "index.html" in layouts and len(layouts) >= 3
    for name, m in layouts.items():
        # index: Figs. 4, 2, 3, the baselines', 5, 6 and the 3 calibration figures; a subject: demos and definitions
        assert (m["images"], m["broken"]) == ((9, 0) if name == "index.html" else (2, 0)), name
        assert m["missing_anchors"] == [], name
        for href in m["anchors"]:
            if not href.startswith("#"):
                assert (report / href.split("#")[0]).exists(), f"{name}: broken link {href}"


def test_every_table_and_the_verdict_column_fit_at_1280_px(layouts):
    for name, m in layouts.items():
        assert m["view"] == browser.WIDTH and m["page_scroll"] <= m["view"], f"{name} scrolls sideways"
        for t in m["tables"]:
            assert t["scroll"] <= t["parent"] + 1 and t["right"] <= m["view"], name
            for th in t["heads"]:
                assert 0 <= th["left"] and th["right"] <= m["view"] and th["width"] > 20, (name, th)
    verdicts = [t for t in layouts["index.html"]["tables"] if t["heads"] and t["heads"][-1]["text"] == "verdict"]
    assert len(verdicts) == 1 and len(verdicts[0]["heads"]) == 10


def test_the_banner_names_the_participants_source(layouts):
    for name, m in layouts.items():
        assert "participants are simulated" in m["banner"] and "targets met" in m["banner"], name
    own = banner("lab-2021", "recorded", None)
    assert "own recorded participants" in own and "simulated" not in own


def test_pages_are_self_contained_link_every_subject_and_say_nothing_internal(report):
    index = (report / "index.html").read_text()
    assert "<pre>" not in index and "<table>" in index and "Calibration of the simulated participants" in index
    pages = sorted(report.glob("*.html"))
    subjects = [p.stem for p in pages if p.name != "index.html"]
    for page in pages:
        text = page.read_text()
        assert "<script" not in text and 'src="data:image/png;base64,' in text
        assert not re.search(r'src="(?!data:)', text)           # nothing fetched from elsewhere
        words = re.sub(r'src="data:[^"]*"', "", text)
        assert not [w for w in INTERNAL if w in words], page.name
        if page.name != "index.html":
            assert f'href="{page.name}"' in index and 'href="index.html"' in text
            assert "longest stay" in text and "first entry" in text
    # previous / next links follow the page order
    first, second = sorted(subjects)[:2]
    assert f'href="{second}.html" rel="next"' in (report / f"{first}.html").read_text()


def test_screenshots_of_the_index_and_a_subject_page(report, tmp_path):
    if browser.CHROMIUM is None:
        pytest.skip("chromium is not installed")
    from PIL import Image

    for shot in browser.screenshots(report, tmp_path / "img", tmp_path):
        with Image.open(shot) as im:
            assert im.size[0] == browser.WIDTH
            assert len(np.unique(np.asarray(im.convert("L").resize((64, 64))))) > 20   # figures and tables, not blank


def test_snakemake_report_has_the_summary_the_tables_and_every_figure(report, tmp_path):
    import zipfile

    from small_pipeline import small_args, snakemake

    work = report.parents[1]
    out = snakemake(work, *small_args(work), "--report", str(tmp_path / "report.zip"))
    assert out.returncode == 0, out.stderr[-3000:]
    archive = zipfile.ZipFile(tmp_path / "report.zip")
    members = set(archive.namelist())
    names = {Path(n).name for n in members}
    for name in ("summary.md", "index.html", "comparisons.csv", "subjects.csv", "fig2.png", "fig3.png", "fig4.png",
                 "fig5.png", "fig6.png", "calibration_population.png", "calibration_learning.png",
                 "calibration_skilled.png", "S01_demos.png", "expert_definitions.png", "S01.html", "expert.html",
                 "runs.csv", "arm_tests.csv"):
        assert name in names, name
    # every link of the study's pages resolves inside the zip (the report folder is bundled whole)
    pages = [n for n in members if n.endswith(".html") and Path(n).name != "report.html"]
    assert len(pages) == len(list(report.glob("*.html"))) >= 3
    for page in pages:
        for href in re.findall(r'href="([^"#]+)', archive.read(page).decode()):
            target = str(Path(os.path.normpath(Path(page).parent / href)))
            assert target in members, f"{page}: {href} is not in the zip"
    # each table has its own caption, naming the table (not every output of its rule)
    rendered = archive.read(next(n for n in members if n.endswith("report.html"))).decode()
    assert "Statistics table" not in rendered and "Paired comparisons (the paper" in rendered


def _traj(inside: list[int], dt: float = 0.05) -> Trajectory:
    t = np.arange(len(inside) + 1) * dt
    theta = np.r_[np.where(np.array(inside) > 0, 0.0, np.pi), np.pi]
    return Trajectory(t, np.c_[theta, np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)], np.zeros((len(t), 1)))


def test_stays_merge_gaps_shorter_than_the_tolerance():
    traj = _traj([0] * 4 + [1] * 20 + [0] * 2 + [1] * 10 + [0] * 10 + [1] * 4)
    assert len(success_intervals(traj)) == 3
    merged = success_intervals(traj, gap=0.2)
    assert [(round(a, 2), round(b, 2)) for a, b in merged] == [(0.2, 1.8), (2.3, 2.5)]
    s = stays(traj, gap=0.2)
    assert s["first_entry_s"] == pytest.approx(0.2) and s["longest_stay_s"] == pytest.approx(1.6)
    assert s["time_inside_s"] == pytest.approx(1.7)
    assert np.isnan(stays(_traj([0] * 5))["first_entry_s"])


def test_unmet_arm_claims_are_listed_with_their_numbers_and_cause():
    text = ("### The paper's claims, and what came out\n\n- posneg cleaning, median score >= 0.9: **not met** "
            "(median score 0.40).\n- reaching, no contact: **met** (0/2).\n\nWhy posneg cleaning falls short. "
            "The bowl is in the middle.\n\n### Later\n")
    (title, v, why), = arm_failures(text)
    assert "cleaning" in title and v == "does not reproduce"
    assert why == ["the numbers: median score 0.40.", "likely cause: The bowl is in the middle."]


def test_arm_claims_partly_met_are_listed_as_partly():
    text = ("### The paper's claims, and what came out\n\n- posneg cleaning, no contact and median score >= 0.9: "
            "**partly met** (0/10 with contact, median score 0.83).\n\nWhy posneg cleaning falls short. "
            "None of its 10 runs scored 0: the shortfall is coverage.\n")
    (title, v, why), = arm_failures(text)
    assert v == "partly" and why[0] == "the numbers: 0/10 with contact, median score 0.83."


def test_the_cleaning_note_is_not_the_cause_of_the_comparisons_between_definitions():
    text = ("### The paper's claims, and what came out\n\n- posneg cleaning, median score >= 0.9: **partly met** "
            "(median score 0.83).\n- cleaning, posneg significantly outperforms posonly and negonly: **not testable** "
            "(p = 0.25).\n\nWhy posneg cleaning falls short. The shortfall is coverage.\n")
    (t1, v1, why1), (t2, v2, why2) = arm_failures(text)
    assert v1 == "partly" and why1[-1] == "likely cause: The shortfall is coverage."
    assert v2 == "not testable" and why2 == ["the numbers: p = 0.25."]


def test_arm_verdict_of_a_two_part_claim():
    from ergimit.arm.summary import _verdict

    assert [_verdict(True, True), _verdict(True, False), _verdict(False, True)] == ["met", "partly met", "not met"]


def test_a_subject_page_shows_its_shortfall(tmp_path):
    png = tmp_path / "f.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n")
    sel = Selection("S05", positives=[Attempt(3, a, 2.0 + a, 30.0) for a in (1, 2, 3)],
                    rules={"positive": "best_of_set_3"},
                    notes={"negative": "only 1 unsuccessful attempts in set 1 (3 needed): no negative demonstrations"})
    metrics = [{"subject": "S05", "source": "demo_pos", "item": "s3a1", "success_time_s": 3.0, "ergodic_metric": 0.004,
                "first_entry_s": 0.5, "longest_stay_s": 2.0},
               {"subject": "S05", "source": "posonly", "item": "0", "success_time_s": 4.5, "ergodic_metric": 0.003,
                "first_entry_s": 1.25, "longest_stay_s": 4.0}]
    page = subject_page(sel, metrics, [png, png], neighbours=("S04", None))
    assert page == subject_page(sel, metrics, [png, png], neighbours=("S04", None))
    assert page.count('class="note"') == 2                          # negonly and posneg skipped
    assert "negonly skipped</b>: only 1 unsuccessful attempts in set 1" in page
    assert "<td>1.25</td><td>4</td><td>4.5</td>" in page
    assert 'href="S04.html" rel="prev"' in page and 'rel="next"' not in page


def test_metric_rows_read_as_the_metrics_frame(tmp_path):
    from ergimit.errors import InputError
    from ergimit.study.results import read_metric_rows, read_metrics, write_metrics

    path = tmp_path / "metrics.csv"
    write_metrics(path, [("S01", "demo_pos", "s3a1", 2.5, 1 / 3, 0.25, 2.0), ("S01", "posonly", "0", 0.0, 0.1,
                                                                           float("nan"), 0.0),
                         ("S02", "posneg", "1", 7.0, 2e-5, 1.5, 6.5)])
    rows, records = read_metric_rows(path), read_metrics(path).to_dict("records")
    assert ",0.0,0.1,,0.0\n" in path.read_text()                  # never entered: an empty first entry
    assert np.isnan(rows[1]["first_entry_s"]) and np.isnan(records[1]["first_entry_s"])
    rows[1]["first_entry_s"] = records[1]["first_entry_s"] = None
    assert rows == records and rows[0]["ergodic_metric"] == 1 / 3 and rows[2]["longest_stay_s"] == 6.5
    assert read_metric_rows(path, "S02") == [records[2]]
    path.write_text(path.read_text().replace("posneg", "posnge"))
    with pytest.raises(InputError, match=r"row 4, column 'source': 'posnge' is not one of"):
        read_metric_rows(path)


def test_numbers_in_tables():
    assert number(float("nan")) == "–" and number(None) == "–"
    assert number(0.000123) == "1.23e-04" and number(12.3456) == "12.3" and number(3) == "3"
    # one notation a column: 0.00161 is not shown beside 5.32e-04
    assert format_column([0.00161, 0.000532, 0.0, None, 2]) == ["1.61e-03", "5.32e-04", "0.00e+00", "–", "2"]
    assert format_column([0.00161, 12.5, "n/a"]) == ["0.00161", "12.5", "n/a"]


def test_the_likely_cause_is_argued_from_the_numbers():
    from ergimit.reports.summary import causes

    rng = np.random.default_rng(3)
    subjects = [f"S{i:02d}" for i in range(1, 25)]
    demos = np.linspace(1.0, 25.0, 24)                        # demos' success times, spread like the study's
    metric_demos = 0.003 - 1e-4 * demos
    metric_posonly = metric_demos + 1e-5 * demos + rng.normal(0, 1e-6, 24)   # worse where the demos are best
    values = pd.concat([
        pd.DataFrame({"subject": subjects, "outcome": "success_time_s", "demos": demos, "posonly": demos}),
        pd.DataFrame({"subject": subjects, "outcome": "ergodic_metric", "demos": metric_demos,
                      "posonly": metric_posonly})])
    row = pd.Series({"cohen_dz": 0.54, "mean_diff": float(np.mean(metric_posonly - metric_demos)), "p_holm": 0.03})
    metric = next(c for c in PAPER_CLAIMS if (c.comparison, c.outcome, c.kind) ==
                  ("posonly_vs_demos", "ergodic_metric", "direction"))
    out = causes(metric, row, values, subjects)
    assert "is better in 0 of 24 subjects" in out[0]
    assert out[-1].startswith("likely cause: posonly loses most where demos is best (rho = -1.00)")
    few = causes(metric, row, values, subjects[:5])
    assert few[-1].startswith("likely cause: only 5 subjects")


def test_pages_figures_and_the_snakefile_import_neither_pandas_nor_numba():
    import subprocess
    import sys

    code = ("import sys\n"
            "from ergimit.commands.report_index import participants\n"
            "from ergimit.evaluation import stays\n"
            "from ergimit.figures.cartpole import definitions_figure, demos_figure\n"
            "from ergimit.reports.html import banner, subject_page\n"
            "from ergimit.study.format import read_study_file, read_table, subject_ids\n"
            "from ergimit.study.results import load_reconstructions, read_metric_rows, subject_panels\n"
            "from ergimit.study.select import EXPERT, demo_paths, read_selection, study_success\n"
            "print(sorted(m for m in ('pandas', 'numba', 'matplotlib', 'scipy') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_study_file_reads_the_protocol_without_the_trials(tmp_path):
    from ergimit.errors import InputError
    from ergimit.study.format import DEFAULT_PROTOCOL, read_study_file, write_study_yaml
    from ergimit.study.select import study_success
    from ergimit.systems import load_plant

    protocol = {**DEFAULT_PROTOCOL, "success": {"theta": 0.3, "theta_dot": 0.5}}
    write_study_yaml(tmp_path, "lab", load_plant().to_dict(), protocol)
    study = read_study_file(tmp_path)                      # no participants.csv, no trials/
    assert study.name == "lab" and study_success(study) == (0.3, 0.5) and study.plant == load_plant()
    (tmp_path / "study.yaml").write_text("name: [lab\n")
    with pytest.raises(InputError, match=r"study.yaml: not valid YAML at line"):
        read_study_file(tmp_path)
