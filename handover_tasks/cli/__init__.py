"""The ``handover`` command: run and report handovers; list, draw, export and check sequences; check engines.

Exit codes: 0 the command did what was asked (for ``run``: the handover
succeeded; for ``validate-impedance``: every acceptance bound held); 1 a
handover or validation ran but did not succeed; 2 bad input, with one line on
standard error naming what is wrong and what would be right.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from fsmcore.errors import HandoverError
from handover_tasks.cli import (
    campaign,
    check,
    check_backend,
    diagram,
    export,
    export_mcap,
    listing,
    report,
    run,
    study,
    sweep,
    validate_impedance,
)
from handover_tasks.cli.common import EXIT_BAD_INPUT

COMMANDS = (
    run,
    listing,
    diagram,
    export,
    check,
    check_backend,
    validate_impedance,
    sweep,
    campaign,
    study,
    report,
    export_mcap,
)
"""Each module adds one sub-command through ``add_parser(subparsers)``."""


NEGATIVE_NUMBER = re.compile(r"^-\.?\d")
"""A value that starts like a negative number (``-5,2``, ``-1e3``, ``-.5``): no option of ours looks so."""


class _Parser(argparse.ArgumentParser):
    """Reports bad arguments in one line and exits with ``EXIT_BAD_INPUT``.

    Any value that starts like a negative number is parsed as a value, so that the option's own
    check refuses it by name (``--stiffness -5,2``: "must be a number above 0 up to 1e+06").
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # argparse's own matcher takes only plain numbers ("-5", "-0.5") as values, not "-5,2" or "-1e3".
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        # argparse quotes the arguments as given: a newline or control character in one stays escaped.
        shown = "".join(char if char.isprintable() else repr(char)[1:-1] for char in message)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {shown}\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every sub-command."""
    parser = _Parser(prog="handover", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in COMMANDS:
        command.add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handover`` console script."""
    parser = build_parser()
    arguments = parser.parse_args(argv)
    try:
        code: int = arguments.handler(arguments)
    except HandoverError as error:
        # Every error the project raises on purpose says in one line what is wrong and what would be right.
        print(f"handover {arguments.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return code


if __name__ == "__main__":
    sys.exit(main())
