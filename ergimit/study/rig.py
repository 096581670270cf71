"""A rig's recordings as they come: its profile, its folders as the lab publishes them, and its bag files.

A rig profile (YAML, `ergimit/data/rigs/trep_omni_cart.yaml` is shipped; docs/rigs.md describes the keys)
names the state topic, its simulation clock, how message fields map to the study's columns (one layout
per message definition the rig has used), the button that marks the start of an attempt, and which
files of a published folder hold what. Bags are read with `rosbags` (pure Python): ROS 1 bags, and
ROS 2 bags (sqlite3 or MCAP) with their message definitions embedded, or the rig's own types.
"""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from ..errors import InputError
from ..yamlio import safe_load
from .format import yaml_problem

STATE_COLUMNS = ("theta", "theta_dot", "x", "x_dot")
MAPPED_COLUMNS = (*STATE_COLUMNS, "u_rig")
FIELD = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)(\[(?P<index>\d+)\])?$")


@dataclass(frozen=True)
class RigProfile:
    """What a rig records and where (see the module docstring)."""

    name: str
    topic: str
    clock: str
    layouts: tuple[dict, ...]
    sign: dict
    start_topic: str | None
    start_field: str | None
    start_value: float | None
    bags: tuple[str, ...]
    exports: tuple[str, ...]
    export_suffix: str
    other_topics: tuple[str, ...]
    source: str = ""

    def export_variants(self) -> list[dict[str, str]]:
        """The layouts as `rostopic echo -p` header columns: q[0] -> field.q0."""
        return [{"field." + f.replace("[", "").replace("]", ""): c for c, f in layout.items()}
                for layout in self.layouts]


def default_profile_path() -> Path:
    return Path(str(resources.files("ergimit") / "data" / "rigs" / "trep_omni_cart.yaml"))


def load_profile(path: str | Path | None = None) -> RigProfile:
    """Read a rig profile (default: the shipped trep_omni_cart one); refuse one it cannot use, in one sentence."""
    path = Path(path) if path is not None else default_profile_path()
    try:
        spec = safe_load(path.read_text())
    except FileNotFoundError:
        raise InputError(f"--rig {path}: no such file.") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"--rig {path}: cannot read the file ({getattr(exc, 'strerror', None) or exc}).") from None
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_problem(exc)}.") from None

    def need(mapping, key, kind, where):
        value = mapping.get(key) if isinstance(mapping, dict) else None
        if not isinstance(value, kind) or (isinstance(value, str) and not value):
            raise InputError(f"{path}: {where}{key} must be {'a name' if kind is str else 'given'}; see docs/rigs.md.")
        return value

    if not isinstance(spec, dict):
        raise InputError(f"{path}: a rig profile is a mapping with name, state and files; see docs/rigs.md.")
    state = need(spec, "state", dict, "")
    layouts = need(state, "layouts", list, "state: ")
    for i, layout in enumerate(layouts):
        if not isinstance(layout, dict) or not all(c in layout for c in STATE_COLUMNS):
            raise InputError(f"{path}: state: layouts[{i}] must map {', '.join(STATE_COLUMNS)} to message fields.")
        for column, f in layout.items():
            if column not in MAPPED_COLUMNS or not isinstance(f, str) or not FIELD.match(f):
                raise InputError(f"{path}: state: layouts[{i}]: {column}: {f!r} must map one of "
                                 f"{', '.join(MAPPED_COLUMNS)} to a field NAME or NAME[i].")
    sign = state.get("sign", {}) or {}
    if not isinstance(sign, dict) or any(v not in (1, -1) for v in sign.values()):
        raise InputError(f"{path}: state: sign must map columns to 1 or -1.")
    if any(c not in MAPPED_COLUMNS for c in sign):
        raise InputError(f"{path}: state: sign maps columns among {', '.join(MAPPED_COLUMNS)} to 1 or -1.")
    start = spec.get("start") or {}
    if start and not (isinstance(start, dict) and isinstance(start.get("topic"), str) and
                      isinstance(start.get("field"), str) and isinstance(start.get("value"), (int, float))
                      and not isinstance(start.get("value"), bool)):
        raise InputError(f"{path}: start must map topic and field to names and value to a number (the button press).")
    files = need(spec, "files", dict, "")
    for key in ("bags", "exports", "other_topics"):
        value = files.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
            raise InputError(f"{path}: files: {key} must be a list of file name patterns.")
    if not isinstance(files.get("export_suffix", ""), str):
        raise InputError(f"{path}: files: export_suffix must be text (e.g. _trep).")
    return RigProfile(
        name=str(need(spec, "name", str, "")), topic=need(state, "topic", str, "state: "),
        clock=need(state, "clock", str, "state: "), layouts=tuple(dict(x) for x in layouts),
        sign={c: float(sign.get(c, 1)) for c in MAPPED_COLUMNS},
        start_topic=start.get("topic"), start_field=start.get("field"),
        start_value=float(start["value"]) if "value" in start else None,
        bags=tuple(files.get("bags", ("*.bag",))), exports=tuple(files.get("exports", ("*.csv",))),
        export_suffix=str(files.get("export_suffix", "")), other_topics=tuple(files.get("other_topics", ())),
        source=str(path))


# ---------------------------------------------------------------------------------------------
# Folders as labs publish them
# ---------------------------------------------------------------------------------------------


@dataclass
class Sources:
    """The recordings to read (bags and exports, each a Path) and the files skipped, with why."""

    bags: list[Path] = field(default_factory=list)
    exports: list[Path] = field(default_factory=list)
    skipped: list[tuple[Path, str]] = field(default_factory=list)


def _matches(name: str, patterns) -> bool:
    return any(fnmatch.fnmatchcase(name, p) for p in patterns)


def is_ros2_bag(path: Path) -> bool:
    return path.is_dir() and (path / "metadata.yaml").is_file()


def find_sources(paths, profile: RigProfile) -> Sources:
    """The files of `paths` the profile reads: a file as given, a folder's files picked by the profile.

    Folders are walked in the order of relative paths (hidden entries skipped); a ROS 2 bag is a folder
    with metadata.yaml. An export whose name is a bag's name plus the profile's `export_suffix`, beside
    that bag, is the same recording: the bag is read (it holds every field) and the export is skipped.
    Every other file is listed as skipped with the reason.
    """
    found = Sources()
    for p in map(Path, paths):
        if not p.exists():
            raise InputError(f"{p}: no such file or folder.")
        if is_ros2_bag(p):
            found.bags.append(p)
        elif p.is_dir():
            _walk(p, p, profile, found)
        elif p.is_file():
            if _matches(p.name, profile.bags) or p.suffix in (".mcap", ".db3"):
                found.bags.append(p)
            else:
                found.exports.append(p)               # a file named on the command line is read as an export
        else:
            raise InputError(f"{p}: not a regular file or folder (a FIFO or a device); give a recording file.")
    bag_stems = {(b.parent, b.name[:-len(b.suffix)] if b.suffix else b.name) for b in found.bags}
    kept = []
    for e in found.exports:
        stem = e.name.split(".")[0]
        if profile.export_suffix and stem.endswith(profile.export_suffix):
            twin = (e.parent, stem[:-len(profile.export_suffix)])
            if twin in bag_stems:
                found.skipped.append((e, f"the export of {twin[1]}.bag, which is read instead"))
                continue
        kept.append(e)
    found.exports = kept
    if not found.bags and not found.exports:
        where = ", ".join(map(str, paths))
        raise InputError(f"{where}: no recording of {profile.topic} here (bags {', '.join(profile.bags)} or exports "
                         f"{', '.join(profile.exports)}, by the rig profile {Path(profile.source).name}).")
    return found


def _walk(root: Path, folder: Path, profile: RigProfile, found: Sources) -> None:
    for p in sorted(folder.iterdir(), key=lambda q: q.name):
        if p.name.startswith("."):
            continue
        if is_ros2_bag(p):
            found.bags.append(p)
        elif p.is_dir():
            _walk(root, p, profile, found)
        elif not p.is_file():
            found.skipped.append((p, "not a regular file (a FIFO, socket or device)"))
        elif _matches(p.name, profile.bags):
            found.bags.append(p)
        elif _matches(p.name, profile.exports):
            found.exports.append(p)
        elif _matches(p.name, profile.other_topics):
            found.skipped.append((p, f"an export of another topic than {profile.topic}"))
        else:
            found.skipped.append((p, "not a recording the rig profile names"))


# ---------------------------------------------------------------------------------------------
# Bags
# ---------------------------------------------------------------------------------------------


@dataclass
class BagRecording:
    """The state messages of one bag, in recording order: wall clock (ns), the clock and the mapped columns."""

    path: Path
    stamps: np.ndarray                 # int64 ns, the time each message was recorded
    clock: np.ndarray                  # the simulation clock of each message, s
    columns: dict[str, np.ndarray]     # study column -> values (as recorded, sign not applied)
    starts: np.ndarray                 # int64 ns of each start press


def _field(msg, spec: str):
    m = FIELD.match(spec)
    value = getattr(msg, m["name"])
    if m["index"] is not None:
        i = int(m["index"])
        return value[i] if len(value) > i else np.nan
    return value


def read_bag(path: str | Path, profile: RigProfile) -> BagRecording:
    """The profile's state topic (and start presses) of a ROS 1 or ROS 2 bag, through rosbags."""
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:                                   # pragma: no cover - pinned in environment.txt
        raise InputError(f"{path}: reading bag files needs the rosbags package (pip install rosbags).") from None
    path = Path(path)
    ros2 = is_ros2_bag(path)
    bag = path.parent if path.suffix in (".mcap", ".db3") and is_ros2_bag(path.parent) else path
    stamps, clock, starts = [], [], []
    columns: dict[str, list] = {}
    layout = None
    try:
        store = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
        with AnyReader([bag], default_typestore=store) as reader:
            state = [c for c in reader.connections if c.topic == profile.topic]
            if not state:
                topics = sorted({c.topic for c in reader.connections})
                raise InputError(f"{bag}: no topic {profile.topic} in this bag (it has {', '.join(topics) or 'none'}); "
                                 f"the rig profile {Path(profile.source).name} reads the state from {profile.topic}.")
            press = [c for c in reader.connections if c.topic == profile.start_topic]
            for conn, stamp, raw in reader.messages(connections=state + press):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic == profile.start_topic and conn.topic != profile.topic:
                    if float(getattr(msg, profile.start_field)) == profile.start_value:
                        starts.append(stamp)
                    continue
                if layout is None:
                    layout = next((lay for lay in profile.layouts
                                   if all(hasattr(msg, FIELD.match(f)["name"]) for f in lay.values())), None)
                    if layout is None:
                        raise InputError(f"{bag}: {profile.topic} messages of type {conn.msgtype} have none of the "
                                         f"layouts of the rig profile {Path(profile.source).name}.")
                    columns = {c: [] for c in layout}
                stamps.append(stamp)
                clock.append(float(getattr(msg, profile.clock)))
                for c, f in layout.items():
                    columns[c].append(float(_field(msg, f)))
    except InputError:
        raise
    except KeyboardInterrupt:
        raise
    except Exception as exc:                               # rosbags' errors: a broken or foreign file
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{bag}: not a readable ROS bag ({detail}).") from None
    if not stamps:
        raise InputError(f"{bag}: topic {profile.topic} holds no message.")
    return BagRecording(bag, np.array(stamps, np.int64), np.array(clock, float),
                        {c: np.array(v, float) for c, v in columns.items()}, np.array(starts, np.int64))
