"""The grasp model that every backend applies, engine-free.

A grasper (the robot's gripper or the person's hand) holds the object through a
rigid grasp constraint, engaged only while physics says it can hold: both of
its pads touch the object and its drive is squeezing. The constraint breaks as
soon as a pad loses contact (the grasper opened, or the object was pulled out)
or the load it carries exceeds what friction at the two pads can hold
(``2 * mu * grip_force``), in which case the object slips out. Contacts remain
real contacts throughout, so the fingers stop on the object and the aperture is
read from the joints.
"""

from __future__ import annotations

from dataclasses import dataclass

from backends.model import pad_graspers
from fsmcore.engine.interfaces import Holder, LatchChange, LatchEvent
from fsmcore.engine.scene import SceneSpec, partner_name


@dataclass
class GraspLatch:
    """Decides, once per control tick, whether one grasper's constraint is engaged.

    Attributes:
        capacity: the largest load the grasp holds (N).
        engaged: whether the constraint is on after the last ``update``.
        slipped: True once the load has exceeded the capacity since the last engagement.
    """

    capacity: float
    engaged: bool = False
    slipped: bool = False

    def update(self, both_pads_touch: bool, squeezing: bool, load: float) -> tuple[tuple[LatchChange, str], ...]:
        """Decide whether the constraint is engaged from now on (``engaged``); return what changed.

        Args:
            both_pads_touch: both pads are in contact with the object.
            squeezing: the grasper is commanded to close (any closure above zero).
            load: force the engaged constraint carries now (N); ignored when disengaged.

        Returns:
            The changes, in order, each with its detail: an engagement; or the end of an engaged grip
            (a slip when the load broke it, a release when the grasper stopped squeezing, else a
            break); and a break when the object leaves the pads after a slip while the grasper squeezes.
        """
        changes: list[tuple[LatchChange, str]] = []
        if self.engaged:
            if load > self.capacity:
                self.engaged = False
                self.slipped = True
                changes.append((LatchChange.SLIP, f"load {load:.1f} N above the grip's {self.capacity:.1f} N"))
            elif not squeezing:
                self.engaged = False
                changes.append((LatchChange.RELEASE, "stopped squeezing"))
            elif not both_pads_touch:
                self.engaged = False
                changes.append((LatchChange.BREAK, "a pad lost the object while squeezing"))
        elif both_pads_touch and squeezing and not self.slipped:
            self.engaged = True
            changes.append((LatchChange.ENGAGE, ""))
        if not both_pads_touch:
            if self.slipped and squeezing:
                changes.append((LatchChange.BREAK, "the object left the pads after slipping"))
            self.slipped = False
        return tuple(changes)


GRASPERS = ("robot", "human")
"""The two graspers: the robot's gripper and the person's hand."""


def _named(grasper: str, detail: str) -> str:
    """A grip change's detail; a partner robot's names the partner, as its event's grasper is ``Holder.ROBOT``."""
    if grasper in GRASPERS:
        return detail
    return f"{grasper}: {detail}" if detail else grasper


class Grasps:
    """Both graspers' latches and what the contacts say, kept by a world between steps.

    The world reports which pads touch the object after every step
    (``touching``) and the load each engaged constraint carried (``loads``);
    ``update`` then says which constraints to create and which to remove.
    """

    def __init__(self, capacities: dict[str, float], pads: dict[str, str]) -> None:
        """Latches with each grasper's friction capacity, in order; ``pads`` maps each pad's name to its grasper.

        The capacities name ``GRASPERS`` first, then any partner robots.
        """
        self.latches = {grasper: GraspLatch(capacity) for grasper, capacity in capacities.items()}
        self._pads_of = {
            grasper: frozenset(pad for pad, owner in pads.items() if owner == grasper) for grasper in self.latches
        }
        self.loads = dict.fromkeys(self.latches, 0.0)
        self._holds = dict.fromkeys(self.latches, False)
        self._holder = Holder.NONE

    @classmethod
    def of_scene(cls, spec: SceneSpec) -> Grasps:
        """The grasps of the model built from ``spec``: its pads, each grasper's friction capacity."""
        robot = spec.robot.gripper.grasp_capacity
        partners = {partner_name(index): robot for index in range(len(spec.layout.partners))}
        return cls({"robot": robot, "human": spec.hand.grasp_capacity, **partners}, pad_graspers(spec))

    def touching(self, pads: frozenset[str]) -> None:
        """Record the pads in contact with the object now."""
        self._holds = {grasper: owned <= pads for grasper, owned in self._pads_of.items()}
        robot = any(holds for grasper, holds in self._holds.items() if grasper != "human")
        human = self._holds["human"]
        if robot and human:
            self._holder = Holder.BOTH
        elif robot:
            self._holder = Holder.ROBOT
        else:
            self._holder = Holder.HUMAN if human else Holder.NONE

    def holds(self, grasper: str) -> bool:
        """Both pads of ``grasper`` touch the object."""
        return self._holds[grasper]

    def holder(self) -> Holder:
        """Who holds the object, from the contacts alone (any robot's gripper counts as ``Holder.ROBOT``)."""
        return self._holder

    def holding(self) -> frozenset[str]:
        """The graspers that hold the object, from the contacts alone."""
        return frozenset(grasper for grasper, holds in self._holds.items() if holds)

    def update(self, squeezing: dict[str, bool], t: float) -> tuple[list[str], list[str], list[LatchEvent]]:
        """Run each latch on the latest contacts and loads, at simulated time ``t``.

        Returns:
            The graspers whose constraint must be engaged now, those whose constraint must be removed,
            and the grip changes (``LatchEvent``), robot's first.
        """
        engage: list[str] = []
        release: list[str] = []
        events: list[LatchEvent] = []
        for grasper, latch in self.latches.items():
            was_engaged = latch.engaged
            changes = latch.update(self._holds[grasper], squeezing[grasper], self.loads[grasper])
            if changes:
                who = Holder.HUMAN if grasper == "human" else Holder.ROBOT
                events.extend(LatchEvent(t, change, who, _named(grasper, detail)) for change, detail in changes)
            if latch.engaged and not was_engaged:
                engage.append(grasper)
            elif was_engaged and not latch.engaged:
                release.append(grasper)
        return engage, release, events
