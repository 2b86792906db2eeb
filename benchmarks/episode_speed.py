"""How fast a whole handover episode runs, and what the framework costs next to the physics.

For each task (rigid behavior, default participant) it prints:

* the real-time factor: simulated seconds per wall second of the whole episode;
* ``ratio_bare``: the episode's wall time over a bare ``mj_step`` loop on the same
  model from the same initial state for the same simulated time (the robot and
  hand idle, so with fewer contacts than the episode has);
* ``ratio_engine``: the episode's wall time over the time MuJoCo itself spent
  stepping inside that episode (same contacts, same grasps), which isolates what
  the state machine, controllers, hand source and trace add.

Usage: ``python benchmarks/episode_speed.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import mujoco

from backends.mujoco.world import MujocoWorld
from fsmcore.scene import SceneSpec
from handover_tasks.session import HandoverRun, run_handover
from handover_tasks.tasks import TASKS

_STEPPERS = ("mj_step", "mj_step1", "mj_step2")


@contextmanager
def engine_clock() -> Iterator[list[float]]:
    """Accumulate the wall time spent inside MuJoCo's step functions while the block runs."""
    spent = [0.0]
    originals = {name: getattr(mujoco, name) for name in _STEPPERS}

    def timed(function: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[0] += time.perf_counter() - start

        return wrapper

    for name, function in originals.items():
        setattr(mujoco, name, timed(function))
    try:
        yield spent
    finally:
        for name, function in originals.items():
            setattr(mujoco, name, function)


def bare_loop_seconds(task: str, sim_time: float) -> float:
    """Wall time of ``mj_step`` called once per physics step for ``sim_time`` from the task's start."""
    spec = SceneSpec()
    world = MujocoWorld(spec.with_layout(TASKS[task].layout(spec.object)))
    model, data = world.model, world.data
    steps = round(sim_time / model.opt.timestep)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return time.perf_counter() - start


def measure(task: str) -> dict[str, float]:
    """One episode of ``task`` and its two baselines."""
    with engine_clock() as spent:
        result = run_handover(HandoverRun(task=task))
    bare = bare_loop_seconds(task, result.sim_time)
    return {
        "sim_s": result.sim_time,
        "wall_s": result.wall_time,
        "rtf": result.sim_time / result.wall_time,
        "ratio_bare": result.wall_time / bare,
        "ratio_engine": result.wall_time / spent[0],
        "us_per_tick_outside_engine": (result.wall_time - spent[0]) / result.ticks * 1e6,
        "success": float(result.success),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="episodes per task; the median is printed")
    arguments = parser.parse_args()
    columns = ("sim_s", "wall_s", "rtf", "ratio_bare", "ratio_engine", "us_per_tick_outside_engine", "success")
    print(f"backend mujoco {mujoco.__version__}, median of {arguments.repeats} episodes per task")
    print(f"{'task':<16}" + "".join(f"{name:>{len(name) + 2}}" for name in columns))
    for task in TASKS:
        runs = [measure(task) for _ in range(arguments.repeats)]
        medians = {name: statistics.median(run[name] for run in runs) for name in columns}
        print(f"{task:<16}" + "".join(f"{medians[name]:>{len(name) + 2}.3f}" for name in columns))


if __name__ == "__main__":
    main()
