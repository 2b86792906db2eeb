"""The channels of a run's log, in Foxglove's well-known schemas, and what each tick publishes on them.

``/tf`` (``foxglove.FrameTransforms``): the robot's body, the gripper, the
object and the hand as children of ``world``. ``/scene``
(``foxglove.SceneUpdate``): their shapes, the gripper's fingers at their
aperture, the hand shaded by its closure, and the flashlight lit by the signal.
``/trace`` (JSON schema): every trace column of the tick, plottable in Foxglove
and PlotJuggler. ``/state`` (JSON schema): each state entered. ``/events``
(``foxglove.Log``): each event. Log times are simulated time (ns).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import foxglove
from foxglove.channels import FrameTransformsChannel, LogChannel, SceneUpdateChannel
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    Log,
    LogLevel,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    Timestamp,
    Vector3,
)
from foxglove.messages import Pose as FoxglovePose

from fsmcore.engine.scene import GRASP_SITE_DEPTH, SceneSpec
from fsmcore.episode.trace import COLUMNS
from fsmcore.geometry import Pose
from fsmcore.machine.events import Event, EventEntry, EventLog, TimelineEntry
from handover_tasks.logs.snapshot import Snapshot

TOPICS = ("/tf", "/scene", "/trace", "/state", "/events")
WORLD = "world"
TRACE_SCHEMA = {
    "title": "space_handover.Trace",
    "type": "object",
    "properties": {name: {"type": ["number", "null"]} for name in COLUMNS},
}
STATE_SCHEMA = {
    "title": "space_handover.State",
    "type": "object",
    "properties": {
        "t": {"type": "number"},
        "path": {"type": "string"},
        "phase": {"type": "string"},
        "state": {"type": "string"},
    },
}
_LEVELS = {Event.ABORT.value: LogLevel.Error, Event.TIMEOUT.value: LogLevel.Warning}


def nanoseconds(t: float) -> int:
    """Simulated seconds as a log time."""
    return round(t * 1e9)


def _stamp(t: float) -> Timestamp:
    whole = int(t)
    return Timestamp(whole, round((t - whole) * 1e9))


def _vector(values: Iterable[float]) -> Vector3:
    x, y, z = values
    return Vector3(x=float(x), y=float(y), z=float(z))


def _rotation(pose: Pose) -> Quaternion:
    w, x, y, z = (float(value) for value in pose.quaternion)
    return Quaternion(x=x, y=y, z=z, w=w)


_FACING_X = Quaternion(x=0.0, y=0.7071067811865476, z=0.0, w=0.7071067811865476)
"""Turns a cylinder's axis (its local z) onto x: the flashlight looks ahead of the robot."""


def _at(offset: Iterable[float] = (0.0, 0.0, 0.0), orientation: Quaternion | None = None) -> FoxglovePose:
    turned = orientation or Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
    return FoxglovePose(position=_vector(offset), orientation=turned)


def _box(size: Iterable[float], colour: Color, offset: Iterable[float] = (0.0, 0.0, 0.0)) -> CubePrimitive:
    return CubePrimitive(pose=_at(offset), size=_vector(size), color=colour)


class Channels:
    """The log's channels in one Foxglove context (whose sinks, a file or a server, receive them).

    Made before any sink, so that a client connecting to the live server is told of every channel at once.

    Args:
        context: the Foxglove context the channels belong to.
    """

    def __init__(self, context: foxglove.Context) -> None:
        self.tf = FrameTransformsChannel("/tf", context=context)
        self.scene = SceneUpdateChannel("/scene", context=context)
        self.trace = foxglove.Channel("/trace", schema=TRACE_SCHEMA, context=context)
        self.state = foxglove.Channel("/state", schema=STATE_SCHEMA, context=context)
        self.events = LogChannel("/events", context=context)
        self.spec = SceneSpec()
        self.log = EventLog()
        self._states = 0
        self._events = 0

    def follow(self, log: EventLog, spec: SceneSpec) -> None:
        """Publish the states and events of ``log`` with the ticks, and draw the shapes of ``spec``.

        Called once, before the first tick is published (a live episode's log and scene exist only then).
        """
        self.log, self.spec = log, spec
        self._states = self._events = 0

    def publish_log(self, until: float = math.inf) -> None:
        """The states entered and events emitted up to ``until`` (s) not published yet."""
        timeline, events = self.log.timeline, self.log.events
        while self._states < len(timeline) and timeline[self._states].t <= until:
            self._publish_state(timeline[self._states])
            self._states += 1
        while self._events < len(events) and events[self._events].t <= until:
            self._publish_event(events[self._events])
            self._events += 1

    def publish_tick(self, snapshot: Snapshot) -> None:
        """The states and events up to this tick, then its frames, shapes and signals."""
        t = snapshot.t
        self.publish_log(t)
        stamp = _stamp(t)
        transforms = [
            FrameTransform(
                timestamp=stamp,
                parent_frame_id=WORLD,
                child_frame_id=name,
                translation=_vector(pose.position),
                rotation=_rotation(pose),
            )
            for name, pose in snapshot.frames.items()
        ]
        self.tf.log(FrameTransforms(transforms=transforms), log_time=nanoseconds(t))
        self.scene.log(SceneUpdate(entities=self._entities(snapshot, stamp)), log_time=nanoseconds(t))
        self.trace.log({name: snapshot.signals.get(name) for name in COLUMNS}, log_time=nanoseconds(t))

    def _publish_state(self, entry: TimelineEntry) -> None:
        self.state.log(entry.as_dict(), log_time=nanoseconds(entry.t))

    def _publish_event(self, entry: EventEntry) -> None:
        message = entry.event + (f": {entry.detail}" if entry.detail else "")
        log = Log(
            timestamp=_stamp(entry.t), level=_LEVELS.get(entry.event, LogLevel.Info), message=message, name="episode"
        )
        self.events.log(log, log_time=nanoseconds(entry.t))

    def _entities(self, snapshot: Snapshot, stamp: Timestamp) -> list[SceneEntity]:
        spec = self.spec
        robot, gripper = spec.robot, spec.robot.gripper
        grey, metal = Color(r=0.75, g=0.75, b=0.78, a=0.9), Color(r=0.35, g=0.35, b=0.4, a=1.0)
        lit = snapshot.value("signal")
        light = Color(r=1.0, g=0.85, b=0.1, a=1.0) if lit > 0.0 else Color(r=0.25, g=0.25, b=0.2, a=1.0)
        # The gripper frame is the grasp site, GRASP_SITE_DEPTH ahead of the palm, between the fingers.
        spread = (gripper.closed_gap + gripper.finger_thickness) / 2 + gripper.finger_travel * snapshot.value(
            "gripper_aperture"
        )
        finger_x = gripper.finger_length / 2 - GRASP_SITE_DEPTH
        closure = snapshot.value("hand_closure")
        skin = Color(r=0.95, g=0.75 - 0.3 * closure, b=0.6 - 0.3 * closure, a=1.0)
        palm = [2 * half for half in gripper.palm_half_size]
        finger = (gripper.finger_length, gripper.finger_thickness, gripper.finger_height)
        face = -1.0 if robot.perching is not None else 1.0  # the flashlight is on the face the arm works from
        entities = {
            "robot": (
                [_box((robot.base_size,) * 3, grey)],
                [
                    CylinderPrimitive(
                        pose=_at((face * (robot.base_size / 2 + 0.005), 0.0, 0.06), _FACING_X),
                        size=_vector((0.03, 0.03, 0.01)),
                        color=light,
                    )
                ],
            ),
            "gripper": (
                [
                    _box(palm, metal, (-GRASP_SITE_DEPTH - gripper.palm_half_size[0], 0.0, 0.0)),
                    *(_box(finger, metal, (finger_x, side * spread, 0.0)) for side in (1, -1)),
                ],
                [],
            ),
            "object": ([_box([2 * half for half in spec.object.half_size], Color(r=0.2, g=0.6, b=0.9, a=1.0))], []),
            "hand": ([_box([2 * half for half in spec.hand.palm_half_size], skin)], []),
        }
        return [
            SceneEntity(timestamp=stamp, frame_id=name, id=name, cubes=cubes, cylinders=cylinders)
            for name, (cubes, cylinders) in entities.items()
            if name in snapshot.frames
        ]
