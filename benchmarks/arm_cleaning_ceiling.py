"""What limits the cleaning score: the planner and barriers, or the definition learned from the demos?

Runs the study's cleaning planner (same starts and seeds as the arm batch, 60 s, the executed arm
scored) on four definitions: an ideal one (uniform over the workspace outside the keep-out disc,
projected on the same K basis) and the batch's posneg, each pure ergodic and with the keep-out disc
declared as a barrier. One line each: scores, median, coverage, contacts, runs too near the object.

    python benchmarks/arm_cleaning_ceiling.py [results/arm/cleaning] [--runs 10]
"""

from __future__ import annotations

import argparse

import numpy as np

from ergimit.arm import plan as P
from ergimit.arm.runs import batch_definitions
from ergimit.arm.tasks import TASKS
from ergimit.control.cbf import SafetySet, disc
from ergimit.control.sac import reconstruct
from ergimit.definitions import TaskDefinition


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("batch", nargs="?", default="results/arm/cleaning", help="an arm-run output folder (cleaning)")
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0, help="the batch's seed (config arm.seed)")
    args = ap.parse_args()
    task, planner = TASKS["cleaning"], P.ArmPlanner()
    posneg = batch_definitions(args.batch)["posneg"]
    ob = task.obstacle
    outside = lambda x: (np.hypot(x[:, 0] - ob.x, x[:, 1] - ob.y) > task.keep_out_radius).astype(float)  # noqa: E731
    ideal = TaskDefinition(posneg.space, posneg.space.basis.phi_k_from_density(outside), {"method": "ideal"})
    keep_out = SafetySet(keep_out=(disc((ob.x, ob.y), task.keep_out_radius),))
    print(f"cleaning, {args.runs} runs of 60 s, K = {posneg.space.K}, keep-out radius {task.keep_out_radius:.3f} m")
    for name, definition, safety in [("ideal", ideal, None), ("ideal + keep-out barrier", ideal, keep_out),
                                     ("posneg", posneg, None), ("posneg + keep-out barrier", posneg, keep_out)]:
        rows = []
        for run in range(1, args.runs + 1):
            start, seed = P.run_start(task, args.seed, run)
            rec = reconstruct(definition, planner.plant, 60.0, seed=seed, config=planner.sac,
                              x0=np.r_[np.asarray(start, float), 0.0, 0.0], bounds=task.bounds, safety=safety)
            _, s = P.execute_and_score(task, rec.trajectory.t, rec.trajectory.states[:, :2])
            rows.append((s.score, s.coverage, s.collided, s.too_near))
        score, cover, hit, near = map(np.array, zip(*rows))
        print(f"{name:26s} median score {np.median(score):.2f}  scores {' '.join(f'{v:.2f}' for v in score)}  "
              f"median coverage {np.median(cover):.2f}  contacts {hit.sum()}  too near {near.sum()}")


if __name__ == "__main__":
    main()
