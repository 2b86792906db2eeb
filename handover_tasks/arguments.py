"""The types of command-line arguments and the bad-input error, below the CLI so that sweeps can check options too.

``handover_tasks.run_options`` (the options of ``handover run``, which a sweep
sets), the sweeps and every sub-command of ``handover_tasks.cli`` share them.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterable

from fsmcore.checks import is_nonzero_finite, is_positive_finite
from fsmcore.errors import HandoverError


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


def positive_float(text: str) -> float:
    """A finite number above zero."""
    return _number(text, "a positive finite number", is_positive_finite)


def nonzero_float(text: str) -> float:
    """A finite number other than zero (its sign may carry a direction)."""
    return _number(text, "a finite non-zero number", is_nonzero_finite)


def fraction(text: str) -> float:
    """A finite number strictly between 0 and 1."""
    return _number(text, "a number between 0 and 1 (exclusive)", lambda value: 0.0 < value < 1.0)


def nonnegative_seconds(text: str) -> float:
    """A finite number of seconds, zero or more."""
    return _number(text, "a number of seconds >= 0", lambda value: math.isfinite(value) and value >= 0.0)


def nonnegative_int(text: str) -> int:
    """A whole number, zero or more."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """A whole number above zero."""
    value = nonnegative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value


def listed(names: Iterable[str], default: str | None = None) -> str:
    """``names`` as help text says them, ``"a (default), b or c"``, marking ``default`` if given."""
    spoken = [f"{name} (default)" if name == default else name for name in names]
    return spoken[0] if len(spoken) == 1 else f"{', '.join(spoken[:-1])} or {spoken[-1]}"
