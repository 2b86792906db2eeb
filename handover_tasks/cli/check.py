"""``handover check``: validate sequence files without running them, listing every problem at its line."""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmcore.machine.validation import SequenceError
from handover_tasks.arguments import InputError
from handover_tasks.cli.common import EXIT_SUCCESS
from handover_tasks.sequence_files import load


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover check``."""
    parser = subparsers.add_parser("check", help="validate sequence files", description=__doc__.splitlines()[0])
    parser.add_argument("files", type=Path, nargs="+", metavar="FILE", help="sequence files (docs/declaring.md)")
    parser.add_argument("--task", help="check against this task instead of each file's own")
    parser.set_defaults(handler=handle)


def handle(arguments: argparse.Namespace) -> int:
    """Print one line per valid file; refuse (exit 2) listing every problem of the others."""
    refused: list[str] = []
    for path in arguments.files:
        try:
            loaded = load(path, arguments.task)
        except SequenceError as error:
            refused.append(str(error))
            continue
        leaves = sum(1 for _ in loaded.sequence.leaves())
        print(f"{path}: sequence {loaded.sequence.name!r} is valid ({leaves} states, task {loaded.task})")
    if refused:
        raise InputError("\n".join(refused))
    return EXIT_SUCCESS
