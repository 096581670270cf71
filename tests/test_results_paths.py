"""A study's results are byte-identical wherever they are written: the paths the outputs record (the
validation summary's folder, a definition's demo sources, the calibration report's study) are relative to
the results folder. Two tiny runs into results folders at different depths are compared file by file."""

from __future__ import annotations

from pathlib import Path

from small_pipeline import SMALL, snakemake

TINY = "simulation: {seed: 2021, subjects: 2, sets: 3, attempts: 3, duration: 5.0}\n"
TARGETS = ("validated/study.json", "validated/expert.json", "definitions/expert", "calibration")
COMPARED = (".json", ".csv", ".md", ".yaml", ".gz")


def outputs(results: Path) -> dict[str, bytes]:
    return {p.relative_to(results).as_posix(): p.read_bytes() for p in sorted(results.rglob("*"))
            if p.is_file() and p.name.endswith(COMPARED) and "logs" not in p.relative_to(results).parts}


def test_results_do_not_depend_on_where_they_are_written(tmp_path):
    runs = {}
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text(TINY)
    for name, results in (("near", tmp_path / "a" / "results"), ("far", tmp_path / "b" / "deeper" / "out")):
        done = snakemake(tmp_path / name, *[f"{results}/{t}" for t in TARGETS], "--cores", "2",
                         "--configfile", str(SMALL), str(tiny), "--config", f"results_dir={results}")
        assert done.returncode == 0, done.stderr[-3000:]
        runs[name] = outputs(results)
        for rel, data in runs[name].items():
            assert str(tmp_path).encode() not in data, f"{rel} records an absolute path"
    assert {"validated/study.json", "definitions/expert/expert.json", "calibration/calibration.md"} <= set(runs["near"])
    assert runs["near"].keys() == runs["far"].keys()
    differ = [rel for rel in runs["near"] if runs["near"][rel] != runs["far"][rel]]
    assert not differ, f"differ between the two results folders: {differ}"
