"""What the CLI tests share."""

from __future__ import annotations

import pytest

from handover_tasks.cli import main


def bad_input_error(arguments: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """Run ``handover ARGUMENTS``, expect exit 2 with one line on standard error, return that line."""
    code: int | str | None
    try:
        code = main(arguments)
    except SystemExit as exited:
        code = exited.code
    assert code == 2
    error = capsys.readouterr().err
    assert len(error.strip().splitlines()) == 1
    return error
