"""What a study is (study/design.py) and config values typed by the schema (config_values.py): fast unit tests."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ergimit.config_values import coerce
from ergimit.study.design import PAPER_RULE, RuleError, check_design, check_rule, describe, rule_from_spec, study_rule
from ergimit.study.select import Attempt, select

SCHEMA = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml").read_text())


def test_nested_command_line_values_are_typed_by_the_schema():
    # snakemake's --config 'selection={positives: {set: 1}}' arrives with every leaf a string
    given = {"selection": {"rule": "extremes", "positives": {"set": "1", "count": "3", "require_success": "false"}},
             "reconstruction": {"duration": "4", "seeds": ["0", "1"]}, "raw_dir": "123"}
    typed = coerce(given, SCHEMA)
    assert typed["selection"]["positives"] == {"set": 1, "count": 3, "require_success": False}
    assert typed["reconstruction"] == {"duration": 4.0, "seeds": [0, 1]}
    assert typed["raw_dir"] == "123"                  # a string where the schema takes a string
    # a value that is not of the type is left for the schema's refusal
    assert coerce({"selection": {"positives": {"set": "one"}}}, SCHEMA)["selection"]["positives"]["set"] == "one"


def test_rules_from_specs_and_their_refusals():
    assert rule_from_spec(PAPER_RULE, "x").positive_set == 3
    rule = rule_from_spec({"rule": "extremes", "positives": {"set": 1}, "negatives": {"set": 1}}, "x")
    assert (rule.kind, rule.positives, rule.negatives) == ("extremes", 3, 3)
    for spec, message in (({"rule": "best"}, "rule 'best' is not one of sets, extremes, labels"),
                          ({"positives": {"set": 0}}, "positives.set must be a whole number >= 1, got 0"),
                          ({"positives": {"sets": 1}}, "positives takes set, count, require_success"),
                          ({"order": 1}, "unknown key 'order'")):
        with pytest.raises(RuleError, match=message):
            rule_from_spec(spec, "x")


def test_a_rule_the_study_cannot_follow_is_one_sentence():
    one = {"protocol": {"sets": 1, "attempts_per_set": 4}}
    rule, where = study_rule(one, None, "s/study.yaml")
    with pytest.raises(RuleError) as exc:
        check_rule(rule, where, 1, 4, "s/study.yaml")
    text = str(exc.value)
    assert text.startswith("s/study.yaml: the study has one session (set 1), but the selection rule (the paper's "
                           "rule, the default) takes positives from set 3; state the study's rule under selection:")
    assert text.count(". ") == 0 and text.endswith("'.")
    extremes = rule_from_spec({"rule": "extremes", "positives": {"set": 1}, "negatives": {"set": 1}}, "x")
    with pytest.raises(RuleError, match="set 1 has at most 4 attempts, fewer than the 3 positives and 3 negatives"):
        check_rule(extremes, "x", 1, 4, "s/study.yaml")
    with pytest.raises(RuleError, match="no attempt is labelled positive or negative"):
        check_rule(rule_from_spec({"rule": "labels"}, "x"), "x", 1, 4, "s/study.yaml", labelled=False)
    with pytest.raises(RuleError, match="design: sets maps set numbers 1 to 1"):
        check_design({"protocol": {"sets": 1}, "design": {"sets": {3: "late"}}}, "s/study.yaml")
    assert describe({**one, "design": {"participants": "one operator"}}, extremes, "s/study.yaml") == (
        "Design: one session; demonstrations chosen by s/study.yaml: positives the 3 best attempts of set 1 by "
        "success time, negatives the 3 worst of set 1. Participants: one operator.")


def test_extremes_takes_the_best_and_the_worst_but_not_an_attempt_that_ended_at_the_goal():
    attempts = [Attempt(1, a, st, 10.0, "", ended) for a, st, ended in
                [(1, 5.0, False), (2, 0.1, True), (3, 0.2, False), (4, 4.0, False), (5, 0.3, False), (6, 6.0, False),
                 (7, 0.4, False)]]
    rule = rule_from_spec({"rule": "extremes", "positives": {"set": 1}, "negatives": {"set": 1}}, "x")
    chosen = select("R01", attempts, rule)
    assert [a.attempt for a in chosen.positives] == [6, 1, 4]
    assert [a.attempt for a in chosen.negatives] == [3, 5, 7]       # attempt 2 ended at the goal
    labels = select("R01", [Attempt(1, 1, 1.0, 10.0, "positive")], rule_from_spec({"rule": "labels"}, "x"))
    assert labels.learnable() == [] and "only 1 attempts labelled positive" in labels.notes["positive"]
