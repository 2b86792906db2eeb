"""``handover diagram``: the state diagram of a shipped task, as Mermaid or DOT text.

``handover diagram --all DIR`` writes every shipped task in both formats; the
project's ``diagrams/`` folder is made this way, and a test fails when it is stale.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.diagrams import DiagramFormat, diagram
from fsmcore.machine import CompiledSequence
from handover_tasks.cli.common import EXIT_SUCCESS, InputError, one_of
from handover_tasks.sequences import SequenceOptions
from handover_tasks.tasks import TASKS


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover diagram``."""
    parser = subparsers.add_parser(
        "diagram", help="print or write a task's state diagram", description=__doc__.splitlines()[0]
    )
    target = parser.add_mutually_exclusive_group(required=True)
    target.add_argument("--task", help="a shipped task (see 'handover list')")
    target.add_argument("--all", type=Path, metavar="DIR", help="write every shipped task, both formats, into DIR")
    parser.add_argument("--format", default="mermaid", help="mermaid (default) or dot")
    parser.add_argument("--out", type=Path, help="write to this file instead of standard output")
    parser.set_defaults(handler=handle)


def task_diagram(task: str, form: DiagramFormat) -> str:
    """The diagram of a shipped task with its default options."""
    return diagram(CompiledSequence(TASKS[task].build(SequenceOptions())), form)


def write_all(folder: Path) -> list[Path]:
    """Write ``TASK.mmd`` and ``TASK.dot`` for every shipped task; return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for task in TASKS:
        for form in DiagramFormat:
            path = folder / f"{task}{form.suffix}"
            path.write_text(task_diagram(task, form))
            paths.append(path)
    return paths


def handle(arguments: argparse.Namespace) -> int:
    """Print or write the diagram(s)."""
    if arguments.all is not None:
        for path in write_all(arguments.all):
            print(f"wrote {path}")
        return EXIT_SUCCESS
    task = one_of("task", arguments.task, TASKS)
    try:
        form = DiagramFormat(arguments.format)
    except ValueError:
        raise InputError(
            f"unknown format {arguments.format!r}; valid formats: {', '.join(f.value for f in DiagramFormat)}"
        ) from None
    text = task_diagram(task, form)
    if arguments.out is None:
        print(text, end="")
    else:
        arguments.out.parent.mkdir(parents=True, exist_ok=True)
        arguments.out.write_text(text)
        print(f"wrote {arguments.out}")
    return EXIT_SUCCESS
