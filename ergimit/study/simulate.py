"""The simulated cart-pole study: a population of human operators who learn, and the study folder.

`draw_population` draws each participant's traits (delay, intermittency, motor noise, skill at the
first attempt and after practice, learning speed, idiosyncratic balance-gain errors); a
participant's `operator(practice)` maps skill after `practice` attempts to an `Operator`.
`write_simulated_study` runs every attempt (the numba closed loop of `operator.py`) and writes a
study folder in the raw format. Every random number comes from a SeedSequence keyed on (seed,
subject, set, attempt), so a result never depends on the order in which attempts are run.
Distributions, values and sources: docs/participants.md.
"""

from __future__ import annotations

import shutil
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd

from .. import fpmath as fp
from ..errors import InputError
from ..systems import CartPole, load_plant
from .format import DEFAULT_PROTOCOL, TRIAL_COLUMNS, subject_ids, write_participants, write_study_yaml, write_trials
from .operator import Operator, run_operator

PARTICIPANT_DECIMALS = 4  # traits are rounded when drawn, so participants.csv describes them exactly


@dataclass(frozen=True)
class Population:
    """The participants' trait distributions and how skill s in [0, 1] sets the operator (docs/participants.md).

    Trait fields (delay .. gain_error) hold distribution parameters as commented; the fields used by
    `Participant.operator` hold a constant or a (value at s = 0, value at s = 1) pair, linear in s.
    """

    delay: tuple[float, float] = (0.20, 0.30)            # s, uniform
    refractory: tuple[float, float] = (0.18, 0.28)       # s, uniform
    noise_cv: tuple[float, float] = (0.10, 0.20)         # uniform
    skill_start: tuple[float, float] = (2.0, 10.0)       # Beta(a, b): skill at the first attempt
    skill_gain: tuple[float, float] = (5.0, 2.0)         # Beta(a, b): share of the remaining gap learnt
    learning_attempts: tuple[float, float] = (45.0, 0.5)  # lognormal (median, sigma of log): attempts per e-fold
    gain_error: float = 0.4                              # sd of log gain error at s = 0 (per gain)
    threshold: float = 4.0                               # m/s^2
    noise_floor: float = 0.5                             # m/s^2
    pump_accel: float = 12.0                             # m/s^2
    pump_gain: float = 3.0
    aim_mean: tuple[float, float] = (0.8, 0.0)           # energy aim (0 = upright, 1 = twice the gap)
    aim_sd: tuple[float, float] = (0.3, 0.1)
    center_x: float = 3.0                                # 1/s^2
    center_v: float = 2.5                                # 1/s
    catch_theta: tuple[float, float] = (0.20, 0.60)      # rad
    catch_theta_dot: tuple[float, float] = (1.0, 3.0)    # rad/s
    fall_theta: tuple[float, float] = (0.8, 1.2)         # rad
    edge_margin: float = 1.0                             # m
    brake_accel: float = 15.0                            # m/s^2
    anticipation: tuple[float, float] = (0.0, 0.7)       # share of the delay predicted away
    balance_gains: tuple[float, float, float, float] = (10.0, 4.5, 0.3, 0.8)  # skilled kp, kd, kx, kv


@dataclass(frozen=True)
class Participant:
    """One simulated participant: traits drawn once; skill(practice) follows an exponential learning curve."""

    subject: str
    delay: float
    refractory: float
    noise_cv: float
    skill_start: float
    skill_end: float
    learning_attempts: float
    kp_error: float
    kd_error: float

    def skill(self, practice: int) -> float:
        """Skill after `practice` earlier attempts: s_end - (s_end - s_start) exp(-practice / learning_attempts)."""
        return self.skill_end - (self.skill_end - self.skill_start) * fp.exp(-practice / self.learning_attempts)

    def operator(self, practice: int, plant: CartPole, population: Population = Population()) -> Operator:
        """The closed-loop operator of this participant after `practice` earlier attempts."""
        s = self.skill(practice)

        def at(pair):
            return pair[0] + (pair[1] - pair[0]) * s

        kp, kd, kx, kv = population.balance_gains
        return Operator(
            delay=self.delay, refractory=self.refractory, threshold=population.threshold,
            noise_cv=self.noise_cv, noise_floor=population.noise_floor,
            pump_accel=population.pump_accel, pump_gain=population.pump_gain,
            aim_mean=at(population.aim_mean), aim_sd=at(population.aim_sd),
            center_x=population.center_x, center_v=population.center_v,
            catch_theta=at(population.catch_theta), catch_theta_dot=at(population.catch_theta_dot),
            fall_theta=at(population.fall_theta),
            kp=kp * fp.exp((1.0 - s) * self.kp_error), kd=kd * fp.exp((1.0 - s) * self.kd_error),
            kx=kx, kv=kv,
            edge_margin=population.edge_margin, brake_accel=population.brake_accel,
            anticipation=at(population.anticipation))


def seeded_rng(seed: int, *key: int) -> np.random.Generator:
    """The generator of one draw, keyed by position (not by order of use)."""
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=tuple(int(k) for k in key)))


def draw_population(n_subjects: int, seed: int, population: Population = Population()) -> list[Participant]:
    """n participants S01.. with traits drawn from `population` (participant i uses its own stream)."""
    out = []
    for i, subject in enumerate(subject_ids(n_subjects)):
        rng = seeded_rng(seed, 0, i)
        start = rng.beta(*population.skill_start)
        end = start + (1.0 - start) * rng.beta(*population.skill_gain)
        median, sigma = population.learning_attempts
        traits = dict(
            delay=rng.uniform(*population.delay), refractory=rng.uniform(*population.refractory),
            noise_cv=rng.uniform(*population.noise_cv), skill_start=start, skill_end=end,
            learning_attempts=median * fp.exp(sigma * rng.standard_normal()),
            kp_error=population.gain_error * rng.standard_normal(),
            kd_error=population.gain_error * rng.standard_normal())
        out.append(Participant(subject, **{k: round(float(v), PARTICIPANT_DECIMALS) for k, v in traits.items()}))
    return out


def participants_table(participants: list[Participant]) -> pd.DataFrame:
    """participants.csv: subject plus every trait of the model (metadata for analyses)."""
    return pd.DataFrame([asdict(p) for p in participants], columns=[f.name for f in fields(Participant)])


def attempt_times(protocol: dict, plant: CartPole) -> np.ndarray:
    """Row times of one attempt: attempt_length * sample_rate rows from t = 0, recorded to 1e-6 s."""
    n = int(round(float(protocol["attempt_length"]) * plant.sample_rate))
    return np.round(np.arange(n) / plant.sample_rate, 6)


def simulate_participant(participant: Participant, index: int, plant: CartPole, protocol: dict, seed: int,
                         population: Population = Population()) -> Iterator[tuple[int, int, np.ndarray, np.ndarray]]:
    """(set, attempt, states (N, 4), u (N,)) of every attempt of one participant, in protocol order."""
    n = len(attempt_times(protocol, plant))
    per_set = int(protocol["attempts_per_set"])
    for set_ in range(1, int(protocol["sets"]) + 1):
        for attempt in range(1, per_set + 1):
            practice = (set_ - 1) * per_set + attempt - 1
            operator = participant.operator(practice, plant, population)
            states, u, _ = run_operator(plant, operator, n, seeded_rng(seed, 1, index, set_, attempt))
            yield set_, attempt, states, u


def attempts_frame(subject: str, t: np.ndarray, attempts, label_of=None) -> pd.DataFrame:
    """Long-format rows (TRIAL_COLUMNS, plus `label` if label_of(set, attempt) is given) of one subject."""
    blocks = []
    for set_, attempt, states, u in attempts:
        block = {"subject": subject, "set": set_, "attempt": attempt, "t": t,
                 **{c: states[:, j] for j, c in enumerate(TRIAL_COLUMNS[4:8])}, "u": u}
        if label_of is not None:
            block["label"] = label_of(set_, attempt)
        blocks.append(pd.DataFrame(block))
    return pd.concat(blocks, ignore_index=True)


def write_simulated_study(folder: str | Path, seed: int, n_subjects: int = 24, protocol: dict | None = None,
                          plant: CartPole | None = None, population: Population = Population(),
                          suffix: str = ".csv.gz", name: str | None = None, workers: int = 1) -> list[Participant]:
    """Simulate the study and write it as a study folder (study.yaml, participants.csv, trials/).

    Subjects are independent (keyed seeds), so `workers` processes give the same bytes as one.
    """
    plant = plant or load_plant()
    protocol = dict(DEFAULT_PROTOCOL if protocol is None else protocol)
    participants = draw_population(n_subjects, seed, population)
    with study_folder(folder) as tmp:
        jobs = [(tmp / "trials" / f"{p.subject}{suffix}", p, i, plant, protocol, seed, population)
                for i, p in enumerate(participants)]
        if workers > 1:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                list(pool.map(_write_participant, *zip(*jobs)))
        else:
            for job in jobs:
                _write_participant(*job)
        write_participants(tmp, participants_table(participants))
        sets = int(protocol["sets"])
        described = {1: "first session: novices' attempts"} if sets >= 1 else {}
        described.update({k: "a later session of the same participants" for k in range(2, sets + 1)})
        design = {"sets": described, "participants": f"{n_subjects} simulated novice operators (ergimit's model of "
                                                     f"learning the swing-up), not people"}
        write_study_yaml(tmp, name or f"simulated-seed{seed}", plant.to_dict(), protocol, design=design)
    return participants


def _write_participant(path: Path, participant: Participant, index: int, plant: CartPole, protocol: dict,
                       seed: int, population: Population) -> None:
    """Simulate one participant and write their trials file."""
    t = attempt_times(protocol, plant)
    rows = simulate_participant(participant, index, plant, protocol, seed, population)
    write_trials(path, attempts_frame(participant.subject, t, rows))


@contextmanager
def study_folder(folder: str | Path) -> Iterator[Path]:
    """Build a study in a hidden sibling folder, then put it in place of `folder` in one rename.

    An existing `folder` is replaced only if it is a study (holds study.yaml) or empty, so a
    half-written study never looks complete and no unrelated folder is deleted.
    """
    folder = Path(folder)
    if folder.exists() and not (folder.is_dir() and ((folder / "study.yaml").is_file() or not any(folder.iterdir()))):
        raise InputError(f"{folder}: exists and is not a study folder (no study.yaml); refusing to replace it.")
    tmp = folder.resolve().with_name(f".{folder.resolve().name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if folder.exists():
        shutil.rmtree(folder)
    tmp.rename(folder)
