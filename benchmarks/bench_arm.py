"""Wall time and tracking error of executing 60 s plans on the simulated arm (python benchmarks/bench_arm.py).

The plans circle each task's obstacle at 10 Hz with the radius swinging between 0.12 and 0.19 m,
so they stay in free space; one line per task and top speed.
"""

from __future__ import annotations

import numpy as np

from ergimit.arm.execute import execute_plan
from ergimit.arm.tasks import TASKS


def orbit(task, duration: float, laps: float, rate: float = 10.0):
    """A plan circling the obstacle `laps` times in `duration` s, radius 0.155 +- 0.035 m (times, positions)."""
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    angle = 2 * np.pi * laps * t / duration
    radius = 0.155 + 0.035 * np.sin(7.0 * angle)
    ob = task.obstacle
    return t, np.column_stack([ob.x + radius * np.cos(angle), ob.y + radius * np.sin(angle)])


def main() -> None:
    print("task      top speed  wall time  tracking median  tracking max  collided  min clearance")
    for task in TASKS.values():
        for laps in (1.0, 3.0, 6.0):
            t, xy = orbit(task, 60.0, laps)
            speed = np.max(np.linalg.norm(np.diff(xy, axis=0), axis=1) / np.diff(t))
            res = execute_plan(task, t, xy)
            print(f"{task.name:9s} {speed:6.3f} m/s {res.wall_time:7.2f} s {res.tracking_median * 1e3:11.2f} mm "
                  f"{res.tracking_max * 1e3:10.2f} mm  {str(res.collided):8s} {res.min_clearance:8.3f} m")


if __name__ == "__main__":
    main()
