"""Every row of docs/errors.md is run here: the command, its exit code and its one-sentence message.

The table is the single source: a row added to the doc is a new test, and a message changed in the
code without the doc (or the other way round) fails. Commands run in-process in a folder holding the
files the table names (built below), so that the messages show the same relative paths as the doc.
"""

from __future__ import annotations

import gzip
import json
import math
import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ergimit.cli import main
from ergimit.definitions import upright
from ergimit.study.format import DEFAULT_PROTOCOL, format_trial_rows, write_participants, write_study_yaml
from ergimit.systems import default_plant_path
from ergimit.fileio import format_rows

DOC = Path(__file__).resolve().parents[1] / "docs" / "errors.md"
COLUMNS = ("t", "theta", "theta_dot", "x", "x_dot", "u")
ROW = re.compile(r"^\| (?P<case>[^|]+?) \| `(?P<command>[^`]+)` \| (?P<exit>\d) \| `(?P<message>[^`]*)` \|$")


def table_rows() -> list[dict]:
    rows = [m.groupdict() for m in map(ROW.match, DOC.read_text().splitlines()) if m]
    for r in rows:   # a | inside a cell is written \| in the Markdown table
        r["message"] = r["message"].replace("\\|", "|")
    assert len(rows) >= 20, f"{DOC}: expected the table of bad inputs"
    return rows


def swing(n=121, rate=60.0) -> np.ndarray:
    """A short, valid cart-pole trajectory: the pendulum swinging near hanging, the cart still."""
    t = np.arange(n) / rate
    theta = math.pi - 0.3 * np.cos(2 * t)
    return np.column_stack([t, theta, 0.6 * np.sin(2 * t), np.zeros(n), np.zeros(n), np.zeros(n)])


def make_files(folder: Path) -> None:
    """The inputs the table's commands name."""
    good = format_rows(COLUMNS, swing())
    (folder / "good.csv").write_text(good)
    (folder / "bad.csv").write_text(format_rows(COLUMNS, swing() * [1, -1, 1, 1, 1, 1] + [0, 2 * math.pi, 0, 0, 0, 0]))
    (folder / "good.csv.gz").write_bytes(gzip.compress(good.encode(), mtime=0))
    (folder / "cut.csv.gz").write_bytes(gzip.compress(good.encode(), mtime=0)[:200])
    (folder / "binary.csv").write_bytes(bytes(range(256)) * 4)
    (folder / "latin1.csv").write_bytes(good.replace("t,theta", "t,th\u00e9ta,theta", 1).encode("latin-1"))
    (folder / "one-row.csv").write_text("\n".join(good.splitlines()[:2]) + "\n")
    lines = good.splitlines()
    (folder / "repeated-t.csv").write_text("\n".join(lines[:11] + [lines[10]] + lines[11:]) + "\n")
    (folder / "a-folder").mkdir()
    (folder / "a-folder" / "keep.txt").write_text("untouched\n")

    spec = upright().to_dict()
    spec["phi_k"][5] = float("nan")
    (folder / "nan-phi.json").write_text(json.dumps(spec))
    spec = upright().to_dict()
    spec["phi_k"] = spec["phi_k"][:-1]
    (folder / "short-phi.json").write_text(json.dumps(spec))
    spec = upright().to_dict()
    spec["features"]["K"] = -2
    (folder / "negative-K.json").write_text(json.dumps(spec))
    spec = upright().to_dict()
    spec["features"]["hi"][1] = spec["features"]["lo"][1]
    (folder / "empty-box.json").write_text(json.dumps(spec))
    (folder / "task.json").write_text(json.dumps(upright().to_dict()))

    # clocks, units and magnitudes a cart-pole recording cannot have
    gap = swing()
    gap[60:, 0] += 1000.0
    (folder / "gap.csv").write_text(format_rows(COLUMNS, gap))
    (folder / "negative-t.csv").write_text(format_rows(COLUMNS, swing() - [100, 0, 0, 0, 0, 0]))
    (folder / "degrees.csv").write_text(format_rows(COLUMNS, swing() * [1, 180 / math.pi, 180 / math.pi, 1, 1, 1]))
    huge = swing()
    huge[30, 1] = 1e300
    (folder / "huge-theta.csv").write_text(format_rows(COLUMNS, huge))
    spec = upright().to_dict()
    spec["phi_k"] = [1e300] * len(spec["phi_k"])
    (folder / "huge-phi.json").write_text(json.dumps(spec))
    plant_text = default_plant_path().read_text()
    (folder / "no-damping.yaml").write_text("\n".join(ln for ln in plant_text.splitlines() if not ln.startswith("damping")))
    (folder / "twice-damping.yaml").write_text(plant_text + "damping: 0.5\n")
    ros = ["%time,field.sys_time,field.q0,field.q1,field.dq0,field.dq1,field.sac0,field.u0"]
    ros += [f"{1000 + i},{(i + 0.5) / 60},{math.pi - 0.001 * i},0.5,0.0,0.0,0.0,0.0" for i in range(121)]
    (folder / "ros.csv").write_text("\n".join(ros) + "\n")
    (folder / "ros2.csv").write_text("\n".join(ros).replace(",0.5,", ",0.25,") + "\n")
    from ergimit.study.import_ros import import_ros
    import_ros([folder / "ros.csv"], folder / "imported", "R01")
    (folder / "exported").mkdir()
    (folder / "exported" / "S01_s1a1.csv").write_text("t,theta,theta_dot,x,x_dot,u\n0.0,3.14,0,0,0,\n")

    study = folder / "study"
    (study / "trials").mkdir(parents=True)
    plant = yaml.safe_load(default_plant_path().read_text())
    write_study_yaml(study, "tiny", plant, {**DEFAULT_PROTOCOL, "sets": 1, "attempts_per_set": 1,
                                            "attempt_length": 2.5, "length_tolerance": 0.5})
    write_participants(study, pd.DataFrame({"subject": ["S01"]}))
    data = swing()
    (study / "trials" / "S01.csv").write_text(
        format_trial_rows("S01", 1, 1, data[:, 0], data[:, 1:5], data[:, 5], header=True))
    import shutil
    shutil.copytree(study, folder / "dup-study")
    text = (study / "study.yaml").read_text()
    (folder / "dup-study" / "study.yaml").write_text(text.replace("protocol:", "name: again\nprotocol:", 1))


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("errors")
    make_files(folder)
    return folder


def outputs(argv) -> list[str]:
    """The files a command would write (the values of its --out and --summary options)."""
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a in ("--out", "--summary")]


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def run_in(folder, argv, capsys, monkeypatch) -> tuple[int, str, str]:
    """`python -m ergimit ARGV` in-process in `folder`, without a display (as on CI)."""
    monkeypatch.chdir(folder)
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusals
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


ROWS = table_rows()


@pytest.mark.parametrize("row", ROWS, ids=[r["case"] for r in ROWS])
def test_every_row_of_the_table(row, inputs, tmp_path, capsys, monkeypatch):
    work = tmp_path / "work"
    import shutil
    shutil.copytree(inputs, work)
    os.mkfifo(work / "fifo.csv")            # a FIFO cannot be copied: made in each work folder
    argv = shlex.split(row["command"])
    assert argv[:3] == ["python", "-m", "ergimit"]
    argv = argv[3:]
    before = snapshot(work)
    code, out, err = run_in(work, argv, capsys, monkeypatch)
    assert "Traceback" not in err
    assert code == int(row["exit"]), (out, err)
    if code:  # the first line is the sentence (validate lists every broken rule, a sentence a line)
        lines = err.strip().splitlines()
        assert lines[0] == row["message"]
        assert all(ln.startswith(f"ergimit {argv[0]}: ") and ln.endswith(".") for ln in lines)
        assert snapshot(work) == before, "a refused command left a file behind"
    else:
        assert row["message"] in out
        for path in outputs(argv):
            assert (work / path).is_file()
        assert not [p for p in work.rglob(".*tmp*")]


def test_the_table_names_every_case_of_the_issue():
    """The doc covers each kind of bad input (a row a kind, at least)."""
    commands = " ".join(r["command"] for r in ROWS)
    for needle in ("good.csv.gz", "binary.csv", "--out a-folder", "--summary a-folder", "one-row.csv",
                   "--K -3", "--theta-dot-max 0", "nan-phi.json", "repeated-t.csv", "replay study",
                   "gap.csv", "negative-t.csv", "degrees.csv", "huge-theta.csv", "fifo.csv", "/dev/zero",
                   "--negative good.csv", "--out bad.csv", "--out task.json", "--K 5000", "--seed -1", "--dt 0",
                   "--horizon -2", "--q nan", "--duration inf", "--duration 1e12", "--duration 0.01", "huge-phi.json",
                   "no-damping.yaml", "twice-damping.yaml", "dup-study", "import-ros ros.csv", "--out exported"):
        assert needle in commands, needle


def test_ctrl_c_ends_with_one_line_and_no_partial_file(inputs, tmp_path, capsys, monkeypatch):
    import ergimit.control.sac as sac

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sac, "reconstruct", interrupted)
    code, out, err = run_in(tmp_path, ["reconstruct", "upright", "--duration", "1", "--out", "run.csv"], capsys,
                            monkeypatch)
    assert code == 130 and err == "ergimit reconstruct: interrupted; nothing was written.\n"
    assert list(tmp_path.iterdir()) == []


def test_replay_without_a_display_returns_at_once(inputs):
    """No DISPLAY and no SDL driver named (as on CI): the sentence comes within a second of start-up."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    start = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "ergimit", "replay", "study", "--subject", "S01", "--set", "1",
                        "--attempt", "1"], cwd=inputs, env=env, capture_output=True, text=True, timeout=30)
    elapsed = time.perf_counter() - start
    assert r.returncode == 2 and "no display" in r.stderr and r.stderr.count("\n") == 1
    # Python and pygame start-up are part of it; the check itself runs before the study is read.
    assert elapsed < 5.0
    start = time.perf_counter()
    code = subprocess.run([sys.executable, "-c", "import ergimit.cli"], env=env).returncode
    startup = time.perf_counter() - start
    assert code == 0 and elapsed - startup < 1.0


def test_replay_to_a_file_shows_its_progress(inputs, tmp_path, capsys, monkeypatch):
    """A long GIF takes a while: a line at every tenth of the frames, on stderr; no display needed."""
    out = tmp_path / "attempt.gif"
    code, stdout, err = run_in(inputs, ["replay", "study", "--subject", "S01", "--set", "1", "--attempt", "1",
                                        "--out", str(out), "--fps", "10", "--width", "160"], capsys, monkeypatch)
    assert code == 0 and out.is_file()
    lines = err.strip().splitlines()
    assert lines[0] == f"ergimit replay: {out}: 1 of 21 frames drawn"
    assert lines[-1] == f"ergimit replay: {out}: 21 of 21 frames drawn"
    assert len(lines) == 11
    assert "21 frames" in stdout


@pytest.mark.parametrize("environ,platform,ok", [
    ({}, "linux", False),
    ({"DISPLAY": ":0"}, "linux", True),
    ({"WAYLAND_DISPLAY": "wayland-0"}, "linux", True),
    ({"SDL_VIDEODRIVER": "dummy"}, "linux", True),   # a driver the user named is trusted
    ({}, "darwin", True),
    ({}, "win32", True),
])
def test_display_check(environ, platform, ok):
    from ergimit.recorder.display import display_problem

    assert (display_problem(environ, platform) is None) == ok
