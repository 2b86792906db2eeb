"""The saturation-aware impedance law: each behavior a share of the thrust, its wrench kept in direction.

On Astrobee's nozzles Eq. 13 asks for more than they make as soon as a person pulls, and the
allocation then produces the wrench that misses least: rigid and compliant both push at the
nozzles' most, so the stiffness no longer shows (docs/propulsion.md). This law keeps the
difference the robot can produce. A behavior has a thrust share ``s`` (0 < s <= 1): at each tick
of impedance control its command ``u`` becomes ``c u`` with

    c = min(1, s * lambda(u)),   lambda(u) = the largest factor of u the propulsion makes exactly

(``Propulsion.largest_scale``). The produced wrench keeps the law's direction (stiffness and
damping in the law's proportions, force and torque together) and is never saturated. The stiffest
behavior (share 1) holds as tightly as the thrust allows; a behavior with a tenth of its stiffness
gets a tenth of that thrust, so at any displacement it pushes back at most a tenth as hard, as it
does with unlimited thrust. While ``s u`` is within reach the law is Eq. 13 unchanged, and with
unlimited thrust (``IdealPropulsion``) always.
"""

from __future__ import annotations

from fsmcore.checks import require_positive_finite
from fsmcore.control.impedance import RIGID_STIFFNESS
from fsmcore.control.propulsion import Propulsion
from fsmcore.geometry import Vector


def share_of(linear_stiffness: float) -> float:
    """The thrust share of a behavior of this linear stiffness: its ratio to the rigid behavior's, at most 1."""
    require_positive_finite(linear_stiffness, "linear stiffness", unit="N/m")
    return min(1.0, linear_stiffness / RIGID_STIFFNESS[0])


def shared_scale(propulsion: Propulsion, force: Vector, torque: Vector, rotation: Vector, share: float) -> float:
    """``c = min(1, share * lambda)``: the factor of the commanded world-frame wrench the law applies.

    Called by ``Robot.tick`` at every tick of impedance control with a thrust share, before ``produce``.
    """
    return min(1.0, share * propulsion.largest_scale(force, torque, rotation, up_to=1.0 / share))
