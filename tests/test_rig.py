"""A lab's folder as published, read through the rig profile: bags (ROS 1, ROS 2 sqlite3 and MCAP) and exports.

The lab folder is built from the real one beside the repository (shared/data/real-cartpole/lab-folder):
its bags and all four kinds of export, plus one recording holding a restart. ROS 2 bags are written
here with rosbags' own writer from the real ROS 1 bag's messages.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ergimit import cli
from ergimit.errors import InputError
from ergimit.study.format import read_study
from ergimit.study.import_ros import read_bag_trials, read_ros_export
from ergimit.study.rig import find_sources, load_profile

REPO = Path(__file__).resolve().parents[1]
LAB = next((p for p in (REPO.parent / "shared" / "data" / "real-cartpole" / "lab-folder" / "timed-10",
                        Path("/work/shared/data/real-cartpole/lab-folder/timed-10")) if p.is_dir()), None)
needs_lab = pytest.mark.skipif(LAB is None, reason="the real lab folder (shared/data/real-cartpole) is not here")
STATE = ["theta", "theta_dot", "x", "x_dot"]


def restart_recording(path: Path) -> Path:
    """An export of one recording that holds a restart: 3 s of pump1's trial (%time 30 s earlier), the clock
    falling back, then swingccw3's trial with the cart 1 cm over (so that it is a recording of its own)."""
    pump = pd.read_csv(LAB / "pump1_trep.txt", dtype={"%time": "int64"})
    swing = pd.read_csv(LAB / "swingccw3_trep.txt", dtype={"%time": "int64"})
    fragment = pump.iloc[:182].copy()
    fragment["%time"] -= 30 * 10**9
    later = swing.copy()
    later["%time"] = fragment["%time"].iloc[-1] + 10**7 + (later["%time"] - later["%time"].iloc[0])
    later["field.q1"] = later["field.q1"].where(later.index == 0, later["field.q1"] + 0.01)
    lines = pd.concat([fragment, later]).to_csv(index=False, float_format="%.12g", lineterminator="\n")
    path.write_text(lines)
    return path


def lab_folder(root: Path, bags=True, exports=True) -> Path:
    """The published layout: NAME.bag beside NAME_trep.txt, NAME_cart.txt, NAME_mass.txt, NAME_ff.txt."""
    root.mkdir()
    for f in sorted(LAB.iterdir()):
        if (f.suffix == ".bag" and bags) or (f.suffix == ".txt" and (exports or not f.name.endswith("_trep.txt"))):
            shutil.copy(f, root / f.name)
    restart_recording(root / "restarted_trep.txt")
    return root


def attempts(study: Path) -> list[pd.DataFrame]:
    return [rows for _, _, rows in read_study(study).attempts("R01")]


@pytest.fixture
def main(monkeypatch):
    monkeypatch.setattr(cli, "COMMANDS", {k: cli.COMMANDS[k] for k in ("validate", "import-ros")})
    return cli.main


@needs_lab
def test_the_lab_folder_as_published_imports_its_complete_attempts_in_recording_order(tmp_path, main, capsys):
    lab = lab_folder(tmp_path / "lab")
    out = tmp_path / "from-bags"
    assert main(["import-ros", str(lab), "--subject", "R01", "--attempt-length", "10", "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    skipped = sorted(Path(line.split(": skipped, ")[0]).name for line in printed if ": skipped, " in line)
    assert skipped == sorted([f"{n}_{k}.txt" for n in ("lazy", "pump1", "swingccw3") for k in ("cart", "mass", "ff", "trep")])
    assert all("which is read instead" in line for line in printed if "_trep.txt: skipped" in line)
    kept = [line.split(" trial ")[0].rsplit("/", 1)[1] + " " + line.split(" trial ")[1].split(" ")[0]
            for line in printed if "-> set 1, attempt" in line]
    dropped = [line for line in printed if "-> dropped" in line]
    # recording order (the wall clock): lazy_backup_0 (2016-03-28 16:47:26), lazy (16:47:53), the restarted
    # recording (its complete trial ~30 s after pump1's fragment... then swingccw3 and pump1 of 2016-05-19
    assert kept == ["lazy_backup_0.bag 1", "swingccw3.bag 1", "restarted_trep.txt 2", "pump1.bag 1"]
    assert [d.split(" trial ")[0].rsplit("/", 1)[1] for d in dropped] == ["lazy.bag", "restarted_trep.txt"]
    assert "incomplete: it stops at 9.833 s" in dropped[0] and "a fragment: restarted" in dropped[1]
    frames = attempts(out)
    assert [len(f) for f in frames] == [601, 601, 601, 601]
    # u: the operator's command as the bag records it (u[0] of /trep_sys), on the newer message layout
    assert frames[0]["u_rig"].isna().all() and frames[1]["u_rig"].notna().all() and frames[3]["u_rig"].notna().all()

    # the same folder as exports only: the same attempts (but lazy_backup_0, which has no export), the same states
    only = lab_folder(tmp_path / "exports", bags=False)
    out2 = tmp_path / "from-exports"
    assert main(["import-ros", str(only), "--subject", "R01", "--attempt-length", "10", "--out", str(out2)]) == 0
    capsys.readouterr()
    frames2 = attempts(out2)
    assert len(frames2) == 3
    for a, b in zip(frames[1:], frames2):
        assert np.array_equal(a[STATE].to_numpy(np.float32), b[STATE].to_numpy(np.float32))
        assert np.allclose(a["t"], b["t"], atol=1e-6)
        # the export prints u0 to 12 digits: the bag's float32 value
        assert np.array_equal(a["u_rig"].to_numpy(np.float32), b["u_rig"].to_numpy(np.float32))


@needs_lab
def test_bags_follow_the_profile_and_the_stylus_button(tmp_path):
    profile = load_profile()
    assert profile.topic == "/trep_sys" and profile.start_topic == "/omni1_button"
    found = find_sources([LAB], profile)
    assert sorted(p.name for p in found.bags) == ["lazy.bag", "lazy_backup_0.bag", "pump1.bag", "swingccw3.bag"]
    assert found.exports == []
    bag = read_bag_trials(LAB / "pump1.bag", profile)
    export = read_ros_export(LAB / "pump1_trep.txt", profile=profile)
    assert len(bag) == len(export) == 1 and bag[0].recorded == export[0].recorded
    assert np.array_equal(bag[0].frame[STATE].to_numpy(np.float32), export[0].frame[STATE].to_numpy(np.float32))
    # the rig's u[0] is the cart's velocity step, two samples late: u_rig[i] = x_dot[i-1] - x_dot[i-2]
    f = bag[0].frame
    step = f["x_dot"].to_numpy()[1:-1] - f["x_dot"].to_numpy()[:-2]
    assert np.allclose(f["u_rig"].to_numpy()[2:], step, atol=1e-5)


def write_ros2(path: Path, source: Path, storage: str, restart_at: int | None = None) -> Path:
    """A ROS 2 bag (sqlite3 or MCAP) of a ROS 1 bag's /trep_sys and /omni1_button messages, written with
    rosbags; with `restart_at`, the operator presses the button there and the clock starts again."""
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    store = get_typestore(Stores.ROS2_HUMBLE)
    with AnyReader([source]) as reader:
        defs = {c.topic: (c.msgtype, c.msgdef.data) for c in reader.connections
                if c.topic in ("/trep_sys", "/omni1_button")}
        for msgtype, text in defs.values():
            store.register(get_types_from_msg(text, msgtype))
        messages = [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in
                    reader.messages(connections=[c for c in reader.connections if c.topic in defs])]
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns = {topic: writer.add_connection(topic, msgtype, typestore=store) for topic, (msgtype, _) in defs.items()}
        state = [m for m in messages if m[0] == "/trep_sys"]
        for topic, stamp, msg in messages:
            if restart_at is not None and topic == "/trep_sys" and stamp == state[restart_at][1]:
                press = store.types[defs["/omni1_button"][0]](grey_button=1, white_button=0)
                writer.write(conns["/omni1_button"], stamp - 1000, store.serialize_cdr(press, defs["/omni1_button"][0]))
            writer.write(conns[topic], stamp, store.serialize_cdr(msg, defs[topic][0]))
    return path


@needs_lab
@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_bags_read_as_the_ros1_bag(tmp_path, storage):
    profile = load_profile()
    ros1 = read_bag_trials(LAB / "pump1.bag", profile)
    ros2 = read_bag_trials(write_ros2(tmp_path / "pump1", LAB / "pump1.bag", storage), profile)
    assert len(ros2) == 1 and ros2[0].recorded == ros1[0].recorded and ros2[0].unit == "messages"
    assert np.array_equal(ros2[0].frame.to_numpy(), ros1[0].frame.to_numpy(), equal_nan=True)
    # a button press mid-recording starts a new trial (the earlier one is then a restart)
    split = read_bag_trials(write_ros2(tmp_path / "restart", LAB / "pump1.bag", storage, restart_at=300), profile)
    assert [len(tr.frame) for tr in split] == [299, 302] and [tr.last for tr in split] == [False, True]
    with pytest.raises(InputError, match="no topic /nope in this bag"):
        read_bag_trials(tmp_path / "pump1", load_profile_with(tmp_path, "/nope"))


def load_profile_with(tmp_path: Path, topic: str):
    text = load_profile().source
    path = tmp_path / "rig.yaml"
    path.write_text(Path(text).read_text().replace("topic: /trep_sys", f"topic: {topic}"))
    return load_profile(path)


def test_a_broken_bag_or_profile_is_one_sentence(tmp_path):
    bag = tmp_path / "broken.bag"
    bag.write_bytes(b"#ROSBAG V2.0\n" + bytes(100))
    with pytest.raises(InputError, match=r"broken.bag: not a readable ROS bag \("):
        read_bag_trials(bag, load_profile())
    rig = tmp_path / "rig.yaml"
    rig.write_text("name: x\nname: y\n")
    with pytest.raises(InputError, match=r"the key 'name' appears twice"):
        load_profile(rig)
    rig.write_text("name: x\nstate: {topic: /a, clock: t, layouts: [{theta: q}]}\nfiles: {}\n")
    with pytest.raises(InputError, match=r"layouts\[0\] must map theta, theta_dot, x, x_dot"):
        load_profile(rig)
