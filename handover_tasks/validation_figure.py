"""The figure of the impedance validation, laid out like the paper's Fig. 2.

One column per behavior (rigid on the left, compliant on the right, as in the
paper), one row per axis of ``x = [p_e, phi_e]``: the simulated error
``x_tilde`` and the error ``x_tilde'`` that Eq. 17 predicts, over the time of
the push (shaded). The forced axis also shows, on its right-hand scale, the
external force and the thrust the robot answers with. Drawn with matplotlib's
object API on its Agg canvas: no display and no global state.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from handover_tasks.impedance_metrics import BehaviorMetrics
from handover_tasks.impedance_validation import AXES, ValidationRecord

_SCALES = (1e3,) * 3 + (180.0 / math.pi,) * 3
_UNITS = ("mm",) * 3 + ("deg",) * 3
_FLOORS = (0.5,) * 3 + (0.05,) * 3
"""Smallest half-height of a row (mm, deg), so that an axis that does not move reads as flat."""

_METRES_BEYOND = 2.0
"""A position row whose error exceeds this (m) is drawn in metres."""


def _scale(record: ValidationRecord, index: int) -> tuple[float, str]:
    if index < 3 and np.abs(record.error[:, index]).max() > _METRES_BEYOND:
        return 1.0, "m"
    return _SCALES[index], _UNITS[index]


def _draw_axis(axes: Axes, record: ValidationRecord, index: int, floor: float) -> None:
    scale, unit = _scale(record, index)
    error = record.error[:, index] * scale
    predicted = record.predicted[:, index] * scale
    axes.axvspan(record.push_start, record.push_end, color="0.93", zorder=0)
    axes.plot(record.time, error, color="C0", linewidth=1.6, label=r"$\tilde{x}$ simulated")
    axes.plot(
        record.time, predicted, color="C1", linewidth=1.1, linestyle="--", label=r"$\tilde{x}'$ predicted, Eq. 17"
    )
    extent = max(float(np.abs(error).max()), float(np.abs(predicted).max()))
    half = max(1.1 * extent, floor)
    axes.set_ylim(-half, half)
    axes.set_ylabel(f"{AXES[index]} ({unit})")
    axes.grid(True, linewidth=0.3)


def _draw_force(axes: Axes, record: ValidationRecord, index: int) -> None:
    twin = axes.twinx()
    unit = "N" if index < 3 else "N m"
    twin.plot(record.time, record.force[:, index], color="0.35", linewidth=1.0, label=r"$f_{ext}$")
    twin.plot(record.time, record.wrench[:, index], color="C2", linewidth=0.9, linestyle=":", label="thrust")
    limit = 1.2 * max(float(np.abs(record.force[:, index]).max()), float(np.abs(record.wrench[:, index]).max()))
    twin.set_ylim(-limit, limit)
    twin.set_ylabel(f"force ({unit})", color="0.35")
    twin.legend(loc="lower right", fontsize=7, frameon=False)


def _column_title(record: ValidationRecord, metrics: BehaviorMetrics) -> str:
    stiffness = np.diag(record.gains.stiffness)
    forced = metrics.forced
    scale, unit = _scale(record, record.setup.axis_index)
    digits = 3 if unit == "m" else 2
    return (
        f"{record.setup.behavior.name}: k_D = {stiffness[0]:g} N/m, {stiffness[3]:g} N m/rad\n"
        f"nrmse {forced.nrmse:.4f} · displacement {forced.steady_displacement * scale:.{digits}f} {unit} "
        f"(f / k_D = {forced.expected_displacement * scale:.{digits}f} {unit})"
    )


def validation_figure(records: Sequence[ValidationRecord], metrics: Sequence[BehaviorMetrics], title: str) -> Figure:
    """Six rows (axes) by one column per behavior, as in Fig. 2."""
    figure = Figure(figsize=(6.2 * len(records), 13.0), layout="constrained")
    grid = figure.subplots(len(AXES), len(records), sharex=True, squeeze=False)
    for column, (record, behavior) in enumerate(zip(records, metrics, strict=True)):
        forced = record.setup.axis_index
        for index in range(len(AXES)):
            axes = grid[index][column]
            _draw_axis(axes, record, index, _FLOORS[index])
            if index == forced:
                _draw_force(axes, record, index)
        grid[0][column].set_title(_column_title(record, behavior), fontsize=10)
        grid[0][column].legend(loc="upper right", fontsize=8, frameon=False)
        grid[-1][column].set_xlabel("time (s)")
    figure.suptitle(title, fontsize=12)
    return figure


def save_validation_figure(
    records: Sequence[ValidationRecord], metrics: Sequence[BehaviorMetrics], title: str, path: Path
) -> Path:
    """Draw the figure and write it as PNG."""
    validation_figure(records, metrics, title).savefig(path, dpi=100)
    return path
