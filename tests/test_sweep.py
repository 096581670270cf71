"""The parameter sweep: its table is checked, and a tiny sweep runs through the pipeline into a summary."""

import pandas as pd
import pytest

from ergimit.errors import InputError
from ergimit.study.sweep import read_sweep_table
from small_pipeline import small_args, small_run, snakemake


def write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize("text,message", [
    ("K\tspeed\n8\t1\n", "unknown column 'speed'"),
    ("K\thorizon\n8\tlong\n", "row 2, column 'horizon': 'long' is not a number."),
    ("negative_weight\n1.0\n", "row 2, column 'negative_weight': 1.0 is out of range (0 <= gamma < 1)."),
    ("K\n8\n8\n", "row 3 repeats an earlier setting."),
])
def test_bad_sweep_table_is_one_sentence(tmp_path, text, message):
    path = write(tmp_path / "sweep.tsv", text)
    with pytest.raises(InputError, match=None) as err:
        read_sweep_table(path)
    assert str(err.value).startswith(f"{path}: ") and message in str(err.value)


@pytest.mark.mutates_small_run   # it adds the sweep to the session's run
def test_a_tiny_sweep_runs_into_a_summary_and_figure(tmp_path_factory):
    work = small_run(tmp_path_factory)
    table = write(work / "sweep.tsv", "K\tq\tnegative_weight\n8\t100000\t0.5\n4\t100000\t0.5\n8\t100000\t0.25\n")
    sweep = write(work / "sweep.yaml", f"sweep: {{table: {table}, subjects: 2, seeds: [0]}}\n")
    args = small_args(work, targets=("sweep",))
    args.insert(args.index("--configfile") + 2, str(sweep))   # one --configfile: small.yaml, then the sweep
    done = snakemake(work, *args)
    assert done.returncode == 0, done.stderr[-3000:]
    summary = pd.read_csv(work / "results" / "sweep" / "summary.csv")
    assert len(summary) == 3 * 2 and set(summary["outcome"]) == {"success_time_s", "ergodic_metric"}
    assert list(summary["K"].unique()) == [8, 4] and (summary["n_subjects"] == 2).all()
    assert (work / "results" / "sweep" / "sweep.png").stat().st_size > 10_000
    # K changes the definitions, so posneg's outcome moves; the demos (the same attempts) do not
    st = summary[summary["outcome"] == "success_time_s"].set_index(["K", "negative_weight"])
    assert st["demos"].nunique() == 1
    # a parameter left out of the table (horizon) takes the baseline's value
    assert (work / "results" / "sweep" / "K~4" / "horizon~2.0" / "q~100000.0" / "negative_weight~0.5" / "metrics.csv").exists()
