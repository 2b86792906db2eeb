"""The options of ``handover run`` that choose the run, and the run they choose.

``handover run`` adds them to its parser, with the options of one interactive
run (outputs, viewers, a tracker's calibration); a sweep reads each episode
with a parser of these options alone (``handover_tasks.sweeps.options``), so
an episode is checked exactly as ``handover run`` checks its options. It lives
below ``handover_tasks.cli`` so that the sweeps need nothing of the CLI.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.checks import require_one_of
from fsmcore.control.propulsion import PROPULSIONS
from fsmcore.engine.registry import registered_backends
from fsmcore.engine.scene import SceneSpec
from fsmcore.machine.context import Thresholds
from handover_tasks.arguments import InputError, fraction, listed, name_text, nonnegative_int, number_in, whole_in
from handover_tasks.arms import ARMS, IMPEDANCE_LAWS
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.faults import FaultError, parse_fault
from handover_tasks.objects import DEFAULT_OBJECT, OBJECTS
from handover_tasks.run_settings import RunSettings
from handover_tasks.sequence_files import load
from handover_tasks.sequences import ReleaseRule, SequenceOptions
from handover_tasks.session import HandoverRun
from handover_tasks.tasks import TASKS

DEFAULT_TASK = HandoverRun.task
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


def fault_text(text: str) -> str:
    """A fault choice, ``NAME[:KEY=VALUE,...]``, checked and written canonically (parameters in the fault's order)."""
    try:
        return parse_fault(text).text
    except FaultError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add every option that chooses the run to ``parser`` (``handover run``'s, and a sweep's checking parser)."""
    defaults = Thresholds()
    parser.add_argument("--task", help=f"{listed(TASKS, DEFAULT_TASK)}; with --sequence, overrides its task")
    parser.add_argument("--sequence", type=Path, metavar="FILE", help="run this sequence file (docs/declaring.md)")
    parser.add_argument("--backend", default="mujoco", help="physics backend (default mujoco); see 'handover list'")
    parser.add_argument("--behavior", default=DEFAULT_BEHAVIOR, help=listed(BEHAVIORS, DEFAULT_BEHAVIOR))
    parser.add_argument(
        "--participant",
        type=name_text,
        help="scripted person (default: the task's; see 'handover list'), replay:FILE or leap[:URL] (live tracker)",
    )
    parser.add_argument("--seed", type=nonnegative_int, default=0, help="draws the participant (default 0)")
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
    parser.add_argument(
        "--fault",
        "--faults",
        dest="faults",
        action="append",
        type=fault_text,
        metavar="NAME[:KEY=VALUE,...]",
        help="inject a fault (repeatable); 'handover list faults' names them, docs/faults.md describes them",
    )


def run_choices(arguments: argparse.Namespace) -> HandoverRun:
    """The run ``handover run``'s parsed ``arguments`` choose, every name checked (a sweep checks its episodes with it).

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
        faults=tuple(parse_fault(text) for text in arguments.faults or ()),
    )
