"""The baselines in the study: each subject's training sets, policies and closed-loop runs.

A baseline's training set is the demonstrations of one of the subject's task definitions
(`ergimit.baselines.TRAINING_DEFINITION`), read from the subject's selection.csv exactly as rule `learn`
reads them: bc and bc-knn take posonly's positives, bc-neg posneg's positives and negatives; the expert
subject's one definition (its positives) trains bc and bc-knn. A definition the subject cannot learn
(too few demonstrations) gives no baseline either. Seed s trains the networks with seed s and runs every
policy from seed s's hanging start, as reconstruction seed s runs its definition.

Folder written by `write_subject_baselines` (results/baselines/<subject>/):
- `policies/<baseline>_<seed>.json`: the trained policy (ergimit.baselines.policy's format);
- `runs/<baseline>_<seed>.csv`: its closed-loop run (trajectory CSV, the reconstructions' columns).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from ..study.select import EXPERT, EXPERT_DEFINITIONS, SUBJECT_DEFINITIONS, demo_paths, read_selection
from . import BASELINE_SOURCES, TRAINING_DEFINITION, USES_NEGATIVES

_RUN = re.compile(r"^(?P<baseline>[a-z][a-z-]*)_(?P<seed>\d+)\.csv$")


def training_definition(subject: str, baseline: str) -> str | None:
    """The task definition whose demonstrations train `baseline` for `subject` (None: no such definition)."""
    if subject == EXPERT:
        return None if USES_NEGATIVES[baseline] else next(iter(EXPERT_DEFINITIONS))
    return TRAINING_DEFINITION[baseline]


def training_sets(selection_csv: str | Path) -> dict[str, dict[str, list[Path]]]:
    """{baseline: {"definition": name, "positive": [paths], "negative": [paths]}} of the baselines a subject's
    selection allows: the demonstrations of each baseline's definition, by the definition's roles."""
    selection = read_selection(selection_csv)
    plan = EXPERT_DEFINITIONS if selection.subject == EXPERT else SUBJECT_DEFINITIONS
    learnable = selection.learnable()
    out = {}
    for baseline in BASELINE_SOURCES:
        definition = training_definition(selection.subject, baseline)
        if definition is None or definition not in learnable:
            continue
        roles = plan[definition]
        out[baseline] = {"definition": definition,
                         **{role: demo_paths(selection_csv, role) if role in roles else [] for role in
                            ("positive", "negative")}}
    return out


def run_name(baseline: str, seed: int) -> str:
    return f"{baseline}_{int(seed)}.csv"


def baseline_runs(folder: str | Path) -> list[tuple[str, int, Path]]:
    """(baseline, seed, path) of a subject's baseline runs, by baseline (BASELINE_SOURCES order) then seed."""
    runs = Path(folder) / "runs"
    found = []
    for p in runs.iterdir() if runs.is_dir() else ():
        m = _RUN.match(p.name)
        if m and m["baseline"] in BASELINE_SOURCES:
            found.append((m["baseline"], int(m["seed"]), p))
    return sorted(found, key=lambda f: (BASELINE_SOURCES.index(f[0]), f[1]))


def write_subject_baselines(selection_csv: str | Path, plant, seeds, duration: float, config, out: str | Path,
                            log=print) -> None:
    """Train every baseline the selection allows, once a seed, run each closed loop; write `out` whole."""
    from ..trajectories import read_trajectory, write_trajectory
    from .learn import train_baseline
    from .policy import save_policy
    from .rollout import run_policy

    out = Path(out)
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "policies").mkdir(parents=True)
    (tmp / "runs").mkdir()
    for baseline, demos in training_sets(selection_csv).items():
        positives = [read_trajectory(p) for p in demos["positive"]]
        negatives = [read_trajectory(p) for p in demos["negative"]] if USES_NEGATIVES[baseline] else []
        for seed in seeds:
            policy = train_baseline(baseline, positives, negatives, seed, accel_limit=plant.accel_limit)
            policy.training["definition"] = demos["definition"]
            save_policy(tmp / "policies" / f"{baseline}_{int(seed)}.json", policy)
            run = run_policy(policy, plant, duration, seed, config)
            write_trajectory(tmp / "runs" / run_name(baseline, seed), run)
            derived = [d for d in policy.training["positives"] + policy.training.get("negatives", [])
                       if d["u"] != "recorded"]
            note = (f"; u derived from x_dot in {len(derived)} demos, "
                    f"{sum(d.get('dropped_beyond_accel_limit', 0) for d in derived)} of "
                    f"{sum(d['samples'] for d in derived)} samples beyond the plant's acceleration limit dropped"
                    if derived else "")
            log(f"{baseline} seed {seed}: trained on {len(positives)} positive and {len(negatives)} negative "
                f"demos of {demos['definition']}{note}, {len(run.t)} rows")
    shutil.rmtree(out, ignore_errors=True)
    tmp.replace(out)
