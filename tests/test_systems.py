"""Systems as classes: every shipped system's statement holds (Jacobians against finite differences), a
system in a user's own file runs from the command line, and a broken one is refused in one sentence."""

import json
import textwrap

import numpy as np
import pytest

from ergimit.cli import main
from ergimit.errors import InputError
from ergimit.systems import SHIPPED, load_plant, plant_from_dict, shipped, system_problem

USER_SYSTEM = '''
"""A unicycle written outside the package: x, y, heading; forward speed and turn rate."""
from dataclasses import dataclass

import numpy as np
from numba import njit

from ergimit import fpmath as fp
from ergimit.systems import FeatureMap, InputLimit, System, Wall


@njit(cache=True)
def f(x, u, p, out):
    s, c = fp.sincos(x[2])
    out[0] = u[0] * c
    out[1] = u[0] * s
    out[2] = u[1]


@njit(cache=True)
def dfdx(x, u, p, out):
    s, c = fp.sincos(x[2])
    out[:, :] = 0.0
    out[0, 2] = -u[0] * s
    out[1, 2] = u[0] * c


@njit(cache=True)
def h(x, p, out):
    s, c = fp.sincos(x[2])
    out[:, :] = 0.0
    out[0, 0] = c
    out[1, 0] = s
    out[2, 1] = 1.0


@njit(cache=True)
def ahead(x, p, out):           # a point 0.1 m ahead of the base: a feature map
    s, c = fp.sincos(x[2])
    out[0] = x[0] + 0.1 * c
    out[1] = x[1] + 0.1 * s


@njit(cache=True)
def ahead_jac(x, p, out):
    s, c = fp.sincos(x[2])
    out[:, :] = 0.0
    out[0, 0] = 1.0
    out[0, 2] = -0.1 * s
    out[1, 1] = 1.0
    out[1, 2] = 0.1 * c


@dataclass(frozen=True)
class MyUnicycle(System):
    speed: float = 0.5
    turn: float = 2.0

    name = "my_unicycle"
    states = (("x", "m"), ("y", "m"), ("heading", "rad"))
    inputs = (("v", "m/s"), ("omega", "rad/s"))
    angles = ("heading",)
    f = staticmethod(f)
    dfdx = staticmethod(dfdx)
    h = staticmethod(h)
    feature_maps = (FeatureMap("ahead", (("ahead_x", "m"), ("ahead_y", "m")), ahead, ahead_jac,
                               {"ahead_x": (0.0, 2.0), "ahead_y": (0.0, 2.0)}),)

    def start(self):
        return np.array([1.0, 1.0, 0.0])

    def input_limits(self, space=None, bounds=None):
        return (InputLimit("v", self.speed), InputLimit("omega", self.turn))

    def walls(self, space, config, bounds=None):
        return (Wall("x", 0.0, 2.0), Wall("y", 0.0, 2.0))

    def feature_box(self, name):
        return {"x": (0.0, 2.0), "y": (0.0, 2.0)}[name]
'''


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_every_shipped_system_states_itself_consistently(name):
    """Names, one limit per input, shapes (bounds-checked), dfdx against finite differences of f, f affine in u."""
    system = shipped(name)()
    assert system_problem(system) is None
    assert system.name == name and plant_from_dict({"system": name}) == system


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_jacobians_match_finite_differences(name):
    system = shipped(name)()
    rng = np.random.default_rng(3)
    n, m = system.n_states, system.n_inputs
    for _ in range(4):
        x = (np.zeros(n) if system.start() is None else system.start()) + rng.normal(0, 0.5, n)
        u = rng.normal(0, 0.5, m)
        J = system.jacobian(x, u)
        fd = np.column_stack([(system.x_dot(x + e, u) - system.x_dot(x - e, u)) / 2e-6 for e in 1e-6 * np.eye(n)])
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-7)
        assert np.allclose(system.x_dot(x, u), system.x_dot(x, np.zeros(m)) + system.input_matrix(x) @ u)


def test_the_arm_forward_kinematics_jacobian_matches_finite_differences():
    arm = shipped("two_link_arm")()
    for q in ([0.3, 1.2], [-1.0, 0.4], [2.0, -2.5]):
        p, J = arm.end_effector(q)
        fd = np.column_stack([(arm.end_effector(np.add(q, e))[0] - arm.end_effector(np.subtract(q, e))[0]) / 2e-6
                              for e in 1e-6 * np.eye(2)])
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-8)
        assert np.hypot(*p) <= arm.l1 + arm.l2 + 1e-12


def test_an_unknown_system_is_refused_by_name(tmp_path):
    (tmp_path / "p.yaml").write_text("system: segway\n")
    with pytest.raises(InputError, match=r"unknown system 'segway'; known systems are cartpole, double_integrator"):
        load_plant(tmp_path / "p.yaml")


@pytest.mark.parametrize("mistake,rule", [
    (("    out[0, 2] = -u[0] * s\n", "    out[0, 3] = -u[0] * s\n"), "writes outside its output"),
    (("    out[1, 2] = u[0] * c\n", "    out[1, 2] = -u[0] * c\n"), "dfdx disagrees with finite differences of f"),
    (('InputLimit("v", self.speed), InputLimit("omega", self.turn)', 'InputLimit("v", self.speed),'),
     "input 'omega' needs exactly one InputLimit"),
    (("    out[1, 2] = 0.1 * c\n", "    out[1, 2] = -0.1 * c\n"),
     "feature map 'ahead': jac disagrees with finite differences of y"),
    (("    out[1, 1] = 1.0\n    out[1, 2]", "    out[2, 1] = 1.0\n    out[1, 2]"), "feature map 'ahead': y or jac writes outside"),
])
def test_a_broken_system_file_is_refused_in_one_sentence(tmp_path, capsys, mistake, rule):
    old, new = mistake
    assert old in USER_SYSTEM
    (tmp_path / "broken.py").write_text(USER_SYSTEM.replace(old, new, 1))
    (tmp_path / "plant.yaml").write_text("system: broken.py\n")
    code = main(["reconstruct", "upright", "--plant", str(tmp_path / "plant.yaml"), "--out", str(tmp_path / "r.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and not (tmp_path / "r.csv").exists()
    assert len(err.splitlines()) == 1 and str(tmp_path / "broken.py") in err and rule in err


def _circle(path, cx, cy, r, T=20.0, w=0.5):
    t = np.arange(0.0, T, 1 / 30)
    x, y, th = cx + r * np.cos(w * t), cy + r * np.sin(w * t), w * t + np.pi / 2
    rows = np.column_stack([t, x, y, (th + np.pi) % (2 * np.pi) - np.pi, np.full_like(t, r * w), np.full_like(t, w)])
    path.write_text("t,x,y,heading,v,omega\n" + "\n".join(",".join(repr(float(v)) for v in row) for row in rows) + "\n")


@pytest.mark.slow  # compiles the controller's loops for the user's system (about a minute from a cold cache)
def test_a_system_in_a_users_file_learns_reconstructs_and_evaluates_from_the_command_line(tmp_path, capsys):
    """Demos circling the lower-left of the floor (positive) and the upper-right (negative): the posneg
    reconstruction of the user's unicycle spends more time lower-left than upper-right."""
    (tmp_path / "mine.py").write_text(textwrap.dedent(USER_SYSTEM))
    (tmp_path / "plant.yaml").write_text("system: mine.py\nspeed: 0.5\n")
    _circle(tmp_path / "good.csv", 0.6, 0.6, 0.3)
    _circle(tmp_path / "bad.csv", 1.4, 1.4, 0.3)
    plant = str(tmp_path / "plant.yaml")
    assert main(["learn", str(tmp_path / "good.csv"), "--negative", str(tmp_path / "bad.csv"), "--plant", plant,
                 "--features", "x,y", "--K", "6", "--out", str(tmp_path / "task.json")]) == 0
    task = json.loads((tmp_path / "task.json").read_text())
    assert task["features"]["names"] == ["x", "y"] and task["provenance"]["method"] == "posneg"
    assert main(["reconstruct", str(tmp_path / "task.json"), "--plant", plant, "--controller", "sac",
                 "--q", "1000", "--dt", "0.05", "--horizon", "1.0", "--duration", "20", "--out",
                 str(tmp_path / "run.csv")]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(tmp_path / "run.csv"), "--plant", plant, "--task", str(tmp_path / "task.json")]) == 0
    result = json.loads(capsys.readouterr().out)
    assert "success_time_s" not in result and result["task_features"] == ["x", "y"]
    assert np.isfinite(result["task_ergodic_metric"]) and result["duration_s"] == pytest.approx(20.0)
    xy = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1, usecols=(1, 2))
    lower_left = np.mean((xy[:, 0] < 1.0) & (xy[:, 1] < 1.0))
    upper_right = np.mean((xy[:, 0] > 1.0) & (xy[:, 1] > 1.0))
    print(f"lower-left {lower_left:.3f}, upper-right {upper_right:.3f}, metric {result['task_ergodic_metric']:.4g}")
    assert lower_left > 2 * upper_right, (lower_left, upper_right)


def test_cartpole_with_four_features_keeps_the_cart_on_the_track_without_the_track_barrier():
    """Expert positives and track-end negatives, track barrier off (benchmarks/track_features.py, seed 0, 30 s):
    the (theta, theta_dot, x, x_dot) posneg keeps |x| <= 4 m for >= 95 % of the run, the paper's
    (theta, theta_dot) posneg from the same demos does not."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from track_features import demos  # noqa: E402

    from ergimit.control.sac import reconstruct
    from ergimit.definitions import cartpole_features, learn, state_features

    plant, pos, neg = demos()
    free = shipped("cartpole")(track_half_length=50.0)
    two = learn(cartpole_features(), pos, neg)
    four = learn(state_features(plant, ("theta", "theta_dot", "x", "x_dot"), 4), pos, neg)
    inside = {label: np.mean(np.abs(reconstruct(d, free, 30.0, seed=0).trajectory.column("x")) <= 4.0)
              for label, d in (("two", two), ("four", four))}
    assert inside["four"] >= 0.95 and inside["two"] < 0.95, inside


def test_evaluate_reports_success_only_where_the_system_states_a_success_set(tmp_path, capsys, monkeypatch):
    uni = shipped("unicycle")
    (tmp_path / "plant.yaml").write_text("system: unicycle\n")
    (tmp_path / "run.csv").write_text("t,x,y,heading,v,omega\n0,0.2,1,0,,\n1,0.7,1,0,,\n2,0.1,1,0,,\n3,0.3,1,0,,\n")
    args = ["evaluate", str(tmp_path / "run.csv"), "--plant", str(tmp_path / "plant.yaml")]
    assert main(args) == 0
    assert "success_time_s" not in json.loads(capsys.readouterr().out)
    monkeypatch.setattr(uni, "success", {"x": 0.5})   # |x| < 0.5: rows 0 and 2 (each holds for 1 s)
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["success_time_s"] == 2.0
