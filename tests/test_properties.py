"""Random corruptions of valid files never end in a traceback or a partial output (hypothesis).

Each property starts from a valid file (a trajectory, a task definition, a study folder, a ROS
export), corrupts it (truncation, byte flips, NaN/inf/empty/garbage cells, a column dropped or
added, rows shuffled or repeated, another encoding, gzip) and runs the reader or the command
in-process: it either succeeds (exit 0, a complete output) or refuses with exit 2 and sentences
on stderr, writing nothing. Examples are derandomised and few, so CI stays fast and repeatable.
"""

from __future__ import annotations

import contextlib
import gzip
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ergimit.cli import main
from ergimit.definitions import TaskDefinition, upright
from ergimit.errors import InputError
from ergimit.study.format import DEFAULT_PROTOCOL, format_trial_rows, write_participants, write_study_yaml
from ergimit.systems import default_plant_path
from ergimit.trajectories import read_trajectory
from ergimit.fileio import format_rows

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])

CELLS = ["nan", "NaN", "inf", "-inf", "1e309", "", " ", "abc", "0x10", "1,2", "\"3\"", "--1", "1e-400", "0"]
ENCODINGS = ["utf-16", "utf-32", "utf-8-sig", "cp1252"]


# ---------------------------------------------------------------------------------------------
# Valid files and their corruptions
# ---------------------------------------------------------------------------------------------


def trajectory_bytes(n=61) -> bytes:
    t = np.arange(n) / 60.0
    data = np.column_stack([t, math.pi - 0.3 * np.cos(2 * t), 0.6 * np.sin(2 * t), 0.1 * t, np.full(n, 0.1),
                            np.zeros(n)])
    return format_rows(("t", "theta", "theta_dot", "x", "x_dot", "u"), data).encode()


def trials_bytes(n=61) -> bytes:
    t = np.arange(n) / 60.0
    states = np.column_stack([math.pi - 0.3 * np.cos(2 * t), 0.6 * np.sin(2 * t), np.zeros(n), np.zeros(n)])
    return format_trial_rows("S01", 1, 1, t, states, np.zeros(n), header=True).encode()


def ros_bytes(n=61) -> bytes:
    """A newer-variant `rostopic echo -p` export of one trial: placeholder row, then the simulation clock."""
    rows = ["%time,field.sys_time,field.q0,field.q1,field.dq0,field.dq1,field.sac0,field.u0",
            "0,0.0,0.0,0.0,0.0,0.0,0.0,1.5"]
    for i in range(n):
        rows.append(f"{1000 + i},{(i + 0.5) / 60:.6f},{math.pi - 0.01 * i:.6f},{0.5 + 0.001 * i:.6f},-0.6,0.06,0.0,0.25")
    return ("\n".join(rows) + "\n").encode()


def definition_bytes() -> bytes:
    return (json.dumps(upright().to_dict(), indent=1) + "\n").encode()


def _lines(data: bytes) -> list[str]:
    return data.decode("latin-1").split("\n")


def _join(lines: list[str]) -> bytes:
    return "\n".join(lines).encode("latin-1")


@st.composite
def corruption(draw, data: bytes) -> bytes:
    """`data` after one corruption of a randomly drawn kind."""
    kind = draw(st.sampled_from(["truncate", "flip", "cell", "drop-column", "extra-column", "shuffle",
                                 "duplicate", "encoding", "gzip", "blank-line"]))
    lines = _lines(data)
    body = [i for i, ln in enumerate(lines[1:], start=1) if ln]
    if not data:
        return data
    if not body and kind in ("shuffle", "duplicate", "blank-line"):
        kind = "flip"
    if kind == "truncate":
        return data[:draw(st.integers(0, len(data) - 1))]
    if kind == "flip":
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 4))):
            out[draw(st.integers(0, len(out) - 1))] = draw(st.integers(0, 255))
        return bytes(out)
    if kind == "cell":
        r = draw(st.sampled_from([0] + body))
        cells = lines[r].split(",")
        cells[draw(st.integers(0, len(cells) - 1))] = draw(st.sampled_from(CELLS))
        lines[r] = ",".join(cells)
        return _join(lines)
    if kind in ("drop-column", "extra-column"):
        width = len(lines[0].split(","))
        c = draw(st.integers(0, width - 1 if kind == "drop-column" else width))
        some = draw(st.booleans())  # the change on every line, or on the header only
        for i, ln in enumerate(lines):
            if ln and (i == 0 or some):
                cells = ln.split(",")
                if kind == "drop-column":
                    del cells[min(c, len(cells) - 1)]
                else:
                    cells.insert(c, "extra" if i == 0 else "1")
                lines[i] = ",".join(cells)
        return _join(lines)
    if kind == "shuffle":
        rows = [lines[i] for i in body]
        order = draw(st.permutations(range(len(rows))))
        return _join([lines[0]] + [rows[i] for i in order] + [""])
    if kind == "duplicate":
        r = draw(st.sampled_from(body))
        return _join(lines[:r + 1] + [lines[r]] * draw(st.integers(1, 3)) + lines[r + 1:])
    if kind == "blank-line":
        r = draw(st.sampled_from(body))
        return _join(lines[:r] + [""] + lines[r:])
    if kind == "encoding":
        return data.decode("latin-1").encode(draw(st.sampled_from(ENCODINGS)))
    packed = gzip.compress(data, mtime=0)
    return packed[:draw(st.integers(10, len(packed)))] if draw(st.booleans()) else packed


def corrupted(data: bytes):
    """One to three corruptions in a row."""
    return st.integers(1, 3).flatmap(lambda k: _chain(data, k))


def _chain(data: bytes, k: int):
    s = corruption(data)
    for _ in range(k - 1):
        s = s.flatmap(corruption)
    return s


# ---------------------------------------------------------------------------------------------
# Running a command in-process
# ---------------------------------------------------------------------------------------------


def run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def assert_clean_refusal_or_success(argv, code, err, folder: Path) -> None:
    """Exit 0, or exit 2 with sentences `ergimit CMD: error: ...` on stderr; never a .tmp left behind."""
    assert code in (0, 2), (argv, code, err)
    event(f"exit {code}")
    lines = err.strip().splitlines()
    assert all(ln.startswith(f"ergimit {argv[0]}: ") for ln in lines), err
    if code == 2:
        errors = [ln for ln in lines if ln.startswith(f"ergimit {argv[0]}: error: ")]
        assert errors and all(ln.endswith(".") for ln in errors), err
    assert not list(folder.rglob(".*tmp*")), list(folder.rglob("*"))


@contextlib.contextmanager
def scratch():
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


# ---------------------------------------------------------------------------------------------
# The properties
# ---------------------------------------------------------------------------------------------


@SETTINGS
@given(corrupted(trajectory_bytes()))
def test_the_trajectory_reader_and_learn(data):
    with scratch() as d:
        demo = d / "demo.csv"
        demo.write_bytes(data)
        try:
            traj = read_trajectory(demo)
        except InputError as exc:
            assert str(exc).startswith(f"{demo}: ") and str(exc).endswith(".")
        else:
            assert np.isfinite(traj.t).all() and np.isfinite(traj.states).all()
            assert (np.diff(traj.t) > 0).all()
        argv = ["learn", demo, "--out", d / "task.json"]
        code, _, err = run(argv)
        assert_clean_refusal_or_success(argv, code, err, d)
        if code == 0:
            definition = TaskDefinition.load(d / "task.json")
            assert np.isfinite(definition.phi_k).all()
        else:
            assert not (d / "task.json").exists()


@SETTINGS
@given(corrupted(trajectory_bytes()))
def test_evaluate(data):
    with scratch() as d:
        run_csv = d / "run.csv"
        run_csv.write_bytes(data)
        argv = ["evaluate", run_csv]
        code, out, err = run(argv)
        assert_clean_refusal_or_success(argv, code, err, d)
        if code == 0:
            result = json.loads(out)
            assert all(math.isfinite(v) for v in result.values() if not isinstance(v, (bool, type(None))))


@st.composite
def json_mutation(draw) -> bytes:
    """A definition with one field changed to a wrong value (or its bytes corrupted)."""
    spec = upright().to_dict()
    kind = draw(st.sampled_from(["phi", "K", "box", "names", "periodic", "drop", "bytes"]))
    odd = st.sampled_from([float("nan"), float("inf"), -1, 0, 2.5, "x", None, [], {}, True])
    if kind == "phi":
        spec["phi_k"][draw(st.integers(0, len(spec["phi_k"]) - 1))] = draw(odd)
    elif kind == "K":
        spec["features"]["K"] = draw(odd)
    elif kind == "box":
        spec["features"][draw(st.sampled_from(["lo", "hi"]))][draw(st.integers(0, 1))] = draw(odd)
    elif kind == "names":
        spec["features"]["names"] = draw(st.sampled_from([[], ["theta"], ["theta", "theta"], "theta", None]))
    elif kind == "periodic":
        spec["features"]["periodic"] = draw(st.sampled_from([[1, 0], [True], "yes", None]))
    elif kind == "drop":
        where = draw(st.sampled_from(["top", "features"]))
        keys = spec if where == "top" else spec["features"]
        del keys[draw(st.sampled_from(sorted(keys)))]
    else:
        return draw(corruption(definition_bytes()))
    return json.dumps(spec).encode()


@SETTINGS
@given(json_mutation())
def test_the_definition_loader(data):
    with scratch() as d:
        path = d / "task.json"
        path.write_bytes(data)
        try:
            definition = TaskDefinition.load(path)
        except InputError as exc:
            assert str(exc).startswith(f"{path}: ") and str(exc).endswith("."), str(exc)
        else:
            space = definition.space
            assert np.isfinite(definition.phi_k).all()
            assert definition.phi_k.shape == ((space.K + 1) ** len(space.names),)
            assert all(lo < hi for lo, hi in zip(space.lo, space.hi))


def write_study(folder: Path, trials: bytes, suffix=".csv") -> None:
    (folder / "trials").mkdir(parents=True)
    write_study_yaml(folder, "tiny", yaml.safe_load(default_plant_path().read_text()),
                     {**DEFAULT_PROTOCOL, "sets": 1, "attempts_per_set": 1, "attempt_length": 1.0})
    write_participants(folder, pd.DataFrame({"subject": ["S01"]}))
    (folder / "trials" / f"S01{suffix}").write_bytes(trials)


STUDY_FILES = ["trials", "study.yaml", "participants.csv"]


@st.composite
def corrupted_study(draw):
    which = draw(st.sampled_from(STUDY_FILES))
    suffix = draw(st.sampled_from([".csv", ".csv.gz"])) if which == "trials" else ".csv"
    with scratch() as d:  # the valid file to corrupt
        write_study(d / "s", trials_bytes())
        valid = (d / "s" / which).read_bytes() if which != "trials" else trials_bytes()
    data = draw(corrupted(valid))
    if which == "trials" and suffix == ".csv.gz":
        data = gzip.compress(data, mtime=0)
    return which, suffix, data


@SETTINGS
@given(corrupted_study())
def test_the_study_validator(case):
    which, suffix, data = case
    with scratch() as d:
        study = d / "study"
        write_study(study, trials_bytes() if which != "trials" else data, suffix)
        if which != "trials":
            (study / which).write_bytes(data)
        argv = ["validate", study, "--summary", d / "validated.json"]
        code, _, err = run(argv)
        assert_clean_refusal_or_success(argv, code, err, d)
        assert (d / "validated.json").exists() == (code == 0)


@SETTINGS
@given(corrupted(ros_bytes()))
def test_import_ros(data):
    with scratch() as d:
        export = d / "pump.csv"
        export.write_bytes(data)
        out = d / "study"
        argv = ["import-ros", export, "--subject", "R01", "--set", "1", "--out", out]
        code, _, err = run(argv)
        assert_clean_refusal_or_success(argv, code, err, d)
        if code == 2:
            assert not out.exists() or not any(out.rglob("*")), "a refused import wrote files"
        else:
            code, _, err = run(["validate", out])
            assert code == 0, err


# ---------------------------------------------------------------------------------------------
# The option parser and the YAML readers
# ---------------------------------------------------------------------------------------------

NASTY = ["-1", "0", "-0", "1", "2", "0.5", "1e300", "-1e300", "nan", "inf", "-inf", "1e-300", "", "x", "3.5e0", "--"]
# command -> (fixed arguments, {option: values}); values beyond the nasty ones are the option's sensible range
OPTIONS = {
    "reconstruct": (["upright", "--duration", "0.5"],
                    {"--seed": ["0", "7"], "--duration": ["0.2"], "--q": ["10"], "--R": ["0.01"], "--horizon": ["0.5"],
                     "--dt": ["0.05"], "--replan-every": ["1", "3"], "--controller": ["sac", "sac+ilqr", "nope"]}),
    "learn": (["good.csv"], {"--K": ["3", "5"], "--theta-dot-max": ["10"], "--negative-weight": ["0.3"],
                             "--negative": ["good.csv", "other.csv"]}),
    "evaluate": (["good.csv"], {"--plant": ["plant.yaml", "good.csv", "nope.yaml"]}),
    "validate": (["study"], {"--tolerance": ["0.1"]}),
    "export": (["study", "--subject", "S01"], {"--set": ["1", "9"], "--attempt": ["1", "4"]}),
}


@st.composite
def command_line(draw):
    name = draw(st.sampled_from(sorted(OPTIONS)))
    fixed, options = OPTIONS[name]
    chosen = draw(st.lists(st.sampled_from(sorted(options)), min_size=1, max_size=3, unique=True))
    argv = [name, *fixed]
    for option in chosen:
        argv += [option, draw(st.sampled_from(options[option] + NASTY))]
    out = draw(st.sampled_from(["out.csv", "good.csv", "study", "task.json"] if name != "validate" else ["v.json"]))
    argv += ["--summary" if name == "validate" else "--out", out]
    return argv


@settings(SETTINGS, max_examples=60)
@given(command_line())
def test_every_option_refuses_what_it_cannot_use_and_overwrites_nothing(argv):
    """Random option values (negative, zero, huge, NaN, inf, empty, garbage, an input as the output): exit 0,
    or exit 2 with one-sentence refusals; no input of the command changed, no traceback."""
    with scratch() as d:
        (d / "good.csv").write_bytes(trajectory_bytes())
        (d / "other.csv").write_bytes(trajectory_bytes(91))
        (d / "task.json").write_bytes(definition_bytes())
        (d / "plant.yaml").write_text(default_plant_path().read_text())
        write_study(d / "study", trials_bytes())
        # the inputs: every file the command line names but its output (writing the output is its job)
        named = {a for a in argv[:-2]} | {argv[0]}
        before = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()
                  and (p.name in named or p.relative_to(d).parts[0] in named)}
        import os
        cwd = os.getcwd()
        os.chdir(d)
        try:
            code, _, err = run(argv)
        finally:
            os.chdir(cwd)
        assert "Traceback" not in err
        assert_clean_refusal_or_success(argv, code, err, d)
        for path, data in before.items():
            assert path.read_bytes() == data, f"{argv}: {path.name} was overwritten"


def yaml_mutation(draw, valid: dict) -> str:
    """A YAML text from a valid mapping: a key given twice, a value replaced, a key dropped or added, a scalar
    for the mapping, or text that is not YAML."""
    text = yaml.safe_dump(valid, sort_keys=False)
    kind = draw(st.sampled_from(["twice", "value", "drop", "add", "scalar", "garbage", "nest"]))
    keys = list(valid)
    key = draw(st.sampled_from(keys))
    if kind == "twice":
        return text + yaml.safe_dump({key: valid[key]}, sort_keys=False)
    if kind == "value":
        return yaml.safe_dump({**valid, key: draw(st.sampled_from([None, "x", -1, 0, 1e300, float("nan"), True,
                                                                   [1, 2], {"a": 1}, ".inf"]))}, sort_keys=False)
    if kind == "drop":
        return yaml.safe_dump({k: v for k, v in valid.items() if k != key}, sort_keys=False)
    if kind == "add":
        return text + "extra_key: 1\n"
    if kind == "scalar":
        return "42\n"
    if kind == "nest":
        return yaml.safe_dump({key: valid}, sort_keys=False)
    return draw(st.sampled_from(["a: [1, 2\n", "key: value: other\n", "\t- x\n", "{\n", "--- !!python/object:os.system\n"]))


@st.composite
def plant_text(draw):
    return yaml_mutation(draw, yaml.safe_load(default_plant_path().read_text()))


@SETTINGS
@given(plant_text())
def test_the_plant_reader(text):
    from ergimit.systems import load_plant

    with scratch() as d:
        path = d / "plant.yaml"
        path.write_text(text)
        try:
            load_plant(path)
        except InputError as exc:
            message = str(exc)
            assert message.startswith(str(path)) and message.endswith(".") and "\n" not in message
            event("refused")
        else:
            event("accepted")


@st.composite
def study_yaml_text(draw):
    with scratch() as d:
        write_study(d / "s", trials_bytes())
        valid = yaml.safe_load((d / "s" / "study.yaml").read_text())
    part = draw(st.sampled_from(["top", "plant", "protocol", "selection"]))
    if part == "top":
        return yaml_mutation(draw, valid)
    base = ({"rule": "extremes", "positives": {"set": 1, "count": 1}, "negatives": {"set": 1, "count": 1}}
            if part == "selection" else valid[part])
    text = yaml_mutation(draw, base)
    try:
        inner = yaml.safe_load(text)
    except yaml.YAMLError:
        return text                                      # not YAML: the whole file
    return yaml.safe_dump({**valid, part: inner}, sort_keys=False)


@settings(SETTINGS, max_examples=25)
@given(study_yaml_text())
def test_study_yaml_readers(text):
    """validate and read_study_file on a mutated study.yaml: a valid study or sentences, never a traceback."""
    from ergimit.study.format import read_study_file

    with scratch() as d:
        write_study(d / "study", trials_bytes())
        (d / "study" / "study.yaml").write_text(text)
        argv = ["validate", d / "study"]
        code, _, err = run(argv)
        assert_clean_refusal_or_success(argv, code, err, d)
        try:
            read_study_file(d / "study")
        except InputError as exc:
            assert "\n" not in str(exc)


@st.composite
def rig_text(draw):
    from ergimit.study.rig import default_profile_path

    valid = yaml.safe_load(default_profile_path().read_text())
    part = draw(st.sampled_from(["top", "state", "start", "files"]))
    if part == "top":
        return yaml_mutation(draw, valid)
    text = yaml_mutation(draw, valid[part])
    try:
        inner = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return yaml.safe_dump({**valid, part: inner}, sort_keys=False)


@SETTINGS
@given(rig_text())
def test_the_rig_profile_reader(text):
    """A mutated rig profile is read or refused in one sentence naming the file (never a traceback)."""
    from ergimit.study.rig import load_profile

    with scratch() as d:
        path = d / "rig.yaml"
        path.write_text(text)
        try:
            load_profile(path)
        except InputError as exc:
            assert str(exc).startswith(f"{path}") or str(exc).startswith(f"--rig {path}")
            assert "\n" not in str(exc)
            event("refused")
        else:
            event("accepted")
