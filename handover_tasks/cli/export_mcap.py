"""``handover export-mcap``: a run's folder as an MCAP file that Foxglove and PlotJuggler open."""

from __future__ import annotations

import argparse
from pathlib import Path

from handover_tasks.arguments import InputError, output_file
from handover_tasks.cli.common import report_written
from handover_tasks.logs import export_mcap
from handover_tasks.run_folder import RunFolderError, load_run


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover export-mcap``."""
    parser = subparsers.add_parser(
        "export-mcap", help="write a run's folder as an MCAP log", description=__doc__.splitlines()[0]
    )
    parser.add_argument("run", type=Path, metavar="RUN_DIR", help="a folder 'handover run --out' wrote")
    parser.add_argument("--out", type=output_file, metavar="FILE", help="the log (default RUN_DIR/run.mcap)")
    parser.set_defaults(handler=handle)


def handle(arguments: argparse.Namespace) -> int:
    """Write the MCAP file."""
    out: Path = arguments.out or arguments.run / "run.mcap"
    if out.suffix != ".mcap":
        raise InputError(f"--out {out}: name the log FILE.mcap")
    try:
        run = load_run(arguments.run)
    except RunFolderError as error:
        raise InputError(str(error)) from None
    return report_written([export_mcap(run, out)])
