"""`ergimit learn-subject`: a subject's definitions in one process, the same bytes as `learn` one at a time."""

import subprocess
import sys

import numpy as np

from ergimit.study.select import SELECTION_COLUMNS
from ergimit.trajectories import Trajectory, write_trajectory


def ergimit(*args):
    return subprocess.run([sys.executable, "-m", "ergimit", *map(str, args)], capture_output=True, text=True)


def demo(path, seed):
    """A short swinging trajectory, different for each seed."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, 3.0, 1 / 60)
    theta = np.pi * np.cos(0.5 * t + rng.uniform(0, 1)) + 0.1 * rng.standard_normal(t.size)
    states = np.column_stack([theta, np.gradient(theta, t), 0.1 * np.sin(t), 0.1 * np.cos(t)])
    write_trajectory(path, Trajectory(t, states, np.full((t.size, 1), np.nan)))


def selection(folder, negatives=True):
    """A selection.csv with 2 positives and (optionally) 2 negatives, and their demos."""
    (folder / "demos").mkdir(parents=True)
    rows = [",".join(SELECTION_COLUMNS)]
    for role, items in (("positive", ("s3a1", "s3a2")), ("negative", ("s1a1", "s1a2") if negatives else ())):
        for rank, item in enumerate(items, 1):
            demo(folder / "demos" / f"{item}.csv", len(rows))
            rows.append(f"S01,{role},{rank},{item[1]},{item[3]},{item},1.0,3.0,rule,demos/{item}.csv,")
        if not items:
            rows.append(f"S01,{role},,,,,,,,,only 0 unsuccessful attempts in set 1 (3 needed): no negative demonstrations")
    (folder / "selection.csv").write_text("\n".join(rows) + "\n")
    return folder / "selection.csv"


def test_same_bytes_as_learn_one_definition_at_a_time(tmp_path):
    table = selection(tmp_path / "sel")
    out = tmp_path / "together"
    r = ergimit("learn-subject", table, "--negative-weight", 0.4, "--K", 6, "--out-dir", out)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["negonly.json", "posneg.json", "posonly.json"]
    pos = [tmp_path / "sel" / "demos" / f"{i}.csv" for i in ("s3a1", "s3a2")]
    neg = [tmp_path / "sel" / "demos" / f"{i}.csv" for i in ("s1a1", "s1a2")]
    negative = [a for n in neg for a in ("--negative", n)]   # one file a --negative
    for name, args in (("posonly", pos), ("negonly", [*negative, "--uniform"]), ("posneg", [*pos, *negative])):
        one = tmp_path / f"{name}.json"
        r = ergimit("learn", *args, "--negative-weight", 0.4, "--K", 6, "--out", one)
        assert r.returncode == 0, r.stderr
        assert (out / f"{name}.json").read_bytes() == one.read_bytes(), name


def test_a_definition_the_selection_does_not_allow_is_one_sentence(tmp_path):
    table = selection(tmp_path / "sel", negatives=False)
    r = ergimit("learn-subject", table, "--out-dir", tmp_path / "out")
    assert r.returncode == 0, r.stderr                     # by default: what the selection allows
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["posonly.json"]
    r = ergimit("learn-subject", table, "--definitions", "posneg", "--out-dir", tmp_path / "bad")
    assert r.returncode == 2
    assert r.stderr.strip() == (f"ergimit learn-subject: error: {table}: S01 cannot learn posneg: only 0 "
                                "unsuccessful attempts in set 1 (3 needed): no negative demonstrations.")
    assert not (tmp_path / "bad").exists()
    r = ergimit("learn-subject", table, "--definitions", "expert", "--out-dir", tmp_path / "bad")
    assert r.returncode == 2 and "has no task definition 'expert'" in r.stderr


def test_paths_relative_to_writes_the_demos_sources_as_seen_from_a_folder(tmp_path):
    """--paths-relative-to DIR: sources inside DIR relative to it (the same bytes wherever DIR is), others absolute;
    learn and learn-subject record the same."""
    import json

    table = selection(tmp_path / "sel")
    r = ergimit("learn-subject", table, "--paths-relative-to", tmp_path, "--out-dir", tmp_path / "inside")
    assert r.returncode == 0, r.stderr
    demos = json.loads((tmp_path / "inside" / "posonly.json").read_text())["provenance"]["demos"]
    assert [d["source"] for d in demos] == ["sel/demos/s3a1.csv", "sel/demos/s3a2.csv"]
    r = ergimit("learn-subject", table, "--paths-relative-to", tmp_path / "elsewhere", "--out-dir", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    demos = json.loads((tmp_path / "out" / "posonly.json").read_text())["provenance"]["demos"]
    assert [d["source"] for d in demos] == [str(tmp_path / "sel" / "demos" / f"{i}.csv") for i in ("s3a1", "s3a2")]
    one = tmp_path / "one.json"
    r = ergimit("learn", *[tmp_path / "sel" / "demos" / f"{i}.csv" for i in ("s3a1", "s3a2")], "--paths-relative-to",
                tmp_path, "--out", one)
    assert r.returncode == 0, r.stderr
    assert one.read_bytes() == (tmp_path / "inside" / "posonly.json").read_bytes()


def test_validate_writes_the_study_folder_relative_to_a_folder(tmp_path):
    import json
    import shutil
    from pathlib import Path

    study = tmp_path / "results" / "raw" / "study"
    shutil.copytree(Path(__file__).resolve().parents[1] / "data" / "raw" / "example-real-operator", study)
    summary = tmp_path / "results" / "validated.json"
    r = ergimit("validate", study, "--paths-relative-to", tmp_path / "results", "--summary", summary)
    assert r.returncode == 0, r.stderr
    assert json.loads(summary.read_text())["folder"] == "raw/study"
    assert str(tmp_path) not in summary.read_text()
