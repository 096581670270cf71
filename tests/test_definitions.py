"""Task definitions from labelled demonstrations, and their JSON files."""

import json

import numpy as np
import pytest

from ergimit.definitions import FeatureSpace, TaskDefinition, cartpole_features, learn, upright
from ergimit.errors import InputError
from ergimit.trajectories import Trajectory

SPACE = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), 8)


def circle(cx, cy, r=0.06, T=20.0, n=2001):
    t = np.linspace(0, T, n)
    xy = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
    return Trajectory(t, xy, np.full((n, 0), np.nan), ("x", "y"), (), f"circle({cx},{cy})")


def density_at(d, p):
    return d.basis.density(d.phi_k, np.asarray([p], float))[0]


def test_posonly_is_the_length_weighted_average():
    a, b = circle(0.3, 0.3, T=10), circle(0.7, 0.7, T=30)
    d = learn(SPACE, [a, b])
    ca = SPACE.basis.c_k(a.t, a.states)
    cb = SPACE.basis.c_k(b.t, b.states)
    assert np.allclose(d.phi_k, 0.25 * ca + 0.75 * cb)
    assert d.phi_k[0] * SPACE.basis.h_k[0] == pytest.approx(1.0)   # unit mass
    assert d.provenance["method"] == "posonly"


def test_negative_demo_lowers_the_density_where_it_went():
    pos = [circle(0.5, 0.5, r=0.3)]
    neg = [circle(0.8, 0.2, r=0.05)]
    p = learn(SPACE, pos)
    pn = learn(SPACE, pos, neg, negative_weight=0.5)
    assert pn.provenance["method"] == "posneg"
    assert density_at(pn, (0.8, 0.2)) < density_at(p, (0.8, 0.2)) - 0.5
    assert pn.phi_k[0] * SPACE.basis.h_k[0] == pytest.approx(1.0)   # rescaled to unit mass


def test_negonly_needs_and_uses_the_uniform_term():
    neg = [circle(0.2, 0.2, r=0.05)]
    with pytest.raises(InputError, match="uniform"):
        learn(SPACE, [], neg)
    d = learn(SPACE, [], neg, uniform=True)
    assert d.provenance["method"] == "negonly"
    assert density_at(d, (0.2, 0.2)) < density_at(d, (0.8, 0.8))


def test_explicit_weights_are_used_as_given():
    a, b = circle(0.3, 0.3), circle(0.7, 0.7)
    d = learn(SPACE, [a], [b], weights=[1.0, -0.25])
    c = SPACE.basis.c_k_batch([(a.t, a.states), (b.t, b.states)])
    assert np.allclose(d.phi_k, c[0] - 0.25 * c[1])


def test_definition_file_round_trips_and_names_what_it_holds(tmp_path):
    d = learn(SPACE, [circle(0.3, 0.3)], [circle(0.7, 0.7)])
    path = tmp_path / "task.json"
    d.save(path)
    spec = json.loads(path.read_text())
    assert spec["features"]["names"] == ["x", "y"] and spec["features"]["K"] == 8
    assert [x["label"] for x in spec["provenance"]["demos"]] == ["positive", "negative"]
    back = TaskDefinition.load(path)
    assert np.array_equal(back.phi_k, d.phi_k) and back.space == d.space


def test_definition_of_another_dimension_is_refused(tmp_path):
    path = tmp_path / "task.json"
    learn(SPACE, [circle(0.3, 0.3)]).save(path)
    with pytest.raises(InputError, match=r"task.json: the definition is over 2 dimension\(s\) \(x, y\); "
                                         r"this system needs 2 \(theta, theta_dot\)"):
        TaskDefinition.load(path, expect=cartpole_features())
    spec = json.loads(path.read_text())
    spec["phi_k"] = spec["phi_k"][:-1]
    path.write_text(json.dumps(spec))
    with pytest.raises(InputError, match="phi_k has 80 coefficients; K = 8 in 2 dimensions needs 81"):
        TaskDefinition.load(path)


def test_upright_is_a_delta_at_the_origin():
    d = upright()
    axes, dens = d.density_grid(61)
    i, j = np.unravel_index(np.argmax(dens), dens.shape)
    assert abs(axes[0][i]) < 0.11 and abs(axes[1][j]) < 0.4


def test_periodic_features_wrap_unwrapped_angles():
    space = cartpole_features()
    t = np.array([0.0, 1.0])
    states = np.array([[2 * np.pi + 0.1, 0, 0, 0], [-4 * np.pi - 0.1, 0, 0, 0]])
    f = space.features(Trajectory(t, states, np.full((2, 1), np.nan)))
    assert np.allclose(f[:, 0], [0.1, -0.1])
