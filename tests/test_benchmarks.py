"""The benchmark scripts' argument handling and tables, on tiny fakes (nothing is timed here)."""

import importlib.util
import json

import pytest

from small_pipeline import ROOT


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


bench_pipeline = load("bench_pipeline")
bench_engine = load("bench_engine")


@pytest.mark.parametrize("argv, message", [
    (["--repeat", "0", "--compare", "HEAD"], "--repeat must be at least 1"),
    (["--repeat", "2"], "--repeat needs --compare REV"),
])
def test_pipeline_bad_arguments(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        bench_pipeline.parse_args(argv)
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_pipeline_defaults_are_the_whole_study():
    args = bench_pipeline.parse_args(["--compare", "044aa50"])
    assert (args.target, args.configfile, args.repeat, args.warmup) == ("all", "config/config.yaml", 1, True)


def test_engine_bad_arguments(capsys):
    with pytest.raises(SystemExit):
        bench_engine.parse_args(["--seeds", "0"])
    assert "--seeds must be at least 1" in capsys.readouterr().err


def fake_metadata(work, records):
    folder = work / ".snakemake" / "metadata"
    folder.mkdir(parents=True)
    for i, (rule, job, start, end) in enumerate(records):
        (folder / f"out{i}").write_text(json.dumps({"rule": rule, "job_hash": job, "starttime": start, "endtime": end}))
    (folder / "broken").write_text("{not json")


def test_rule_times_group_the_outputs_of_a_job(tmp_path):
    # learn_subject's job 1 wrote three outputs (10.0 -> 10.5 .. 11.0): one job of 1.0 s
    fake_metadata(tmp_path, [("learn_subject", 1, 10.0, 10.5), ("learn_subject", 1, 10.0, 11.0),
                             ("learn_subject", 1, 10.0, 10.8), ("learn_subject", 2, 20.0, 20.5),
                             ("reconstruct", 3, 11.0, 15.0)])
    times = bench_pipeline.rule_times(tmp_path)
    assert times == {"learn_subject": [1.0, 0.5], "reconstruct": [4.0]}
    table = bench_pipeline.rule_table({"old": {"learn": [0.5, 0.7, 0.6], "reconstruct": [5.0]}, "new": times})
    lines = table.splitlines()
    assert lines[0] == ("| rule | old jobs | old total s | old per job s | new jobs | new total s | new per job s |")
    assert lines[2] == "| reconstruct | 1 | 5.0 | 5.00 | 1 | 4.0 | 4.00 |"        # the costliest rule first
    assert "| learn | 3 | 1.8 | 0.60 | 0 | 0.0 |  |" in lines
    assert lines[-1] == "| (all jobs) | 4 | 6.8 |  | 3 | 5.5 |  |"


def test_compare_results_finds_differing_and_missing_tables(tmp_path):
    for side, value in (("old", "1"), ("new", "2")):
        (tmp_path / side / "stats").mkdir(parents=True)
        (tmp_path / side / "metrics.csv").write_text("a\n1\n")
        (tmp_path / side / "stats" / "comparisons.csv").write_text(f"p\n{value}\n")
        (tmp_path / side / "logs").mkdir()
        (tmp_path / side / "logs" / "x.csv").write_text(side)                # logs are not compared
        (tmp_path / side / "fig.png").write_text(side)                       # nor figures
    (tmp_path / "new" / "summary.md").write_text("# new\n")
    diff = bench_pipeline.compare_results(tmp_path / "old", tmp_path / "new")
    assert diff == {"identical": ["metrics.csv"], "differ": ["stats/comparisons.csv"], "only_old": [],
                    "only_new": ["summary.md"]}
