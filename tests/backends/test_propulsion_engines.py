"""Propulsion on the real engines: under Astrobee's, no tick's produced wrench leaves what the nozzles can make.

Every shipped task flies rigid (the behavior that commands most) on every
registered engine with ``propulsion="astrobee"``; the trace's ``thrust_*``
columns (body frame) must stay within ``AstrobeePropulsion``'s limits on every
axis at every tick, and where a tick is not flagged saturated the produced
wrench is the commanded one. Under the ideal propulsion they are the same
wrench at every tick, in another frame.
"""

from __future__ import annotations

import numpy as np
import pytest

from fsmcore.control.propulsion import AstrobeePropulsion
from fsmcore.engine import registered_backends
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.summary import episode_summary
from fsmcore.episode.trace import COLUMNS
from handover_tasks.tasks import TASKS
from tests.episodes import episode

LIMITS = AstrobeePropulsion()


def columns(result: EpisodeResult, first: str, last: str) -> np.ndarray:
    return result.trace.series[:, COLUMNS.index(first) : COLUMNS.index(last) + 1]


def magnitudes(result: EpisodeResult) -> tuple[np.ndarray, np.ndarray]:
    """Commanded (world) and produced (body) force magnitudes per tick: equal when nothing is lost."""
    commanded = np.linalg.norm(columns(result, "wrench_fx", "wrench_fz"), axis=1)
    produced = np.linalg.norm(columns(result, "thrust_fx", "thrust_fz"), axis=1)
    return commanded, produced


@pytest.mark.parametrize("backend", registered_backends())
@pytest.mark.parametrize("task", sorted(TASKS))
def test_no_tick_produces_more_than_astrobees_nozzles_can(task: str, backend: str) -> None:
    result = episode(task, backend=backend, propulsion="astrobee")
    thrust = columns(result, "thrust_fx", "thrust_tz")
    assert np.all(np.isfinite(thrust))
    assert np.all(thrust >= LIMITS.lower - 1e-9)
    assert np.all(thrust <= LIMITS.upper + 1e-9)
    saturated = result.trace.column("saturated").astype(bool)
    commanded, produced = magnitudes(result)
    np.testing.assert_allclose(produced[~saturated], commanded[~saturated], atol=1e-3)
    assert episode_summary(result, {})["thrust_saturated_fraction"] == pytest.approx(saturated.mean(), abs=1e-4)


@pytest.mark.parametrize("backend", registered_backends())
def test_the_rigid_giver_asks_for_more_than_astrobee_has(backend: str) -> None:
    result = episode("robot-to-human", backend=backend, propulsion="astrobee")
    commanded, produced = magnitudes(result)
    saturated = result.trace.column("saturated").astype(bool)
    assert saturated.any()
    assert np.all(produced[saturated] < commanded[saturated])
    peak = episode_summary(result, {})["peak_thrust_n"]
    assert isinstance(peak, float)
    assert peak == pytest.approx(produced.max(), abs=1e-4)
    assert peak <= np.linalg.norm(LIMITS.limits[:3])


@pytest.mark.parametrize("backend", registered_backends())
def test_ideal_propulsion_produces_every_commanded_wrench(backend: str) -> None:
    result = episode("robot-to-human", backend=backend)
    commanded, produced = magnitudes(result)
    assert not result.trace.column("saturated").any()
    np.testing.assert_allclose(produced, commanded, rtol=1e-9, atol=1e-12)
    assert episode_summary(result, {})["peak_thrust_n"] == pytest.approx(commanded.max(), abs=1e-4)


@pytest.mark.parametrize("backend", registered_backends())
def test_under_the_saturation_aware_law_no_impedance_tick_saturates_and_the_compliant_robot_yields_more(
    backend: str,
) -> None:
    peaks = {}
    for behavior in ("rigid", "compliant"):
        result = episode("robot-to-human", behavior, backend=backend, propulsion="astrobee", saturation_aware=True)
        error = columns(result, "ic_error_x", "ic_error_z")
        impedance = ~np.isnan(error[:, 0])
        assert impedance.any()
        assert not result.trace.column("saturated")[impedance].any()
        peaks[behavior] = float(np.linalg.norm(error[impedance], axis=1).max())
    assert peaks["rigid"] < peaks["compliant"]
