"""Features that are functions of the state: every shipped feature map's Jacobian against finite
differences, the controller's pull-back through it, a definition that records its map by name and is
rebuilt from the system, and the two-link arm learned in end-effector coordinates, reconstructed in
joint space, keeping out of a disc (ergimit.synthetic, benchmarks/synthetic_tasks.py)."""

import json

import numpy as np
import pytest

from ergimit.cli import main
from ergimit.control.cbf import SafetySet, disc
from ergimit.control.sac import SACConfig, reconstruct
from ergimit.definitions import TaskDefinition, learn, state_features
from ergimit.errors import InputError
from ergimit.synthetic import arm_task
from ergimit.systems import SHIPPED, feature_map_problem, shipped
from ergimit.trajectories import write_trajectory

ARM_CONFIG = SACConfig(controller="sac", q=1000.0, dt=0.05, horizon=1.0)   # as benchmarks/synthetic_tasks.py


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_every_feature_map_jacobian_matches_finite_differences(name):
    system = shipped(name)()
    rng = np.random.default_rng(5)
    n, p = system.n_states, system._p()
    for fmap in system.feature_maps:
        assert feature_map_problem(system, fmap, system.start()) is None
        for _ in range(4):
            x = (np.zeros(n) if system.start() is None else system.start()) + rng.normal(0, 0.7, n)
            J = fmap.jacobian(x, p)
            fd = np.column_stack([(fmap.values(x + e, p)[0] - fmap.values(x - e, p)[0]) / 2e-6
                                  for e in 1e-6 * np.eye(n)])
            assert J.shape == (len(fmap.names), n) and np.allclose(J, fd, rtol=1e-6, atol=1e-8)


def test_the_arm_end_effector_map_is_its_forward_kinematics():
    arm = shipped("two_link_arm")()
    fmap = arm.feature_map("ee_x,ee_y")
    assert fmap == arm.feature_map("end_effector") and fmap.names == ("ee_x", "ee_y")
    for q in ([0.3, 1.2], [-1.0, 0.4], [2.0, -2.5]):
        p, J = arm.end_effector(q)
        x = np.array([*q, 0.2, -0.1])
        assert np.allclose(fmap.values(x, arm._p())[0], p)
        assert np.allclose(fmap.jacobian(x, arm._p())[:, :2], J) and not fmap.jacobian(x, arm._p())[:, 2:].any()


def test_the_controller_pulls_the_ergodic_gradient_back_through_the_map():
    """lx = dt J^T grad_y (sum_k w_k F_k(y)) against finite differences in the joints; lxx = J^T P J."""
    from ergimit.control.ilqr import _ergodic_grad_hess
    from ergimit.control.sac import make_task

    arm = shipped("two_link_arm")()
    fmap = arm.feature_map("end_effector")
    space = state_features(arm, fmap.names, 4)
    rng = np.random.default_rng(0)
    w = rng.normal(0.0, 1.0, (space.K + 1) ** 2)
    definition = TaskDefinition(space, w)
    task = make_task(definition, np.arange(2))
    k = arm.kernels(fmap)
    p, dt = arm._p(), 0.1
    n, K1 = task.inv_hd.shape

    def scratch():
        return (np.empty(n), np.empty(n), np.empty((n, K1)), np.empty((n, K1)), np.empty((n, K1)),
                np.empty(K1 ** n), np.empty(n), np.empty((n, n)), np.empty((n, n)))

    for x in ([0.3, 1.2, 0.1, 0.0], [-0.4, 0.9, 0.0, 0.3]):
        x = np.array(x)
        lx, lxx = np.zeros(4), np.zeros((4, 4))
        k.ergodic_grad_hess(x, p, task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd, w, dt, lx, lxx,
                            *scratch(), np.empty(n), np.empty((n, 4)), np.empty(n), np.empty((n, n)))

        def value(x):
            return dt * float(space.basis.F_k(fmap.values(x, p))[0] @ w)

        fd = np.array([(value(x + e) - value(x - e)) / 2e-6 for e in 1e-6 * np.eye(4)])
        assert np.allclose(lx, fd, rtol=1e-5, atol=1e-7), (lx, fd)
        ly, lyy = np.zeros(2), np.zeros((2, 2))
        _ergodic_grad_hess(fmap.values(x, p)[0], task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd, w, dt,
                           ly, lyy, *scratch())
        J = fmap.jacobian(x, p)
        assert np.allclose(lxx, J.T @ lyy @ J) and np.all(np.linalg.eigvalsh(lxx) > -1e-12)


def test_a_mapped_definition_records_its_map_and_is_rebuilt_from_the_system(tmp_path):
    task = arm_task()
    space = state_features(task.plant, ("ee_x", "ee_y"), 4)
    assert space.map == "end_effector"
    learn(space, task.positives).save(tmp_path / "task.json")
    assert json.loads((tmp_path / "task.json").read_text())["features"]["map"] == "end_effector"
    loaded = TaskDefinition.load(tmp_path / "task.json")
    with pytest.raises(InputError, match=r"the feature map 'end_effector' of a system; give the system \(--plant\)"):
        loaded.space.features(task.positives[0])
    with pytest.raises(InputError, match=r"which the unicycle system does not name \(its feature maps: none\)"):
        loaded.space.bind(shipped("unicycle")())
    bound = loaded.space.bind(task.plant)
    assert np.array_equal(bound.features(task.positives[0]), space.features(task.positives[0]))
    with pytest.raises(InputError, match=r"'ee_z' is not a state of the two_link_arm system .* nor a feature map "
                                         r"it names \(ee_x,ee_y \(the feature map 'end_effector'\)\)"):
        state_features(task.plant, ("ee_x", "ee_z"), 4)


@pytest.fixture(scope="module")
def arm_definitions():
    task = arm_task()
    space = state_features(task.plant, task.features, task.K)
    return task, learn(space, task.positives, task.negatives), learn(space, task.positives)


def _entries(task, definition, seed, duration, declared=False):
    cx, cy, r = task.disc
    safety = SafetySet(keep_out=(disc((cx, cy), r, task.features),), alpha=0.5) if declared else None
    traj = reconstruct(definition, task.plant, duration, seed=seed, config=ARM_CONFIG, safety=safety).trajectory
    return task.entries(traj)


def test_the_arm_learned_in_end_effector_coordinates_keeps_out_of_the_disc_where_posonly_does_not(arm_definitions):
    """posneg in (ee_x, ee_y), reconstructed in joint space, seeds 0 and 1, 15 s: no entry into the disc;
    the posonly definition from the same positives enters it (benchmarks/synthetic_tasks.py: 10 of 10)."""
    task, posneg, posonly = arm_definitions
    for seed in (0, 1):
        assert _entries(task, posneg, seed, 15.0) == 0
        assert _entries(task, posonly, seed, 15.0) > 0


def test_the_arm_with_the_disc_declared_as_a_keep_out_never_enters_it(arm_definitions):
    task, posneg, _ = arm_definitions
    for seed in (0, 1):
        assert _entries(task, posneg, seed, 15.0, declared=True) == 0


@pytest.mark.xfail(strict=True, reason="without a declared keep-out the posneg arm enters the disc in 2 of 10 seeds "
                                       "(5 and 7, by 18 mm at t = 0.7 s): the seeded exploratory push of the first "
                                       "nominal plan (explore = 1.0) carries the end effector from its start 8 cm "
                                       "off the disc into it before SAC's one action per cycle cancels it")
def test_the_arm_without_a_declared_keep_out_stays_out_in_every_seed(arm_definitions):
    task, posneg, _ = arm_definitions
    assert [_entries(task, posneg, seed, 2.0) for seed in (5, 7)] == [0, 0]


def test_the_arm_from_the_command_line_in_end_effector_coordinates(tmp_path, capsys, arm_definitions):
    task = arm_definitions[0]
    (tmp_path / "arm.yaml").write_text("system: two_link_arm\n")
    files = []
    for i, d in enumerate(task.positives + task.negatives):
        files.append(str(tmp_path / f"demo{i}.csv"))
        write_trajectory(files[-1], d)
    cx, cy, r = task.disc
    (tmp_path / "keep-out.yaml").write_text(f"keep_out:\n  - disc: {{center: {{ee_x: {cx}, ee_y: {cy}}}, "
                                            f"radius: {r}}}\n")
    assert main(["learn", *files[:2], "--negative", files[2], "--plant", str(tmp_path / "arm.yaml"), "--features",
                 "ee_x,ee_y", "--K", "8", "--out", str(tmp_path / "task.json")]) == 0
    assert json.loads((tmp_path / "task.json").read_text())["features"]["map"] == "end_effector"
    assert main(["reconstruct", str(tmp_path / "task.json"), "--controller", "sac", "--q", "1000", "--dt", "0.05",
                 "--horizon", "1.0", "--duration", "10", "--safety", str(tmp_path / "keep-out.yaml"), "--out",
                 str(tmp_path / "run.csv")]) == 0     # the plant recorded in the definition: no --plant
    capsys.readouterr()
    assert main(["evaluate", str(tmp_path / "run.csv"), "--task", str(tmp_path / "task.json")]) == 0   # its plant
    result = json.loads(capsys.readouterr().out)
    assert result["task_features"] == ["ee_x", "ee_y"] and np.isfinite(result["task_ergodic_metric"])
    assert "success_time_s" not in result
    (tmp_path / "bad.yaml").write_text("keep_out:\n  - disc: {center: {q1: 0.4, q2: 0.4}, radius: 0.1}\n")
    code = main(["reconstruct", str(tmp_path / "task.json"), "--plant", str(tmp_path / "arm.yaml"), "--duration", "1",
                 "--safety", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "bad.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and not (tmp_path / "bad.csv").exists()
    assert "'q1' is not a feature of the definition's feature map 'end_effector'" in err


def test_replay_refuses_a_study_of_another_system(tmp_path, capsys):
    (tmp_path / "study.yaml").write_text("name: s\nplant: {system: unicycle}\nprotocol: {}\n")
    (tmp_path / "participants.csv").write_text("subject\nS01\n")
    (tmp_path / "trials").mkdir()
    code = main(["replay", str(tmp_path), "--subject", "S01", "--set", "1", "--attempt", "1", "--out",
                 str(tmp_path / "a.gif")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and not (tmp_path / "a.gif").exists()
    assert "replay draws the cart-pole's attempts; this study's plant is the system 'unicycle'" in err
