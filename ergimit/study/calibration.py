"""Calibration of the simulated participants: targets fixed in advance, measurements, and the report.

The targets (TARGETS, also in docs/participants.md) were set from the real operator's recordings
and the paper's protocol before the model was tuned, and before any reconstruction was run:
(a) the skilled end of the population against the real operator's trials over their first 10 s
(ergimit/data/real_operator_summary.csv, made by `summarize_recordings` from the lab's ROS
exports), (b) the novice population across sets. `calibration_report` measures a study folder
and writes calibration.md, calibration.json, the per-attempt table and the figures.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.ndimage import median_filter

from ..errors import InputError
from ..evaluation import first_success, success_time
from ..trajectories import Trajectory, atomic_write_text, format_rows
from .format import attempt_trajectory, read_study
from .import_ros import read_ros_export
from .simulate import Participant

WINDOW = 10.0        # s: the real timed trials last 10 s, so attempts are compared over their first 10 s
COMPLETE = 9.5       # s: a real trial this long covers the window (restarted attempts last < 5 s)
PEAK_FILTER = 9      # samples (0.15 s at 60 Hz): running median before the peak pendulum speed
SKILLED_SHARE = 0.25  # the skilled end: this share of participants, highest skill at the last attempt
MEASURES = ("first_success", "success_time", "x_range", "max_abs_x", "peak_theta_dot", "max_abs_theta_dot")
COMPARED = ("first_success", "success_time", "x_range", "peak_theta_dot")   # against the real operator
SUMMARY_SOURCE = ("real operator (one experienced person, Phantom Omni stylus) from the public ROS package "
                  "fitzsi28/trep_omni_cart, folder trajectories/ (copy in /work/shared/data/real-cartpole); "
                  "one row per trial, measures over the first 10 s (ergimit.study.calibration.summarize_recordings)")


@dataclass(frozen=True)
class Target:
    """A bound on one number of `population_stats`, with what it means and where the bound comes from."""

    key: str
    lo: float | None
    hi: float | None
    text: str
    source: str

    def met(self, value: float) -> bool:
        return (self.lo is None or value >= self.lo) and (self.hi is None or value <= self.hi)

    def bound(self) -> str:
        if self.lo is not None and self.hi is not None:
            return f"[{self.lo:g}, {self.hi:g}]"
        return f">= {self.lo:g}" if self.lo is not None else f"<= {self.hi:g}"


_REAL = "real operator, 29 trials of >= 9.5 s, first 10 s"
TARGETS = (
    Target("skilled_reach_rate", 0.772, None, "skilled: share of attempts reaching the success set in 10 s",
           f"{_REAL}: 27 of 29 reach it; 95% Clopper-Pearson lower bound"),
    Target("skilled_first_success_median", 2.033, 3.892, "skilled: median time to the first success (s)",
           f"{_REAL}: interquartile range"),
    Target("skilled_success_time_median", 0.300, 1.267, "skilled: median success time in 10 s (s)",
           f"{_REAL}: interquartile range"),
    Target("skilled_x_range_median", 4.345, 5.849, "skilled: median cart excursion max x - min x in 10 s (m)",
           f"{_REAL}: interquartile range"),
    Target("skilled_peak_theta_dot_median", 4.861, 5.633,
           "skilled: median peak |theta_dot| in 10 s after a 0.15 s running median (rad/s)",
           f"{_REAL}: interquartile range"),
    Target("set1_success_rate", None, 0.5, "population: share of set-1 attempts with any success time",
           "protocol: set 1 is mostly failures (paper: set 1 is on average the worst set)"),
    Target("last_minus_first_success_rate", 0.2, None, "population: set-3 minus set-1 share of successful attempts",
           "protocol: set 3 clearly better (paper: on average the best set); 0.2 is a judgement"),
    Target("last_set_success_rate", None, 0.9, "population: share of set-3 attempts with any success time",
           "protocol: set 3 imperfect (positives are 'possibly suboptimal'); 0.9 is a judgement"),
    Target("min_set1_failures", 3, None, "population: fewest unsuccessful set-1 attempts of any participant",
           "paper: 3 negative demonstrations (unsuccessful set-1 attempts) per subject"),
    Target("min_last_set_successes", 3, None, "population: fewest successful set-3 attempts of any participant",
           "paper: 3 positive demonstrations ('at least somewhat successful') per subject"),
    Target("best3_success_time_median", 2.0, 15.0,
           "population: median over participants of the mean success time of their 3 best set-3 attempts (s)",
           "paper: Subject 6's 3 best set-3 attempts average 5.6 s; the range around it is a judgement"),
)


def summary_path() -> Path:
    """The committed summary of the real operator's recordings."""
    return Path(str(resources.files("ergimit") / "data" / "real_operator_summary.csv"))


# ---------------------------------------------------------------------------------------------
# Measures of one attempt
# ---------------------------------------------------------------------------------------------


def attempt_measures(traj: Trajectory, window: float | None = WINDOW) -> dict:
    """Outcomes of one attempt over its first `window` seconds (all of it if None).

    first_success and success_time as in ergimit.evaluation (NaN if never); x_range: max - min
    cart position (origin-free: the real rig starts wherever the stylus is); peak_theta_dot:
    max |theta_dot| after a 0.15 s running median (the rig's theta_dot has one-sample spikes from
    stylus jitter); max_abs_theta_dot: the raw maximum.
    """
    if window is not None:
        keep = traj.t - traj.t[0] < window - 1e-9
        traj = Trajectory(traj.t[keep], traj.states[keep], traj.u[keep], traj.state_names, traj.input_names)
    x, theta_dot = traj.column("x"), traj.column("theta_dot")
    first = first_success(traj)
    return {
        "first_success": np.nan if first is None else first,
        "success_time": success_time(traj),
        "x_range": float(np.ptp(x)),
        "max_abs_x": float(np.max(np.abs(x))),
        "peak_theta_dot": float(np.max(np.abs(median_filter(theta_dot, PEAK_FILTER, mode="nearest")))),
        "max_abs_theta_dot": float(np.max(np.abs(theta_dot))),
    }


def attempt_table(attempts) -> pd.DataFrame:
    """One row per (subject, set, attempt, Trajectory): duration, MEASURES over the whole attempt,
    and `w10_<measure>` over its first WINDOW seconds."""
    rows = []
    for subject, set_, attempt, traj in attempts:
        rows.append({"subject": subject, "set": set_, "attempt": attempt, "duration": traj.duration,
                     **attempt_measures(traj, window=None),
                     **{f"w10_{k}": v for k, v in attempt_measures(traj).items()}})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------------
# The real operator
# ---------------------------------------------------------------------------------------------


def summarize_recordings(folder: str | Path) -> pd.DataFrame:
    """One row per trial of the ROS exports under `folder`: file, trial, duration, MEASURES (first 10 s).

    Trials are cleaned by `import_ros.read_ros_export` (split where the clock falls back, repeated
    clock values and the zero placeholder row dropped).
    """
    folder = Path(folder)
    files = sorted(folder.rglob("*.csv"))
    if not files:
        raise InputError(f"{folder}: no ROS export (*.csv) under this folder.")
    rows = []
    for path in files:
        for trial in read_ros_export(path):
            traj = attempt_trajectory(trial.frame)
            measures = {k: round(v, 6) for k, v in attempt_measures(traj).items()}
            rows.append({"file": path.relative_to(folder).as_posix(), "trial": trial.index,
                         "duration": round(traj.duration, 6), **measures})
    return pd.DataFrame(rows)


def write_summary(frame: pd.DataFrame, path: str | Path, source: str = SUMMARY_SOURCE) -> None:
    """The summary CSV with a comment line naming its source (floats in the project's fixed format)."""
    numeric = ["duration", *MEASURES]
    body = format_rows(numeric, frame[numeric].to_numpy(float)).splitlines()
    lines = [f"# {source}", "file,trial," + body[0]]
    lines += [f"{f},{int(i)},{b}" for f, i, b in zip(frame["file"], frame["trial"], body[1:])]
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_summary(path: str | Path | None = None) -> pd.DataFrame:
    """A per-trial summary written by `write_summary` (default: the committed real-operator one)."""
    path = summary_path() if path is None else Path(path)
    try:
        frame = pd.read_csv(path, comment="#")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: cannot read the trial summary ({exc}).") from None
    missing = [c for c in ("duration", *MEASURES) if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing column {missing[0]!r}; a trial summary has file, trial, duration, "
                         f"{', '.join(MEASURES)}.")
    return frame


def reference_trials(summary: pd.DataFrame) -> pd.DataFrame:
    """The real trials the targets use: every trial that lasted at least COMPLETE seconds.

    Shorter ones are restarts (1.5-4.5 s) or recordings stopped at the first success, whose first
    10 s are not comparable with a simulated attempt's.
    """
    return summary[summary["duration"] >= COMPLETE].reset_index(drop=True)


def real_reference(real: str | Path | None = None) -> tuple[pd.DataFrame, str]:
    """The real trials to compare with and a line naming them: a summary CSV (default: the committed
    one), a folder of ROS exports, or a study folder (study.yaml, its attempts' first 10 s)."""
    if real is None:
        return reference_trials(read_summary()), f"committed summary {summary_path().name}"
    real = Path(real)
    if real.is_file():
        return reference_trials(read_summary(real)), f"summary {real}"
    if (real / "study.yaml").is_file():
        study = read_study(real)
        table = attempt_table((s, st, a, attempt_trajectory(rows)) for s, st, a, rows in study.iter_attempts())
        table = table.drop(columns=list(MEASURES)).rename(columns={f"w10_{m}": m for m in MEASURES})
        return reference_trials(table), f"study folder {real}"
    if real.is_dir():
        return reference_trials(summarize_recordings(real)), f"ROS exports under {real}"
    raise InputError(f"{real}: no such file or folder; --real takes a summary CSV, a folder of ROS exports "
                     f"or a study folder.")


# ---------------------------------------------------------------------------------------------
# The simulated population
# ---------------------------------------------------------------------------------------------


def skilled_subjects(skill: pd.Series) -> list[str]:
    """The skilled end: the top SKILLED_SHARE of participants by skill (at least one), ties by id."""
    n = max(1, int(round(SKILLED_SHARE * len(skill))))
    order = sorted(skill.index, key=lambda s: (-skill[s], s))
    return order[:n]


def population_stats(table: pd.DataFrame, skill: pd.Series, sets: int) -> dict:
    """Every number a target refers to, from an `attempt_table` and skill by subject.

    An attempt is successful if it has any success time (the selection's rule for positives;
    negatives are attempts with none).
    """
    ok = table["success_time"] > 0
    by_set = [float(ok[table["set"] == s].mean()) for s in range(1, sets + 1)]
    first, last = table["set"] == 1, table["set"] == sets
    best3 = table[last].groupby("subject")["success_time"].apply(lambda v: float(np.sort(v.to_numpy())[-3:].mean()))
    top = skilled_subjects(skill)
    skilled = table[last & table["subject"].isin(top)]
    stats = {
        "success_rate_by_set": by_set,
        "set1_success_rate": by_set[0],
        "last_set_success_rate": by_set[-1],
        "last_minus_first_success_rate": by_set[-1] - by_set[0],
        "min_set1_failures": int((~ok & first).groupby(table["subject"]).sum().min()),
        "min_last_set_successes": int((ok & last).groupby(table["subject"]).sum().min()),
        "best3_success_time_median": float(best3.median()),
        "skilled_subjects": top,
        "skilled_attempts": int(len(skilled)),
        "skilled_reach_rate": float((skilled["w10_success_time"] > 0).mean()),
    }
    for m in MEASURES:
        stats[f"skilled_{m}_median"] = float(np.nanmedian(skilled[f"w10_{m}"]))
    return stats


def real_stats(reference: pd.DataFrame) -> dict:
    """The real operator's numbers on the same keys (reach rate, medians and quartiles)."""
    stats = {"real_trials": int(len(reference)), "real_reach_rate": float((reference["success_time"] > 0).mean())}
    for m in MEASURES:
        v = reference[m].dropna().to_numpy()
        stats[f"real_{m}_quartiles"] = [float(q) for q in np.percentile(v, [25, 50, 75])]
    return stats


def check_targets(stats: dict) -> list[dict]:
    """Each target with the measured value and whether it is met."""
    return [{**asdict(t), "bound": t.bound(), "value": stats[t.key], "met": t.met(stats[t.key])} for t in TARGETS]


def study_skill(study) -> pd.Series:
    """Skill at the last attempt of every simulated participant (participants.csv holds the traits)."""
    table = study.participants
    names = [f.name for f in fields(Participant) if f.name != "subject"]
    missing = [c for c in names if c not in table.columns]
    if missing:
        raise InputError(f"{study.folder / 'participants.csv'}: missing column {missing[0]!r}; calibration needs "
                         f"a simulated study whose participants.csv lists the model's traits.")
    practice = int(study.protocol["sets"]) * int(study.protocol["attempts_per_set"]) - 1
    return pd.Series({row["subject"]: Participant(row["subject"], **{k: float(row[k]) for k in names}).skill(practice)
                      for _, row in table.iterrows()})


# ---------------------------------------------------------------------------------------------
# The report
# ---------------------------------------------------------------------------------------------


def calibration_report(study_dir: str | Path, out_dir: str | Path, real: str | Path | None = None) -> dict:
    """Measure a simulated study against the targets; write calibration.md/.json, attempts.csv, figures (PNG and
    PDF, drawn by ergimit/figures/calibration.py)."""
    from ..figures.calibration import learning_figure, population_figure, skilled_figure
    from ..figures.style import savefig

    study = read_study(study_dir)
    out = Path(out_dir)
    table = attempt_table((s, st, a, attempt_trajectory(rows)) for s, st, a, rows in study.iter_attempts())
    skill = study_skill(study)
    sets = int(study.protocol["sets"])
    stats = population_stats(table, skill, sets)
    reference, real_name = real_reference(real)
    stats.update(real_stats(reference))
    results = check_targets(stats)
    skilled = table[(table["set"] == sets) & table["subject"].isin(stats["skilled_subjects"])]
    figures = {"population": savefig(population_figure(table, sets), out / "calibration_population")[0],
               "learning": savefig(learning_figure(table, int(study.protocol["attempts_per_set"])),
                                   out / "calibration_learning")[0],
               "skilled": savefig(skilled_figure(skilled, reference, results, COMPARED),
                                  out / "calibration_skilled")[0]}
    _write_attempts(table, out / "calibration_attempts.csv")
    report = {"study": str(study_dir), "study_name": study.name, "real": real_name, "stats": stats,
              "targets": results, "figures": {k: v.name for k, v in figures.items()}}
    atomic_write_text(out / "calibration.json", json.dumps(report, indent=1, default=float) + "\n")
    atomic_write_text(out / "calibration.md", _markdown(report))
    return report


def _write_attempts(table: pd.DataFrame, path: Path) -> None:
    """The per-attempt table as CSV (subject, set, attempt, then the measures in the fixed float format)."""
    columns = [c for c in table.columns if c not in ("subject", "set", "attempt")]
    body = format_rows(columns, table[columns].to_numpy(float)).splitlines()
    keys = [f"{s},{int(st)},{int(a)}" for s, st, a in zip(table["subject"], table["set"], table["attempt"])]
    lines = ["subject,set,attempt," + body[0]] + [f"{k},{b}" for k, b in zip(keys, body[1:])]
    atomic_write_text(path, "\n".join(lines) + "\n")


def _markdown(report: dict) -> str:
    stats = report["stats"]
    met = sum(r["met"] for r in report["targets"])
    lines = [f"# Calibration of the simulated participants: {report['study_name']}", "",
             f"Study `{report['study']}`; real operator: {report['real']} ({stats['real_trials']} trials). "
             f"Targets and model: docs/participants.md. **{met} of {len(report['targets'])} targets met.**", "",
             "| target | bound | value | met | source of the bound |", "|---|---|---|---|---|"]
    for r in report["targets"]:
        verdict = "yes" if r["met"] else "**no**"
        lines.append(f"| {r['text']} | {r['bound']} | {r['value']:.3g} | {verdict} | {r['source']} |")
    lines += ["", "Success rate by set (share of attempts with any success time): "
              + ", ".join(f"set {i}: {v:.3f}" for i, v in enumerate(stats["success_rate_by_set"], start=1)) + ".",
              f"Skilled end: {', '.join(stats['skilled_subjects'])} (their {stats['skilled_attempts']} last-set "
              f"attempts, first 10 s).", "",
              "| measure (first 10 s) | skilled model median | real median | real quartiles |", "|---|---|---|---|"]
    for m in MEASURES:
        q = stats[f"real_{m}_quartiles"]
        lines.append(f"| {m} | {stats[f'skilled_{m}_median']:.3g} | {q[1]:.3g} | {q[0]:.3g} - {q[2]:.3g} |")
    lines += ["", f"![success by set]({report['figures']['population']})", "",
              f"![learning]({report['figures']['learning']})", "",
              f"![skilled model vs real operator]({report['figures']['skilled']})", ""]
    return "\n".join(lines)
