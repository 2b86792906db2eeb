"""``handover run``: one handover, its timeline on the terminal, its summary and trace on disk.

``--sequence FILE`` runs a sequence file instead of the task's own sequence,
with the scene, targets and success criterion of the file's ``task`` (or of
``--task``); the file's thresholds and impedance apply unless an option
overrides them. ``--live-diagram FILE`` redraws the state diagram, the active
state highlighted, whenever the state changes.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from fsmcore.engine.interfaces import LatchChange
from fsmcore.episode.monitors import HandForceLimit, invariants
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.trace import Trace
from fsmcore.machine.declaration import SEPARATOR
from fsmcore.machine.diagrams import GraphvizNotInstalledError, LiveDiagram
from handover_tasks import run_options
from handover_tasks.arguments import (
    InputError,
    output_file,
    output_folder,
)
from handover_tasks.cli import foxglove_options, viewing
from handover_tasks.cli.common import EXIT_NOT_SUCCESS, EXIT_SUCCESS
from handover_tasks.interrupt import EXIT_INTERRUPTED, Interruption
from handover_tasks.outputs import RunFolderWriter, check_file
from handover_tasks.participants import make_hand_source
from handover_tasks.session import HandoverRun, run_handover, write_outputs

DETAILED = frozenset({"move", "timeout", "abort", *LatchChange})
"""Events the timeline prints with their detail (where to, after how long, why, whose grip)."""


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover run``: the options that choose the run (``run_options``), then those of one run."""
    parser = subparsers.add_parser(
        "run", help="run one handover and print its timeline", description=__doc__.splitlines()[0]
    )
    run_options.add_arguments(parser)
    parser.add_argument(
        "--live-diagram", type=output_file, metavar="FILE", help="redraw the state diagram here (.mmd .dot .svg .png)"
    )
    parser.add_argument("--tracker-calibration", type=Path, help="JSON calibration of a live tracker (docs/person.md)")
    parser.add_argument(
        "--out", type=output_folder, help="output folder (default runs/TASK-BEHAVIOR-PARTICIPANT-seedN)"
    )
    viewing.add_arguments(parser)
    foxglove_options.add_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="print only the outcome line")
    parser.set_defaults(handler=handle)


def _live_diagram(run: HandoverRun, path: Path) -> LiveDiagram:
    try:
        return LiveDiagram(run.compiled, path)
    except GraphvizNotInstalledError as error:
        raise InputError(f"--live-diagram {path}: {error}") from None


def format_timeline(trace: Trace) -> list[str]:
    """One line per state entered: time, phase, state and the events that happened in it.

    With partner robots, a partner's states and events carry its name as a prefix; each line shows
    the events of its own robot until that robot enters its next state (grip changes are the first
    robot's lines').
    """
    lines = [f"{'t (s)':>9}  {'phase':<22} {'state':<20} events"]
    entries = trace.timeline
    robots = {event.event.rpartition(SEPARATOR)[0] for event in trace.events} - {""}

    def robot_of(path: str) -> str:
        first = path.partition(SEPARATOR)[0]
        return first if first in robots else ""

    for index, entry in enumerate(entries):
        robot = robot_of(entry.path)
        later = (other.t for other in entries[index + 1 :] if robot_of(other.path) == robot)
        end = next(later, float("inf"))
        events = [
            f"{event.event}({event.detail})"
            if event.event.rpartition(SEPARATOR)[2] in DETAILED and event.detail
            else event.event
            for event in trace.events
            if entry.t <= event.t < end and event.event.rpartition(SEPARATOR)[0] == robot
        ]
        lines.append(f"{entry.t:9.3f}  {entry.phase or '-':<22} {entry.state:<20} {' '.join(events)}")
    return lines


def format_outcome(result: EpisodeResult) -> str:
    """The outcome line: outcome, cause and reason, with simulated and wall time."""
    factor = result.sim_time / result.wall_time if result.wall_time > 0 else float("inf")
    return (
        f"outcome: {result.outcome.value}, cause: {result.cause.value} ({result.reason}) "
        f"after {result.sim_time:.2f} s simulated in {result.wall_time:.2f} s ({factor:.0f}x real time)"
    )


def check_outputs(arguments: argparse.Namespace, out: Path) -> RunFolderWriter:
    """Every output location of the run, checked before it starts; the run folder's writer.

    Raises:
        OutputError: naming the option whose location cannot be written.
    """
    for option in ("video", "live_diagram", "mcap"):
        path = getattr(arguments, option)
        if path is not None:
            check_file(path, "--" + option.replace("_", "-"))
    return RunFolderWriter(out)


def handle(arguments: argparse.Namespace) -> int:
    """Run the handover; exit 0 on success, 1 otherwise, 130 after SIGINT (the run ends aborted, files written)."""
    run = run_options.run_choices(arguments)
    name = run.compiled.sequence.name
    label = run.participant_name.partition(":")[0]
    out = arguments.out or Path("runs") / f"{name}-{run.behavior}-{label}-seed{run.seed}"
    with check_outputs(arguments, out) as folder, Interruption() as interruption:
        observers = [_live_diagram(run, arguments.live_diagram)] if arguments.live_diagram else []
        source = make_hand_source(run.participant_name, arguments.tracker_calibration, run.task)
        monitors = (HandForceLimit(), *invariants(run.compiled), interruption)
        with contextlib.ExitStack() as stack:
            chosen = [*observers, *viewing.observers(arguments, stack), *foxglove_options.observers(arguments, stack)]
            result = run_handover(run, source, chosen, monitors)
        if not arguments.quiet:
            print(f"{name} · {run.backend} · {run.behavior} · {run.participant_name} · seed {run.seed}")
            print("\n".join(format_timeline(result.trace)))
        print(format_outcome(result))
        paths = folder.commit(lambda staged: write_outputs(run, result, staged))
    if not arguments.quiet:
        logged = [path for path in (arguments.video, arguments.mcap) if path is not None]
        print("wrote " + ", ".join(str(path) for path in [*paths, *logged]))
    if interruption.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_SUCCESS if result.success else EXIT_NOT_SUCCESS
