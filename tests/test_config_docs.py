"""config/README.md documents every key of the config schema (and no other), and the schema's defaults are
the library's where both have one."""

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())


def schema_keys(node=SCHEMA, prefix=""):
    """Every key of the schema as a dotted path (a $ref is a key of its own, its keys documented where defined)."""
    for name, sub in node.get("properties", {}).items():
        yield prefix + name
        yield from schema_keys(sub, f"{prefix}{name}.")


def documented_keys():
    text = (ROOT / "config" / "README.md").read_text()
    return re.findall(r"^\| `([^`]+)` \|", text, flags=re.M)


def default(path):
    node = SCHEMA
    for name in path.split("."):
        node = node["properties"][name]
    return node["default"]


def test_every_schema_key_is_documented_once_and_no_other():
    keys, documented = list(schema_keys()), documented_keys()
    assert len(keys) > 50           # the walk reached the nested keys
    assert sorted(set(keys) - set(documented)) == [], "keys of the schema missing from config/README.md"
    assert sorted(set(documented) - set(keys)) == [], "keys documented in config/README.md that the schema lacks"
    assert len(documented) == len(set(documented)), "a key documented twice"


def test_the_documented_defaults_are_the_schemas():
    text = (ROOT / "config" / "README.md").read_text()
    rows = dict(re.findall(r"^\| `([^`]+)` \| [^|]*(?:\\\|[^|]*)* \| ([^|]+) \|", text, flags=re.M))
    assert rows["features.K"].strip() == f"`{default('features.K')}`"
    assert rows["stats.bootstrap.resamples"].strip() == f"`{default('stats.bootstrap.resamples')}`"


def test_the_schemas_defaults_are_the_librarys():
    from dataclasses import fields

    from ergimit.arm.plan import ArmPlanner
    from ergimit.control.sac import SACConfig
    from ergimit.definitions import CARTPOLE_K, NEGATIVE_WEIGHT, THETA_DOT_MAX

    assert default("features.K") == CARTPOLE_K
    assert default("features.theta_dot_max") == THETA_DOT_MAX
    assert default("learning.negative_weight") == NEGATIVE_WEIGHT
    planner = ArmPlanner()
    for key in ("K", "negative_weight", "speed_limit", "accel_limit", "safety_threshold"):
        assert default(f"arm.{key}") == getattr(planner, key), key
    sac = SCHEMA["properties"]["reconstruction"]["properties"]["sac"]["properties"]
    assert set(sac) == {f.name for f in fields(SACConfig)}


def test_the_cli_defaults_of_learn_are_the_librarys():
    from ergimit.cli import build_parser
    from ergimit.definitions import CARTPOLE_K, NEGATIVE_WEIGHT, THETA_DOT_MAX

    parser = build_parser()
    for argv in (["learn", "x.csv", "--out", "t.json"], ["learn-subject", "s.csv", "--out-dir", "d"]):
        args = parser.parse_args(argv)
        assert (args.K, args.theta_dot_max, args.negative_weight) == (CARTPOLE_K, THETA_DOT_MAX, NEGATIVE_WEIGHT)


def test_the_version_is_written_once():
    import ergimit

    pyproject = (ROOT / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in pyproject and 'version = {attr = "ergimit.__version__"}' in pyproject
    assert not re.search(r"^version\s*=\s*\"", pyproject, flags=re.M)   # no literal version
    assert re.fullmatch(r"\d+\.\d+\.\d+", ergimit.__version__)


def test_the_conda_environment_installs_ergimit_and_pins_environment_txt():
    env = yaml.safe_load((ROOT / "workflow" / "envs" / "ergimit.yaml").read_text())
    pip = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict))
    assert "-e ../.." in pip         # the checkout itself (the env file's folder is workflow/envs)
    pins = {line.strip() for line in (ROOT / "environment.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")}
    assert {p for p in pip if "==" in p} <= pins


def test_ruff_is_clean_with_the_configured_rules():
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], capture_output=True, text=True,
                         cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
