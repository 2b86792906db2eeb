"""Episodes shared by the test modules: each configuration runs once per test session, on the real engine."""

from __future__ import annotations

import functools

from fsmcore.episode.runner import EpisodeResult
from handover_tasks.session import HandoverRun, run_handover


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
