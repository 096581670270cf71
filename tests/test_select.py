"""Demonstration selection (ergimit/study/select.py): the paper's rule, labelled attempts, shortfalls with
notes, the selection.csv round trip, and the `select` command on a small study folder."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ergimit.cli import main
from ergimit.study.format import DEFAULT_PROTOCOL, write_participants, write_study_yaml, write_trials
from ergimit.study.select import (SELECTION_COLUMNS, Attempt, SelectionRule, demo_paths, read_selection, select)
from ergimit.systems import load_plant
from ergimit.trajectories import read_trajectory


def attempts(successes: dict[int, list[float]], label: str = "") -> list[Attempt]:
    return [Attempt(s, a, st, 30.0, label) for s, values in successes.items() for a, st in enumerate(values, 1)]


def test_paper_rule_best_of_set_3_and_first_unsuccessful_of_set_1():
    sel = select("S01", attempts({1: [0.0, 2.0, 0.0, 0.0, 0.0], 2: [9.0, 9.0, 9.0], 3: [1.0, 4.0, 0.0, 4.0, 3.0, 0.5]}))
    assert [a.item for a in sel.positives] == ["s3a2", "s3a4", "s3a5"]   # tie 4.0 broken by attempt
    assert [a.item for a in sel.negatives] == ["s1a1", "s1a3", "s1a4"]
    assert sel.notes == {} and sel.learnable() == ["posonly", "negonly", "posneg"]
    assert sel.rules == {"positive": "best_of_set_3", "negative": "unsuccessful_in_set_1"}


def test_counts_and_sets_come_from_the_rule():
    rule = SelectionRule(positive_set=2, positives=2, negative_set=3, negatives=1)
    sel = select("S01", attempts({2: [1.0, 3.0, 2.0], 3: [5.0, 0.0, 0.0]}), rule)
    assert [a.item for a in sel.positives] == ["s2a2", "s2a3"]
    assert [a.item for a in sel.negatives] == ["s3a2"]


def test_shortfall_selects_none_of_that_role_and_says_why():
    sel = select("S07", attempts({1: [1.0, 0.0, 2.0, 3.0], 3: [0.0, 6.0, 0.0, 5.0, 4.0]}))
    assert sel.negatives == [] and len(sel.positives) == 3
    assert "only 1 unsuccessful attempts in set 1 (3 needed)" in sel.notes["negative"]
    d = sel.definitions()
    assert d["posonly"] is None and d["negonly"] == d["posneg"] == sel.notes["negative"]
    assert sel.learnable() == ["posonly"]


def test_unsuccessful_attempts_are_not_positives_unless_allowed():
    few = attempts({1: [0.0] * 3, 3: [0.0, 2.0, 0.0]})
    assert select("S01", few).positives == []
    assert "only 1 successful attempts in set 3" in select("S01", few).notes["positive"]
    loose = select("S01", few, SelectionRule(require_success=False))
    assert [a.item for a in loose.positives] == ["s3a2", "s3a1", "s3a3"]


def test_labelled_attempts_are_used_as_labelled():
    expert = attempts({1: [20.0, 25.0, 22.0]}, "positive") + [Attempt(1, a, 0.0, 30.0, "negative") for a in (4, 5, 6)]
    sel = select("expert", expert)
    assert [a.item for a in sel.positives] == ["s1a2", "s1a3", "s1a1"]
    assert [a.item for a in sel.negatives] == ["s1a4", "s1a5", "s1a6"]
    assert sel.rules == {"positive": "labelled", "negative": "labelled"}
    assert sel.learnable() == ["expert"]
    # labelled negatives of a subject replace set 1's, and are never taken as set-3 positives
    mixed = attempts({1: [0.0] * 5, 3: [3.0, 2.0, 1.0]}) + [Attempt(3, a, 9.0, 30.0, "negative") for a in (7, 8, 9)]
    sel = select("S02", mixed)
    assert [a.item for a in sel.negatives] == ["s3a7", "s3a8", "s3a9"]
    assert [a.item for a in sel.positives] == ["s3a1", "s3a2", "s3a3"]


def attempt_rows(subject, set_, attempt, inside_s, label=None, length=2.0, rate=60.0):
    """One attempt hanging at rest except `inside_s` seconds upright (inside the success set)."""
    t = np.round(np.arange(int(length * rate)) / rate, 6)
    theta = np.full(t.size, np.pi)
    theta[: int(round(inside_s * rate))] = 0.0
    frame = pd.DataFrame({"subject": subject, "set": set_, "attempt": attempt, "t": t, "theta": theta,
                          "theta_dot": 0.0, "x": 0.0, "x_dot": 0.0, "u": 0.0})
    if label is not None:
        frame["label"] = label
    return frame


@pytest.fixture
def study(tmp_path):
    """Two subjects, sets 1 and 3 of 4 attempts of 2 s: S01 has everything, S02 no unsuccessful set-1 attempt."""
    folder = tmp_path / "study"
    inside = {"S01": {1: [0, 0.5, 0, 0], 3: [0.5, 1.5, 1.0, 0.25]}, "S02": {1: [1, 1, 1, 1], 3: [1.0, 1.0, 1.0, 1.0]}}
    for s, sets in inside.items():
        frame = pd.concat([attempt_rows(s, k, a, v) for k, values in sets.items() for a, v in enumerate(values, 1)],
                          ignore_index=True)
        write_trials(folder / "trials" / f"{s}.csv", frame)
    write_participants(folder, pd.DataFrame({"subject": list(inside)}))
    protocol = {**DEFAULT_PROTOCOL, "attempts_per_set": 4, "attempt_length": 2.0, "length_tolerance": 0.05}
    write_study_yaml(folder, "tiny", load_plant().to_dict(), protocol)
    assert main(["validate", str(folder)]) == 0
    return folder


def test_select_command_writes_the_table_and_the_demos(study, tmp_path):
    out = tmp_path / "S01"
    assert main(["select", str(study), "--subject", "S01", "--out-table", str(out / "selection.csv"),
                 "--out-demos", str(out / "demos")]) == 0
    text = (out / "selection.csv").read_text()
    assert text.splitlines()[0] == ",".join(SELECTION_COLUMNS)
    sel = read_selection(out / "selection.csv")
    assert [a.item for a in sel.positives] == ["s3a2", "s3a3", "s3a1"]
    assert [a.success_time_s for a in sel.positives] == pytest.approx([1.5, 1.0, 0.5], abs=1e-9)
    assert [a.item for a in sel.negatives] == ["s1a1", "s1a3", "s1a4"]
    paths = demo_paths(out / "selection.csv", "positive")
    assert [p.name for p in paths] == ["s3a2.csv", "s3a3.csv", "s3a1.csv"]
    traj = read_trajectory(paths[0])
    assert traj.t.size == 120 and traj.states[0, 0] == 0.0 and (out / "demos" / "s1a4.csv").is_file()
    assert paths[0].read_text().startswith("t,theta,theta_dot,x,x_dot,u\n")
    assert sorted(p.name for p in (out / "demos").iterdir()) == sorted(f"{a.item}.csv" for a in sel.positives + sel.negatives)


def test_select_command_records_a_shortfall_without_failing(study, tmp_path, capsys):
    out = tmp_path / "S02"
    assert main(["select", str(study), "--subject", "S02", "--out-table", str(out / "selection.csv"),
                 "--out-demos", str(out / "demos")]) == 0
    assert "S02: only 0 unsuccessful attempts in set 1 (3 needed)" in capsys.readouterr().err
    rows = (out / "selection.csv").read_text().splitlines()
    assert rows[-1].startswith("S02,negative,,,,,,,,,only 0 unsuccessful attempts in set 1 (3 needed)")
    sel = read_selection(out / "selection.csv")
    assert sel.learnable() == ["posonly"] and "negative" in sel.notes
    assert main(["select", str(study), "--subject", "S09", "--out-table", str(out / "x.csv"),
                 "--out-demos", str(out / "d")]) == 2
    assert "no subject 'S09'" in capsys.readouterr().err
