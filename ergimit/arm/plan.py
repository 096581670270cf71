"""Ergodic planning on the arm tasks (paper §IV): task definitions over (x, y) from the demos, plans, runs.

The end effector is planned as the engine's 2-D double integrator [x, y, x_dot, y_dot] (input: the
accelerations) by ergodic SAC over the task's workspace box; the plan is sent through IK to the
arm (`execute_plan`) and scored from what the arm measured, never from the plan.

Definitions (`learn_definitions`): posonly = every positive demo, negonly = every negative demo plus
the uniform distribution, posneg = the first POSNEG_POSITIVES[task] positives (file order: pos_01,
pos_02, ...; each demo is drawn from its own seeded generator, so the first ones are as good a
sample as any, and the choice never depends on the demos' content) with every negative: the
paper's 13 + 3 (reaching) and 3 + 2 (cleaning).

Planner parameters (`ArmPlanner`), chosen for the arm, not from the runs' scores: speed limit 0.1 m/s
per axis (at most 0.14 m/s on a diagonal; the demonstrations' keys move at 0.05 and 0.08 m/s per
axis), acceleration limit 0.5 m/s^2 (4 % of the Panda's 13 m/s^2 Cartesian limit; tracked by the
position-controlled arm to about a millimetre), and the SAC settings the engine tests on the double
integrator (q = 1e3, R = 0.01, T = 1 s, 20 Hz control and plan samples, barrier weight 100); a sweep
of T in {0.5, 1, 1.5} s and gamma in {-5, -15} changed the plans' final ergodic metric by less than
the spread between runs, so the tested setting was kept.

Run r (from 1) of a batch with seed S starts at rest at `task.random_start(default_rng([S, r]))` and
uses the next draw of that generator as the SAC seed: every definition is run from the same starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import registry
from ..control.sac import Reconstruction, SACConfig, reconstruct
from ..definitions import FeatureSpace, TaskDefinition, learn
from ..errors import InputError
from ..systems import DoubleIntegrator
from .execute import ExecutionResult, execute_plan
from .scores import CleaningScore, ReachingScore, score
from .tasks import TaskLayout

DEFINITIONS = registry.DEFINITION_NAMES   # the paper's comparisons, pure ergodic control
SAFE = "posneg+safe"   # posneg run behind the barrier of its learned avoid set (ArmPlanner.safety = "learned")
SAFETY_MODES = ("none", "learned")
POSNEG_POSITIVES = {"reaching": 13, "cleaning": 3}  # positives in the paper's posneg definitions
CONTACT_REACH = 0.035  # m: the fingers can touch an obstacle when the grasp point is this close to its side
# The arm keeps pure SAC (the iLQR refinement was chosen on the cart-pole) with the running density term
# (eta = 0.5, chosen on the synthetic ring task; docs/engine.md "The first move from rest").
ARM_SAC = SACConfig(q=1.0e3, R=0.01, horizon=1.0, dt=0.05, substeps=1, barrier_weight=100.0, explore=0.05,
                    controller="sac", density_weight=0.5)


@dataclass(frozen=True)
class ArmPlanner:
    """What turns demos into plans: the basis order K, the negative weight gamma, the plant limits, SAC."""

    K: int = 8
    negative_weight: float = 0.5
    speed_limit: float = 0.10    # m/s per axis
    accel_limit: float = 0.5     # m/s^2 per axis
    sac: SACConfig = field(default=ARM_SAC)
    safety: str = "none"         # "learned": also run posneg behind its learned avoid set (column SAFE)
    safety_threshold: float = 1.0  # the avoid set: negatives' density above this x uniform where posneg < 0

    @property
    def plant(self) -> DoubleIntegrator:
        return DoubleIntegrator(dims=2, accel_limit=self.accel_limit, speed_limit=self.speed_limit)

    def to_dict(self) -> dict:
        return {"K": self.K, "negative_weight": self.negative_weight, "speed_limit": self.speed_limit,
                "accel_limit": self.accel_limit, "sac": self.sac.to_dict(), "safety": self.safety,
                "safety_threshold": self.safety_threshold}


def feature_space(task: TaskLayout, K: int) -> FeatureSpace:
    """The ergodic domain of an arm task: (x, y) over its workspace box."""
    b = task.bounds
    return FeatureSpace(("x", "y"), tuple(b[:, 0]), tuple(b[:, 1]), (False, False), K)


def select_demos(task: TaskLayout, demos, definition: str, source: str = "demos"):
    """The (positives, negatives) a definition is learned from (see the module docstring)."""
    positives = [d for d, label in demos if label == "positive"]
    negatives = [d for d, label in demos if label == "negative"]
    needs = {n: ("positive" in d.roles, "negative" in d.roles) for n, d in registry.DEFINITIONS.items()}
    if definition not in needs:
        raise InputError(f"unknown definition {definition!r}; the definitions are {', '.join(DEFINITIONS)}.")
    for wanted, have, kind in zip(needs[definition], (positives, negatives), ("positive (pos_XX.csv)",
                                                                           "negative (neg_XX.csv)")):
        if wanted and not have:
            raise InputError(f"{source}: the {definition} definition needs {kind} demonstrations; there are none.")
    if definition == "posonly":
        return positives, []
    if definition == "negonly":
        return [], negatives
    return positives[: POSNEG_POSITIVES.get(task.name, len(positives))], negatives


def learn_definitions(task: TaskLayout, demos, planner: ArmPlanner = ArmPlanner(),
                      source: str = "demos") -> dict[str, TaskDefinition]:
    """posonly, negonly and posneg definitions over (x, y) from (Trajectory, label) demos (`load_demos`)."""
    space = feature_space(task, planner.K)
    demos = [(replace(d, source=Path(d.source).name), label) for d, label in demos]  # portable provenance
    out = {}
    for name in DEFINITIONS:
        pos, neg = select_demos(task, demos, name, source)
        out[name] = learn(space, pos, neg, uniform=not pos, negative_weight=planner.negative_weight)
        out[name].provenance.update(task=task.name, definition=name)
    if planner.safety == "learned":
        _, negatives = select_demos(task, demos, "posneg", source)
        N = learn(space, negatives).phi_k  # the negatives alone, length-weighted to unit mass
        pn = out["posneg"]
        out[SAFE] = TaskDefinition(space, pn.phi_k.copy(), {**pn.provenance, "definition": SAFE, "learned_safety": {
            "negatives_phi_k": [float(v) for v in N], "threshold": planner.safety_threshold,
            "avoid": "vol*phi < 0 and vol*N > threshold (N: the posneg negatives' density)"}})
    elif planner.safety != "none":
        raise InputError(f"unknown safety {planner.safety!r}; the choices are {', '.join(SAFETY_MODES)}.")
    return out


def learned_safety(definition: TaskDefinition):
    """The barrier of a definition's learned avoid set (None if the definition carries none)."""
    from ..control.cbf import LearnedSet, SafetySet

    ls = definition.provenance.get("learned_safety")
    if not ls:
        return None
    return SafetySet(learned=LearnedSet(np.asarray(definition.phi_k, float), np.asarray(ls["negatives_phi_k"], float),
                                        float(definition.basis.volume), float(ls["threshold"])))


def avoidance_margin(task: TaskLayout) -> float:
    """How close to the obstacle's side the grasp point must not come: the safety distance, else CONTACT_REACH."""
    return float(getattr(task, "safety_distance", CONTACT_REACH))


def zone_density(task: TaskLayout, definition: TaskDefinition, points: int = 121) -> float:
    """Mean density of a definition over the avoidance zone (the obstacle and its margin) / the uniform density.

    1 means the zone is as likely as anywhere, 0 never visited, < 0 actively avoided (posneg).
    """
    axes, values = definition.density_grid(points)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    zone = task.obstacle.surface_distance(mesh) < avoidance_margin(task)
    return float(values[zone].mean() * definition.basis.volume)


def run_start(task: TaskLayout, seed: int, run: int) -> tuple[np.ndarray, int]:
    """Start position and SAC seed of run `run` (from 1) of a batch seeded `seed`."""
    rng = np.random.default_rng([seed, run])
    start = task.random_start(rng)
    return start, int(rng.integers(2**31))


def plan(task: TaskLayout, definition: TaskDefinition, start, duration: float, seed: int,
         planner: ArmPlanner = ArmPlanner()) -> Reconstruction:
    """Ergodic SAC on the double integrator from rest at `start`, kept inside the workspace box."""
    x0 = np.r_[np.asarray(start, float), 0.0, 0.0]
    return reconstruct(definition, planner.plant, duration, seed=seed, config=planner.sac, x0=x0,
                       bounds=task.bounds, safety=learned_safety(definition))


@dataclass
class ArmRun:
    """One planned and executed run, and its score from the measured end effector and contacts."""

    task: TaskLayout
    definition: str
    run: int
    start: np.ndarray
    sac_seed: int
    plan: Reconstruction
    execution: ExecutionResult
    score: ReachingScore | CleaningScore

    @property
    def plan_metric(self) -> float:
        """Ergodic metric of the whole plan against its definition (the controller's objective)."""
        return float(self.plan.epsilon[-1])

    def _first(self, flags) -> float:
        hits = np.flatnonzero(flags)
        return float(self.execution.t[hits[0]]) if hits.size else float("nan")

    @property
    def first_contact(self) -> float:
        """Time of the first sample with a contact (s), NaN if the arm never touched the obstacle."""
        return self._first(self.execution.contact)

    @property
    def first_in_zone(self) -> float:
        """When the measured end effector first came within `avoidance_margin` of the obstacle (s), else NaN."""
        ee = self.execution.ee[:, :2]
        return self._first(self.task.obstacle.surface_distance(ee) < avoidance_margin(self.task))


def run_arm(task: TaskLayout, name: str, definition: TaskDefinition, run: int, seed: int, duration: float,
            planner: ArmPlanner = ArmPlanner()) -> ArmRun:
    """Plan run `run` of definition `name`, execute it on the arm and score what the arm did."""
    start, sac_seed = run_start(task, seed, run)
    rec = plan(task, definition, start, duration, sac_seed, planner)
    execution, result = execute_and_score(task, rec.trajectory.t, rec.trajectory.states[:, :2])
    return ArmRun(task=task, definition=name, run=run, start=start, sac_seed=sac_seed, plan=rec,
                  execution=execution, score=result)


def execute_and_score(task: TaskLayout, t, xy) -> tuple[ExecutionResult, ReachingScore | CleaningScore]:
    """Drive the arm along a planned path and score what it measured (end effector, contacts), not the plan."""
    execution = execute_plan(task, t, xy)
    return execution, score(task, execution.ee, execution.contact)
