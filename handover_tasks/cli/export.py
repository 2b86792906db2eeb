"""``handover export``: a shipped task's sequence as a sequence file, to read, copy and change.

``handover export --all DIR`` writes every shipped task; the project's
``sequences/`` folder is made this way, and a test fails when it is stale.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from handover_tasks.cli.common import EXIT_SUCCESS, one_of, task_or_all
from handover_tasks.sequence_files import export
from handover_tasks.tasks import TASKS


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover export``."""
    parser = subparsers.add_parser(
        "export", help="write a shipped task's sequence as a YAML sequence file", description=__doc__.splitlines()[0]
    )
    task_or_all(parser, "write every shipped task into DIR as TASK.yaml")
    parser.add_argument("--out", type=Path, help="write to this file instead of standard output")
    parser.set_defaults(handler=handle)


def write_all(folder: Path) -> list[Path]:
    """Write ``TASK.yaml`` for every shipped task; return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for task in TASKS:
        path = folder / f"{task}.yaml"
        path.write_text(export(task))
        paths.append(path)
    return paths


def handle(arguments: argparse.Namespace) -> int:
    """Print or write the sequence file(s)."""
    if arguments.all is not None:
        for path in write_all(arguments.all):
            print(f"wrote {path}")
        return EXIT_SUCCESS
    text = export(one_of("task", arguments.task, TASKS))
    if arguments.out is None:
        sys.stdout.write(text)
    else:
        arguments.out.parent.mkdir(parents=True, exist_ok=True)
        arguments.out.write_text(text)
        print(f"wrote {arguments.out}")
    return EXIT_SUCCESS
