"""Episodes shared by the test modules: each configuration runs once per test session, on the real engine."""

from __future__ import annotations

import functools

from fsmcore.episode.runner import EpisodeResult
from handover_tasks.session import HandoverRun, run_handover
from handover_tasks.tasks import TASKS


@functools.cache
def episode(
    task: str,
    behavior: str = "rigid",
    participant: str | None = None,
    seed: int = 0,
    backend: str = "mujoco",
    propulsion: str = "ideal",
    saturation_aware: bool = False,
) -> EpisodeResult:
    """The result of one handover, computed on first use."""
    run = HandoverRun(
        task=task,
        behavior=behavior,
        participant=participant,
        seed=seed,
        backend=backend,
        propulsion=propulsion,
        saturation_aware=saturation_aware,
    )
    return run_handover(run)


PERSON_TASKS = tuple(name for name, task in TASKS.items() if task.partner is None)
"""The tasks with a person in them: robot-to-robot has none (its hand stays parked), so the tests of the
person's grip, forces and handover metrics run on these."""
