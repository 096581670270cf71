"""The study pipeline end to end on config/small.yaml: the results contract, a second run is a no-op,
deterministic and restartable outputs, a subject short of demos, a bad study, a bad config, lint, report."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pandas as pd
import pytest
import yaml

from ergimit.study.format import read_study, write_participants, write_trials
from ergimit.baselines import BASELINE_SOURCES
from ergimit.study.results import METRICS_COLUMNS, SOURCES
from ergimit.stats import COMPARISON_COLUMNS

from small_pipeline import ROOT, SMALL, small_args, small_run, snakemake

CONFIG = yaml.safe_load(SMALL.read_text())
SEEDS = CONFIG["reconstruction"]["seeds"]
REPLICATE = CONFIG["reconstruction"]["replicate_seeds"]
TABLES = ("metrics.csv", "stats/comparisons.csv", "stats/subjects.csv", "stats/noninferiority.csv", "stats/bootstrap.csv",
          "stats/mixed_model.csv", "stats/power.csv", "stats/attempts.csv", "stats/learning.csv", "stats/runs.csv",
          "stats/densities.csv", "replicate/metrics.csv", "stats/replicate/comparisons.csv",
          "stats/replicate/noninferiority.csv", "stats/replicate/runs.csv", "summary.md")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return small_run(tmp_path_factory)


@pytest.fixture(scope="module")
def results(work):
    return work / "results"


def subjects_of(results: Path) -> list[str]:
    return sorted(p.name for p in (results / "selection").iterdir() if p.is_dir())


def test_results_contract(results):
    metrics = pd.read_csv(results / "metrics.csv", dtype={"item": str})
    assert tuple(metrics.columns) == METRICS_COLUMNS
    assert set(metrics["source"]) <= set(SOURCES)
    n = CONFIG["simulation"]["subjects"]
    study = [f"S{i:02d}" for i in range(1, n + 1)]
    assert subjects_of(results) == study + ["expert"]
    assert set(metrics["subject"]) == set(study) | {"expert"}
    expert = metrics[metrics["subject"] == "expert"]
    assert sorted(expert.loc[expert["source"] == "expert", "item"]) == [str(s) for s in SEEDS]
    for subject, rows in metrics.groupby("subject"):
        folder = results / "reconstructions" / subject
        for source, items in rows.groupby("source")["item"]:
            if source.startswith("demo_"):
                assert all(i.startswith("s") and "a" in i for i in items)
                continue
            assert sorted(items) == sorted(str(s) for s in SEEDS)   # every seed of every definition and baseline
            runs = results / "baselines" / subject / "runs" if source in BASELINE_SOURCES else folder
            for seed in SEEDS:
                path = runs / f"{source}_{seed}.csv"
                assert path.read_text().startswith("t,theta,theta_dot,x,x_dot,u\n")
    first = pd.read_csv(results / "reconstructions" / "expert" / f"expert_{SEEDS[0]}.csv")
    assert first["t"].iloc[-1] == pytest.approx(CONFIG["reconstruction"]["duration"])
    assert first["theta"].iloc[0] == pytest.approx(3.141592653589793, abs=0.01)  # the (seeded) hanging start
    assert metrics[["success_time_s", "ergodic_metric"]].notna().all().all()
    assert (metrics["success_time_s"] >= 0).all() and (metrics["ergodic_metric"] > 0).all()

    comparisons = pd.read_csv(results / "stats" / "comparisons.csv", keep_default_na=False)
    assert tuple(comparisons.columns) == COMPARISON_COLUMNS
    assert len(comparisons) == 8 and set(comparisons["outcome"]) == {"success_time_s", "ergodic_metric"}
    assert (comparisons["n_subjects"] == n).all()
    for name in ("fig2", "fig3", "fig4"):
        assert (results / "figures" / f"{name}.png").stat().st_size > 10_000
        assert (results / "figures" / f"{name}.pdf").read_bytes().startswith(b"%PDF")
    for subject in study + ["expert"]:
        assert (results / "report" / f"{subject}.html").is_file()
    assert (comparisons["family"] == "paper").sum() == 6
    summary = (results / "summary.md").read_text()
    assert "posneg > demos" in summary and "5.7e-10" in summary and "expert definition (3 expert demos)" in summary
    assert "posneg ≥ expert demos" in summary and "negonly alone can succeed, a held inversion" in summary
    assert f"seeds {', '.join(map(str, REPLICATE))}" in summary
    # the replicate: the same definitions from other perturbed starts, evaluated like the study
    replicate = pd.read_csv(results / "replicate" / "metrics.csv", dtype={"item": str})
    demos = metrics["source"].str.startswith("demo_")
    assert replicate[replicate["source"].str.startswith("demo_")].reset_index(drop=True).equals(
        metrics[demos].reset_index(drop=True))
    assert set(replicate.loc[~replicate["source"].str.startswith("demo_"), "item"]) == {str(s) for s in REPLICATE}
    runs = pd.read_csv(results / "stats" / "runs.csv")   # one row a reconstruction (the baselines' runs are not)
    reconstructions = ~demos & ~metrics["source"].isin(BASELINE_SOURCES)
    assert len(runs) == reconstructions.sum() and set(runs["seed"]) == set(SEEDS)
    assert set(pd.read_csv(results / "stats" / "replicate" / "runs.csv")["seed"]) == set(REPLICATE)


def test_a_second_run_has_nothing_to_do(work):
    out = snakemake(work, *small_args(work), "-n")
    assert out.returncode == 0, out.stderr
    assert "Nothing to be done" in out.stdout + out.stderr


def test_lint_is_clean(tmp_path):
    out = snakemake(tmp_path, "--lint", "--configfile", str(SMALL), "--config", f"results_dir={tmp_path}")
    assert out.returncode == 0, out.stdout + out.stderr


def test_snakemake_report_has_every_figure(work, results, tmp_path):
    report = tmp_path / "report.zip"
    out = snakemake(work, *small_args(work), "--report", str(report))
    assert out.returncode == 0, out.stderr[-3000:]
    names = zipfile.ZipFile(report).namelist()
    for fig in ("fig2.png", "fig3.png", "fig4.png", "S01_demos.png", "expert_definitions.png"):
        assert any(n.endswith(fig) for n in names), fig


def _cartpole_tables(sums: dict) -> dict:
    """The published checksums of the cart-pole tables (the session's small run leaves the arm out)."""
    return {rel: digest for rel, digest in sums.items() if not rel.startswith("arm/")}


def test_tables_match_the_published_checksums_of_the_small_run(results):
    """The tables of this fresh run are byte for byte those of the run whose checksums the package
    publishes (ergimit/data/checksums/small.sha256): the same numbers on any machine that runs CI."""
    from ergimit.study.checksums import compare, published

    expected = _cartpole_tables(published("small"))
    assert "metrics.csv" in expected and "stats/comparisons.csv" in expected
    problems = compare(results, expected)
    problems = [p for p in problems if not (p.kind == "extra" and p.table.startswith("arm/"))]
    assert not problems, "\n".join(p.sentence(results, "small") for p in problems)


def test_verify_names_the_table_of_a_changed_reconstruction(results, tmp_path):
    """`verify` passes on this run and fails, naming metrics.csv, once one reconstruction's row changes."""
    from ergimit.study.checksums import format_checksums, table_checksums

    sums = tmp_path / "published.sha256"
    sums.write_text(format_checksums(table_checksums(results)))
    ok = subprocess.run([sys.executable, "-m", "ergimit", "verify", str(results), "--checksums", str(sums)],
                        cwd=ROOT, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "byte-identical" in ok.stdout
    changed = tmp_path / "changed"
    shutil.copytree(results, changed, ignore=shutil.ignore_patterns("raw", "reconstructions", "figures", "report"))
    lines = (changed / "metrics.csv").read_text().splitlines(keepends=True)
    row = next(i for i, line in enumerate(lines) if ",posneg," in line)
    cells = lines[row].rstrip("\n").split(",")
    cells[-1] = repr(float(cells[-1]) * 1.000001)      # one reconstruction's ergodic metric, a millionth off
    lines[row] = ",".join(cells) + "\n"
    (changed / "metrics.csv").write_text("".join(lines))
    bad = subprocess.run([sys.executable, "-m", "ergimit", "verify", str(changed), "--checksums", str(sums)],
                         cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 1
    assert f"{changed / 'metrics.csv'}: differs from the published" in bad.stderr
    assert "1 of" in bad.stderr.splitlines()[-1]


@pytest.mark.mutates_small_run
def test_rerun_of_removed_outputs_gives_the_same_bytes(work, results):
    """Outputs removed (as after a crash) are rebuilt byte for byte: selection, reconstructions, baselines (policy
    files retrained with the same seeds, their runs), tables, figures. One subject's folders are removed (the
    rules are the same for every subject), and the session's run is rebuilt in place (it holds the run alone)."""
    keep = {p: (results / p).read_bytes() for p in TABLES + ("figures/fig4.png", "figures/fig4.pdf",
                                                            "reconstructions/S01/posneg_0.csv",
                                                            "baselines/S01/policies/bc_0.json",
                                                            "baselines/S01/policies/bc-neg_1.json",
                                                            "baselines/S01/runs/bc-knn_0.csv",
                                                            "selection/S01/selection.csv")}
    for p in ("metrics.csv", "stats", "figures/fig4.png", "reconstructions/S01", "baselines/S01", "selection/S01"):
        target = results / p
        shutil.rmtree(target) if target.is_dir() else target.unlink()
    out = snakemake(work, *small_args(work))
    assert out.returncode == 0, out.stderr[-3000:]
    for p, data in keep.items():
        assert (results / p).read_bytes() == data, f"{p} differs after the rerun"


def study_copy(results: Path, dest: Path, subjects=None, drop=None) -> Path:
    """A copy of the small run's simulated study with only `subjects` (default all), and without the rows
    of the first of them that match drop(frame)."""
    shutil.copytree(results / "raw" / "simulated", dest)
    study = read_study(dest)
    if subjects is not None:
        for s in set(study.subjects) - set(subjects):
            study.trial_files[s].unlink()
        write_participants(dest, study.participants[study.participants["subject"].isin(subjects)])
    if drop is not None:
        frame = study.trials(subjects[0])
        write_trials(study.trial_files[subjects[0]], frame[~drop(frame)].reset_index(drop=True))
    return dest


def test_a_subject_without_negatives_gets_a_note_and_is_counted(results, tmp_path):
    # S02 without its set 1 (no negatives: no negonly, no posneg) beside S03 as it was; one seed and short
    # reconstructions (what is checked is which definitions, baselines and pairs exist, not their outcomes)
    study = study_copy(results, tmp_path / "study", ["S02", "S03"], lambda f: f["set"] == 1)
    work = tmp_path / "work"
    r = work / "results"
    seeds = [0]
    out = snakemake(work, *small_args(work, f"raw_dir={study}", f"expert_dir={results / 'raw' / 'expert'}",
                                      f"reconstruction={{duration: 5.0, seeds: {seeds}}}",
                                      targets=[r / "stats" / "comparisons.csv", r / "metrics.csv",
                                               *(r / "figures" / "subjects" / f"S02_{k}.png" for k in ("demos", "definitions"))]))
    assert out.returncode == 0, out.stderr[-3000:]
    rows = list(csv.DictReader((r / "selection" / "S02" / "selection.csv").open()))
    note = [row["note"] for row in rows if row["role"] == "negative"]
    assert note == ["only 0 unsuccessful attempts in set 1 (3 needed): no negative demonstrations"]
    assert sorted(p.name for p in (r / "definitions" / "S02").glob("*.json")) == ["posonly.json"]
    assert sorted(p.name for p in (r / "reconstructions" / "S02").glob("*.csv")) == [f"posonly_{s}.csv" for s in seeds]
    # the baselines of posonly's demos, none of posneg's
    assert sorted(p.name for p in (r / "baselines" / "S02" / "policies").iterdir()) == sorted(
        f"{b}_{s}.json" for b in ("bc", "bc-knn") for s in seeds)
    table = pd.read_csv(r / "stats" / "comparisons.csv", keep_default_na=False).set_index(["comparison", "outcome"])
    for comparison in ("posneg_vs_demos", "posneg_vs_posonly", "negonly_vs_demos"):
        row = table.loc[(comparison, "success_time_s")]
        assert (row["n_subjects"], row["n_pairs"], row["n_excluded"]) == (2, 1, 1)
        assert row["excluded"].startswith("S02: no ") and "at least 2" in row["note"] and row["p"] == ""
    assert table.loc[("posonly_vs_demos", "ergodic_metric"), "n_excluded"] == 0
    # its page, as the report folder's rule writes it (the folder needs the whole study: written here alone)
    page_path = tmp_path / "S02.html"
    done = subprocess.run([sys.executable, "-m", "ergimit", "report", "--selection", str(r / "selection" / "S02" / "selection.csv"),
                           "--metrics", str(r / "metrics.csv"), "--study", str(study), "--figures",
                           *(str(r / "figures" / "subjects" / f"S02_{k}.png") for k in ("demos", "definitions")),
                           "--out", str(page_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    page = page_path.read_text()
    assert "posneg skipped" in page and "negonly skipped" in page and "only 0 unsuccessful attempts" in page


def test_a_bad_study_stops_before_anything_downstream(results, tmp_path):
    study = study_copy(results, tmp_path / "study")
    (study / "study.yaml").write_text((study / "study.yaml").read_text().replace("sample_rate: 60.0", "sample_rate: -60"))
    work = tmp_path / "work"
    work.mkdir()
    # the session's expert and a cart-pole target: the validations are the first jobs (no arm branch beside them)
    out = snakemake(work, *small_args(work, f"raw_dir={study}", f"expert_dir={results / 'raw' / 'expert'}",
                                      targets=[work / "results" / "metrics.csv"]))
    assert out.returncode != 0
    assert "Error in rule validate_study" in out.stdout + out.stderr
    assert "sample_rate" in out.stderr                     # the validator's message reaches the console
    selected = work / "results" / "selection"                # the expert is another study: it may go on
    study_selected = [p.name for p in selected.iterdir() if p.name != "expert"] if selected.exists() else []
    assert study_selected == []


@pytest.mark.parametrize("setting, message", [
    ("reconstruction={seeds: []}", "config reconstruction.seeds: [] should be non-empty"),
    ("simulation={subjects: many}", "config simulation.subjects: 'many' is not of type 'integer'"),
    ("selection_count=3", "Additional properties are not allowed ('selection_count' was unexpected)"),
    ("raw_dir=/nonexistent/study", "config raw_dir: '/nonexistent/study' is not a folder"),
])
def test_a_bad_config_gives_one_clear_message(tmp_path, setting, message):
    out = snakemake(tmp_path, "-n", "--cores", "1", "--config", setting)
    assert out.returncode != 0
    assert message in out.stdout + out.stderr


def test_a_replicate_must_start_from_other_seeds(tmp_path):
    config = tmp_path / "overlap.yaml"
    config.write_text("reconstruction: {seeds: [0, 1], replicate_seeds: [1, 2]}\n")
    out = snakemake(tmp_path, "-n", "--cores", "1", "--configfile", str(config))
    assert out.returncode != 0
    assert ("config reconstruction.replicate_seeds: [1] also in reconstruction.seeds; the replicate must start "
            "from other perturbed starts.") in out.stdout + out.stderr


@pytest.mark.slow
def test_a_killed_clean_run_restarts_to_the_same_bytes(work, results, tmp_path):
    """A second clean run, killed (SIGKILL) while reconstructing and restarted, writes the same bytes as the
    session's uninterrupted run. It builds one subject's reconstructions (the job the kill interrupts, a
    directory output a kill leaves half written) and what they need; the tables and figures downstream of
    rebuilt reconstructions are compared byte for byte in test_rerun_of_removed_outputs."""
    other = tmp_path / "other"
    other.mkdir()
    compared = ("selection/S01/selection.csv", "definitions/S01/posneg.json")
    targets = [other / "results" / "reconstructions" / "S01"]
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(other),
           *small_args(other, targets=targets)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    started = other / "results" / "reconstructions"      # a reconstruct job is running or done
    while time.time() < deadline and proc.poll() is None and not (started.is_dir() and any(started.iterdir())):
        time.sleep(0.2)
    killed = proc.poll() is None
    if killed:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert killed, "the run finished before it could be killed"
    assert snakemake(other, "--unlock", *small_args(other, targets=targets)).returncode == 0
    out = snakemake(other, *small_args(other, targets=targets))
    assert out.returncode == 0, out.stderr[-3000:]
    for p in compared:
        assert (other / "results" / p).read_bytes() == (results / p).read_bytes(), f"{p} differs"
    reconstructions = sorted((results / "reconstructions" / "S01").rglob("*.csv"))
    assert len(reconstructions) >= 3 * len(SEEDS)          # every definition x seed of S01
    for a in reconstructions:
        assert (other / "results" / a.relative_to(results)).read_bytes() == a.read_bytes(), a
    assert sorted(p.name for p in (other / "results" / "reconstructions" / "S01").rglob("*")) == sorted(
        p.name for p in (results / "reconstructions" / "S01").rglob("*"))   # nothing left over from the kill


def test_the_pipeline_regenerates_the_calibration_report(results):
    """The simulated participants' calibration (issue 3) is part of every run on the embedded study."""
    report = (results / "calibration" / "calibration.md").read_text()
    assert "met" in report and "skilled" in report
    for name in ("calibration_skilled", "calibration_population", "calibration_learning"):
        assert (results / "calibration" / f"{name}.png").stat().st_size > 10_000
