"""Invariants of the shipped sequences under random sensor streams, on the scripted double.

Hypothesis draws what the robot's sensors report over time (an object in the
palm or not, a grasp that closes on the object or on nothing, a person pulling
or not); the shipped machines must keep the paper's ordering whatever happens.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsmcore.controllers.motion import MotionLimits
from fsmcore.episode import Episode, Thresholds
from fsmcore.machine import CompiledSequence
from fsmcore.robot import Robot
from fsmcore.runner import EpisodeResult, EpisodeRunner, Outcome, RunConfig, Verdict
from fsmcore.trace import Trace
from handover_tasks.behaviors import RIGID
from handover_tasks.participants import Absent
from handover_tasks.sequences import SequenceOptions
from handover_tasks.tasks import HANDOVER_POSE, TASKS, targets
from tests.doubles import ScriptedWorld

FAST = MotionLimits(speed=2.0, acceleration=4.0, angular_speed=2.0, angular_acceleration=4.0)
OPTIONS = SequenceOptions(wait_timeout=3.0, grasp_retries=2)
BUDGET = 60.0

readings = st.tuples(
    st.floats(0.05, 2.0),  # how long these readings last (s)
    st.booleans(),  # object in the palm
    st.sampled_from([0.0, 0.42]),  # where a closing gripper stops: on nothing or on the object
    st.sampled_from([0.0, 0.2]),  # speed a person pulls the end-effector with
)


def run_on_double(task: str, stream: list[tuple[float, bool, float, float]]) -> tuple[EpisodeResult, CompiledSequence]:
    world = ScriptedWorld()
    ends = np.cumsum([segment[0] for segment in stream])

    def script(scripted: ScriptedWorld) -> None:
        index = int(np.searchsorted(ends, scripted.time))
        if index < len(stream):
            _, detected, closed, pull = stream[index]
            scripted.object_detected = detected
            scripted.closed_aperture = closed
            scripted.ee_velocity_bias = np.array([pull, 0.0, 0.0])

    world.script = script
    script(world)
    compiled = CompiledSequence(TASKS[task].build(OPTIONS))
    episode = Episode(world, Robot(world.robot, FAST), RIGID, Thresholds(), targets(HANDOVER_POSE, 0.4), Trace())
    runner = EpisodeRunner(
        world, compiled, episode, Absent(), lambda _w, _t: Verdict(False), HANDOVER_POSE, RunConfig(time_budget=BUDGET)
    )
    return runner.run(), compiled


@given(st.sampled_from(list(TASKS)), st.lists(readings, min_size=1, max_size=30))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_shipped_sequences_keep_the_papers_ordering(task: str, stream: list[tuple[float, bool, float, float]]) -> None:
    result, compiled = run_on_double(task, stream)
    declared = set(compiled.states)
    assert all(entry.path in declared for entry in result.trace.timeline)
    assert result.sim_time <= BUDGET + 0.02
    assert result.outcome in (Outcome.FAILED, Outcome.TIMEOUT, Outcome.ABORTED)

    ic_on = False
    grasp_failures = 0
    closed_since_failure = True
    for entry in result.trace.events:
        if entry.event == "ic_on":
            assert not ic_on, "impedance control switched on twice"
            ic_on = True
        elif entry.event == "ic_off":
            assert ic_on, "impedance control switched off while off"
            ic_on = False
        elif entry.event in ("signal", "release", "grasp_ok", "grasp_failed"):
            assert ic_on, f"{entry.event} at {entry.t:.3f} s with impedance control off"
        elif entry.event == "move":
            assert not ic_on, f"the robot flew ({entry.detail}) with impedance control on"
        if entry.event == "grasp_failed":
            grasp_failures += 1
            closed_since_failure = False
            reopened = signalled = False
        elif not closed_since_failure:
            if entry.event == "gripper_open":
                reopened = True
            elif entry.event == "signal":
                signalled = reopened
            elif entry.event == "gripper_close":
                assert reopened, "closed again without re-opening"
                assert signalled, "closed again without signalling after re-opening"
                closed_since_failure = True
    assert result.retries <= OPTIONS.grasp_retries
    assert result.trace.event_names().count("retry") <= OPTIONS.grasp_retries
