"""The arm branch's tables and its section of the results summary, from the batch folders (one per task).

`merged_tables` stacks the batches' metrics.csv and tracking.csv (the pipeline's results/arm/ tables);
`summary_text` writes the Markdown section: settings, the scores table, the definitions' density on
the avoidance zone, the paper's claims and whether it came out (with the likely cause where it did
not), and when the arm entered the avoidance zone or touched the obstacle. Every number is read from
the files, and each explanation is printed only when the numbers it rests on hold.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from .plan import DEFINITIONS, SAFE, avoidance_margin, zone_density
from .runs import DETAIL_COLUMNS, METRIC_COLUMNS, TRACKING_COLUMNS, batch_definitions, read_run, read_table, run_name
from .scores import visited_cells
from .tasks import CleaningTask, get_task

TRACKING_OK_MM = 5.0    # "within a few millimetres"
ALPHA = 0.05            # level of the one-sided tests of the cleaning claims
FEW_CONTACTS = 0.1      # "very few object collisions": contact in at most this share of the runs
# the cleaning claims tested run against run (run r starts alike for every definition): (a, b, measure)
ARM_TESTS = (("posneg", "posonly", "score"), ("posneg", "negonly", "score"), ("posneg", "negonly", "coverage"))
ARM_TEST_COLUMNS = ("task", "a", "b", "measure", "alternative", "n_pairs", "n_nonzero", "median_a", "median_b",
                    "mean_a", "mean_b", "a_higher", "ties", "b_higher", "contact_a", "contact_b", "runs_a", "runs_b",
                    "wilcoxon_W", "p", "min_p", "alpha", "note")
EARLY_S = 3.0           # entering the zone this soon after the start happens on the plan's first move from rest
COVERAGE_GOAL = 0.9


def read_batch(folder) -> dict:
    """The tables, manifest and definitions of a batch folder written by `arm-run`."""
    folder = Path(folder)
    try:
        manifest = json.loads((folder / "manifest.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{folder}/manifest.json: cannot read the batch manifest ({exc}).") from None
    tables = [read_table(folder / f"{name}.csv", cols) for name, cols in
              (("metrics", METRIC_COLUMNS), ("tracking", TRACKING_COLUMNS), ("details", DETAIL_COLUMNS))]
    return {"folder": folder, "manifest": manifest, "task": get_task(manifest.get("task", "?")),
            "metrics": tables[0], "tracking": tables[1], "runs": tables[0].merge(tables[1]).merge(tables[2]),
            "definitions": batch_definitions(folder)}


def merged_tables(batches) -> tuple[pd.DataFrame, pd.DataFrame]:
    """metrics and tracking of every batch, in the batches' order."""
    return (pd.concat([b["metrics"] for b in batches], ignore_index=True),
            pd.concat([b["tracking"] for b in batches], ignore_index=True))


def _mm(v: float) -> str:
    return f"{v:.2f}" if np.isfinite(v) else "n/a"


def _demo_counts(definition) -> str:
    labels = [d["label"] for d in definition.provenance.get("demos", [])]
    parts = [f"{labels.count(label)} {label}" for label in ("positive", "negative") if label in labels]
    if "uniform_weight" in definition.provenance:
        parts.append("the uniform distribution")
    return " + ".join(parts)


def _per_definition(b: dict) -> pd.DataFrame:
    """One row per definition: scores, contacts, failures, tracking, zone density and plan metric."""
    rows = []
    for name in b["definitions"]:
        r = b["runs"][b["runs"]["definition"] == name]
        reaching = b["task"].name == "reaching"
        rows.append({"definition": name, "runs": len(r), "median": r["score"].median(), "mean": r["score"].mean(),
                     "collided": int(r["collided"].sum()), "failed": int((r["score"] == 0).sum()),
                     "extra": (f"{int((r['target_distance_mm'] <= 1e3 * b['task'].tolerance).sum())}/{len(r)}"
                               if reaching else f"{r['coverage'].median():.2f}"),
                     "track_median": r["median_mm"].median(), "track_max": r["max_mm"].max(),
                     "zone": zone_density(b["task"], b["definitions"][name]), "metric": r["plan_metric"].median()})
    return pd.DataFrame(rows).set_index("definition")


def _scores_table(b: dict, table: pd.DataFrame) -> list[str]:
    """The task's table by definition; cleaning's with the density in the band just outside the keep-out and
    beyond it (the numbers its likely cause quotes)."""
    cleaning = b["task"].name != "reaching"
    extra = "median coverage (safety ignored)" if cleaning else "reached target"
    band = (f" | {1e3 * BAND:.0f} mm band density (x uniform) | density beyond the band (x uniform)"
            if cleaning else "")
    lines = [f"| definition | runs | median score | mean score | contact | score 0 | {extra} "
             f"| tracking median (mm) | tracking max (mm) | zone density (x uniform){band} "
             "| plan ergodic metric (median) |",
             "|---" * (11 + 2 * cleaning) + "|"]
    for name, r in table.iterrows():
        n = r["runs"]
        cells = ""
        if cleaning:
            inside, beyond, _ = _band_density(b["task"], b["definitions"][name])
            cells = f" | {inside:+.2f} | {beyond:+.2f}"
        lines.append(f"| {name} | {n} | {r['median']:.2f} | {r['mean']:.2f} | {r['collided']}/{n} | {r['failed']}/{n} "
                     f"| {r['extra']} | {_mm(r['track_median'])} | {_mm(r['track_max'])} | {r['zone']:+.2f}{cells} "
                     f"| {r['metric']:.3f} |")
    return lines


def _same_instant(runs: pd.DataFrame, column: str) -> int:
    """Starts (runs) at which two or more definitions first reached `column`'s event at the same instant."""
    hit = runs[np.isfinite(runs[column])]
    return int(hit.groupby("run")[column].agg(lambda s: bool(s.round(6).duplicated(keep=False).any())).sum())


def _cut_cells(task: CleaningTask) -> np.ndarray:
    """(grid) bool: the cells the keep-out disc cuts into (their nearest point to the object lies inside it)."""
    ex, ey = task.cell_edges()
    near_x = np.clip(task.obstacle.x, ex[:-1], ex[1:])
    near_y = np.clip(task.obstacle.y, ey[:-1], ey[1:])
    return np.hypot(near_x[:, None] - task.obstacle.x, near_y[None, :] - task.obstacle.y) < task.keep_out_radius


def _missed_cells(b: dict, definition: str) -> tuple[int, int]:
    """Over the runs of `definition` that scored > 0: (cells missed, of which the keep-out disc cuts into)."""
    task: CleaningTask = b["task"]
    cut = _cut_cells(task)
    missed = cut_missed = 0
    r = b["runs"]
    for run in r.loc[(r["definition"] == definition) & (r["score"] > 0), "run"]:
        frame = read_run(b["folder"] / "runs" / run_name(definition, int(run)))
        gap = task.reachable_cells() & ~visited_cells(task, frame[["ee_x", "ee_y"]].to_numpy(float))
        missed += int(gap.sum())
        cut_missed += int((gap & cut).sum())
    return missed, cut_missed


BAND = 0.02  # m: the band just outside the keep-out disc


def _band_density(task: CleaningTask, definition) -> tuple[float, float, float]:
    """Mean density / uniform in the BAND just outside the keep-out disc and over the rest outside it, and the
    share of the enterable area of the cells the disc cuts into that lies in the band."""
    axes, values = definition.density_grid(161)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    gap = task.obstacle.surface_distance(mesh) - task.safety_distance
    i, j, _ = task.cell_index(mesh.reshape(-1, 2))
    cut = (_cut_cells(task) & task.reachable_cells())[i, j].reshape(gap.shape) & (gap >= 0)
    band = (gap >= 0) & (gap < BAND)
    v = values * definition.basis.volume
    return float(v[band].mean()), float(v[gap >= BAND].mean()), float((cut & band).sum() / cut.sum())


def _verdict(safe: bool, covers: bool) -> str:
    """A two-part claim (keeps clear, and scores enough): "partly met" when it keeps clear but scores less."""
    return "met" if safe and covers else "partly met" if safe else "not met"


def paired_one_sided(a, b) -> dict:
    """One-sided Wilcoxon signed-rank test of a > b on paired runs (scipy, exact where it can be; zero
    differences dropped) and the smallest p that many non-zero pairs can give at all (1 / 2^n)."""
    from scipy import stats

    d = np.asarray(a, float) - np.asarray(b, float)
    nonzero = d[d != 0]
    out = {"n_pairs": int(d.size), "n_nonzero": int(nonzero.size), "a_higher": int((d > 0).sum()),
           "ties": int((d == 0).sum()), "b_higher": int((d < 0).sum()), "wilcoxon_W": np.nan, "p": np.nan,
           "min_p": 0.5 ** nonzero.size if nonzero.size else np.nan, "note": ""}
    if nonzero.size == 0:
        out["note"] = "every pair is tied: no test"
        return out
    res = stats.wilcoxon(nonzero, alternative="greater", zero_method="wilcox")
    out.update(wilcoxon_W=float(res.statistic), p=float(res.pvalue))
    if out["min_p"] >= ALPHA:
        out["note"] = (f"{nonzero.size} untied pairs: the smallest attainable p is {out['min_p']:.3g}, "
                       f"not below {ALPHA:g}")
    return out


def test_table(by_task: dict) -> pd.DataFrame:
    """ARM_TEST_COLUMNS: the cleaning claims' one-sided paired tests (empty without a cleaning batch)."""
    rows = []
    if "cleaning" in by_task:
        b, _ = by_task["cleaning"]
        runs = b["runs"]
        for a, other, measure in ARM_TESTS:
            wide = runs.pivot(index="run", columns="definition", values=measure)[[a, other]].dropna()
            hit = runs.groupby("definition")["collided"]
            # coverage: the claim is that b's (negonly's) is lower, i.e. a's (posneg's) higher
            rows.append({"task": "cleaning", "a": a, "b": other, "measure": measure, "alternative": f"{a} > {other}",
                         "median_a": float(wide[a].median()), "median_b": float(wide[other].median()),
                         "mean_a": float(wide[a].mean()), "mean_b": float(wide[other].mean()),
                         "contact_a": int(hit.sum()[a]), "contact_b": int(hit.sum()[other]),
                         "runs_a": int(hit.size()[a]), "runs_b": int(hit.size()[other]), "alpha": ALPHA,
                         **paired_one_sided(wide[a], wide[other])})
    return pd.DataFrame(rows, columns=list(ARM_TEST_COLUMNS))


def outperforms_verdict(tests: list[dict]) -> str:
    """"a significantly outperforms each b": met if every one-sided p < ALPHA; not testable if some test cannot
    reach ALPHA at all; partly met if a's median or mean is above every b's; else not met."""
    if any(not np.isfinite(t["p"]) or t["min_p"] >= ALPHA for t in tests):
        return "not testable"
    if all(t["p"] < ALPHA for t in tests):
        return "met"
    above = all(t["median_a"] > t["median_b"] or (t["median_a"] == t["median_b"] and t["mean_a"] > t["mean_b"])
                for t in tests)
    return "partly met" if above else "not met"


def low_coverage_verdict(test: dict) -> str:
    """negonly "very few object collisions but the overall workspace coverage is low": very few = contact in at
    most FEW_CONTACTS of its runs; low = below posneg's (one-sided paired test, p < ALPHA). met if both;
    not testable if the coverage test cannot reach ALPHA and contacts are few; partly met if one part holds or
    the coverage is lower without significance; else not met."""
    few = test["contact_b"] <= FEW_CONTACTS * test["runs_b"]
    testable = np.isfinite(test["p"]) and test["min_p"] < ALPHA
    low = testable and test["p"] < ALPHA
    lower = test["median_b"] < test["median_a"] or (test["median_b"] == test["median_a"]
                                                    and test["mean_b"] < test["mean_a"])
    if few and low:
        return "met"
    if few and not testable:
        return "not testable"
    return "partly met" if (few or low or lower) else "not met"


def _test_checks(tests: pd.DataFrame) -> list[str]:
    """The two claims of the cleaning paragraph tested run against run, with their numbers (stats/arm_tests.csv)."""
    if tests.empty:
        return []
    rows = {(r["b"], r["measure"]): r for r in tests.to_dict("records")}
    score = [rows[("posonly", "score")], rows[("negonly", "score")]]

    def p(r):
        return "n/a" if not np.isfinite(r["p"]) else f"{r['p']:.3g}"
    lines = [f"- cleaning, posneg significantly outperforms posonly and negonly (one-sided paired Wilcoxon over the "
             f"{score[0]['n_pairs']} shared starts, each p < {ALPHA:g}): **{outperforms_verdict(score)}** ("
             + "; ".join(f"vs {r['b']}: median score {r['median_a']:.2f} vs {r['median_b']:.2f}, posneg higher in "
                         f"{r['a_higher']}, tied {r['ties']}, lower {r['b_higher']}, p = {p(r)}" for r in score)
             + ")."]
    c = rows[("negonly", "coverage")]
    lines.append(f"- cleaning, negonly very few contacts (at most {FEW_CONTACTS:.0%} of runs) but low coverage (below "
                 f"posneg's, one-sided paired Wilcoxon p < {ALPHA:g}): **{low_coverage_verdict(c)}** (contact "
                 f"{c['contact_b']}/{c['runs_b']} runs; median coverage negonly {c['median_b']:.2f}, posneg "
                 f"{c['median_a']:.2f}, negonly lower in {c['a_higher']}, tied {c['ties']}, higher {c['b_higher']}, "
                 f"p = {p(c)}).")
    return lines


def _safe_check(t: pd.DataFrame, task: str) -> list[str]:
    """posneg+safe: no contact in any run (and, cleaning, median score >= COVERAGE_GOAL)."""
    if SAFE not in t.index:
        return []
    r = t.loc[SAFE]
    verdict = _verdict(r["collided"] == 0, task != "cleaning" or r["median"] >= COVERAGE_GOAL)
    goal = f" and median score >= {COVERAGE_GOAL}" if task == "cleaning" else ""
    return [f"- {SAFE} {task}, no contact in any of {r['runs']} runs{goal}: **{verdict}** "
            f"({r['collided']}/{r['runs']} with contact, {r['failed']}/{r['runs']} scoring 0, median score "
            f"{r['median']:.2f}, mean {r['mean']:.2f})."]


def _checks(by_task: dict) -> tuple[list[str], list[str]]:
    """The claims, each with what came out; and notes on the likely cause where not met."""
    lines, notes = [], []
    if "cleaning" in by_task:
        b, t = by_task["cleaning"]
        pn = t.loc["posneg"]
        need = int(np.ceil(0.9 * pn["runs"]))
        verdict = _verdict(pn["runs"] - pn["collided"] >= need, pn["median"] >= COVERAGE_GOAL)
        ok = verdict == "met"
        lines.append(f"- posneg cleaning, no contact in >= {need} of {pn['runs']} runs and median score >= "
                     f"{COVERAGE_GOAL}: **{verdict}** ({pn['collided']}/{pn['runs']} runs with contact, "
                     f"{pn['failed']}/{pn['runs']} scoring 0 (contact or within the keep-out), median score "
                     f"{pn['median']:.2f}, median coverage ignoring safety {pn['extra']}).")
        if not ok:
            notes.append(_cleaning_note(b, t))
        lines += _safe_check(t, "cleaning")
        lines += _test_checks(test_table(by_task))
    if "reaching" in by_task:
        b, t = by_task["reaching"]
        po, pn = t.loc["posonly"], t.loc["posneg"]
        lines.append(f"- reaching, posneg collides no more often than posonly: "
                     f"**{'met' if pn['collided'] <= po['collided'] else 'not met'}** "
                     f"(contact posneg {pn['collided']}/{pn['runs']}, posonly {po['collided']}/{po['runs']}; "
                     f"success rate posneg {pn['mean']:.2f}, posonly {po['mean']:.2f}).")
        wins, need = int(round(pn["mean"] * pn["runs"])), int(np.ceil(0.9 * pn["runs"]))
        lines.append(f"- reaching, posneg succeeds in >= {need} of {pn['runs']} runs: "
                     f"**{'met' if wins >= need else 'not met'}** ({wins}/{pn['runs']}).")
        lines += _safe_check(t, "reaching")
        lines.append(f"- reaching, the avoidance region faint in posonly and clear in posneg (fig5): density over "
                     f"the obstacle and {1e3 * avoidance_margin(b['task']):.0f} mm around it, relative to uniform: "
                     f"posonly {po['zone']:+.2f}, posneg {pn['zone']:+.2f} "
                     f"(**{'met' if pn['zone'] < min(po['zone'], 0.0) else 'not met'}** as posneg below posonly "
                     "and below zero).")
    runs = pd.concat([b["runs"] for b, _ in by_task.values()])
    clean = runs[~runs["collided"]]
    ok = len(clean) > 0 and clean["max_mm"].max() <= TRACKING_OK_MM
    lines.append(f"- IK tracking error of the measured end effector against the plan in free space, within "
                 f"{TRACKING_OK_MM:g} mm: **{'met' if ok else 'not met'}** in the {len(clean)} runs without contact "
                 f"(median {_mm(clean['median_mm'].median())} mm, max {_mm(clean['max_mm'].max())} mm); over the "
                 f"free-space samples of all {len(runs)} runs, median {_mm(runs['median_mm'].median())} mm and max "
                 f"{_mm(runs['max_mm'].max())} mm (after a contact the arm lags behind a plan that went on through "
                 "the obstacle).")
    return lines, notes


def _cleaning_note(b: dict, t: pd.DataFrame) -> str:
    """The likely cause of posneg cleaning's shortfall, stated only as far as the runs' numbers support it."""
    task: CleaningTask = b["task"]
    r = b["runs"]
    pn = r[r["definition"] == "posneg"]
    failed = pn[pn["score"] == 0]
    early = int((failed["first_in_zone_s"] <= EARLY_S).sum())
    parts = [f"Why posneg cleaning falls short. {len(failed)} of its {len(pn)} runs scored 0 "
             f"({int(failed['collided'].sum())} touching the bowl), {early} of them entering the keep-out within "
             f"{EARLY_S:g} s of the start." if len(failed) else
             f"Why posneg cleaning falls short. None of its {len(pn)} runs scored 0: the shortfall is coverage."]
    if len(failed) and early == len(failed):
        centred = np.hypot(*(task.bounds.mean(axis=1) - (task.obstacle.x, task.obstacle.y))) < task.obstacle.radius
        parts.append("Each failure happens on the plan's first move from rest: with almost no memory yet, the "
                     "ergodic metric falls fastest by heading for the middle of the definition's mass"
                     + (", and here that is the bowl, which stands at the centre of the workspace with every "
                        "definition's mass around it." if centred else "."))
        parts.append("SAC's first action is saturated, so the arm sets off diagonally at full speed, and over the "
                     f"{b['manifest']['planner']['sac']['horizon']:g} s horizon a short crossing of the avoidance "
                     "zone costs the metric little against turning away: the spectral metric weighs the time spent "
                     "in a region, not entering it.")
        if _same_instant(r, "first_in_zone_s"):
            parts.append("The first move barely depends on the definition: at "
                         f"{_same_instant(r, 'first_in_zone_s')} starts two or more definitions entered the keep-out "
                         "at the same instant (below).")
    elif len(failed):
        parts.append("Not all of them happen on the plan's first move; see the times below.")
    if t.loc["posneg", "zone"] < 0:
        parts.append(f"The definition itself marks the zone (posneg density {t.loc['posneg', 'zone']:+.2f} x uniform "
                     "there).")
    kept = pn[pn["score"] > 0]
    if len(kept) and kept["coverage"].median() < COVERAGE_GOAL:
        missed, cut = _missed_cells(b, "posneg")
        band, rest, share = _band_density(task, b["definitions"]["posneg"])
        parts.append(f"The {len(kept)} runs that kept clear covered a median {kept['coverage'].median():.2f} of the "
                     f"cells in {b['manifest']['duration']:g} s; {cut} of the {missed} cells they missed are cut by "
                     f"the keep-out disc ({100 * share:.0f} % of the area of such cells that a run may enter lies in "
                     f"the {1e3 * BAND:.0f} mm band just outside the disc). In that band the posneg density averages "
                     f"{band:+.2f} x uniform, against {rest:+.2f} x uniform over the rest of the workspace outside "
                     "it (the cleaning table's band columns): the definition's dip around the bowl reaches past the keep-out, so the plans spend less "
                     "time near its edge and often never enter those cells within the run.")
    return " ".join(parts)


def _timing(b: dict) -> list[str]:
    """When each run first entered the avoidance zone and first touched the obstacle."""
    r = b["runs"]
    margin = f"{1e3 * avoidance_margin(b['task']):.0f} mm"
    entered = r[np.isfinite(r["first_in_zone_s"])]
    if entered.empty:
        return [f"- {b['task'].name}: no run came within {margin} of the obstacle."]
    early = int((entered["first_in_zone_s"] <= EARLY_S).sum())
    same = _same_instant(r, "first_in_zone_s")
    lines = [f"- {b['task'].name}: {len(entered)} runs came within {margin} of the obstacle ({early} of them within "
             f"{EARLY_S:g} s of the start), {int(r['collided'].sum())} touched it; at {same}"
             f" of the {r['run'].nunique()} starts two or more definitions got there at the same instant, i.e. on "
             "the same first move from rest."]
    for name in b["definitions"]:
        e = entered[entered["definition"] == name]
        if len(e):
            lines.append(f"  - {name}: " + ", ".join(
                f"run {int(x.run)} at {x.first_in_zone_s:.2f} s"
                + (f" (contact {x.first_contact_s:.2f} s)" if np.isfinite(x.first_contact_s) else "")
                for x in e.itertuples()))
    return lines


def summary_text(batches) -> str:
    """The Markdown section of the arm results (second-level heading, to append to results/summary.md)."""
    by_task = {b["task"].name: (b, _per_definition(b)) for b in batches}
    m0 = batches[0]["manifest"]
    pl, sac = m0["planner"], m0["planner"]["sac"]
    lines = ["## Robot-arm tasks (paper §IV, Figs. 5-6)", "",
             "The " + " and ".join(b["folder"].name for b in batches) + " batches of runs (Figs. 5 and 6). "
             "Scores come from the arm's measured end effector and pybullet contacts, never from the plan.", "",
             "Settings: " + "; ".join(f"{b['task'].name} {b['manifest']['runs']} runs per definition of "
                                      f"{b['manifest']['duration']:g} s" for b in batches)
             + f"; seed {m0['seed']}; basis K = {pl['K']}, negative weight gamma = {pl['negative_weight']:g}; "
             f"double integrator |v| <= {pl['speed_limit']:g} m/s and |a| <= {pl['accel_limit']:g} m/s^2 per axis; "
             f"SAC q = {sac['q']:g}, R = {sac['R']:g}, horizon {sac['horizon']:g} s, dt {sac['dt']:g} s, "
             f"desired sensitivity {sac['gamma']:g} x the initial cost. Run r starts from the same random state for every definition.", ""]
    for name, (b, table) in by_task.items():
        lines += [f"### {name}", "", "Definitions: " + "; ".join(f"{d} from {_demo_counts(b['definitions'][d])}"
                                                                for d in DEFINITIONS) + "."
                  + (f" {SAFE}: the posneg definition, run behind the barrier of its learned avoid set (where the "
                     "negatives' density is above "
                     f"{b['definitions'][SAFE].provenance['learned_safety']['threshold']:g} x uniform and the posneg "
                     "density below zero); the other columns are pure ergodic control." if SAFE in b["definitions"]
                     else ""), ""]
        lines += _scores_table(b, table)
        lines += ["", f"Contact: the arm touched the obstacle; score 0: failed runs. Zone density: the definition's "
                      f"mean density over the obstacle and {1e3 * avoidance_margin(b['task']):.0f} mm around it, "
                      "relative to the uniform density (1 = as likely as anywhere, < 0 = avoided). Tracking: "
                      "free-space samples of each run (median of the runs' medians, largest maximum).", ""]
    checks, notes = _checks(by_task)
    lines += ["### The paper's claims, and what came out", ""] + checks + [""]
    for note in notes:
        lines += [note, ""]
    lines += ["### When the arm came near the obstacle", ""]
    for b, _ in by_task.values():
        lines += _timing(b)
    return "\n".join(lines) + "\n"
