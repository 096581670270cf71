"""What a study is, as its study.yaml says: its sets (the paper's three sessions, or one), and the rule
that picks its demonstrations; checked before any analysis runs.

study.yaml may hold, beside name, plant and protocol:

    design:                      # optional: what each set is
      sets: {1: "one session: the operator's attempts, 30 s each"}
      participants: "one experienced operator of the lab's rig"
    selection:                   # optional: the study's rule (else the paper's, which needs sets 1 and 3)
      rule: extremes             # sets | extremes | labels
      positives: {set: 1, count: 3, require_success: true}
      negatives: {set: 1, count: 3}

Rules (`select.SelectionRule`):
- `sets` (the paper's): the best `positives.count` attempts of `positives.set` by success time as positives,
  `negatives.count` unsuccessful attempts of `negatives.set` as negatives; labelled attempts as labelled.
- `extremes` (one session): the best attempts of `positives.set` by success time as positives, the worst of
  `negatives.set` (those not already positives) as negatives, whether or not they ever entered the success
  set: for a study where every attempt reaches it at some moment.
- `labels`: only the attempts the recorder labelled (`record --negative`, a `label` column).

The pipeline's `selection` config, when given, overrides the study's rule.
"""

from __future__ import annotations

from .select import SelectionRule

RULES = ("sets", "extremes", "labels")
PAPER_RULE = {"rule": "sets", "positives": {"set": 3, "count": 3, "require_success": True},
              "negatives": {"set": 1, "count": 3}}
HOW_TO = ("state the study's rule under selection: in its study.yaml (rule: sets, extremes or labels; see "
          "data/raw/README.md, \"What a study is\") or give one with --config "
          "'selection={rule: extremes, positives: {set: 1}, negatives: {set: 1}}'")


class RuleError(ValueError):
    """A selection rule or design that cannot be used; the message is one sentence."""


def rule_from_spec(spec, where: str) -> SelectionRule:
    """A SelectionRule from a `selection:` mapping (missing keys from the paper's rule); one sentence if bad."""
    if not isinstance(spec, dict):
        raise RuleError(f"{where}: a selection rule is a mapping with rule, positives and negatives.")
    unknown = [k for k in spec if k not in ("rule", "positives", "negatives")]
    if unknown:
        raise RuleError(f"{where}: unknown key {unknown[0]!r}; a selection rule has rule, positives and negatives.")
    kind = spec.get("rule", "sets")
    if kind not in RULES:
        raise RuleError(f"{where}: rule {kind!r} is not one of {', '.join(RULES)}.")
    parts = {}
    for role, keys in (("positives", ("set", "count", "require_success")), ("negatives", ("set", "count"))):
        given = spec.get(role) or {}
        if not isinstance(given, dict) or any(k not in keys for k in given):
            raise RuleError(f"{where}: {role} takes {', '.join(keys)}.")
        part = {**PAPER_RULE[role], **given}
        if any(k not in keys for k in part):
            raise RuleError(f"{where}: {role} takes {', '.join(keys)}.")
        for k in ("set", "count"):
            v = part[k]
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise RuleError(f"{where}: {role}.{k} must be a whole number >= 1, got {v!r}.")
        parts[role] = part
    if not isinstance(parts["positives"]["require_success"], bool):
        raise RuleError(f"{where}: positives.require_success must be true or false.")
    return SelectionRule(parts["positives"]["set"], parts["positives"]["count"], parts["negatives"]["set"],
                         parts["negatives"]["count"], parts["positives"]["require_success"], kind=kind)


def rule_spec(rule: SelectionRule) -> dict:
    return {"rule": rule.kind, "positives": {"set": rule.positive_set, "count": rule.positives,
                                             "require_success": rule.require_success},
            "negatives": {"set": rule.negative_set, "count": rule.negatives}}


def study_rule(study_config: dict, override: dict | None, study_path: str) -> tuple[SelectionRule, str]:
    """The rule a study is analysed by, and where it is stated: the config's override, else the study's
    `selection:`, else the paper's."""
    if override is not None:
        return rule_from_spec(override, "config selection"), "the config's selection"
    if "selection" in study_config:
        return rule_from_spec(study_config["selection"], f"{study_path}: selection"), f"the rule in {study_path}"
    return rule_from_spec(PAPER_RULE, "the paper's rule"), "the paper's rule, the default"


def check_design(study_config: dict, study_path: str) -> None:
    """`design:` (optional): sets described within the protocol's sets, participants a sentence."""
    design = study_config.get("design")
    if design is None:
        return
    sets = int(study_config.get("protocol", {}).get("sets", 1))
    if not isinstance(design, dict) or any(k not in ("sets", "participants") for k in design):
        raise RuleError(f"{study_path}: design: a mapping of sets (set number -> what it is) and participants.")
    described = design.get("sets", {})
    if not isinstance(described, dict) or any(isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= sets
                                              or not isinstance(v, str) for k, v in described.items()):
        raise RuleError(f"{study_path}: design: sets maps set numbers 1 to {sets} (the protocol's sets) to a "
                        f"description.")
    if "participants" in design and not isinstance(design["participants"], str):
        raise RuleError(f"{study_path}: design: participants is a sentence about who they are.")


def check_rule(rule: SelectionRule, where: str, sets: int, attempts_per_set: int, study_path: str,
               labelled: bool | None = None) -> None:
    """Refuse a rule the study cannot follow, in one sentence naming what is missing and how to choose a rule."""
    if rule.kind == "labels":
        if labelled is False:
            raise RuleError(f"{study_path}: no attempt is labelled positive or negative, yet the selection rule "
                            f"({where}) takes labelled demonstrations only; {HOW_TO}.")
        return
    for role, s in (("positives", rule.positive_set), ("negatives", rule.negative_set)):
        if s > sets:
            design = "one session (set 1)" if sets == 1 else f"sets 1 to {sets}"
            raise RuleError(f"{study_path}: the study has {design}, but the selection rule ({where}) takes "
                            f"{role} from set {s}; {HOW_TO}.")
    if rule.kind == "extremes" and rule.positive_set == rule.negative_set and \
            attempts_per_set < rule.positives + rule.negatives:
        raise RuleError(f"{study_path}: set {rule.positive_set} has at most {attempts_per_set} attempts, fewer "
                        f"than the {rule.positives} positives and {rule.negatives} negatives of the selection rule "
                        f"({where}); ask for fewer.")


def describe(study_config: dict, rule: SelectionRule, where: str) -> str:
    """One sentence on what the study is and how its demonstrations are chosen (for the summary)."""
    protocol = study_config.get("protocol", {})
    sets = int(protocol.get("sets", 1))
    design = study_config.get("design") or {}
    parts = design.get("sets") or {}
    shape = ("one session" if sets == 1 else f"{sets} sets") + (
        f" ({'; '.join(f'set {k}: {v}' for k, v in sorted(parts.items()))})" if parts else "")
    if rule.kind == "sets":
        how = (f"positives the {rule.positives} best attempts of set {rule.positive_set} by success time, negatives "
               f"{rule.negatives} unsuccessful attempts of set {rule.negative_set}")
    elif rule.kind == "extremes":
        how = (f"positives the {rule.positives} best attempts of set {rule.positive_set} by success time, negatives "
               f"the {rule.negatives} worst of set {rule.negative_set}")
    else:
        how = "the attempts the recorder labelled positive or negative"
    who = f" Participants: {design['participants']}." if design.get("participants") else ""
    return f"Design: {shape}; demonstrations chosen by {where}: {how}.{who}"
