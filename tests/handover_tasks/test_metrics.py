"""Handover metrics: pinned on a hand-built trace, and checked on the real engines against readings of the trace."""

from __future__ import annotations

import numpy as np
import pytest

from fsmcore.engine import registered_backends
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.trace import COLUMNS, HOLDER_CODES, Trace
from fsmcore.machine.events import EventLog
from handover_tasks.metrics import HandoverMetrics, fluency, handover_metrics
from tests.episodes import PERSON_TASKS, episode

PERIOD = 0.1
BOTH = HOLDER_CODES["both"]


def _hand_built() -> Trace:
    """20 ticks of 0.1 s: the robot gives; every number below is set so the metrics can be counted by hand.

    Robot active at ticks 0-4 (flying), 12-13 (gripper opening), 15-19 (flying away); the person at
    7-10 (reaching towards the end-effector) and 12 (fingers closing). Nobody holds the object at
    ticks 0-2 while it drifts 1 cm a tick; the robot holds it at 3-9, both at 10-12, the person after.
    """
    log = EventLog()
    log.enter(0.0, "approach.move_to_handover")
    log.enter(0.5, "transfer.signal")
    log.enter(1.5, "retraction.move_away")
    log.enter(1.9, "done")
    log.emit(0.5, "signal")
    log.emit(1.2, "release")
    rows = []
    for tick in range(20):
        row = dict.fromkeys(COLUMNS, 0.0)
        row["t"] = tick * PERIOD
        row["ee_velocity_x"] = 0.1 if tick <= 4 or tick >= 15 else 0.0
        row["gripper_aperture"] = 0.2 if tick <= 11 else (0.6 if tick == 12 else 1.0)
        row["hand_x"] = 1.0 - 0.01 * min(max(tick - 6, 0), 4)
        row["hand_closure"] = 0.5 if tick <= 11 else 0.8
        row["holder"] = 0 if tick <= 2 else 1 if tick <= 9 else BOTH if tick <= 12 else 2
        row["object_x"] = 0.5 + 0.01 * min(tick, 2)
        for axis in ("x", "y", "z", "roll", "pitch", "yaw"):
            row[f"ic_error_{axis}"] = 0.01 if 5 <= tick <= 14 else np.nan
        if tick == 11:
            row["hand_force_x"], row["hand_force_y"] = 3.0, 4.0
            row["ic_error_x"], row["ic_error_y"], row["ic_error_z"] = 0.03, 0.04, 0.0
        if tick == 17:
            row["hand_force_x"] = 50.0  # outside the transfer: not an interaction force
        force = {2: (0.6, 0.0), 3: (0.3, 0.4)}.get(tick, (0.0, 0.0))
        for prefix in ("wrench", "thrust"):
            if f"{prefix}_fx" in COLUMNS:
                row[f"{prefix}_fx"], row[f"{prefix}_fy"] = force
        rows.append([row[name] for name in COLUMNS])
    return Trace.from_series(log, np.array(rows))


def test_a_hand_built_trace_gives_the_numbers_counted_by_hand() -> None:
    (metrics,) = handover_metrics(_hand_built(), PERIOD)
    assert metrics.giver == "robot"
    assert metrics.receiver == "human"
    assert metrics.completed
    assert metrics.transfer_time_s == pytest.approx(0.7)
    assert metrics.reaction_time_s == pytest.approx(0.2)
    assert metrics.overlap_s == pytest.approx(0.3)
    # Robot idle at 5-11 and 14 (8 of 20); person idle but at 7-10 and 12 (15 of 20); both at 12.
    assert metrics.robot_idle_fraction == pytest.approx(0.40)
    assert metrics.human_idle_fraction == pytest.approx(0.75)
    assert metrics.concurrent_activity_fraction == pytest.approx(0.05)
    # Gaps: 5-6 (robot stops, person starts) and 11 (person stops, robot starts) count; 14 (robot resumes) not.
    assert metrics.functional_delay_s == pytest.approx(0.3)
    assert metrics.peak_interaction_force_n == pytest.approx(5.0)
    assert metrics.peak_ee_displacement_m == pytest.approx(0.05)
    assert metrics.peak_thrust_n == pytest.approx(0.6)
    assert metrics.thrust_saturated_fraction == 0.0
    assert metrics.object_drift_m == pytest.approx(0.02)


def test_overlapping_activity_adds_no_functional_delay() -> None:
    robot = np.array([1, 1, 1, 0, 0, 0], dtype=bool)
    human = np.array([0, 0, 1, 1, 1, 0], dtype=bool)
    result = fluency(robot, human, PERIOD)
    assert result is not None
    assert result.functional_delay_s == 0.0
    assert result.concurrent_activity_fraction == pytest.approx(1 / 6)
    assert result.robot_idle_fraction == pytest.approx(0.5)
    assert result.human_idle_fraction == pytest.approx(0.5)


def _period(result: EpisodeResult) -> float:
    return float(np.median(np.diff(result.trace.column("t"))))


def _metrics(result: EpisodeResult) -> list[HandoverMetrics]:
    return handover_metrics(result.trace, _period(result))


CASES = [(task, backend) for backend in registered_backends() for task in PERSON_TASKS]


@pytest.mark.parametrize(("task", "backend"), CASES)
def test_each_task_has_its_handovers_with_the_right_giver(task: str, backend: str) -> None:
    givers = [metrics.giver for metrics in _metrics(episode(task, backend=backend))]
    expected = {"robot-to-human": ["robot"], "human-to-robot": ["human"], "collaborative": ["human", "robot"]}
    assert givers == expected[task]


@pytest.mark.parametrize(("task", "backend"), CASES)
def test_robot_transfer_time_is_signal_to_release_and_human_the_hand_letting_go(task: str, backend: str) -> None:
    result = episode(task, backend=backend)
    period = _period(result)
    t, holder = result.trace.column("t"), result.trace.column("holder")
    signals = [entry.t for entry in result.trace.events if entry.event == "signal"]
    releases = [entry.t for entry in result.trace.events if entry.event == "release"]
    for metrics in _metrics(result):
        assert metrics.completed
        assert metrics.transfer_time_s is not None
        signal = next(s for s in signals if metrics.start_s <= s < metrics.end_s)
        if metrics.giver == "robot":
            release = next(r for r in releases if r > signal)
        else:  # the first tick after the signal at which the robot alone holds what both held
            handed = np.flatnonzero((t[1:] > signal) & (holder[:-1] == BOTH) & (holder[1:] == HOLDER_CODES["robot"]))
            release = float(t[handed[0] + 1])
        assert metrics.transfer_time_s == pytest.approx(release - signal, abs=period + 1e-9)


@pytest.mark.parametrize(("task", "backend"), CASES)
def test_overlap_is_the_ticks_both_hold_the_object(task: str, backend: str) -> None:
    result = episode(task, backend=backend)
    both_ticks = int(np.count_nonzero(result.trace.column("holder") == BOTH))
    assert both_ticks > 0
    assert sum(metrics.overlap_s for metrics in _metrics(result)) == pytest.approx(both_ticks * _period(result))


@pytest.mark.parametrize(("task", "backend"), CASES)
def test_reaction_time_precedes_the_hand_closing_in_on_the_robot(task: str, backend: str) -> None:
    result = episode(task, backend=backend)
    trace = result.trace
    t = trace.column("t")
    gap = np.linalg.norm(
        np.column_stack([trace.column(f"hand_{axis}") - trace.column(f"ee_{axis}") for axis in "xyz"]), axis=1
    )
    for metrics in _metrics(result):
        assert metrics.signal_s is not None
        assert metrics.reaction_time_s is not None
        at_signal = gap[np.searchsorted(t, metrics.signal_s)]
        closer = np.flatnonzero((t >= metrics.signal_s) & (gap < at_signal - 0.005))
        # The hand starts to move at the reaction time, and is 5 mm closer a few ticks later.
        assert 0.0 <= metrics.reaction_time_s <= t[closer[0]] - metrics.signal_s <= metrics.reaction_time_s + 0.3


@pytest.mark.parametrize(("task", "backend"), CASES)
def test_forces_thrust_and_drift_agree_with_the_trace(task: str, backend: str) -> None:
    result = episode(task, backend=backend)
    trace = result.trace
    found = _metrics(result)
    peak_force = max(metrics.peak_interaction_force_n or 0.0 for metrics in found)
    # The largest force on the hand happens while an object changes hands; the runner measures it on its own.
    assert peak_force == pytest.approx(result.max_hand_force, abs=1e-4)
    commanded = np.linalg.norm(np.column_stack([trace.column(f"wrench_f{axis}") for axis in "xyz"]), axis=1)
    assert max(metrics.peak_thrust_n or 0.0 for metrics in found) == pytest.approx(commanded.max())
    for metrics in found:
        assert metrics.thrust_saturated_fraction == 0.0
        assert metrics.peak_ee_displacement_m is not None
        assert 0.0 <= metrics.peak_ee_displacement_m < 0.1
        assert metrics.object_drift_m == 0.0  # the object floats still until grasped, and is held from then on
        fractions = (metrics.robot_idle_fraction, metrics.human_idle_fraction, metrics.concurrent_activity_fraction)
        assert all(value is not None and 0.0 <= value <= 1.0 for value in fractions)


def test_a_handover_nobody_completes_has_no_transfer_time() -> None:
    (metrics,) = _metrics(episode("robot-to-human", participant="absent"))
    assert metrics.signal_s is not None
    assert metrics.release_s is None
    assert metrics.transfer_time_s is None
    assert metrics.reaction_time_s is None
    assert not metrics.completed
    assert metrics.as_dict()["transfer_time_s"] is None
