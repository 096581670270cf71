"""The engine's command line: learn / reconstruct / evaluate, and one clear sentence for bad input."""

import json
import subprocess
import sys

import pytest


def ergimit(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "ergimit", *map(str, args)], capture_output=True, text=True, cwd=cwd)


HEADER = "t,theta,theta_dot,x,x_dot,u\n"


def write(path, text):
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def upright_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "up.csv"
    r = ergimit("reconstruct", "upright", "--duration", 30, "--seed", 0, "--out", out)
    assert r.returncode == 0, r.stderr
    return out


def test_reconstruct_evaluate_learn_round_trip(upright_csv, tmp_path):
    r = ergimit("evaluate", upright_csv)
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["success_time_s"] >= 20.0 and not result["left_track"]
    assert result["ergodic_metric"] > 0
    task = tmp_path / "task.json"
    r = ergimit("learn", upright_csv, "--negative", upright_csv, "--out", task)
    assert r.returncode == 0, r.stderr
    assert json.loads(task.read_text())["provenance"]["method"] == "posneg"


@pytest.mark.parametrize("body,message", [
    ("t,theta,theta_dot,x,u\n0,3.1,0,0,\n", "missing column 'x_dot'; the header must be t,theta,theta_dot,x,x_dot,u."),
    (HEADER + "0,3.1,0,0,0,\n0.1,nan,0,0,0,\n", "row 3, column 'theta' is 'nan'; values must be finite numbers."),
    (HEADER + "0,3.1,0,0,0,\n0.2,3.1,0,0,0,\n0.1,3.1,0,0,0,\n", "row 4: time goes backwards (t = 0.1 s after 0.2 s)."),
    (HEADER + "0,3.1,0,0,0,\n0.1,abc,0,0,0,\n", "row 3, column 'theta': 'abc' is not a number."),
])
def test_bad_demo_file_gets_one_clear_sentence(tmp_path, body, message):
    demo = write(tmp_path / "demo.csv", body)
    r = ergimit("learn", demo, "--out", tmp_path / "task.json")
    assert r.returncode != 0
    assert r.stderr.strip() == f"ergimit learn: error: {demo}: {message}"
    assert "Traceback" not in r.stderr and not (tmp_path / "task.json").exists()


def test_unknown_plant_key_is_named(tmp_path, upright_csv):
    plant = write(tmp_path / "plant.yaml", "mass: 0.1\nlenght: 2.0\n")
    r = ergimit("evaluate", upright_csv, "--plant", plant)
    assert r.returncode != 0
    assert f"{plant}: unknown plant key 'lenght' for system 'cartpole'" in r.stderr
    assert r.stderr.count("\n") == 1


def test_definition_of_another_dimension_is_refused(tmp_path):
    task = write(tmp_path / "task.json", json.dumps({
        "format": "ergimit-task-definition/1",
        "features": {"names": ["x", "y", "z"], "lo": [0, 0, 0], "hi": [1, 1, 1], "periodic": [False] * 3, "K": 1},
        "phi_k": [0.0] * 8}))
    r = ergimit("reconstruct", task, "--duration", 1, "--out", tmp_path / "run.csv")
    assert r.returncode != 0
    assert "the definition is over 3 dimension(s) (x, y, z); this system needs 2 (theta, theta_dot)." in r.stderr
    assert not (tmp_path / "run.csv").exists()


def test_negatives_alone_need_uniform(tmp_path, upright_csv):
    r = ergimit("learn", "--negative", upright_csv, "--out", tmp_path / "t.json")
    assert r.returncode != 0 and "need --uniform" in r.stderr
    r = ergimit("learn", "--negative", upright_csv, "--uniform", "--out", tmp_path / "t.json")
    assert r.returncode == 0 and "negonly" in r.stdout
