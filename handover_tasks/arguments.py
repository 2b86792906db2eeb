"""The bad-input error and the argument types every option of every command is read with.

They live below ``handover_tasks.cli`` so that what checks a run's options outside the CLI (a sweep's
episodes, ``handover_tasks.run_options``) needs nothing of it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable
from pathlib import Path

from fsmcore.errors import HandoverError
from handover_tasks.outputs import OutputError, check_file, check_folder


class InputError(HandoverError):
    """Input the user can correct: the message says what is wrong and what would be right."""


def _number(text: str, kind: str, accept: Callable[[float], bool]) -> float:
    """``text`` as a float that ``accept`` takes, else an argparse error saying it must be ``kind``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be {kind}, got {text!r}") from None
    if not accept(value):
        raise argparse.ArgumentTypeError(f"must be {kind}, got {text!r}")
    return value


def fraction(text: str) -> float:
    """A finite number strictly between 0 and 1."""
    return _number(text, "a number between 0 and 1 (exclusive)", lambda value: 0.0 < value < 1.0)


def nonnegative_int(text: str) -> int:
    """A whole number, zero or more (of at most 20 digits: a seed or a count, never a 5000-digit one)."""
    try:
        value = int(text) if len(text) <= 20 else -1
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}")
    return value


def _output(text: str, check: Callable[[Path, str], None]) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty; give a path")
    path = Path(text)
    try:
        check(path, "")
    except OutputError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return path


def output_folder(text: str) -> Path:
    """A folder this process can make or write into (checked when the arguments are parsed, before any work)."""
    return _output(text, check_folder)


def output_file(text: str) -> Path:
    """A file this process can create or overwrite (checked when the arguments are parsed, before any work)."""
    return _output(text, check_file)


def number_in(low: float, high: float, unit: str = "", *, from_low: bool = False) -> Callable[[str], float]:
    """An argument type: a finite number above ``low`` (from it, with ``from_low``) and at most ``high``.

    Every numeric option has a range where the command means something; beyond it (``1e-300`` s,
    ``1e308`` N) a run hangs or the physics breaks, so the number is refused when it is parsed.
    """
    shown = f" {unit}" if unit else ""
    kind = f"a number {'from' if from_low else 'above'} {low:g} up to {high:g}{shown}"

    def parse(text: str) -> float:
        return _number(text, kind, lambda value: (low <= value if from_low else low < value) and value <= high)

    parse.__name__ = "number"  # argparse names the type in its messages
    return parse


def magnitude_in(low: float, high: float, unit: str = "") -> Callable[[str], float]:
    """An argument type: a number whose size is from ``low`` up to ``high``; its sign may carry a direction."""
    shown = f" {unit}" if unit else ""
    kind = f"a number of size {low:g} to {high:g}{shown} (either sign)"

    def parse(text: str) -> float:
        return _number(text, kind, lambda value: low <= abs(value) <= high)

    parse.__name__ = "number"
    return parse


def whole_in(low: int, high: int) -> Callable[[str], int]:
    """An argument type: a whole number from ``low`` to ``high``."""

    def parse(text: str) -> int:
        stripped = text.strip()
        if (
            not stripped.lstrip("+-").isdigit()
            or len(stripped) > len(str(high)) + 1
            or not low <= int(stripped) <= high
        ):
            raise argparse.ArgumentTypeError(f"must be a whole number {low}..{high}, got {text!r}")
        return int(stripped)

    parse.__name__ = "whole number"
    return parse


def numeric_kind(kind: object) -> str | None:
    """``"whole"`` or ``"real"`` for an argument type of this module that reads numbers, else None."""
    name = getattr(kind, "__name__", "")
    if kind is nonnegative_int or name == "whole number":
        return "whole"
    if kind is fraction or name == "number":
        return "real"
    return None


port = whole_in(0, 65535)
"""A TCP port, 0 (any free one) to 65535."""


def name_text(text: str) -> str:
    """A name: not empty, not only spaces (an empty ``--participant`` would quietly mean the default)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty; give a name (see 'handover list')")
    return text


def listed(names: Iterable[str], default: str | None = None) -> str:
    """``names`` as help text says them, ``"a (default), b or c"``, marking ``default`` if given."""
    spoken = [f"{name} (default)" if name == default else name for name in names]
    return spoken[0] if len(spoken) == 1 else f"{', '.join(spoken[:-1])} or {spoken[-1]}"
