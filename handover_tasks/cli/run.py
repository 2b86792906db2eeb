"""``handover run``: one handover, its timeline on the terminal, its summary and trace on disk."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from fsmcore.episode import Thresholds
from fsmcore.hand_source import HandSourceError
from fsmcore.registry import BackendError, registered_backends
from fsmcore.runner import EpisodeResult
from fsmcore.trace import Trace
from fsmcore.view import ViewUnavailableError
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.cli import viewing
from handover_tasks.cli.common import (
    EXIT_NOT_SUCCESS,
    EXIT_SUCCESS,
    InputError,
    fraction,
    nonnegative_int,
    one_of,
    positive_float,
)
from handover_tasks.participants import make_hand_source
from handover_tasks.sequences import ReleaseRule, SequenceOptions
from handover_tasks.session import HandoverRun, run_handover, write_outputs
from handover_tasks.tasks import TASKS


def stiffness_pair(text: str) -> tuple[float, float]:
    """``LINEAR,ANGULAR`` stiffness (N/m, N m/rad), both positive."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"must be LINEAR,ANGULAR (e.g. 200,20), got {text!r}")
    linear, angular = (positive_float(part) for part in parts)
    return linear, angular


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover run``."""
    parser = subparsers.add_parser(
        "run", help="run one handover and print its timeline", description=__doc__.splitlines()[0]
    )
    defaults = Thresholds()
    parser.add_argument(
        "--task", default="robot-to-human", help="robot-to-human (default), human-to-robot, collaborative"
    )
    parser.add_argument("--backend", default="mujoco", help="physics backend (default mujoco); see 'handover list'")
    parser.add_argument("--behavior", default="rigid", help="rigid (default) or compliant")
    parser.add_argument(
        "--participant",
        help="scripted person (default: the task's; see 'handover list'), replay:FILE or leap[:URL] (live tracker)",
    )
    parser.add_argument("--tracker-calibration", type=Path, help="JSON calibration of a live tracker (docs/person.md)")
    parser.add_argument("--seed", type=nonnegative_int, default=0, help="draws the participant (default 0)")
    parser.add_argument("--out", type=Path, help="output folder (default runs/TASK-BEHAVIOR-PARTICIPANT-seedN)")
    parser.add_argument(
        "--alpha",
        type=positive_float,
        default=defaults.alpha,
        help=f"release speed threshold, m/s (default {defaults.alpha})",
    )
    parser.add_argument(
        "--beta", type=fraction, default=defaults.beta, help=f"grasp aperture threshold, 0..1 (default {defaults.beta})"
    )
    parser.add_argument("--stiffness", type=stiffness_pair, help="override k_D: LINEAR,ANGULAR (N/m, N m/rad)")
    parser.add_argument("--damping-ratio", type=positive_float, help="override the damping ratio (default 1)")
    parser.add_argument(
        "--wait-timeout",
        type=positive_float,
        default=SequenceOptions().wait_timeout,
        help="seconds the robot waits for the person (default 20)",
    )
    parser.add_argument(
        "--retries",
        type=nonnegative_int,
        default=SequenceOptions().grasp_retries,
        help="failed grasp checks retried (default 3)",
    )
    parser.add_argument(
        "--release-rule",
        default=SequenceOptions().release_rule.value,
        help="when the giving robot lets go: speed (the paper's, default) or pull (speed and a sensed pull)",
    )
    viewing.add_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="print only the outcome line")
    parser.set_defaults(handler=handle)


def _choices(arguments: argparse.Namespace) -> HandoverRun:
    task = one_of("task", arguments.task, TASKS)
    backend = one_of("backend", arguments.backend, registered_backends())
    behavior = one_of("behavior", arguments.behavior, BEHAVIORS)
    participant = arguments.participant or TASKS[task].default_participant
    release_rule = ReleaseRule(one_of("release rule", arguments.release_rule, [rule.value for rule in ReleaseRule]))
    return HandoverRun(
        task=task,
        backend=backend,
        behavior=behavior,
        participant=participant,
        seed=arguments.seed,
        thresholds=Thresholds(alpha=arguments.alpha, beta=arguments.beta),
        options=SequenceOptions(
            wait_timeout=arguments.wait_timeout, grasp_retries=arguments.retries, release_rule=release_rule
        ),
        stiffness=arguments.stiffness,
        damping_ratio=arguments.damping_ratio,
    )


def format_timeline(trace: Trace) -> list[str]:
    """One line per state entered: time, phase, state and the events that happened in it."""
    lines = [f"{'t (s)':>9}  {'phase':<22} {'state':<20} events"]
    entries = trace.timeline
    for index, entry in enumerate(entries):
        end = entries[index + 1].t if index + 1 < len(entries) else float("inf")
        events = [
            f"{event.event}({event.detail})"
            if event.event in ("move", "timeout", "abort") and event.detail
            else event.event
            for event in trace.events
            if entry.t <= event.t < end
        ]
        lines.append(f"{entry.t:9.3f}  {entry.phase or '-':<22} {entry.state:<20} {' '.join(events)}")
    return lines


def format_outcome(result: EpisodeResult) -> str:
    """The outcome line, with simulated and wall time."""
    factor = result.sim_time / result.wall_time if result.wall_time > 0 else float("inf")
    return (
        f"outcome: {result.outcome.value} ({result.reason}) after {result.sim_time:.2f} s simulated "
        f"in {result.wall_time:.2f} s ({factor:.0f}x real time)"
    )


def handle(arguments: argparse.Namespace) -> int:
    """Run the handover; exit 0 on success, 1 otherwise."""
    try:
        run = _choices(arguments)
        source = make_hand_source(run.participant_name, arguments.tracker_calibration)
    except ValueError as error:
        raise InputError(str(error)) from None
    label = run.participant_name.partition(":")[0]
    out = arguments.out or Path("runs") / f"{run.task}-{run.behavior}-{label}-seed{run.seed}"
    try:
        with contextlib.ExitStack() as stack:
            result = run_handover(run, source, viewing.observers(arguments, stack))
    except (BackendError, HandSourceError, ViewUnavailableError) as error:
        raise InputError(str(error)) from None
    if not arguments.quiet:
        print(f"{run.task} · {run.backend} · {run.behavior} · {run.participant_name} · seed {run.seed}")
        print("\n".join(format_timeline(result.trace)))
    print(format_outcome(result))
    paths = write_outputs(run, result, out)
    if not arguments.quiet:
        video = [arguments.video] if arguments.video is not None else []
        print("wrote " + ", ".join(str(path) for path in [*paths, *video]))
    return EXIT_SUCCESS if result.success else EXIT_NOT_SUCCESS
