"""What the sub-commands share: exit codes and writing their outputs."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from functools import partial
from pathlib import Path

from handover_tasks.arguments import output_folder
from handover_tasks.outputs import written

EXIT_SUCCESS = 0
EXIT_NOT_SUCCESS = 1
EXIT_BAD_INPUT = 2


def task_or_all(parser: argparse.ArgumentParser, all_help: str) -> argparse._MutuallyExclusiveGroup:
    """Add the required choice of ``--task TASK`` or ``--all DIR``; return the group to add more choices."""
    choice = parser.add_mutually_exclusive_group(required=True)
    choice.add_argument("--task", help="a shipped task (see 'handover list')")
    choice.add_argument("--all", type=output_folder, metavar="DIR", help=all_help)
    return choice


def write_files(folder: Path, contents: Iterable[tuple[str, bytes]]) -> list[Path]:
    """Write each ``(file name, content)`` into ``folder``, made if missing; return the paths in order."""
    written("--all", folder, lambda: folder.mkdir(parents=True, exist_ok=True))
    paths = []
    for name, content in contents:
        path = folder / name
        written("--all", path, partial(path.write_bytes, content))
        paths.append(path)
    return paths


def report_written(paths: Iterable[Path]) -> int:
    """Say which files were written; the sub-command's exit code."""
    for path in paths:
        print(f"wrote {path}")
    return EXIT_SUCCESS


def deliver(content: bytes, out: Path | None) -> int:
    """Write ``content`` (UTF-8 text unless ``out`` is given) to standard output, or to ``out`` and say so."""
    if out is None:
        sys.stdout.write(content.decode("utf-8"))
        return EXIT_SUCCESS

    def write() -> None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(content)

    written("--out", out, write)
    return report_written((out,))
