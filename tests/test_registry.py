"""The study's vocabulary is written once (ergimit/registry.py): every module that names definitions, groups,
outcomes, figures or tables reads them from there; the report captions and docs/method.md's table section
are the registry's, byte for byte; adding a figure or a table is one entry plus its function; every PDF
figure embeds TrueType fonts, never Type 3."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ergimit import registry
from small_pipeline import small_run

ROOT = Path(__file__).resolve().parents[1]


def test_the_report_captions_on_disk_are_the_generated_ones():
    captions = registry.report_captions()
    on_disk = {p.name: p.read_text() for p in (ROOT / "workflow" / "report").glob("*.rst")}
    assert sorted(on_disk) == sorted(captions), "run python -m ergimit.registry --write-report-captions"
    for name, text in captions.items():
        assert on_disk[name] == text, f"{name}: run python -m ergimit.registry --write-report-captions"
    # every caption a rule names exists, and every figure and table of the pipeline has its caption in a rule
    rules = "\n".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    named = set(re.findall(r'caption\("([\w]+)"\)', rules))
    assert named and all(f"{n}.rst" in captions for n in named), named - {c[:-4] for c in captions}
    assert {f"table_{t}" for t in registry.TABLES} <= named
    assert {f.key for f in registry.FIGURES.values() if f.section != "calibration"} <= named | {"fig2", "fig3", "fig4"}
    assert "calibration" in named and not re.search(r'caption="', rules)   # every caption through caption()


def test_docs_method_table_section_is_the_generated_one():
    assert registry.method_section() == registry.method_tables(), \
        "run python -m ergimit.registry --write-method-tables"


def test_every_module_takes_its_names_from_the_registry():
    from ergimit.arm import plan
    from ergimit.commands import learn_subject
    from ergimit.reports import html
    from ergimit.stats import paired
    from ergimit.study import results, select
    from ergimit.study import sweep

    assert tuple(select.SUBJECT_DEFINITIONS) == registry.DEFINITION_NAMES == plan.DEFINITIONS
    assert select.EXPERT_DEFINITIONS == {"expert": ("positive",)} and select.EXPERT == registry.EXPERT
    assert paired.GROUPS == registry.GROUPS and tuple(paired.OUTCOMES) == tuple(registry.OUTCOMES)
    assert sweep.GROUPS == registry.COMPARED and html.GROUPS == registry.SHOWN
    assert results.METRICS_COLUMNS == tuple(registry.METRICS) and results.DEFINITION_SOURCES == registry.ALL_DEFINITIONS
    assert paired.VALUE_COLUMNS == ("subject", "outcome", *registry.GROUPS)
    import argparse

    p = argparse.ArgumentParser()
    learn_subject.add_arguments(p)
    choices = next(a.choices for a in p._actions if a.dest == "definitions")
    assert tuple(choices) == registry.ALL_DEFINITIONS
    with pytest.raises(SystemExit):
        p.parse_args(["sel.csv", "--out-dir", "x", "--definitions", "posnge"])
    # the table docs the reports read are the registry's tables
    from ergimit.stats_docs import table_docs

    assert {n: d[2] for n, d in table_docs().items()} == {n: t.columns for n, t in registry.TABLES.items()}


def _example_figure(values: pd.DataFrame):
    """A figure added at run time: one panel of the demos' success times."""
    from ergimit.figures.style import use_style

    plt = use_style()
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot(values["demos"].to_numpy(float), "o")
    ax.set_ylabel(r"success time $t_s$ (s)")
    return fig


def test_a_figure_and_a_table_added_at_run_time_are_one_entry_each(tmp_path, monkeypatch):
    from ergimit.figures.style import savefig
    from ergimit.reports.html import csv_table, index_page
    from ergimit.study.select import Selection

    monkeypatch.setattr(registry, "FIGURES", dict(registry.FIGURES))
    monkeypatch.setattr(registry, "TABLES", dict(registry.TABLES))
    entry = registry.register_figure(registry.Figure(
        "demo_spread", "figures/demo_spread", f"{__name__}:_example_figure", "Spread of the demos",
        "Each subject's mean success time over its positive demonstrations.", order=0))
    table = registry.register_table(registry.Table(
        "demo_spread", "Spread of the demos", "the rule `demo_spread`", "One row a subject: the mean of its demos.",
        {"subject": "subject id", "demos": "mean success time of the positive demos (s)"}))
    values = pd.DataFrame({"subject": ["S01", "S02"], "outcome": "success_time_s", "demos": [2.5, 4.0]})
    png, pdf = savefig(entry.function()(values), tmp_path / Path(entry.file).name)
    csv = tmp_path / "stats" / f"{table.name}.csv"
    csv.parent.mkdir()
    values[list(table.columns)].to_csv(csv, index=False)

    page = index_page("t", [Selection("S01"), Selection("S02")], values, {png.stem: png}, "summary", [csv], "")
    assert '<h3 id="demo_spread">Spread of the demos</h3>' in page and "over its positive demonstrations" in page
    assert page.index('id="demo_spread"') < page.index('id="statistics"')      # order 0: first of the figures
    assert "One row a subject: the mean of its demos." in csv_table(csv) and "mean success time of the positive demos" \
        in csv_table(csv)
    captions = registry.report_captions()
    assert captions["demo_spread.rst"].startswith("Spread of the demos. Each subject's")
    assert captions["table_demo_spread.rst"].startswith("Spread of the demos (demo_spread.csv).")
    assert "### `demo_spread.csv`: Spread of the demos\n\nWritten by the rule `demo_spread`." in registry.method_tables()
    assert b"/Type3" not in pdf.read_bytes()


def pdf_fonts(path: Path) -> list[str]:
    """The font types a PDF embeds: pdffonts' type column where poppler-utils is installed (.ci/setup.sh installs
    it), else the /Subtype of the PDF's font objects (Type3, TrueType, CIDFontType2, ...)."""
    if shutil.which("pdffonts"):
        lines = subprocess.run(["pdffonts", str(path)], capture_output=True, text=True, check=True).stdout.splitlines()
        kind = re.compile(r"\s(Type 3|Type 1C|Type 1|CID TrueType \(OT\)|CID TrueType|TrueType \(OT\)|TrueType|"
                          r"CID Type 0C|CID Type 0)\s")
        return [m.group(1) if (m := kind.search(line)) else line for line in lines[2:] if line.strip()]
    return [m.decode() for m in re.findall(rb"/Subtype\s*/(Type3|TrueType|Type1|CIDFontType2|CIDFontType0)",
                                           path.read_bytes())]


def _no_type3(fonts: list[str]) -> bool:
    return bool(fonts) and not [f for f in fonts if f in ("Type 3", "Type3")]


def test_pdf_figures_embed_truetype_fonts_not_type3(tmp_path):
    """A figure with text and mathtext (the definitions' labels are mathtext) in the one style."""
    from ergimit.figures.style import savefig, use_style

    plt = use_style()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0], label=r"$\sum_k \phi_k F_k$")
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_title("θ̇ and text")
    ax.legend()
    _, pdf = savefig(fig, tmp_path / "fonts")
    fonts = pdf_fonts(pdf)
    assert _no_type3(fonts) and any("TrueType" in f or "CIDFontType2" in f for f in fonts), fonts


def test_the_small_run_has_a_truetype_pdf_for_every_figure(tmp_path_factory):
    results = small_run(tmp_path_factory) / "results"
    subjects = [p.stem for p in (results / "selection").iterdir() if p.is_dir()]
    for f in registry.FIGURES.values():
        if f.part == "arm" or f.section == "sweep":      # the arm's and the sweep's are not of the cart-pole run
            continue
        files = [f.file.replace("{subject}", s) for s in subjects] if "{subject}" in f.file else [f.file]
        for name in files:
            pdf = results / f"{name}.pdf"
            assert pdf.exists() and (results / f"{name}.png").exists(), name
            assert _no_type3(pdf_fonts(pdf)), (name, pdf_fonts(pdf))


def test_metrics_csv_holds_the_stays_the_pages_show(tmp_path_factory):
    from ergimit.evaluation import stays
    from ergimit.study.format import read_study_file
    from ergimit.study.results import read_metrics
    from ergimit.study.select import demo_paths, study_success
    from ergimit.trajectories import read_trajectory
    results = small_run(tmp_path_factory) / "results"
    metrics = read_metrics(results / "metrics.csv")
    runs = pd.read_csv(results / "stats" / "runs.csv")
    rows = metrics[metrics["source"].isin(registry.DEFINITION_NAMES)].astype({"item": int})
    both = rows.merge(runs, left_on=["subject", "source", "item"], right_on=["subject", "definition", "seed"])
    assert len(both) == len(runs[runs["subject"] != "expert"]) > 0
    for c in ("first_entry_s", "longest_stay_s"):      # the stats' own recomputation from the trajectories agrees
        assert np.allclose(both[f"{c}_x"], both[f"{c}_y"], equal_nan=True, rtol=0, atol=0), c
    assert np.array_equal(both["success_time_s"], both["time_inside_s"])
    demo = metrics[metrics["source"] == "demo_pos"].iloc[0]
    table = results / "selection" / demo["subject"] / "selection.csv"
    path = next(p for p in demo_paths(table, "positive") if p.stem == demo["item"])
    s = stays(read_trajectory(path), *study_success(read_study_file(results / "raw" / "simulated")), gap=0.2)
    assert (s["longest_stay_s"], s["time_inside_s"]) == (demo["longest_stay_s"], demo["success_time_s"])
