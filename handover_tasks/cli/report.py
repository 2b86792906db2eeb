"""``handover report``: the figure of one run (PNG or HTML page), or the metrics of several side by side.

``handover report RUN_DIR`` prints the run's metrics and writes its figure to
``RUN_DIR/report.png`` (or ``--out FILE.png`` / ``--out FILE.html``);
``handover report A B ...`` prints the metrics of every run, one column per
handover. Metric definitions: docs/metrics.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from handover_tasks.arguments import InputError, output_file
from handover_tasks.cli.common import deliver
from handover_tasks.reporting import png_bytes, report_figure, report_page, text_table
from handover_tasks.run_folder import RunFolderError, load_run

FORMATS = (".png", ".html")


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover report``."""
    parser = subparsers.add_parser(
        "report", help="draw a run's figure, or compare the metrics of runs", description=__doc__.splitlines()[0]
    )
    parser.add_argument("runs", type=Path, nargs="+", metavar="RUN_DIR", help="folders 'handover run --out' wrote")
    parser.add_argument(
        "--out", type=output_file, metavar="FILE", help="the figure: FILE.png or FILE.html (one run only)"
    )
    parser.set_defaults(handler=handle)


def handle(arguments: argparse.Namespace) -> int:
    """Print the metrics table; for one run, write its figure."""
    out: Path | None = arguments.out
    if out is not None and out.suffix.lower() not in FORMATS:
        raise InputError(f"--out {out}: the report is written as {' or '.join(FORMATS)}")
    if out is not None and len(arguments.runs) > 1:
        raise InputError("--out draws the figure of one run; give one RUN_DIR, or drop --out to compare runs")
    try:
        runs = [load_run(path) for path in arguments.runs]
    except RunFolderError as error:
        raise InputError(str(error)) from None
    print(text_table(runs), end="")
    if len(runs) > 1:
        return 0
    (run,) = runs
    target = out or run.path / "report.png"
    if target.suffix.lower() == ".html":
        return deliver(report_page(run).encode("utf-8"), target)
    return deliver(png_bytes(report_figure(run)), target)
