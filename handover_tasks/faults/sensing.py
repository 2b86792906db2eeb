"""Faults of the robot's sensing: noise and bias on what the sequence's guards read.

The guards read the gripper's aperture, the palm's range sensor and the
end-effector's velocity; the estimated pull (``fsmcore.machine.primitives.estimated_pull``)
is the change of that velocity over a tick, so velocity noise of ``sigma`` m/s
is pull noise of about ``m sqrt(2) sigma / dt`` N (10 N for 0.01 m/s on Astrobee
at 62.5 Hz). ``pull-bias`` corrupts the pull alone: the estimate subtracts the
thrust the robot believes it applied, so an error of that belief is an error
of the pull and of nothing else. The physics, the trace and the success
criterion see the truth.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from typing_extensions import override

from fsmcore.engine.interfaces import FreeFlyer, Gripper
from fsmcore.geometry import Twist
from handover_tasks.faults.catalog import Param, fault
from handover_tasks.faults.hooks import (
    Clock,
    GripperWrapper,
    Injection,
    PerTick,
    PlantWrapper,
    PullError,
    WrapGripper,
    WrapPlant,
)


class _NoisyAperture(GripperWrapper):
    def __init__(
        self, inner: Gripper, clock: Clock, bias: float, sigma: float, nan_rate: float, rng: np.random.Generator
    ) -> None:
        super().__init__(inner, clock)
        self.error = PerTick(clock, lambda: np.nan if rng.random() < nan_rate else bias + sigma * rng.standard_normal())

    @override
    def aperture(self) -> float:
        return self.inner.aperture() + float(self.error())


@fault(
    "aperture-noise",
    "the gripper's aperture reads BIAS off, with Gaussian noise of SIGMA (fractions of full opening)",
    "grasp checks may fail and be retried; a retry limit ends the transfer; no release on a grip that is not there",
    Param("sigma", 0.03, 0.0, 0.3, "noise, fraction of full opening"),
    Param("bias", 0.0, -0.3, 0.3, "bias, fraction of full opening"),
)
def _aperture(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return WrapGripper(lambda gripper, clock: _NoisyAperture(gripper, clock, values["bias"], values["sigma"], 0.0, rng))


@fault(
    "aperture-nan",
    "the gripper's aperture reads NaN with probability RATE per reading",
    "a non-finite reading is missing: the last finite one holds for 0.05 s, then no guard decides on it;"
    " the handover goes on, and a sensor that reads nothing for 1 s aborts the episode where it is",
    Param("rate", 0.1, 0.0, 1.0, "probability that a reading is NaN"),
)
def _aperture_nan(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return WrapGripper(lambda gripper, clock: _NoisyAperture(gripper, clock, 0.0, 0.0, values["rate"], rng))


class _NoisyPalm(GripperWrapper):
    def __init__(self, inner: Gripper, clock: Clock, miss: float, ghost: float, rng: np.random.Generator) -> None:
        super().__init__(inner, clock)
        self.miss, self.ghost = miss, ghost
        self.chance = PerTick(clock, rng.random)

    @override
    def object_detected(self) -> bool:
        seen = self.inner.object_detected()
        return seen != bool(self.chance() < (self.miss if seen else self.ghost))


@fault(
    "palm-sensor-noise",
    "the palm's range sensor misses an object there with probability MISS and sees one not there with GHOST",
    "placement needs the object seen for a dwell without a break: misses delay it, ghosts alone do not trigger it",
    Param("miss", 0.2, 0.0, 1.0, "probability of not seeing the object between the fingers"),
    Param("ghost", 0.02, 0.0, 1.0, "probability of seeing an object that is not there"),
)
def _palm(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return WrapGripper(lambda gripper, clock: _NoisyPalm(gripper, clock, values["miss"], values["ghost"], rng))


class _NoisyVelocity(PlantWrapper):
    def __init__(self, inner: FreeFlyer, clock: Clock, bias: float, sigma: float, rng: np.random.Generator) -> None:
        super().__init__(inner, clock)
        direction = rng.standard_normal(3)
        offset = bias * direction / np.linalg.norm(direction)
        self.error = PerTick(clock, lambda: offset + sigma * rng.standard_normal(3))

    @override
    def ee_twist(self) -> Twist:
        true = self.inner.ee_twist()
        return Twist(true.linear + self.error(), true.angular)


@fault(
    "velocity-noise",
    "the end-effector's sensed velocity has Gaussian noise SIGMA m/s per axis and a bias BIAS m/s (random direction);"
    " the estimated pull, its change over a tick, gets the noise too",
    "the speed rule (alpha) may release early on noise, the pull rule needs a pull lasting its dwell;"
    " arrival checks may take longer",
    Param("sigma", 0.005, 0.0, 0.1, "noise per axis, m/s"),
    Param("bias", 0.0, 0.0, 0.1, "bias, m/s, in a direction drawn once"),
)
def _velocity(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return WrapPlant(lambda plant, clock: _NoisyVelocity(plant, clock, values["bias"], values["sigma"], rng))


class _PullBias(Injection):
    """The robot believes it applied BIAS N (and noise) less thrust along its gripper's axis than it did."""

    def __init__(self, bias: float, sigma: float, rng: np.random.Generator) -> None:
        self.bias, self.sigma, self.rng = bias, sigma, rng

    @override
    def pull_error(self, error: PullError, clock: Clock) -> PullError:
        reading = PerTick(clock, lambda: self.bias + self.sigma * float(self.rng.standard_normal()))
        return lambda: error() + reading()


@fault(
    "pull-bias",
    "the robot's estimated pull reads BIAS N off, with Gaussian noise of SIGMA N (an error of the thrust it believes"
    " it applied); its sensed velocity, the physics and the trace are true",
    "the speed rule does not read the pull and is not fooled; the pull rule releases on a bias above its force"
    " only where the speed rule would (gripping, faster than alpha); a negative bias that hides the pull keeps"
    " the gripper shut: the person tears the object out (forced_extraction) or the wait ends as a timeout;"
    " noise that breaks its dwell delays a release",
    Param("bias", 1.0, -20.0, 20.0, "bias, N, positive: away from the robot"),
    Param("sigma", 1.0, 0.0, 20.0, "noise, N"),
)
def _pull(values: Mapping[str, float], rng: np.random.Generator) -> Injection:
    return _PullBias(values["bias"], values["sigma"], rng)
