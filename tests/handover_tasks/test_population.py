"""The seeded population of study participants: reproducible, varied, cooperative on every task."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmcore.episode.runner import Outcome
from handover_tasks.participants import POPULATION, Timing
from handover_tasks.session import HandoverRun, run_handover
from tests.episodes import PERSON_TASKS


def people(count: int) -> list[Timing]:
    return [POPULATION.draw(np.random.default_rng(seed)) for seed in range(count)]


def test_one_seed_is_always_the_same_person_and_two_seeds_are_two_people() -> None:
    assert people(10) == people(10)
    assert len({person.reaction for person in people(10)}) == 10


def test_people_stay_within_the_population_ranges_and_some_hesitate_and_tremble() -> None:
    drawn = people(200)
    for name in ("reaction", "reach_speed", "pull_speed", "let_go_delay", "grip_time"):
        low, high = getattr(POPULATION, name)
        values = [getattr(person, name) for person in drawn]
        assert low <= min(values)
        assert max(values) <= high
    hesitant = [person.hesitation for person in drawn if person.hesitation > 0.0]
    assert 0.15 < len(hesitant) / len(drawn) < 0.45
    assert max(abs(person.pull_yaw) for person in drawn) <= math.radians(30.0)
    assert max(person.tremor for person in drawn) > 0.0015


@pytest.mark.parametrize("task", PERSON_TASKS)
def test_a_person_of_the_population_completes_every_task(task: str) -> None:
    result = run_handover(HandoverRun(task=task, participant="person", seed=3))
    assert result.outcome is Outcome.SUCCESS, result.reason
    assert not result.object_lost
