"""People who push and pull with a force budget feel the robot: its stiffness changes the episode through physics.

On every registered engine: in human-to-robot the giver presses the object into
the gripper, so the rigid robot is displaced less than the compliant one and the
two behaviors no longer share a timeline; in every default run the force on the
hand stays within the budget the person commanded, on its magnitude.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from backends.hand import slide_limits
from fsmcore.engine.scene import HandSpec
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.trace import COLUMNS
from tests.engines import BACKENDS
from tests.episodes import PERSON_TASKS, episode


def peak_transfer_displacement(result: EpisodeResult) -> float:
    """The largest position error of the impedance controller from the signal to the retraction (m)."""
    series = result.trace.series
    t = series[:, COLUMNS.index("t")]
    signal = next(entry.t for entry in result.trace.events if entry.event == "signal")
    end = next(entry.t for entry in result.trace.timeline if entry.phase == "retraction")
    error = series[:, COLUMNS.index("ic_error_x") : COLUMNS.index("ic_error_z") + 1]
    during = (t >= signal) & (t < end)
    return float(np.linalg.norm(error[during], axis=1).max())


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("participant", "seed"), [(None, 0), ("person", 1)])
def test_the_rigid_robot_gives_way_less_than_the_compliant_one_to_a_giver(
    participant: str | None, seed: int, backend: str
) -> None:
    rigid = episode("human-to-robot", "rigid", participant, seed, backend)
    compliant = episode("human-to-robot", "compliant", participant, seed, backend)
    assert rigid.success
    assert compliant.success
    assert peak_transfer_displacement(rigid) < peak_transfer_displacement(compliant)
    assert [(entry.path, entry.t) for entry in rigid.trace.timeline] != [
        (entry.path, entry.t) for entry in compliant.trace.timeline
    ]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("behavior", ["rigid", "compliant"])
@pytest.mark.parametrize("task", PERSON_TASKS)
def test_the_force_on_the_hand_never_exceeds_the_persons_budget(task: str, behavior: str, backend: str) -> None:
    series = episode(task, behavior, backend=backend).trace.series
    forces = np.linalg.norm(series[:, COLUMNS.index("hand_force_x") : COLUMNS.index("hand_force_z") + 1], axis=1)
    budgets = series[:, COLUMNS.index("hand_target_force")]
    limits = np.minimum(np.where(np.isnan(budgets), math.inf, budgets), HandSpec().max_force)
    assert forces.max() > 1.0, "the person pushed or pulled"
    assert np.all(forces <= limits + 1e-9)


@pytest.mark.parametrize("demand", [(0.0, 0.0, 0.0), (50.0, 0.0, 0.0), (3.0, -40.0, 20.0), (0.1, 0.2, -0.3)])
def test_the_slides_share_the_budget_in_quadrature_after_the_demand(demand: tuple[float, float, float]) -> None:
    limits = slide_limits(np.array(demand), 10.0)
    assert math.isclose(math.hypot(*limits), 10.0)
    order = np.argsort(np.abs(demand), kind="stable")
    assert all(limits[a] <= limits[b] + 1e-12 for a, b in itertools.pairwise(order))
