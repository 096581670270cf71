"""The baselines (ergimit/baselines/): one interface, seeded and byte-identical training, files that load back
to the same policy, the negatives' hinge, the reconstructions' closed loop, training sets that are exactly the
demonstrations of the definitions they stand beside (on the small pipeline's run), and a sanity check that a
learner trained on the upright controller's own runs balances the pole."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ergimit.baselines import BASELINE_SOURCES, TRAINING_DEFINITION
from ergimit.baselines.learn import BCConfig, demo_pairs, train_baseline
from ergimit.baselines.policy import load_policy, save_policy
from ergimit.baselines.rollout import hanging_start, run_policy
from ergimit.control.sac import SACConfig, reconstruct
from ergimit.definitions import cartpole_features, upright
from ergimit.evaluation import success_time
from ergimit.study.expert import optimal_demonstration
from ergimit.study.select import EXPERT, EXPERT_DEFINITIONS, SUBJECT_DEFINITIONS, demo_paths, read_selection
from ergimit.systems import load_plant
from ergimit.trajectories import Trajectory
from ergimit.fileio import format_rows

from small_pipeline import small_run

PLANT = load_plant()
FAST = BCConfig(hidden=16, steps=300, batch=32, neg_batch=32)   # the properties do not depend on the size


def swings(seed: int, n: int = 2, seconds: float = 4.0) -> list[Trajectory]:
    """Short demonstrations with commands: a pumping cart under a seeded noisy command."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        t = np.arange(int(seconds * 60)) / 60.0
        u = 8.0 * np.sin(2.2 * t + rng.uniform(0, 6)) + rng.normal(0, 1, t.size)
        x = PLANT.hanging
        states = [x]
        for k in range(t.size - 1):
            x = PLANT.step(x, np.array([u[k]]), 1 / 60)
            states.append(x)
        out.append(Trajectory(t, np.array(states), u[:, None], source=f"demo{seed}_{i}.csv"))
    return out


def run_bytes(traj: Trajectory) -> bytes:
    return format_rows(("t",) + traj.state_names + traj.input_names,
                       np.column_stack([traj.t, traj.states, traj.u])).encode()


@pytest.mark.parametrize("learner", BASELINE_SOURCES)
def test_training_twice_with_the_same_seed_gives_byte_identical_policy_files_and_runs(learner, tmp_path):
    pos, neg = swings(1), (swings(2) if learner == "bc-neg" else [])
    files, runs = [], []
    for k in range(2):
        policy = train_baseline(learner, pos, neg, seed=3, bc=FAST)
        save_policy(tmp_path / f"{k}.json", policy)
        files.append((tmp_path / f"{k}.json").read_bytes())
        runs.append(run_bytes(run_policy(policy, PLANT, 3.0, seed=1)))
    assert files[0] == files[1] and runs[0] == runs[1]
    if learner != "bc-knn":   # the seed draws the initial weights and the minibatches
        save_policy(tmp_path / "other.json", train_baseline(learner, pos, neg, seed=4, bc=FAST))
        assert (tmp_path / "other.json").read_bytes() != files[0]


@pytest.mark.parametrize("learner", BASELINE_SOURCES)
def test_a_saved_policy_loads_back_and_acts_bit_for_bit_as_the_trained_one(learner, tmp_path):
    policy = train_baseline(learner, swings(1), swings(2) if learner == "bc-neg" else [], seed=0, bc=FAST)
    save_policy(tmp_path / "p.json", policy)
    loaded = load_policy(tmp_path / "p.json")
    spec = json.loads((tmp_path / "p.json").read_text())
    assert spec["format"] == "ergimit-policy" and spec["learner"] == learner
    assert [d["source"] for d in spec["training"]["positives"]] == ["demo1_0.csv", "demo1_1.csv"]
    rng = np.random.default_rng(5)
    for x in rng.uniform([-np.pi, -5, -4, -3], [np.pi, 5, 4, 3], size=(50, 4)):
        assert policy.act(x)[0] == loaded.act(x)[0]
    assert run_bytes(run_policy(loaded, PLANT, 2.0, 0)) == run_bytes(run_policy(policy, PLANT, 2.0, 0))


def test_a_policy_file_that_is_not_one_is_named(tmp_path):
    from ergimit.errors import InputError

    (tmp_path / "p.json").write_text('{"format": "something else"}')
    with pytest.raises(InputError, match="p.json: not an ergimit policy file"):
        load_policy(tmp_path / "p.json")


def test_the_interface_refuses_demonstrations_a_learner_does_not_use():
    with pytest.raises(ValueError, match="positives alone"):
        train_baseline("bc", swings(1), swings(2), seed=0, bc=FAST)
    with pytest.raises(ValueError, match="no negatives"):
        train_baseline("bc-neg", swings(1), [], seed=0, bc=FAST)


def test_the_hinge_pushes_the_output_away_from_the_negatives_commands():
    """Negatives in the positives' states with commands 0.3 std away: plain bc stays near them (it never saw
    them), bc-neg moves away (the hinge costs until the margin of 1 std)."""
    pos = swings(1, n=3)
    neg = [Trajectory(d.t, d.states, d.u + 0.3 * d.u.std(), source="neg.csv") for d in pos]
    bc = train_baseline("bc", pos, [], seed=0, bc=FAST)
    bcn = train_baseline("bc-neg", pos, neg, seed=0, bc=FAST)
    states, u_neg, _ = demo_pairs(neg[0])
    dist = {name: np.mean([abs(p.act(x)[0] - u) for x, u in zip(states[::5], u_neg[::5, 0])])
            for name, p in (("bc", bc), ("bc-neg", bcn))}
    assert dist["bc-neg"] > 1.5 * dist["bc"], dist


def test_a_demonstration_without_commands_gets_them_from_its_cart_velocity():
    """u_i = (x_dot_(i+1) - x_dot_i) / dt is the plant's own command; a velocity spike beyond the plant's
    acceleration limit is dropped and counted."""
    demo = swings(3, n=1)[0]
    blank = Trajectory(demo.t, demo.states.copy(), np.full_like(demo.u, np.nan), source="blank.csv")
    blank.states[40, 3] += 5.0   # a one-sample spike of the recorded cart velocity
    _, u, note = demo_pairs(blank, accel_limit=PLANT.accel_limit)
    assert note["u"] == "derived from x_dot" and note["dropped_beyond_accel_limit"] == 2
    _, u_true, _ = demo_pairs(demo)
    keep = np.r_[np.ones(39, bool), False, False, np.ones(len(demo.t) - 42, bool)]
    assert np.allclose(u[:, 0], u_true[:-1][keep, 0], atol=1e-9)


def test_the_closed_loop_is_the_reconstructions_own():
    """Same start for a seed, same limits: a policy that asks for more than the plant allows gets exactly the
    limited command the reconstructions' kernels apply, and the rows have the reconstructions' times."""
    cfg = SACConfig()
    rec = reconstruct(upright(cartpole_features()), PLANT, 1.0, seed=4, config=cfg).trajectory

    class Shove:                       # a policy that always demands 1000 m/s^2
        def act(self, x, out):
            out[0] = 1000.0
            return out

    run = run_policy(Shove(), PLANT, 1.0, seed=4, config=cfg)
    assert np.array_equal(run.states[0], rec.states[0]) and np.array_equal(run.t, rec.t)
    assert run.states[0, 0] == hanging_start(PLANT, 4, cfg)[0] != np.pi
    assert np.nanmax(run.u) == pytest.approx(PLANT.accel_limit)
    assert np.max(np.abs(run.column("x_dot"))) <= PLANT.speed_limit + 1e-9


def test_bc_trained_on_the_upright_controllers_runs_balances_the_pole():
    """Sanity: behaviour cloning (its default network and training) on 30 runs of the upright controller
    (energy swing-up, LQR balance), not on the study's demos, swings the pole up and holds it from the
    reconstructions' hanging starts: more than half of the 20 s inside the success set. So a bc that fails in
    the study fails for its data, not for the learner or the closed loop. benchmarks/baseline_sanity.py
    prints the numbers of every learner (bc-knn does not pass this check; docs/method.md says why)."""
    n = 20 * 60
    t = np.arange(n) / 60.0
    rng = np.random.default_rng(7)
    runs = []
    for i in range(30):
        x0 = PLANT.hanging + np.array([rng.uniform(-0.05, 0.05), 0.0, rng.uniform(-1.0, 1.0), 0.0])
        states, u = optimal_demonstration(PLANT, n, x0)
        runs.append(Trajectory(t, states, u[:, None], source=f"run{i}"))
    times = [success_time(run_policy(train_baseline("bc", runs, [], seed), PLANT, 20.0, seed)) for seed in (0, 1)]
    assert np.mean(times) > 10.0, times


# --------------------------------------------------------------- on the small pipeline's run (shared)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return small_run(tmp_path_factory) / "results"


def test_every_baseline_trains_on_exactly_its_definitions_demonstrations(results):
    """The policy files name the demos they saw; they are the selection's demos of the definition's roles,
    the very files the definition's own provenance lists (the baselines see nothing the definitions do not)."""
    subjects = sorted(p.name for p in (results / "selection").iterdir())
    checked = 0
    for subject in subjects:
        table = results / "selection" / subject / "selection.csv"
        learnable = read_selection(table).learnable()
        for policy_file in sorted((results / "baselines" / subject / "policies").glob("*.json")):
            spec = json.loads(policy_file.read_text())
            learner = spec["learner"]
            definition = spec["training"]["definition"]
            assert definition == ("expert" if subject == EXPERT else TRAINING_DEFINITION[learner])
            assert definition in learnable
            roles = {**SUBJECT_DEFINITIONS, **EXPERT_DEFINITIONS}[definition]
            want = {role: [p.name for p in demo_paths(table, role)] if role in roles and
                    (role == "positive" or learner == "bc-neg") else [] for role in ("positive", "negative")}
            seen = {"positive": [d["source"] for d in spec["training"]["positives"]],
                    "negative": [d["source"] for d in spec["training"].get("negatives", [])]}
            assert seen == want, (subject, policy_file.name)
            provenance = json.loads((results / "definitions" / subject / f"{definition}.json").read_text())
            defined = {role: [Path(d["source"]).name for d in provenance["provenance"]["demos"] if d["label"] == role]
                       for role in ("positive", "negative")}
            assert sorted(seen["positive"]) == sorted(defined["positive"])
            if learner == "bc-neg":
                assert sorted(seen["negative"]) == sorted(defined["negative"])
            checked += 1
    assert checked >= 3 * 3 * 2   # 3 subjects x 3 baselines x 2 seeds, and the expert's


def test_metrics_carry_every_baseline_for_every_subject_and_seed(results):
    metrics = pd.read_csv(results / "metrics.csv", dtype={"item": str})
    seeds = sorted(str(s) for s in read_seeds())
    for subject in sorted(p.name for p in (results / "selection").iterdir()):
        want = [b for b in BASELINE_SOURCES if not (subject == EXPERT and b == "bc-neg")]
        rows = metrics[(metrics["subject"] == subject) & metrics["source"].isin(BASELINE_SOURCES)]
        assert sorted(set(rows["source"])) == sorted(want), subject
        for b in want:
            assert sorted(rows.loc[rows["source"] == b, "item"]) == seeds
            for seed in seeds:
                assert (results / "baselines" / subject / "runs" / f"{b}_{seed}.csv").is_file()
    table = pd.read_csv(results / "stats" / "baselines.csv", keep_default_na=False)
    assert len(table) == 14 and set(table["b"]) <= set(BASELINE_SOURCES)
    summary = (results / "summary.md").read_text()
    assert "## The standard learners from the same demonstrations" in summary and "Verdict rule" in summary


def read_seeds():
    import yaml

    from small_pipeline import SMALL

    return yaml.safe_load(SMALL.read_text())["reconstruction"]["seeds"]


def test_the_arm_baselines_train_on_the_definitions_demos_and_keep_the_planners_limits():
    """Arm: the training sets are select_demos' (posonly's for bc and bc-knn, posneg's for bc-neg), and a
    policy demanding 1 m/s towards a corner gets the planner's speed limit and stops inside the workspace box."""
    from ergimit.arm.plan import ArmPlanner, select_demos
    from ergimit.arm.tasks import get_task
    from ergimit.baselines.arm import arm_training_sets, velocity_tracking_run

    task = get_task("reaching")
    xy = lambda i: Trajectory(np.arange(3) / 10, np.full((3, 4), 0.01 * i), np.empty((3, 0)),
                              state_names=("x", "y", "x_dot", "y_dot"), input_names=(), source=f"d{i}")
    demos = [(xy(i), "positive") for i in range(4)] + [(xy(10 + i), "negative") for i in range(2)]
    sets = arm_training_sets(task, demos)
    assert sets["bc"] == (select_demos(task, demos, "posonly")[0], []) and sets["bc-knn"] == sets["bc"]
    assert sets["bc-neg"] == select_demos(task, demos, "posneg")

    class Corner:
        def act(self, x, out):
            out[:] = 1.0
            return out

    planner = ArmPlanner()
    run = velocity_tracking_run(Corner(), task, task.bounds.mean(axis=1), 20.0, planner)
    assert np.max(np.abs(run.states[:, 2:])) <= planner.speed_limit + 1e-12
    assert np.all(run.states[:, :2] <= task.bounds[:, 1] + 1e-9) and np.all(run.states[:, :2] >= task.bounds[:, 0] - 1e-9)
    assert run.states[-1, 0] > task.bounds[0, 1] - 0.02   # it did go to the corner


def test_trainings_forward_pass_is_the_policys_bit_for_bit():
    """The training loop's vectorisable forward pass does the same operations in the same order as the one
    a saved policy acts with."""
    from ergimit.baselines import mlp

    rng = np.random.default_rng(0)
    theta = mlp.glorot_init(rng, 5, 64, 1) + rng.normal(0, 0.1, mlp.n_params(5, 64, 1))
    W2T = np.empty((64, 64))
    mlp._transpose_w2(theta, 5, 64, 1, W2T)
    for z in rng.normal(0, 2, size=(100, 5)):
        a, b = [np.empty(64) for _ in range(2)], [np.empty(64) for _ in range(2)]
        ya, yb = np.empty(1), np.empty(1)
        mlp.forward(theta, 5, 64, 1, z, a[0], a[1], ya)
        mlp.forward_fast(theta, W2T, 5, 64, 1, z, b[0], b[1], yb)
        assert ya[0] == yb[0] and np.array_equal(a[1], b[1])
