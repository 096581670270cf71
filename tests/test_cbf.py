"""Safety sets (control barrier functions) and the first move from rest, on synthetic double-integrator tasks."""

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ergimit.arm.plan import ARM_SAC
from ergimit.control import kernels
from ergimit.control.cbf import SafetySet, disc, load_safety, safety_from_dict
from ergimit.control.sac import limits_and_walls, make_task, reconstruct
from ergimit.definitions import FeatureSpace, TaskDefinition
from ergimit.errors import InputError
from ergimit.systems import DoubleIntegrator, braking_room

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from ring_task import CENTRE, HOLE, ring_definition, ring_starts, run_ring  # noqa: E402

ARM_PLANT = DoubleIntegrator(dims=2, accel_limit=0.5, speed_limit=0.1)


def test_pure_ergodic_sac_goes_around_the_hole():
    """Ring target with a hole of density -1x uniform, 20 starts at rest on the ring, 30 s: none enters the hole."""
    assert ring_definition().basis.density(ring_definition().phi_k, CENTRE[None])[0] < 0
    entered = [run_ring(s, 30.0, ARM_SAC, seed=i)[0] for i, s in enumerate(ring_starts(20))]
    assert sum(entered) == 0


def test_without_the_density_term_the_first_move_cuts_through_the_hole():
    """The cause (docs/engine.md): with eta = 0 most first moves from rest cross the hole."""
    sac = replace(ARM_SAC, density_weight=0.0)
    runs = [run_ring(s, 5.0, sac, seed=i) for i, s in enumerate(ring_starts(20))]
    assert sum(r[0] for r in runs) >= 10
    assert np.nanmedian([r[1] for r in runs]) < 2.5  # the first entry comes with the first move


def test_declared_keep_out_is_never_crossed_even_with_a_short_horizon():
    """The hole as a CBF keep-out disc, pure ergodic cost (eta = 0), 0.5 s horizon: 0 of 20 runs cross it."""
    sac = replace(ARM_SAC, density_weight=0.0, horizon=0.5)
    safety = SafetySet(keep_out=(disc(CENTRE, HOLE),))
    r_min = [run_ring(s, 30.0, sac, seed=i, safety=safety)[3] for i, s in enumerate(ring_starts(20))]
    assert min(r_min) >= HOLE - 1e-9


def _drive(plant, x0, u_cmd, lim, spec, dt, steps):
    x, xs = np.asarray(x0, float), [np.asarray(x0, float)]
    out = np.empty(plant.n_inputs)
    for _ in range(steps):
        kernels.safe_command(x, np.asarray(u_cmd, float), lim, spec, kernels.has_safety_sets(spec), dt, out)
        x = plant.step(x, out, dt)
        xs.append(x)
    return np.array(xs)


@pytest.mark.parametrize("alpha", [1.0, 0.3])
def test_full_speed_at_a_wall_stops_before_it(alpha):
    """Full speed and full throttle at the box's wall (barrier with braking room): the axis stops before it."""
    space = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 4)
    d = TaskDefinition(space, space.basis.uniform_phi_k())
    cfg = replace(ARM_SAC, wall_alpha=alpha)
    lim, _ = limits_and_walls(ARM_PLANT, space, cfg, np.array([[0.0, 0.6], [0.0, 1.0]]))
    xs = _drive(ARM_PLANT, [0.5, 0.5, 0.1, 0.0], [0.5, 0.0], lim, make_task(d, [0, 1]), 0.05, 200)
    assert xs[:, 0].max() <= 0.6 + 1e-8  # a nanometre of rounding
    assert abs(xs[-1, 2]) < 1e-3 and xs[-1, 0] > 0.59  # it stopped at the wall, not short of it
    assert braking_room(0.5, 0.1, 0.6, 0.5) == pytest.approx(0.1 - 0.01)


def test_full_speed_at_a_declared_keep_out_box_stops_before_it():
    """A keep-out box declared in YAML (a wall across the box at x = 0.7): full speed at it stops before it."""
    space = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 4)
    d = TaskDefinition(space, space.basis.uniform_phi_k())
    safety = safety_from_dict({"keep_out": [{"box": {"lo": {"x": 0.7, "y": -1.0}, "hi": {"x": 2.0, "y": 2.0}}}]})
    lim, _ = limits_and_walls(ARM_PLANT, space, ARM_SAC, np.array([[0.0, 1.0], [0.0, 1.0]]))
    spec = make_task(d, [0, 1], safety=safety, plant=ARM_PLANT)
    xs = _drive(ARM_PLANT, [0.5, 0.5, 0.1, 0.1], [0.5, 0.5], lim, spec, 0.05, 200)
    assert xs[:, 0].max() <= 0.7 + 1e-9
    assert xs[-1, 0] > 0.69  # stopped at the side, and slid along it in y
    assert np.abs(xs[:, 2:]).max() <= 0.1 + 1e-9


def test_planner_with_a_keep_out_disc_on_a_target_inside_it():
    """SAC drawn towards a Gaussian peak inside a declared disc stays outside the disc."""
    space = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 8)
    phi = space.basis.phi_k_from_density(lambda p: np.exp(-np.sum((p - 0.5) ** 2, axis=1) / (2 * 0.05 ** 2)))
    d = TaskDefinition(space, phi / phi[0] * space.basis.uniform_phi_k()[0])
    rec = reconstruct(d, ARM_PLANT, 20.0, seed=0, config=ARM_SAC, x0=[0.15, 0.2, 0.0, 0.0],
                      bounds=np.array([[0.0, 1.0], [0.0, 1.0]]), safety=SafetySet(keep_out=(disc((0.5, 0.5), 0.1),)))
    r = np.hypot(*(rec.trajectory.states[:, :2] - 0.5).T)
    assert r.min() >= 0.1 - 1e-9 and r.min() < 0.13  # kept out, but it went right up to it


def test_safety_yaml_is_read_and_bad_files_get_one_sentence(tmp_path):
    good = tmp_path / "safety.yaml"
    good.write_text("alpha: 0.4\nkeep_out:\n  - disc: {center: {x: 0.5, y: 0.0}, radius: 0.1}\n"
                    "  - box: {lo: {x: 0.3}, hi: {x: 0.4}}\n")
    s = load_safety(good)
    assert s.alpha == 0.4 and len(s.keep_out) == 2
    cases = {"keep_out: []\n": "non-empty list",
             "keep_out:\n  - disc: {center: {x: 0.5}, radius: 0.1}\n": "two position states",
             "keep_out:\n  - disc: {center: {x: 0.5, y: 0}, radius: -1}\n": "positive number",
             "keep_out:\n  - box: {lo: {x: 0.5}, hi: {x: 0.4}}\n": "must be below",
             "keep_out:\n  - ring: {}\n": "either",
             "alpha: 2\nkeep_out:\n  - box: {lo: {x: 0}, hi: {x: 1}}\n": "(0, 1]",
             "walls: 1\n": "unknown key",
             "keep_out: [\n": "not valid YAML"}
    for text, words in cases.items():
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(InputError) as err:
            load_safety(bad)
        msg = str(err.value)
        assert words in msg and str(bad) in msg and msg.count(". ") == 0, msg


def test_reconstruct_honours_a_keep_out_file_on_the_cart_pole(tmp_path, capsys):
    """`reconstruct upright --safety FILE.yaml`: a box over the cart position x = 1..6 m is not entered (by more than
    a millimetre: the barrier holds at the 30 Hz control samples, linearised; the 60 Hz rows see within a step)."""
    from ergimit.cli import main
    from ergimit.trajectories import read_trajectory

    f = tmp_path / "keep-out.yaml"
    f.write_text("keep_out:\n  - box: {lo: {x: 1.0}, hi: {x: 6.0}}\n")
    assert main(["reconstruct", "upright", "--duration", "10", "--safety", str(f), "--out", str(tmp_path / "r.csv")]) == 0
    x = read_trajectory(tmp_path / "r.csv").column("x")
    assert x.max() <= 1.0 + 1e-3 and x.min() < -0.5  # it kept out and still moved
    f.write_text("keep_out:\n  - box: {lo: {y: 1.0}, hi: {y: 6.0}}\n")
    assert main(["reconstruct", "upright", "--safety", str(f), "--out", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and "'y' is not a position state" in err and not (tmp_path / "s.csv").exists()
    assert main(["reconstruct", "upright", "--safety", "learned", "--out", str(tmp_path / "s.csv")]) == 2
