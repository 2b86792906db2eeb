"""``handover diagram``: the state diagram of a shipped task or a sequence file.

Mermaid and DOT are text and need nothing else; SVG and PNG need Graphviz's
``dot`` program. ``--active STATE`` highlights one state, as a snapshot of a
running episode would. ``handover diagram --all DIR`` writes every shipped
task in Mermaid and DOT, and each again with Astrobee's arm (``TASK-astrobee-arm``,
``--arm astrobee``); the project's ``diagrams/`` folder is made this way, and a
test fails when it is stale.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.checks import require_one_of
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.diagrams import TEXT_FORMATS, DiagramFormat, render
from handover_tasks.arguments import InputError, output_file
from handover_tasks.arms import ARMS
from handover_tasks.cli.common import deliver, report_written, task_or_all, write_files
from handover_tasks.sequence_files import load
from handover_tasks.sequences import SequenceOptions
from handover_tasks.tasks import TASKS


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover diagram``."""
    parser = subparsers.add_parser(
        "diagram", help="print or write a sequence's state diagram", description=__doc__.splitlines()[0]
    )
    choice = task_or_all(parser, "write every shipped task, mermaid and dot, into DIR")
    choice.add_argument("--sequence", type=Path, metavar="FILE", help="a sequence file (docs/declaring.md)")
    parser.add_argument(
        "--format", default="mermaid", help="mermaid (default), dot, svg or png (svg, png need Graphviz)"
    )
    parser.add_argument("--active", metavar="STATE", help="highlight this state (a full path, e.g. transfer.signal)")
    parser.add_argument("--out", type=output_file, help="write to this file instead of standard output")
    add_arm_argument(parser)
    parser.set_defaults(handler=handle)


ARM_VARIANTS: tuple[tuple[str, SequenceOptions], ...] = (
    ("", SequenceOptions()),
    ("-astrobee-arm", SequenceOptions(perching_arm=True)),
)
"""The shipped sequences ``--all`` writes: each task for the paper's arm, then for Astrobee's (file suffix, options)."""


def add_arm_argument(parser: argparse.ArgumentParser) -> None:
    """``--arm``: the shipped sequence for the paper's arm (default) or for Astrobee's, which deploys and stows."""
    parser.add_argument("--arm", default="paper", help="paper (default) or astrobee: the sequence for that arm")


def arm_options(arguments: argparse.Namespace) -> SequenceOptions:
    """The sequence options of ``--arm``.

    Raises:
        UnknownNameError: for an arm that is not registered.
    """
    return SequenceOptions(perching_arm=ARMS[require_one_of("arm", arguments.arm, ARMS)] is not None)


def task_sequence(task: str, options: SequenceOptions | None = None) -> CompiledSequence:
    """A shipped task's sequence with ``options`` (default: the defaults); with a partner, both side by side."""
    return CompiledSequence(TASKS[task].drawn(options or SequenceOptions()))


def write_all(folder: Path) -> list[Path]:
    """Write ``TASK.mmd`` and ``TASK.dot`` for every shipped task, then with Astrobee's arm; return the paths."""
    files: list[tuple[str, bytes]] = []
    for task in TASKS:
        for suffix, options in ARM_VARIANTS:
            sequence = task_sequence(task, options)
            files.extend((f"{task}{suffix}{form.suffix}", render(sequence, form)) for form in TEXT_FORMATS)
    return write_files(folder, files)


def _sequence(arguments: argparse.Namespace) -> CompiledSequence:
    if arguments.sequence is not None:
        return load(arguments.sequence, need_task=False).compiled
    return task_sequence(require_one_of("task", arguments.task, TASKS), arm_options(arguments))


def handle(arguments: argparse.Namespace) -> int:
    """Print or write the diagram(s)."""
    if arguments.all is not None:
        return report_written(write_all(arguments.all))
    try:
        form = DiagramFormat(arguments.format)
    except ValueError:
        raise InputError(
            f"unknown format {arguments.format!r}; valid formats: {', '.join(f.value for f in DiagramFormat)}"
        ) from None
    if form is DiagramFormat.PNG and arguments.out is None:
        raise InputError("png is binary: write it to a file with --out FILE")
    sequence = _sequence(arguments)
    return deliver(render(sequence, form, arguments.active), arguments.out)
