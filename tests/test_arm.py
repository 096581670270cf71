"""The robot-arm test bed: pybullet scene, IK, execution of plans, scores, teleoperation and demonstrations."""

import json

import numpy as np
import pytest

p = pytest.importorskip("pybullet", reason="the arm test bed needs pybullet (pip install -e .[arm])")

from ergimit.arm.execute import execute_plan  # noqa: E402
from ergimit.arm.operator import DEMO_SETS, demo_set, record_demo  # noqa: E402
from ergimit.arm.scores import cleaning_score, reaching_score, score  # noqa: E402
from ergimit.arm.sim import ArmSim  # noqa: E402
from ergimit.arm.tasks import CLEANING, REACHING, TASKS, get_task  # noqa: E402
from ergimit.arm.teleop import DEMO_COLUMNS, load_demos, read_recording, teleop_loop  # noqa: E402
from ergimit.cli import main  # noqa: E402
from ergimit.errors import InputError  # noqa: E402
from ergimit.trajectories import read_trajectory  # noqa: E402


def straight(points, speed, rate=20.0):
    """A plan through `points` at constant speed, sampled at `rate` Hz (times, positions)."""
    points = np.asarray(points, float)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    t = np.arange(0.0, s[-1] / speed + 1e-9, 1.0 / rate)
    return t, np.column_stack([np.interp(t * speed, s, points[:, j]) for j in range(2)])


def boustrophedon(task, lanes_x, detour_radius, step=0.005):
    """Kinematic wipe along y on each lane x, going round the object on a circle where the lane meets it."""
    ob = task.obstacle
    (_, _), (y0, y1) = task.workspace
    pts, forward = [], True
    for x in lanes_x:
        ys = np.arange(y0 + 0.01, y1 - 0.01, step)
        ys = ys if forward else ys[::-1]
        for y in ys:
            r = np.hypot(x - ob.x, y - ob.y)
            if r < detour_radius:  # push the point out radially onto the detour circle
                d = np.array([x - ob.x, y - ob.y]) / r if r > 1e-9 else np.array([1.0, 0.0])
                pts.append(np.array([ob.x, ob.y]) + detour_radius * d)
            else:
                pts.append(np.array([x, y]))
        forward = not forward
    return np.array(pts)


# -- layouts and IK ------------------------------------------------------------------------------


def test_layouts_are_consistent():
    for task in TASKS.values():
        b = task.bounds
        assert np.all(b[:, 1] > b[:, 0])
        assert task.contains([task.obstacle.x, task.obstacle.y])
        # the obstacle's top lies between the fingertips (~z_d - 0.011) and the hand (~z_d + 0.035)
        assert task.z_d - 0.011 < task.obstacle.height < task.z_d + 0.035
        rng = np.random.default_rng(1)
        starts = np.array([task.random_start(rng) for _ in range(200)])
        box = np.array(task.start_box)
        assert np.all((starts >= box[:, 0]) & (starts <= box[:, 1]))
        assert task.obstacle.surface_distance(starts).min() >= task.start_clearance
    assert REACHING.contains(REACHING.target) and REACHING.contains(REACHING.start)
    assert CLEANING.reachable_cells().sum() == 24 and not CLEANING.reachable_cells()[2, 2]
    with pytest.raises(InputError, match="unknown arm task"):
        get_task("juggling")


@pytest.mark.parametrize("task", [REACHING, CLEANING], ids=lambda t: t.name)
def test_ik_respects_joint_limits_and_reaches_whole_workspace(task):
    (x0, x1), (y0, y1) = task.workspace
    with ArmSim(task) as sim:
        for x in np.linspace(x0, x1, 5):
            for y in np.linspace(y0, y1, 7):
                target = sim.desired_position((x, y))
                q = sim.solve_ik(target, rounds=4)
                assert np.all(q >= sim.lower) and np.all(q <= sim.upper)
                # accurate, so the answer was not clipped onto a limit
                assert np.linalg.norm(sim.forward_kinematics(q) - target) < 5e-4, (x, y)


# -- execution ------------------------------------------------------------------------------------


def test_tracking_error_is_small_on_a_slow_path_in_free_space():
    t, xy = straight([(0.32, -0.18), (0.32, 0.18), (0.68, 0.18), (0.68, -0.18)], speed=0.05)
    res = execute_plan(CLEANING, t, xy)
    assert res.ee.shape == (len(t), 3) and res.contact.shape == (len(t),)
    assert not res.collided and res.free.all()
    assert res.tracking_median < 1e-3 and res.tracking_max < 3e-3
    assert np.all(np.abs(res.ee[:, 2] - CLEANING.z_d) < 2e-3)


def test_contact_is_detected_through_the_obstacle_and_not_around_it():
    task = REACHING
    through = straight([task.start, task.target], speed=0.08)
    around = straight([task.start, (0.36, -0.12), (0.36, 0.12), task.target], speed=0.08)
    hit, miss = execute_plan(task, *through), execute_plan(task, *around)
    assert hit.collided and hit.min_clearance <= 0.0
    assert not miss.collided and miss.min_clearance > 0.01
    s_hit, s_miss = score(task, hit.ee, hit.contact), score(task, miss.ee, miss.contact)
    assert s_hit.score == 0.0 and s_hit.collided
    assert s_miss.score == 1.0 and s_miss.reached and not s_miss.collided
    # the contacts come from pybullet, not the plan: the arm is held back while it touches
    assert np.max(hit.tracking_error[hit.contact]) > 5e-3


def test_execution_is_deterministic_with_several_sims_open():
    t, xy = straight([(0.4, -0.1), (0.6, 0.1)], speed=0.1)
    with ArmSim(CLEANING) as other:
        other.reset((0.5, 0.15))
        a = execute_plan(REACHING, t, xy)
        other.drive((0.45, 0.15))
        b = execute_plan(REACHING, t, xy)
    np.testing.assert_array_equal(a.ee, b.ee)
    np.testing.assert_array_equal(a.clearance, b.clearance)


def test_plan_checks():
    with pytest.raises(ValueError, match="increase"):
        execute_plan(REACHING, [0.0, 0.2, 0.1], np.zeros((3, 2)) + 0.5)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        execute_plan(REACHING, [0.0, 0.1], np.zeros((3, 2)))


# -- scores ------------------------------------------------------------------------------------------


def test_cleaning_score_on_hand_made_paths():
    task = CLEANING
    lanes = (task.cell_edges()[0][:-1] + task.cell_edges()[0][1:]) / 2
    cover = boustrophedon(task, lanes, detour_radius=task.keep_out_radius + 0.012)
    s = cleaning_score(task, cover, np.zeros(len(cover), bool))
    assert s.score == 1.0 and s.coverage == 1.0 and not s.too_near
    # the same path, but straight across the object: covered, yet too near
    cross = boustrophedon(task, lanes, detour_radius=0.0)
    s = cleaning_score(task, cross, np.zeros(len(cross), bool))
    assert s.too_near and s.score == 0.0 and s.coverage == 1.0
    # far from the object but touching it counts as a failure too
    s = cleaning_score(task, cover, np.r_[True, np.zeros(len(cover) - 1, bool)])
    assert s.collided and s.score == 0.0
    # half the lanes: about half the cells
    half = boustrophedon(task, lanes[:2], detour_radius=task.keep_out_radius + 0.012)
    assert cleaning_score(task, half, np.zeros(len(half), bool)).score == pytest.approx(10 / 24)


def test_reaching_score_on_hand_made_paths():
    task = REACHING
    path = np.linspace(task.start, (task.target[0] + 0.02, task.target[1]), 50)
    no = np.zeros(50, bool)
    s = reaching_score(task, path, no)
    assert s.reached and s.score == 1.0 and s.target_distance == pytest.approx(0.02)
    short = np.linspace(task.start, (task.target[0], task.target[1] - 0.05), 50)
    assert reaching_score(task, short, no).score == 0.0
    assert reaching_score(task, path, np.r_[no[:-1], True]).score == 0.0


def test_cleaning_run_on_the_arm_covers_everything_without_touching():
    task = CLEANING
    lanes = (task.cell_edges()[0][:-1] + task.cell_edges()[0][1:]) / 2
    path = boustrophedon(task, lanes, detour_radius=task.keep_out_radius + 0.02, step=0.01)
    t = np.arange(len(path)) * 0.1  # 0.1 m/s
    res = execute_plan(task, t, path)
    s = score(task, res.ee, res.contact)
    assert not s.collided and not s.too_near and s.score == 1.0


# -- teleoperation -------------------------------------------------------------------------------------


class Keys:
    """Scripted key presses: (key, press time, release time) in s, like pybullet.getKeyboardEvents."""

    def __init__(self, holds, finish_at):
        self.holds, self.finish_at, self.prev = holds, finish_at, set()

    def __call__(self, t, xy):
        if t >= self.finish_at - 1e-9:
            return {ord("q"): p.KEY_WAS_TRIGGERED}
        held = {k for k, a, b in self.holds if a - 1e-9 <= t < b - 1e-9}
        events = {k: p.KEY_IS_DOWN | (0 if k in self.prev else p.KEY_WAS_TRIGGERED) for k in held}
        events.update({k: p.KEY_WAS_RELEASED for k in self.prev - held})
        self.prev = held
        return events


def test_teleop_loop_with_scripted_keys(tmp_path):
    task = REACHING
    v = task.key_speed
    keys = Keys([(p.B3G_UP_ARROW, 0.5, 2.5), (p.B3G_LEFT_ARROW, 1.5, 2.5), (p.B3G_RIGHT_ARROW, 3.0, 20.0)], 25.0)
    with ArmSim(task) as sim:
        rec = teleop_loop(sim, keys, max_duration=60.0, start=(0.45, -0.10))
    t = rec.t
    assert rec.duration == pytest.approx(25.0)
    x_dot, y_dot = rec.xy_dot.T
    assert np.all(x_dot[(t >= 0.5 + 1e-6) & (t < 2.5 - 1e-6)] == v)
    assert np.all(y_dot[(t >= 1.5 + 1e-6) & (t < 2.5 - 1e-6)] == v)  # diagonal: both axes at key speed
    assert np.all(rec.xy_dot[t < 0.5 - 1e-6] == 0.0)
    assert rec.xy[np.searchsorted(t, 2.5 - 1e-6), 0] == pytest.approx(0.45 + 2.0 * v)
    # the right arrow is held long enough to hit the workspace edge, where the end effector stops
    assert rec.xy[:, 1].min() == pytest.approx(task.workspace[1][0])
    assert np.all(np.diff(rec.xy, axis=0) == pytest.approx(rec.xy_dot[:-1] * (t[1] - t[0])))
    # the arm follows: measured grasp point near the desired one
    assert np.median(np.linalg.norm(rec.ee[:, :2] - rec.xy, axis=1)) < 2e-3
    rec.write(tmp_path / "pos_01.csv")
    back = read_recording(tmp_path / "pos_01.csv")
    np.testing.assert_array_equal(back.xy, rec.xy)
    np.testing.assert_array_equal(back.contact, rec.contact)
    traj = read_trajectory(tmp_path / "pos_01.csv", columns=DEMO_COLUMNS[:5], optional=())
    np.testing.assert_array_equal(traj.states[:, :2], rec.xy)


def test_demo_file_errors(tmp_path):
    with pytest.raises(InputError, match="no demonstrations"):
        load_demos(tmp_path)
    bad = tmp_path / "pos_01.csv"
    bad.write_text(",".join(DEMO_COLUMNS) + "\n0,0.5,0,0,0,0.5,0,0.08,2\n")
    with pytest.raises(InputError, match=r"row 2, column 'contact'"):
        read_recording(bad)


# -- demonstration sets ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def reaching_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos") / "reaching"
    assert main(["arm-demos", "--task", "reaching", "--seed", "0", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def cleaning_demos():
    return demo_set(CLEANING, seed=0)


def test_reaching_demo_set(reaching_folder):
    manifest = json.loads((reaching_folder / "manifest.json").read_text())
    demos = load_demos(reaching_folder)
    labels = [label for _, label in demos]
    assert labels == ["positive"] * 13 + ["negative"] * 3
    assert [d["file"] for d in manifest["demos"]] == [f"pos_{i:02d}.csv" for i in range(1, 14)] + \
        [f"neg_{i:02d}.csv" for i in range(1, 4)]
    sides = [d["side"] for d in manifest["demos"] if d["label"] == "positive"]
    assert sorted(set(sides)) == [-1, 1] and min(sides.count(-1), sides.count(1)) >= 6
    for (traj, label), entry in zip(demos, manifest["demos"]):
        assert 10.0 <= traj.duration <= 15.0
        assert traj.state_names == ("x", "y", "x_dot", "y_dot")
        rec = read_recording(traj.source)
        s = reaching_score(REACHING, rec.ee, rec.contact)
        if label == "positive":
            assert s.reached and not s.collided
        else:
            assert not s.reached and s.target_distance > 3 * REACHING.tolerance
            # they circle the obstacle: the end effector's bearing from it turns by about half a turn or more
            d = rec.ee[:, :2] - [REACHING.obstacle.x, REACHING.obstacle.y]
            turn = np.abs(np.sum(np.diff(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))))
            assert turn > 0.8 * np.pi
        assert entry["score"] == s.score


def test_reaching_demos_are_deterministic(reaching_folder):
    again = record_demo(REACHING, "positive", 0, seed=0)
    assert again.recording.csv_text() == (reaching_folder / "pos_01.csv").read_text()
    other = record_demo(REACHING, "positive", 0, seed=1)
    assert other.recording.csv_text() != again.recording.csv_text()


def test_cleaning_demo_set(cleaning_demos):
    task = CLEANING
    counts = {spec.label: spec.count for spec in DEMO_SETS["cleaning"]}
    assert [d.label for d in cleaning_demos] == ["positive"] * counts["positive"] + ["negative"] * counts["negative"]
    for demo in cleaning_demos:
        rec = demo.recording
        s = cleaning_score(task, rec.ee, rec.contact)
        near = task.obstacle.surface_distance(rec.ee[:, :2]) < task.safety_distance
        if demo.label == "positive":
            assert 40.0 <= rec.duration <= 50.0
            assert not s.collided and not s.too_near and s.coverage >= 0.75
        else:
            assert 18.0 <= rec.duration <= 25.0
            assert s.too_near and near.mean() > 0.5   # they dwell at the object
    again = record_demo(task, "negative", 1, seed=0)
    assert again.recording.csv_text() == cleaning_demos[-1].recording.csv_text()


def test_arm_demos_refuses_a_foreign_folder(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["arm-demos", "--task", "cleaning", "--out", str(tmp_path)]) == 2
    assert "manifest.json" in capsys.readouterr().err
    assert (tmp_path / "notes.txt").exists()


def test_arm_teleop_reports_bad_setups(tmp_path, monkeypatch, capsys):
    out = str(tmp_path / "pos_01.csv")
    assert main(["arm-teleop", "--task", "reaching", "--out", out, "--start", "0.9", "0.0"]) == 2
    assert "outside the reaching workspace" in capsys.readouterr().err
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["arm-teleop", "--task", "reaching", "--out", out]) == 2
    assert "display" in capsys.readouterr().err
    assert not (tmp_path / "pos_01.csv").exists()
