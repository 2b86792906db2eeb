"""``handover export``: a shipped task's sequence as a sequence file, to read, copy and change.

``handover export --all DIR`` writes every shipped task; the project's
``sequences/`` folder is made this way, and a test fails when it is stale.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.checks import require_one_of
from handover_tasks.cli.common import deliver, output_file, report_written, task_or_all, write_files
from handover_tasks.sequence_files import export
from handover_tasks.tasks import TASKS


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover export``."""
    parser = subparsers.add_parser(
        "export", help="write a shipped task's sequence as a YAML sequence file", description=__doc__.splitlines()[0]
    )
    task_or_all(parser, "write every shipped task into DIR as TASK.yaml")
    parser.add_argument("--out", type=output_file, help="write to this file instead of standard output")
    parser.set_defaults(handler=handle)


def write_all(folder: Path) -> list[Path]:
    """Write ``TASK.yaml`` for every shipped task; return the paths."""
    return write_files(folder, ((f"{task}.yaml", export(task).encode("utf-8")) for task in TASKS))


def handle(arguments: argparse.Namespace) -> int:
    """Print or write the sequence file(s)."""
    if arguments.all is not None:
        return report_written(write_all(arguments.all))
    return deliver(export(require_one_of("task", arguments.task, TASKS)).encode("utf-8"), arguments.out)
