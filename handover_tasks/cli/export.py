"""``handover export``: a shipped task's sequence as a sequence file, to read, copy and change.

``handover export --all DIR`` writes every shipped task, and each again with
Astrobee's arm (``TASK-astrobee-arm.yaml``, what ``--arm astrobee`` runs), and a
partner robot's sequence as ``TASK.ROBOT.yaml``; the project's ``sequences/``
folder is made this way, and a test fails when it is stale.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.checks import require_one_of
from fsmcore.engine.scene import partner_name
from handover_tasks.arguments import output_file
from handover_tasks.cli.common import deliver, report_written, task_or_all, write_files
from handover_tasks.cli.diagram import ARM_VARIANTS, add_arm_argument, arm_options
from handover_tasks.sequence_files import export, export_partner
from handover_tasks.tasks import TASKS


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover export``."""
    parser = subparsers.add_parser(
        "export", help="write a shipped task's sequence as a YAML sequence file", description=__doc__.splitlines()[0]
    )
    task_or_all(parser, "write every shipped task into DIR as TASK.yaml")
    parser.add_argument("--out", type=output_file, help="write to this file instead of standard output")
    add_arm_argument(parser)
    parser.set_defaults(handler=handle)


def write_all(folder: Path) -> list[Path]:
    """Write ``TASK.yaml``, ``TASK-astrobee-arm.yaml`` and a partner robot's ``TASK.ROBOT.yaml`` for every shipped task.

    Returns:
        The paths written.
    """
    files: list[tuple[str, bytes]] = []
    for task in TASKS:
        for suffix, options in ARM_VARIANTS:
            files.append((f"{task}{suffix}.yaml", export(task, options).encode("utf-8")))
            partner = export_partner(task, options)
            if partner is not None:
                files.append((f"{task}{suffix}.{partner_name(0)}.yaml", partner.encode("utf-8")))
    return write_files(folder, files)


def handle(arguments: argparse.Namespace) -> int:
    """Print or write the sequence file(s)."""
    if arguments.all is not None:
        return report_written(write_all(arguments.all))
    task = require_one_of("task", arguments.task, TASKS)
    return deliver(export(task, arm_options(arguments)).encode("utf-8"), arguments.out)
