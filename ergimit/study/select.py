"""Demonstrations per subject, by the paper's rule: the best attempts of the last set as positives,
unsuccessful attempts of the first set as negatives; deliberately labelled attempts are used as such.

The rule (sets and counts from the pipeline's config, `SelectionRule`):
- positives: the attempts labelled `positive` if the subject has any (e.g. the expert study), otherwise
  the unlabelled attempts of `positive_set`; ranked by success time, highest first, ties broken by
  (set, attempt) ascending; the first `positives` of them. With `require_success` an attempt that never
  entered the success set is not a positive.
- negatives: the attempts labelled `negative` if the subject has any, otherwise the unlabelled attempts of
  `negative_set` with zero success time; the first `negatives` in (set, attempt) order (the earliest:
  deterministic without a seed, and the paper's "unsuccessful attempts of set 1" of a novice).
- The `extremes` and `labels` rules (one-session studies; ergimit/study/design.py): the best attempts by success
  time as positives and the worst, among those not ending in the success set, as negatives; or the labelled
  attempts only.
- A role with fewer candidates than its count selects none and records why; the task definitions that need
  it are skipped (`Selection.definitions`), never a crash.

`selection.csv` (one per subject) has the columns SELECTION_COLUMNS: one row per selected demonstration
(`item` = s<set>a<attempt>, `demo` = its trajectory CSV relative to the table's folder, `rule` = how it
was chosen) and, for a role that falls short, one row with only subject, role and `note`.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from ..registry import EXPERT, definition_roles  # EXPERT: the expert study's one subject
from ..evaluation import SUCCESS_THETA, SUCCESS_THETA_DOT, inside_success, success_time
from ..trajectories import atomic_write_text, write_trajectory

if TYPE_CHECKING:   # reading a study needs pandas and the plant (numba); reading a selection does not
    from .format import Study, StudyFile

SELECTION_COLUMNS = ("subject", "role", "rank", "set", "attempt", "item", "success_time_s", "duration_s",
                     "rule", "demo", "note")
# task definition -> the roles of demonstrations it is learned from (the paper's three, and the expert's)
SUBJECT_DEFINITIONS = definition_roles("S")
EXPERT_DEFINITIONS = definition_roles(EXPERT)


@dataclass(frozen=True)
class SelectionRule:
    """Which attempts become demonstrations (the paper: best 3 of set 3, 3 unsuccessful of set 1)."""

    positive_set: int = 3
    positives: int = 3
    negative_set: int = 1
    negatives: int = 3
    require_success: bool = True
    kind: str = "sets"      # sets (the paper's), extremes (one session), labels (see study/design.py)


@dataclass(frozen=True)
class Attempt:
    """One attempt's identity and outcome, as selection sees it."""

    set: int
    attempt: int
    success_time_s: float
    duration_s: float
    label: str = ""
    ended_up: bool = False     # its last sample is in the success set (it ended at the goal)

    @property
    def item(self) -> str:
        return f"s{self.set}a{self.attempt}"


@dataclass
class Selection:
    """The demonstrations of one subject, how they were chosen, and why a role fell short."""

    subject: str
    positives: list[Attempt] = field(default_factory=list)
    negatives: list[Attempt] = field(default_factory=list)
    rules: dict[str, str] = field(default_factory=dict)     # role -> how its demos were chosen
    notes: dict[str, str] = field(default_factory=dict)     # role -> why it has none

    def demos(self, role: str) -> list[Attempt]:
        return self.positives if role == "positive" else self.negatives

    def definitions(self) -> dict[str, str | None]:
        """Each planned task definition -> None if it can be learned, else the reason it is skipped."""
        plan = EXPERT_DEFINITIONS if self.subject == EXPERT else SUBJECT_DEFINITIONS
        out = {}
        for name, roles in plan.items():
            missing = [self.notes[r] for r in roles if r in self.notes]
            out[name] = "; ".join(missing) if missing else None
        return out

    def learnable(self) -> list[str]:
        return [name for name, reason in self.definitions().items() if reason is None]


def select(subject: str, attempts: list[Attempt], rule: SelectionRule = SelectionRule()) -> Selection:
    """Apply the selection rule (module docstring) to a subject's attempts."""
    result = Selection(subject)
    ordered = sorted(attempts, key=lambda a: (a.set, a.attempt))
    labelled_pos = [a for a in ordered if a.label == "positive"]
    labelled_neg = [a for a in ordered if a.label == "negative"]
    unlabelled = [a for a in ordered if a.label == ""]

    if rule.kind == "labels":
        _take(result, "positive", labelled_pos, rule.positives, "labelled", "attempts labelled positive")
        _take(result, "negative", labelled_neg, rule.negatives, "labelled", "attempts labelled negative")
        return result
    if rule.kind == "extremes":   # one session: the best and the worst attempts by success time
        pos = [a for a in unlabelled if a.set == rule.positive_set]
        pool = f"attempts in set {rule.positive_set}"
        if rule.require_success:
            pos, pool = [a for a in pos if a.success_time_s > 0], f"successful {pool}"
        pos = sorted(pos, key=lambda a: -a.success_time_s)
        _take(result, "positive", pos, rule.positives, f"best_of_set_{rule.positive_set}", pool)
        chosen = {a.item for a in result.positives}
        # an attempt that ended at the goal (a protocol that stops at success) is no "what not to do"
        neg = sorted((a for a in unlabelled if a.set == rule.negative_set and a.item not in chosen
                      and not a.ended_up), key=lambda a: a.success_time_s)
        _take(result, "negative", neg, rule.negatives, f"worst_of_set_{rule.negative_set}",
              f"other attempts in set {rule.negative_set} that do not end in the success set")
        return result
    if labelled_pos:
        pos, how, pool = labelled_pos, "labelled", "attempts labelled positive"
    else:
        pos = [a for a in unlabelled if a.set == rule.positive_set]
        how, pool = f"best_of_set_{rule.positive_set}", f"attempts in set {rule.positive_set}"
    if rule.require_success:
        pos = [a for a in pos if a.success_time_s > 0]
        pool = f"successful {pool}"
    pos = sorted(pos, key=lambda a: -a.success_time_s)   # stable: ties stay in (set, attempt) order
    _take(result, "positive", pos, rule.positives, how, pool)

    if labelled_neg:
        neg, how, pool = labelled_neg, "labelled", "attempts labelled negative"
    else:
        neg = [a for a in unlabelled if a.set == rule.negative_set and a.success_time_s == 0]
        how, pool = f"unsuccessful_in_set_{rule.negative_set}", f"unsuccessful attempts in set {rule.negative_set}"
    _take(result, "negative", neg, rule.negatives, how, pool)
    return result


def _take(result: Selection, role: str, candidates: list[Attempt], count: int, how: str, pool: str) -> None:
    if len(candidates) < count:
        result.notes[role] = (f"only {len(candidates)} {pool} ({count} needed): no {role} demonstrations")
        return
    result.demos(role).extend(candidates[:count])
    result.rules[role] = how


def study_success(study: StudyFile) -> tuple[float, float]:
    """(theta, theta_dot) bounds of the success set in the study's protocol (the paper's by default)."""
    success = study.protocol.get("success") or {}
    return float(success.get("theta", SUCCESS_THETA)), float(success.get("theta_dot", SUCCESS_THETA_DOT))


def subject_attempts(study: Study, subject: str):
    """(Attempt, Trajectory) of each of a subject's attempts, success judged by the study's protocol."""
    from .format import attempt_trajectory

    theta, theta_dot = study_success(study)
    for s, a, rows in study.attempts(subject):
        labels = set(rows["label"]) if "label" in rows.columns else {""}
        traj = attempt_trajectory(rows, source=f"{study.folder}: {subject} set {s} attempt {a}")
        ended = bool(inside_success(traj.states[-1:, 0], traj.states[-1:, 1], theta, theta_dot)[0])
        yield Attempt(s, a, success_time(traj, theta, theta_dot), traj.duration, labels.pop(), ended), traj


def select_subject(study: Study, subject: str, rule: SelectionRule, out_table: str | Path,
                   out_demos: str | Path) -> Selection:
    """Select a subject's demonstrations; write selection.csv and each demo as a trajectory CSV."""
    trajectories = {}
    attempts = []
    for attempt, traj in subject_attempts(study, subject):
        attempts.append(attempt)
        trajectories[attempt.item] = traj
    selection = select(subject, attempts, rule)
    out_table, out_demos = Path(out_table), Path(out_demos)
    out_demos.mkdir(parents=True, exist_ok=True)
    for role in ("positive", "negative"):
        for a in selection.demos(role):
            write_trajectory(out_demos / f"{a.item}.csv", trajectories[a.item])
    write_selection(out_table, selection, demo_dir=out_demos)
    return selection


def write_selection(path: str | Path, selection: Selection, demo_dir: str | Path) -> None:
    """selection.csv (SELECTION_COLUMNS); demo paths are written relative to the table's folder."""
    path = Path(path)
    rel = Path(demo_dir).resolve().relative_to(path.parent.resolve())
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SELECTION_COLUMNS)
    for role in ("positive", "negative"):
        if role in selection.notes:
            w.writerow([selection.subject, role, "", "", "", "", "", "", "", "", selection.notes[role]])
        for rank, a in enumerate(selection.demos(role), start=1):
            w.writerow([selection.subject, role, rank, a.set, a.attempt, a.item, repr(a.success_time_s),
                        repr(a.duration_s), selection.rules[role], (rel / f"{a.item}.csv").as_posix(), ""])
    atomic_write_text(path, buf.getvalue())


def read_selection(path: str | Path) -> Selection:
    """A selection.csv back as a Selection (the pipeline plans its task definitions from it)."""
    path = Path(path)
    try:
        rows = list(csv.DictReader(path.read_text().splitlines()))
    except OSError as exc:
        raise InputError(f"{path}: cannot read the selection table ({exc.strerror}).") from None
    if not rows or set(SELECTION_COLUMNS) - set(rows[0]):
        raise InputError(f"{path}: not a selection table; the header must be {','.join(SELECTION_COLUMNS)}.")
    selection = Selection(rows[0]["subject"])
    for r in rows:
        role = r["role"]
        if r["note"]:
            selection.notes[role] = r["note"]
            continue
        selection.demos(role).append(Attempt(int(r["set"]), int(r["attempt"]), float(r["success_time_s"]),
                                             float(r["duration_s"]), "" if r["rule"] != "labelled" else role))
        selection.rules[role] = r["rule"]
    return selection


def demo_paths(path: str | Path, role: str) -> list[Path]:
    """The trajectory files of a role's demonstrations listed in a selection.csv."""
    path = Path(path)
    return [path.parent / r["demo"] for r in csv.DictReader(path.read_text().splitlines())
            if r["role"] == role and r["demo"]]
