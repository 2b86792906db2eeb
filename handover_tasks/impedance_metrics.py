"""How well a recorded push follows the impedance model: the numbers of ``validation.json``.

Per behavior and per axis of ``x = [p_e, phi_e]``:

* ``nrmse``: RMS of ``x_tilde' - x_tilde`` over the whole record; on the forced
  axis divided by the RMS of ``x_tilde`` (so 0.05 is 5 %), on the others
  absolute (m or rad), since there ``x_tilde`` itself is near zero;
* ``steady_displacement``: ``x - x_d`` when the force stops, and
  ``expected_displacement``, ``k_D^-1 f_ext`` (``f / k_D`` on the forced axis);
* ``peak``: the largest ``|x_tilde|``; ``coupling``: that peak over the forced
  axis' peak (m/m, or rad/m on the angles when the push is a force);
* ``settle_s``: time after the force stops until ``|x_tilde|`` stays within
  ``SETTLE_FRACTION`` of its peak, None if it never does within the record.

``CHECKS`` are the issue's acceptance bounds, evaluated from these numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fsmcore.geometry import Vector
from handover_tasks.impedance_validation import AXES, UNITS, ValidationRecord

SETTLE_FRACTION = 0.01
"""The error has settled once it stays within this fraction of its peak."""

STILL = 1e-9
"""An axis whose error never exceeds this (m or rad) did not move: it is settled from the start."""

NRMSE_BOUND = 0.05
DISPLACEMENT_TOLERANCE = 0.02
RATIO_TOLERANCE = 0.05


def _rms(values: Vector) -> float:
    return math.sqrt(float(np.mean(values**2)))


def _last_push_sample(record: ValidationRecord) -> int:
    """Index of the last sample with the force on (found from the force, not by comparing times)."""
    return int(np.flatnonzero(np.any(record.force != 0.0, axis=1))[-1])


def _settle_time(record: ValidationRecord, axis: int, last_push: int) -> float | None:
    error = np.abs(record.error[:, axis])
    peak = float(error.max())
    if peak <= STILL:
        return 0.0
    if last_push + 1 >= len(error):
        return None  # the record ends with the push on (an unstable run stops early)
    released = record.time[last_push + 1]
    outside = np.flatnonzero(error[last_push + 1 :] > SETTLE_FRACTION * peak) + last_push + 1
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == len(error) - 1:
        return None
    return float(record.time[last + 1] - released)


@dataclass(frozen=True)
class AxisMetrics:
    """One axis of one push (see the module docstring)."""

    unit: str
    nrmse: float
    steady_displacement: float
    expected_displacement: float
    peak: float
    coupling: float
    settle_s: float | None


@dataclass(frozen=True)
class BehaviorMetrics:
    """The numbers of one push."""

    forced_axis: str
    axes: dict[str, AxisMetrics]
    nrmse_at_ticks: float
    """The forced axis' nrmse on the samples where the law was just evaluated (no hold error)."""

    @property
    def forced(self) -> AxisMetrics:
        """The forced axis' numbers."""
        return self.axes[self.forced_axis]

    def checks(self) -> dict[str, bool]:
        """The acceptance bounds of one behavior."""
        forced = self.forced
        return {
            "nrmse_within_0.05": forced.nrmse <= NRMSE_BOUND,
            "steady_displacement_within_2_percent": abs(forced.steady_displacement - forced.expected_displacement)
            <= DISPLACEMENT_TOLERANCE * abs(forced.expected_displacement),
            "returns_within_1_percent_of_peak": forced.settle_s is not None,
        }


def behavior_metrics(record: ValidationRecord) -> BehaviorMetrics:
    """Every axis' numbers for one recorded push."""
    forced = record.setup.axis_index
    difference = record.predicted - record.error
    last_push = _last_push_sample(record)
    steady = -record.error[last_push]
    expected = np.linalg.solve(record.gains.stiffness, record.force[last_push])
    peaks = np.abs(record.error).max(axis=0)
    axes = {}
    for index, (name, unit) in enumerate(zip(AXES, UNITS, strict=True)):
        rms = _rms(difference[:, index])
        axes[name] = AxisMetrics(
            unit=unit,
            nrmse=rms / _rms(record.error[:, index]) if index == forced else rms,
            steady_displacement=float(steady[index]),
            expected_displacement=float(expected[index]),
            peak=float(peaks[index]),
            coupling=float(peaks[index] / peaks[forced]) if peaks[forced] > 0.0 else 0.0,
            settle_s=_settle_time(record, index, last_push),
        )
    ticks = record.at_ticks
    at_ticks = _rms(difference[ticks, forced]) / _rms(record.error[ticks, forced])
    return BehaviorMetrics(AXES[forced], axes, at_ticks)


def stiffness_ratio(rigid: BehaviorMetrics, compliant: BehaviorMetrics) -> dict[str, float | bool]:
    """Rigid over compliant steady displacement on the forced axis, against the ratio their stiffnesses give."""
    measured = rigid.forced.steady_displacement / compliant.forced.steady_displacement
    expected = rigid.forced.expected_displacement / compliant.forced.expected_displacement
    return {
        "measured": measured,
        "expected": expected,
        "relative_difference": measured / expected - 1.0,
        "within_5_percent": abs(measured / expected - 1.0) <= RATIO_TOLERANCE,
    }
