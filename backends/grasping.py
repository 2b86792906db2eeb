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

    def update(self, both_pads_touch: bool, squeezing: bool, load: float) -> bool:
        """Return whether the constraint should be engaged from now on.

        Args:
            both_pads_touch: both pads are in contact with the object.
            squeezing: the grasper is commanded to close (any closure above zero).
            load: force the engaged constraint carries now (N); ignored when disengaged.
        """
        if self.engaged:
            if load > self.capacity:
                self.engaged = False
                self.slipped = True
            elif not (both_pads_touch and squeezing):
                self.engaged = False
        elif both_pads_touch and squeezing and not self.slipped:
            self.engaged = True
        if not both_pads_touch:
            self.slipped = False
        return self.engaged
