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
    negative = tmp_path / "negative.csv"         # the same states in another file: allowed (one file is not)
    negative.write_bytes(upright_csv.read_bytes())
    r = ergimit("learn", upright_csv, "--negative", negative, "--out", task)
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


# ---------------------------------------------------------------------------------------------
# Conventions: --version, grouped --help, defaults and an example in every sub-command's --help
# ---------------------------------------------------------------------------------------------

import argparse  # noqa: E402
import shlex  # noqa: E402
from pathlib import Path  # noqa: E402

import yaml  # noqa: E402

from ergimit import __version__  # noqa: E402
from ergimit.cli import COMMANDS, EXAMPLES, HelpFormatter, PIPELINE_STEPS, USER_COMMANDS, build_parser, parse  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_version():
    r = ergimit("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"ergimit {__version__}"


def test_top_help_lists_the_user_commands_first_and_the_pipeline_apart():
    r = ergimit("--help")
    assert r.returncode == 0
    text = r.stdout
    users, steps = text.index("\ncommands:\n"), text.index("\npipeline steps")
    assert users < steps
    listed = [ln.split()[0] for ln in text[users:steps].splitlines()[2:] if ln.startswith("  ")]
    assert listed == list(USER_COMMANDS)
    assert listed[:5] == ["learn", "reconstruct", "evaluate", "validate", "import-ros"]
    assert listed[-2:] == ["record", "replay"]
    for name in PIPELINE_STEPS:
        assert f"\n  {name} " in text[steps:]
    assert set(USER_COMMANDS) | set(PIPELINE_STEPS) == set(COMMANDS)


def _options(parser):
    """(sub-command path, action) of every option of every (nested) sub-parser."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                for path, a in _options(child):
                    yield (name,) + path, a
        else:
            yield (), action


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_sub_command_shows_its_defaults_and_an_example(name):
    parser = build_parser(name)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[name]
    text = sub.format_help()
    assert "\nexample:\n  python -m ergimit " + name in text
    for path, action in _options(sub):
        default = action.default
        if action.option_strings and default not in (None, False, [], argparse.SUPPRESS) \
                and not isinstance(action, argparse._HelpAction):
            assert "default" in HelpFormatter("x")._expand_help(action), (name, path, action.option_strings)


@pytest.mark.parametrize("name", [n for n in EXAMPLES if n in COMMANDS])
def test_every_example_parses(name):
    argv = shlex.split(EXAMPLES[name])
    assert argv[:4] == ["python", "-m", "ergimit", name]
    args = parse(argv[3:])
    assert args.command == name


def test_negative_takes_one_file_and_does_not_swallow_positives():
    args = parse(["learn", "--negative", "n1.csv", "p1.csv", "--negative", "n2.csv", "p2.csv", "--out", "t.json"])
    assert args.positives == ["p1.csv", "p2.csv"] and args.negative == ["n1.csv", "n2.csv"]
    args = parse(["learn", "good1.csv", "good2.csv", "--negative", "bad1.csv", "--out", "task.json"])  # README's
    assert args.positives == ["good1.csv", "good2.csv"] and args.negative == ["bad1.csv"]
    with pytest.raises(SystemExit):
        parse(["learn", "p.csv", "--negative", "n.csv", "--bogus", "--out", "t.json"])
    with pytest.raises(SystemExit):  # a stray file is an error where no positional list takes it
        parse(["evaluate", "run.csv", "--plant", "p.yaml", "other.csv"])


def test_simulations_are_seeded_like_the_pipeline():
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    assert parse(["simulate-study", "--out", "s"]).seed == config["simulation"]["seed"] == 2021
    assert parse(["simulate-expert", "--out", "e"]).seed == config["expert"]["seed"]


def test_learn_defaults_are_the_library_s():
    from ergimit.definitions import CARTPOLE_K, THETA_DOT_MAX

    args = parse(["learn", "p.csv", "--out", "t.json"])
    assert (args.K, args.theta_dot_max, args.negative_weight) == (CARTPOLE_K, THETA_DOT_MAX, 0.5)
