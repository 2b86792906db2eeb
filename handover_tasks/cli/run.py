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

from fsmcore.checks import require_one_of
from fsmcore.control.propulsion import PROPULSIONS
from fsmcore.engine.interfaces import LatchChange
from fsmcore.engine.registry import registered_backends
from fsmcore.engine.scene import SceneSpec
from fsmcore.episode.monitors import HandForceLimit, invariants
from fsmcore.episode.runner import EpisodeResult
from fsmcore.episode.trace import Trace
from fsmcore.machine.context import Thresholds
from fsmcore.machine.declaration import SEPARATOR
from fsmcore.machine.diagrams import GraphvizNotInstalledError, LiveDiagram
from handover_tasks.arms import ARMS, IMPEDANCE_LAWS
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.cli import foxglove_options, viewing
from handover_tasks.cli.common import (
    EXIT_NOT_SUCCESS,
    EXIT_SUCCESS,
    InputError,
    fraction,
    listed,
    name_text,
    nonnegative_int,
    number_in,
    output_file,
    output_folder,
    whole_in,
)
from handover_tasks.interrupt import EXIT_INTERRUPTED, Interruption
from handover_tasks.objects import DEFAULT_OBJECT, OBJECTS
from handover_tasks.outputs import RunFolderWriter, check_file
from handover_tasks.participants import make_hand_source
from handover_tasks.run_settings import RunSettings
from handover_tasks.sequence_files import load
from handover_tasks.sequences import ReleaseRule, SequenceOptions
from handover_tasks.session import HandoverRun, run_handover, write_outputs
from handover_tasks.tasks import TASKS

DEFAULT_TASK = HandoverRun.task
DETAILED = frozenset({"move", "timeout", "abort", *LatchChange})
"""Events the timeline prints with their detail (where to, after how long, why, whose grip)."""
DEFAULT_BEHAVIOR = HandoverRun.behavior


STIFFNESS = number_in(0.0, 1e6)
"""Each of ``--stiffness``'s two gains: above zero, at most 1e6 (N/m or N m/rad)."""


def stiffness_pair(text: str) -> tuple[float, float]:
    """``LINEAR,ANGULAR`` stiffness (N/m, N m/rad), both positive."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"must be LINEAR,ANGULAR (e.g. 200,20), got {text!r}")
    linear, angular = (STIFFNESS(part) for part in parts)
    return linear, angular


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover run``."""
    parser = subparsers.add_parser(
        "run", help="run one handover and print its timeline", description=__doc__.splitlines()[0]
    )
    defaults = Thresholds()
    parser.add_argument("--task", help=f"{listed(TASKS, DEFAULT_TASK)}; with --sequence, overrides its task")
    parser.add_argument("--sequence", type=Path, metavar="FILE", help="run this sequence file (docs/declaring.md)")
    parser.add_argument(
        "--live-diagram", type=output_file, metavar="FILE", help="redraw the state diagram here (.mmd .dot .svg .png)"
    )
    parser.add_argument("--backend", default="mujoco", help="physics backend (default mujoco); see 'handover list'")
    parser.add_argument("--behavior", default=DEFAULT_BEHAVIOR, help=listed(BEHAVIORS, DEFAULT_BEHAVIOR))
    parser.add_argument(
        "--participant",
        type=name_text,
        help="scripted person (default: the task's; see 'handover list'), replay:FILE or leap[:URL] (live tracker)",
    )
    parser.add_argument("--tracker-calibration", type=Path, help="JSON calibration of a live tracker (docs/person.md)")
    parser.add_argument("--seed", type=nonnegative_int, default=0, help="draws the participant (default 0)")
    parser.add_argument(
        "--out", type=output_folder, help="output folder (default runs/TASK-BEHAVIOR-PARTICIPANT-seedN)"
    )
    parser.add_argument(
        "--alpha",
        type=number_in(0.0, 1000.0, "m/s"),
        help=f"release speed threshold, m/s (default {defaults.alpha})",
    )
    parser.add_argument("--beta", type=fraction, help=f"grasp aperture threshold, 0..1 (default {defaults.beta})")
    parser.add_argument("--stiffness", type=stiffness_pair, help="override k_D: LINEAR,ANGULAR (N/m, N m/rad)")
    parser.add_argument("--damping-ratio", type=number_in(0.0, 100.0), help="override the damping ratio (default 1)")
    parser.add_argument(
        "--wait-timeout",
        type=number_in(0.0, 3600.0, "s"),
        help="seconds the robot waits for the person (default 20; shipped tasks only)",
    )
    parser.add_argument(
        "--retries", type=whole_in(0, 1000), help="failed grasp checks retried (default 3; shipped tasks only)"
    )
    parser.add_argument(
        "--release-rule",
        default=SequenceOptions().release_rule.value,
        help="when the giving robot lets go: speed (the paper's, default) or pull (speed and a sensed pull)",
    )
    parser.add_argument(
        "--propulsion", default="ideal", help="ideal (default: the paper's, unlimited) or astrobee (its nozzles)"
    )
    parser.add_argument("--arm", default=HandoverRun.arm, help=listed(ARMS, HandoverRun.arm) + " (docs/arm.md)")
    parser.add_argument(
        "--impedance", default=HandoverRun.impedance_law, help=listed(IMPEDANCE_LAWS, HandoverRun.impedance_law)
    )
    parser.add_argument("--object", default=DEFAULT_OBJECT, help=listed(OBJECTS, DEFAULT_OBJECT))
    parser.add_argument(
        "--saturation-aware",
        action="store_true",
        help="scale the impedance wrench into the behavior's share of the thrust, direction kept (docs/propulsion.md)",
    )
    viewing.add_arguments(parser)
    foxglove_options.add_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="print only the outcome line")
    parser.set_defaults(handler=handle)


def run_choices(arguments: argparse.Namespace) -> HandoverRun:
    """The run ``handover run``'s parsed ``arguments`` choose, every name checked (``handover sweep`` reuses it).

    Raises:
        InputError: for an unknown name or options that do not go together.
        SequenceError: for a ``--sequence`` file that does not load.
    """
    loaded = (
        load(arguments.sequence, arguments.task and require_one_of("task", arguments.task, TASKS))
        if arguments.sequence
        else None
    )
    task = require_one_of("task", (loaded.task if loaded else arguments.task) or DEFAULT_TASK, TASKS)
    backend = require_one_of("backend", arguments.backend, registered_backends())
    behavior = require_one_of("behavior", arguments.behavior, BEHAVIORS)
    release_rule = ReleaseRule(
        require_one_of("release rule", arguments.release_rule, [rule.value for rule in ReleaseRule])
    )
    if loaded and (arguments.wait_timeout is not None or arguments.retries is not None):
        raise InputError("--wait-timeout and --retries apply to the shipped tasks; a sequence file declares its own")
    given = {name: getattr(arguments, name) for name in ("alpha", "beta") if getattr(arguments, name) is not None}
    defaults = SequenceOptions()
    settings = loaded.settings if loaded else RunSettings()
    return HandoverRun(
        task=task,
        backend=backend,
        behavior=behavior,
        participant=arguments.participant,
        seed=arguments.seed,
        thresholds=Thresholds(**{**settings.thresholds, **given}),
        options=SequenceOptions(
            wait_timeout=arguments.wait_timeout or defaults.wait_timeout,
            grasp_retries=defaults.grasp_retries if arguments.retries is None else arguments.retries,
            release_rule=release_rule,
        ),
        stiffness=arguments.stiffness or settings.stiffness,
        damping_ratio=arguments.damping_ratio or settings.damping_ratio,
        sequence=loaded.compiled if loaded else None,
        propulsion=require_one_of("propulsion", arguments.propulsion, PROPULSIONS),
        arm=require_one_of("arm", arguments.arm, ARMS),
        impedance_law=require_one_of("impedance law", arguments.impedance, IMPEDANCE_LAWS),
        scene=SceneSpec(object=OBJECTS[require_one_of("object", arguments.object, OBJECTS)]),
        saturation_aware=arguments.saturation_aware,
    )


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
    run = run_choices(arguments)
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
