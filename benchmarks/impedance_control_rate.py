"""How much the control rate's zero-order hold costs the impedance validation.

Eq. 14 assumes the law acts continuously; the robot evaluates it at the control
rate and holds the wrench in between. For each control rate, arm case and
behavior this prints the forced axis' nrmse between ``x_tilde`` and Eq. 17's
``x_tilde'`` over every physics step, the nrmse on the samples at the control
ticks only (where the applied wrench is the law's), and the steady displacement
against ``f / k_D``. The difference between the two nrmse columns is the hold's
share; what remains at the ticks is what the model leaves out (the finger
servos, the soft lock of a fixed arm).

Usage: ``python benchmarks/impedance_control_rate.py [--axis x] [--backend mujoco] [--duration 8]``.
"""

from __future__ import annotations

import argparse

from handover_tasks.behaviors import COMPLIANT, RIGID
from handover_tasks.impedance_metrics import behavior_metrics
from handover_tasks.impedance_validation import AXES, ValidationSetup, run_validation

RATES = (62.5, 125.0, 250.0, 1000.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--axis", default="x", choices=AXES)
    parser.add_argument("--backend", default="mujoco")
    parser.add_argument("--duration", type=float, default=8.0)
    arguments = parser.parse_args()
    print(f"5 N on {arguments.axis} for {arguments.duration:g} s, {arguments.backend}")
    print(f"{'case':<11} {'behavior':<10} {'rate (Hz)':>9} {'nrmse':>8} {'at ticks':>9} {'steady/(f/k_D)-1':>17}")
    for whole_body in (False, True):
        for behavior in (RIGID, COMPLIANT):
            for rate in RATES:
                setup = ValidationSetup(
                    behavior,
                    backend=arguments.backend,
                    axis=arguments.axis,
                    duration=arguments.duration,
                    whole_body=whole_body,
                    control_rate=rate,
                )
                forced = (metrics := behavior_metrics(run_validation(setup))).forced
                error = forced.steady_displacement / forced.expected_displacement - 1.0
                case = "whole-body" if whole_body else "arm fixed"
                print(
                    f"{case:<11} {behavior.name:<10} {rate:>9g} {forced.nrmse:>8.4f} "
                    f"{metrics.nrmse_at_ticks:>9.4f} {error * 100:>+16.3f}%"
                )


if __name__ == "__main__":
    main()
