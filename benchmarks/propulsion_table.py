"""Rigid and compliant under the ideal and under Astrobee's propulsion: the table of docs/propulsion.md.

For each task, propulsion, law (``eq13``: Eq. 13 as it is; ``aware``: the
saturation-aware law, ``--saturation-aware``) and behavior (default participant,
seed 0) it runs one handover and prints:

* ``peak_ee_mm``: the largest end-effector displacement from the impedance
  set-point while impedance control is on (the norm of ``ic_error``'s position);
* ``transfer_s``: from the robot's last signal to the end of the transfer it announces: its
  ``release`` when it gives (robot-to-human, and the giving back of collaborative), its
  ``grasp_ok`` when it takes (human-to-robot);
* ``hand_n``: the largest force on the person's hand;
* ``sat_all`` / ``sat_ic``: the share of ticks the propulsion saturated, in the
  whole episode and while impedance control is on;
* ``ic_thrust_n``: the largest produced force while impedance control is on (how hard the robot
  pushes back on the person);
* ``peak_thrust_n``: the largest produced force;
* ``outcome``;

and, for Astrobee's propulsion, the cost of its allocation per call (median,
mean, 90th percentile, in microseconds of the thread's CPU time: on a shared
machine wall time also counts the time the process waits for a core).

Usage: ``python benchmarks/propulsion_table.py [--backend NAME] [--tasks TASK,...]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from fsmcore.control.propulsion import AstrobeePropulsion
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.summary import episode_summary
from fsmcore.episode.trace import COLUMNS
from fsmcore.geometry import Vector
from handover_tasks.session import HandoverRun, run_handover
from handover_tasks.tasks import TASKS

LAWS = (("ideal", False), ("astrobee", False), ("astrobee", True))
"""Propulsion and whether the saturation-aware law is on (under ideal it never scales, so it is left out)."""
BEHAVIORS = ("rigid", "compliant")


@contextmanager
def allocation_clock() -> Iterator[list[float]]:
    """Record the CPU time of every ``AstrobeePropulsion.allocate`` call while the block runs."""
    calls: list[float] = []
    original = AstrobeePropulsion.allocate

    def timed(self: AstrobeePropulsion, body_wrench: Vector) -> Vector:
        started = time.thread_time()
        openings = original(self, body_wrench)
        calls.append(time.thread_time() - started)
        return openings

    AstrobeePropulsion.allocate = timed  # type: ignore[method-assign]
    try:
        yield calls
    finally:
        AstrobeePropulsion.allocate = original  # type: ignore[method-assign]


TRANSFER_ENDS = ("release", "grasp_ok")
"""Events that end a transfer: the robot let go, or the robot holds the object."""


def transfer_after_signal(result: EpisodeResult) -> float | None:
    """Seconds from the last ``signal`` to the first transfer end after it (None if either is missing)."""
    signals = [entry.t for entry in result.trace.events if entry.event == "signal"]
    if not signals:
        return None
    ends = [entry.t for entry in result.trace.events if entry.event in TRANSFER_ENDS and entry.t >= signals[-1]]
    return ends[0] - signals[-1] if ends else None


def row(result: EpisodeResult) -> dict[str, object]:
    """The table's figures for one episode."""
    series = result.trace.series
    error = series[:, COLUMNS.index("ic_error_x") : COLUMNS.index("ic_error_z") + 1]
    impedance = ~np.isnan(error[:, 0])
    displacement = np.linalg.norm(error[impedance], axis=1)
    saturated = result.trace.column("saturated")
    thrust = np.linalg.norm(series[:, COLUMNS.index("thrust_fx") : COLUMNS.index("thrust_fz") + 1], axis=1)
    transfer = transfer_after_signal(result)
    summary = episode_summary(result, {})
    return {
        "peak_ee_mm": 1e3 * float(displacement.max()) if impedance.any() else float("nan"),
        "transfer_s": float("nan") if transfer is None else transfer,
        "hand_n": result.max_hand_force,
        "sat_all": float(saturated.mean()),
        "sat_ic": float(saturated[impedance].mean()) if impedance.any() else float("nan"),
        "ic_thrust_n": float(thrust[impedance].max()) if impedance.any() else float("nan"),
        "peak_thrust_n": summary["peak_thrust_n"],
        "outcome": result.outcome.value,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="mujoco", help="physics backend (default mujoco)")
    parser.add_argument("--tasks", default=",".join(TASKS), help="comma-separated (default: every task)")
    arguments = parser.parse_args()
    print(
        f"{'task':<16} {'propulsion':<10} {'law':<6} {'behavior':<10} {'peak_ee_mm':>10} {'transfer_s':>10} "
        f"{'hand_n':>7} {'sat_all':>7} {'sat_ic':>7} {'ic_thrust_n':>11} {'peak_thrust_n':>13}  outcome"
    )
    costs: list[float] = []
    for task in arguments.tasks.split(","):
        for propulsion, aware in LAWS:
            for behavior in BEHAVIORS:
                run = HandoverRun(
                    task=task,
                    behavior=behavior,
                    backend=arguments.backend,
                    propulsion=propulsion,
                    saturation_aware=aware,
                )
                with allocation_clock() as calls:
                    figures = row(run_handover(run))
                if not aware:  # the law's bisection allocates too: its calls are not the allocation's cost
                    costs.extend(calls)
                law = "aware" if aware else "eq13"
                print(
                    f"{task:<16} {propulsion:<10} {law:<6} {behavior:<10} {figures['peak_ee_mm']:>10.1f} "
                    f"{figures['transfer_s']:>10.3f} {figures['hand_n']:>7.2f} {figures['sat_all']:>7.3f} "
                    f"{figures['sat_ic']:>7.3f} {figures['ic_thrust_n']:>11.3f} {figures['peak_thrust_n']:>13.3f}  "
                    f"{figures['outcome']}"
                )
    micro = 1e6 * np.array(costs)
    print(
        f"allocation: {len(micro)} calls, median {np.median(micro):.0f} us, mean {micro.mean():.0f} us, "
        f"90th percentile {np.percentile(micro, 90):.0f} us"
    )


if __name__ == "__main__":
    main()
