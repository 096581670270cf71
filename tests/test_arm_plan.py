"""Ergodic planning on the arm tasks: definitions from the demos, plans on the arm, batches, tables, figures."""

import json

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pybullet", reason="the arm planner executes on the pybullet arm (pip install -e .[arm])")

from ergimit.arm.operator import record_demo  # noqa: E402
from ergimit.arm.plan import (ARM_SAC, DEFINITIONS, ArmPlanner, execute_and_score, learn_definitions, plan,  # noqa: E402
                              run_start, zone_density)
from ergimit.arm.runs import METRIC_COLUMNS, RUN_COLUMNS, TRACKING_COLUMNS  # noqa: E402
from ergimit.arm.tasks import CLEANING, REACHING  # noqa: E402
from ergimit.arm.teleop import load_demos  # noqa: E402
from ergimit.cli import main  # noqa: E402
from ergimit.trajectories import Trajectory  # noqa: E402

# A few demonstrations of each task (the paper's full sets take ~15 s to record): seed 0, as arm-demos.
COUNTS = {"reaching": {"positive": 3, "negative": 2}, "cleaning": {"positive": 2, "negative": 1}}


@pytest.fixture(scope="module")
def demo_dirs(tmp_path_factory):
    """Folders pos_XX.csv / neg_XX.csv of a few scripted demonstrations per task."""
    root = tmp_path_factory.mktemp("arm_demos")
    dirs = {}
    for task in (REACHING, CLEANING):
        folder = root / task.name
        for label, n in COUNTS[task.name].items():
            for i in range(n):
                record_demo(task, label, i, 0).recording.write(folder / f"{label[:3]}_{i + 1:02d}.csv")
        dirs[task.name] = folder
    return dirs


@pytest.fixture(scope="module")
def batches(demo_dirs, tmp_path_factory):
    """A 1-run, 3-s batch per task written by the arm-run command."""
    out = tmp_path_factory.mktemp("arm_runs")
    for name, folder in demo_dirs.items():
        assert main(["arm-run", "--task", name, "--demos", str(folder), "--runs", "1", "--duration", "3",
                     "--seed", "4", "--safety", "learned", "--out", str(out / name)]) == 0
    return out


def test_posneg_puts_less_density_on_the_obstacle_than_posonly(demo_dirs):
    for task in (REACHING, CLEANING):
        defs = learn_definitions(task, load_demos(demo_dirs[task.name]))
        posonly, posneg = zone_density(task, defs["posonly"]), zone_density(task, defs["posneg"])
        # the positives go round the obstacle (posonly well below uniform there); the negatives push posneg lower
        assert posonly < 0.5
        assert posneg < posonly - 0.5
        assert posneg < 0


def test_posneg_uses_the_papers_demo_counts_first_positives_first():
    rng = np.random.default_rng(0)

    def fake(name):
        t = np.linspace(0.0, 10.0, 50)
        xy = CLEANING.bounds[:, 0] + rng.random((50, 2)) * 0.3
        return Trajectory(t, np.column_stack([xy, np.zeros((50, 2))]), np.empty((50, 0)),
                          ("x", "y", "x_dot", "y_dot"), (), f"/some/folder/{name}")

    demos = [(fake(f"pos_{i:02d}.csv"), "positive") for i in range(1, 6)]
    demos += [(fake(f"neg_{i:02d}.csv"), "negative") for i in range(1, 3)]
    defs = learn_definitions(CLEANING, demos)
    used = {n: [d["source"] for d in defs[n].provenance["demos"]] for n in DEFINITIONS}
    assert used["posneg"] == ["pos_01.csv", "pos_02.csv", "pos_03.csv", "neg_01.csv", "neg_02.csv"]
    assert len(used["posonly"]) == 5 and used["negonly"] == ["neg_01.csv", "neg_02.csv"]
    assert defs["negonly"].provenance["uniform_weight"] > 0
    assert defs["posneg"].provenance["negative_weight"] == 0.5
    reach = learn_definitions(REACHING, [(fake(f"pos_{i:02d}.csv"), "positive") for i in range(1, 14)] + demos[5:])
    assert len(reach["posneg"].provenance["demos"]) == 13 + 2


def test_a_planned_run_stays_in_the_workspace_within_the_limits_and_is_tracked(demo_dirs):
    planner = ArmPlanner()
    for task in (REACHING, CLEANING):
        defs = learn_definitions(task, load_demos(demo_dirs[task.name]), planner)
        start, seed = run_start(task, 0, 1)
        rec = plan(task, defs["posneg"], start, 8.0, seed, planner)
        s = rec.trajectory.states
        np.testing.assert_allclose(s[0], [*start, 0.0, 0.0])
        assert np.all(task.contains(s[:, :2]))
        assert np.abs(s[:, 2:]).max() <= planner.speed_limit + 1e-9
        assert np.abs(np.diff(s[:, 2:], axis=0)).max() <= planner.accel_limit * ARM_SAC.dt + 1e-9
        assert np.linalg.norm(s[-1, :2] - start) > 0.05          # it really moved
        execution, _ = execute_and_score(task, rec.trajectory.t, s[:, :2])
        if not execution.contact.any():
            assert execution.tracking_max < 0.003                 # a few millimetres in free space
        assert np.all(np.abs(execution.ee[:, 2] - task.z_d) < 0.005)


def test_scores_come_from_where_the_arm_went_not_from_the_plan():
    # A plan straight through the obstacle to the target: the plan "reaches" it, the arm is stopped or
    # pushed aside by the obstacle, touches it, and fails.
    t = np.arange(0.0, 10.0 + 1e-9, 0.05)
    ends = np.array([REACHING.start, REACHING.target])
    xy = ends[0] + np.clip(t / 10.0, 0, 1)[:, None] * (ends[1] - ends[0])
    execution, result = execute_and_score(REACHING, t, xy)
    plan_clearance = REACHING.obstacle.surface_distance(xy).min()
    assert plan_clearance < -0.04                                 # the plan goes through its middle
    assert result.collided and result.score == 0.0
    measured = REACHING.obstacle.surface_distance(execution.ee[:, :2]).min()
    assert result.clearance == pytest.approx(measured)
    assert measured > plan_clearance + 0.03                       # the arm did not go where the plan went


def test_the_batch_tables_have_the_contract_columns(batches):
    for name in ("reaching", "cleaning"):
        folder = batches / name
        metrics = pd.read_csv(folder / "metrics.csv")
        assert tuple(metrics.columns) == METRIC_COLUMNS
        assert list(metrics["definition"]) == list(DEFINITIONS) + ["posneg+safe"]
        assert set(metrics["task"]) == {name} and set(metrics["run"]) == {1}
        assert metrics["collided"].dtype == bool and metrics["score"].between(0, 1).all()
        assert tuple(pd.read_csv(folder / "tracking.csv").columns) == TRACKING_COLUMNS
        for d in DEFINITIONS:
            run = pd.read_csv(folder / "runs" / f"{d}_01.csv")
            assert tuple(run.columns) == RUN_COLUMNS and len(run) == 61   # 3 s at 20 Hz
            assert json.loads((folder / "definitions" / f"{d}.json").read_text())["provenance"]["definition"] == d
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["runs"] == 1 and manifest["planner"]["K"] == 8


def test_a_short_batch_is_deterministic(batches, demo_dirs, tmp_path):
    again = tmp_path / "reaching"
    assert main(["arm-run", "--task", "reaching", "--demos", str(demo_dirs["reaching"]), "--runs", "1",
                 "--duration", "3", "--seed", "4", "--safety", "learned", "--out", str(again)]) == 0
    files = sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    assert files and all((again / f).read_bytes() == (batches / "reaching" / f).read_bytes() for f in files)


def test_parallel_runs_give_the_same_batch_folder_byte_for_byte(demo_dirs, tmp_path, capsys):
    base = ["arm-run", "--task", "cleaning", "--demos", str(demo_dirs["cleaning"]), "--runs", "2", "--duration", "2",
            "--seed", "3", "--safety", "learned"]
    assert main(base + ["--jobs", "1", "--out", str(tmp_path / "j1")]) == 0
    assert main(base + ["--jobs", "2", "--out", str(tmp_path / "j2")]) == 0
    files = {name: sorted(p.relative_to(tmp_path / name) for p in (tmp_path / name).rglob("*") if p.is_file())
             for name in ("j1", "j2")}
    assert files["j1"] == files["j2"] and len(files["j1"]) == 4 + 4 * 2 + 4   # definitions, runs, 3 tables, manifest
    for f in files["j1"]:
        assert (tmp_path / "j1" / f).read_bytes() == (tmp_path / "j2" / f).read_bytes(), f
    assert list(pd.read_csv(tmp_path / "j2" / "metrics.csv")["run"]) == [1, 2] * 4
    capsys.readouterr()
    assert main(base + ["--jobs", "0", "--out", str(tmp_path / "j0")]) == 2
    assert "--jobs" in capsys.readouterr().err and not (tmp_path / "j0").exists()


def test_summary_and_figures(batches, demo_dirs, tmp_path):
    out = tmp_path / "arm"
    args = ["arm-summary", str(batches / "reaching"), str(batches / "cleaning"), "--out-dir", str(out)]
    assert main(args) == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert tuple(metrics.columns) == METRIC_COLUMNS and list(metrics["task"].unique()) == ["reaching", "cleaning"]
    assert tuple(pd.read_csv(out / "tracking.csv").columns) == TRACKING_COLUMNS
    text = (out / "summary.md").read_text()
    assert text.startswith("## Robot-arm tasks") and "| posneg | 1 |" in text
    assert "The paper's claims, and what came out" in text and "issue" not in text
    assert "| posneg+safe | 1 |" in text and "posneg+safe cleaning, no contact" in text
    fig_args = ["arm-figures", "--reaching", str(batches / "reaching"), "--cleaning", str(batches / "cleaning"),
                "--cleaning-demos", str(demo_dirs["cleaning"]), "--out-dir", str(out / "figures")]
    assert main(fig_args) == 0
    first = {p.name: p.read_bytes() for p in (out / "figures").iterdir()}
    assert set(first) == {"fig5.png", "fig5.pdf", "fig6.png", "fig6.pdf"}
    assert main(fig_args) == 0
    assert {p.name: p.read_bytes() for p in (out / "figures").iterdir()} == first


def test_bad_input_is_one_sentence(demo_dirs, tmp_path, capsys):
    only_pos = tmp_path / "only_pos"
    only_pos.mkdir()
    (only_pos / "pos_01.csv").write_bytes((demo_dirs["reaching"] / "pos_01.csv").read_bytes())
    assert main(["arm-run", "--task", "reaching", "--demos", str(only_pos), "--duration", "3",
                 "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "negonly definition needs negative" in err and str(only_pos) in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()
    assert main(["arm-run", "--task", "reaching", "--demos", str(demo_dirs["reaching"]), "--duration", "3",
                 "--sac", '{"horizonx": 1}', "--out", str(tmp_path / "out")]) == 2
    assert "horizonx" in capsys.readouterr().err
    assert main(["arm-figures", "--reaching", str(tmp_path), "--cleaning", str(tmp_path), "--cleaning-demos",
                 str(demo_dirs["cleaning"]), "--out-dir", str(tmp_path / "f")]) == 2


def test_learned_avoid_set_is_kept_out_of(demo_dirs):
    """posneg+safe: the barrier g(s) = max(vol phi, tau - vol N) at the stopping point never goes below zero."""
    from ergimit.arm.plan import SAFE, learned_safety

    planner = ArmPlanner(safety="learned")
    defs = learn_definitions(CLEANING, load_demos(demo_dirs["cleaning"]), planner)
    assert set(defs) == set(DEFINITIONS) | {SAFE} and np.array_equal(defs[SAFE].phi_k, defs["posneg"].phi_k)
    ls = learned_safety(defs[SAFE]).learned
    basis = defs[SAFE].basis
    avoid = lambda p: np.maximum(ls.volume * basis.density(ls.phi_k, p),  # noqa: E731
                                 ls.threshold - ls.volume * basis.density(ls.negatives_k, p))
    axes, _ = defs[SAFE].density_grid(81)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    assert (avoid(grid) < 0).mean() > 0.01  # there is something to avoid
    assert learned_safety(defs["posneg"]) is None
    start = np.array([0.36, 0.0])  # on the far side of the object from most of the workspace
    assert avoid(start[None])[0] > 0
    x = plan(CLEANING, defs[SAFE], start, 15.0, seed=1, planner=planner).trajectory.states
    stop = x[:, :2] + x[:, 2:] * np.abs(x[:, 2:]) / (2 * planner.accel_limit)
    assert avoid(stop).min() >= -1e-6
