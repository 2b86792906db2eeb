"""The three tasks of the paper's user study: sequence, scene layout, targets and success.

The scene, in the world frame (metres): the robot starts at the origin facing
+x; the person's hand rests at ``HAND_REST`` of ``fsmcore.engine.scene``, palm
towards the robot; the handover location ``HANDOVER_POSE`` puts the gripper's
grasp centre in front of the person with the arm extended, approached from the
front. In robot-to-human the object floats at ``OBJECT_START``, where the robot
knows it is; in human-to-robot the person starts with it in hand.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fsmcore.engine.interfaces import World
from fsmcore.engine.scene import HAND_REST, OBJECT_START, Layout, ObjectSpec, facing, object_in_hand, partner_name
from fsmcore.episode.runner import Verdict
from fsmcore.episode.trace import Trace
from fsmcore.geometry import Pose
from fsmcore.machine.context import Episode, Target, Thresholds
from fsmcore.machine.declaration import Phase, SequenceSpec
from handover_tasks import sequences, success
from handover_tasks.registry import Registry

HANDOVER_POSE = Pose.of((0.95, 0.0, 0.0))
PREGRASP_STANDOFF = 0.08
"""The gripper stops this far (m) short of the grasp, then moves straight in."""


def _object_waypoints(episode: Episode) -> Sequence[Pose]:
    """Pre-grasp then grasp pose of the object's near end, read from where it is now."""
    obj = episode.world.object_pose()
    grasp = obj.compose(Pose.of((-episode.world.spec.object.grasp_offset, 0.0, 0.0)))
    standoff = grasp.compose(Pose.of((-PREGRASP_STANDOFF, 0.0, 0.0)))
    return standoff, grasp


def targets(handover: Pose, retreat: float, standoff: float | None = None) -> Mapping[str, Target]:
    """The named targets the shipped sequences fly to.

    ``standoff``: the handover is approached straight along the end-effector's x axis from this far (m)
    back, as two robots must meet (the object slides between the receiver's fingers, never sideways).
    """
    back = handover.compose(Pose.of((-retreat, 0.0, 0.0)))
    meeting = (handover,) if standoff is None else (handover.compose(Pose.of((-standoff, 0.0, 0.0))), handover)
    return {
        "object": _object_waypoints,
        "pregrasp": lambda episode: _object_waypoints(episode)[:1],
        "handover": lambda _episode: meeting,
        "retreat": lambda _episode: (back,),
    }


HAND_PARKED = Pose.of((0.4, 1.2, 0.0), facing(-0.5 * np.pi))
"""Where the person's hand waits in a task without the person: well clear of both robots' paths."""
MEETING_STANDOFF = 0.25
"""Two robots fly their last this far (m) straight in to the handover location.

The giver starts that leg up to 3 cm off its line with a heavy object swinging in its gripper; at
0.15 m Astrobee's arm carrying the cargo bag had not closed the error when the bag met the
receiver's finger (docs/robot_to_robot.md).
"""
RECEIVER_START = Pose.of((2.0, 0.0, 0.0), facing(np.pi))
"""Where the receiving robot's body starts in robot-to-robot: facing the giver across the handover location."""


@dataclass(frozen=True)
class PartnerRole:
    """A second robot's part in a task (robot-to-robot): its start, its sequence, where it meets the first.

    Attributes:
        build: makes its sequence from the open choices.
        start: its body's starting pose.
        meeting: where its end-effector meets the first robot's, from the first's handover pose and the object.
    """

    build: Callable[[sequences.SequenceOptions], SequenceSpec]
    start: Pose
    meeting: Callable[[Pose, ObjectSpec], Pose]


@dataclass(frozen=True)
class Task:
    """One handover task; its name and description are its registration's (``TASKS``).

    Attributes:
        build: makes the sequence from the open choices.
        robot_gives_first: the robot starts with the object to fetch (else the person holds it).
        judge: makes the success criterion from the handover pose and the thresholds.
        default_participant: the participant a plain ``handover run`` uses; it must fit the task.
        partner: a second robot's part (robot-to-robot): the scene gets it and the person's hand waits
            parked (``HAND_PARKED``); None in the tasks with a person.
    """

    build: Callable[[sequences.SequenceOptions], SequenceSpec]
    robot_gives_first: bool
    judge: Callable[[Pose, Thresholds], Callable[[World, Trace], Verdict]]
    default_participant: str
    partner: PartnerRole | None = None

    def drawn(self, options: sequences.SequenceOptions) -> SequenceSpec:
        """What ``handover diagram`` draws: the sequence, or with a partner both machines side by side.

        Side by side, each robot's machine is one top-level state named after the robot (``robot``,
        ``robot2``), as the timeline prefixes the partner's states; the two run at once, each from its
        own first state, so the drawing is not a sequence to run.
        """
        sequence = self.build(options)
        if self.partner is None:
            return sequence
        partner = self.partner.build(options)
        machines = (("robot", sequence), (partner_name(0), partner))
        return SequenceSpec(
            sequence.name,
            tuple(Phase(robot, machine.phases, machine.description) for robot, machine in machines),
            sequence.terminals,
            f"{sequence.description}; beside it, {partner.description}",
        )

    def layout(self, obj: ObjectSpec) -> Layout:
        """Where robot, object and hand start (and the partner robot, if the task has one)."""
        if self.partner is not None:
            return Layout(Pose(), OBJECT_START, HAND_PARKED, hand_holds_object=False, partners=(self.partner.start,))
        if self.robot_gives_first:
            return Layout(Pose(), OBJECT_START, HAND_REST, hand_holds_object=False)
        return Layout(Pose(), object_in_hand(HAND_REST, obj), HAND_REST, hand_holds_object=True)


TASKS: Registry[Task] = Registry("task")
"""Every task ``--task`` names, in the order ``handover list`` and the help show them."""

TASKS.add(
    "robot-to-human",
    "the robot fetches the floating object and hands it to the person",
    Task(
        sequences.robot_to_human, robot_gives_first=True, judge=success.robot_to_human, default_participant="receiver"
    ),
)
TASKS.add(
    "human-to-robot",
    "the person hands the object to the robot, which checks its grasp and retries",
    Task(sequences.human_to_robot, robot_gives_first=False, judge=success.human_to_robot, default_participant="giver"),
)
TASKS.add(
    "collaborative",
    "the person hands the object to the robot, and the robot hands it back",
    Task(sequences.collaborative, robot_gives_first=False, judge=success.collaborative, default_participant="partner"),
)
TASKS.add(
    "robot-to-robot",
    "one free flyer fetches the object and hands it to another, which checks its grasp and pulls it away",
    Task(
        sequences.robot_to_robot,
        robot_gives_first=True,
        judge=success.robot_to_robot,
        default_participant="absent",
        partner=PartnerRole(sequences.robot_to_robot_receiver, RECEIVER_START, success.receiver_handover),
    ),
)
