"""What every fuzzer of an input format shares: the example budget, the verdict and the hostile inputs.

The budget is a hypothesis profile chosen by ``HYPOTHESIS_PROFILE``: ``ci`` (the
default, 200 examples per fuzzer) or ``long`` (5,000 per fuzzer, the documented
long run: ``HYPOTHESIS_PROFILE=long pytest tests/fuzz``). Only the fuzzers use
these profiles; the other property tests keep their own settings.

``verdict`` calls a parser under a wall-clock limit and accepts exactly two
results: the input is accepted, or refused with a ``HandoverError`` whose
message names the problem (one line per problem, none empty, each located when
the format has lines). Any other exception, or running past the limit, fails the
example: that is a traceback or a hang a user would meet.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import TypeVar

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from fsmcore.errors import HandoverError

settings.register_profile(
    "fuzz-ci",
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
settings.register_profile("fuzz-long", settings.get_profile("fuzz-ci"), max_examples=5000)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
FUZZ = settings.get_profile("fuzz-long" if PROFILE == "long" else "fuzz-ci")
"""The settings of every fuzzer: ``@FUZZ``."""

LIMIT_S = 10.0
"""Wall-clock seconds one example may take before it counts as a hang (a parse takes milliseconds)."""

T = TypeVar("T")


class HangError(Exception):
    """An example ran past ``LIMIT_S``."""


@contextmanager
def time_limit(seconds: float = LIMIT_S) -> Iterator[None]:
    """Raise ``HangError`` in the block once ``seconds`` of wall time have passed (main thread, SIGALRM)."""

    def expire(_signal: int, _frame: FrameType | None) -> None:
        raise HangError(f"no answer within {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def check_message(error: HandoverError, place: str | None = None) -> None:
    """The refusal names its problem: a message with no empty line; every located problem starts at ``place``."""
    message = str(error)
    assert message.strip(), f"{type(error).__name__} with an empty message"
    assert "Traceback" not in message
    lines = message.split("\n")  # not splitlines: a quoted input may hold \x1e or \x85
    assert all(line.strip() for line in lines), message
    problems = getattr(error, "problems", ())
    assert problems or len(lines) == 1, message
    if place is not None:
        for problem in problems:
            assert str(problem).startswith(place), str(problem)


def verdict(call: Callable[[], T], place: str | None = None) -> T | HandoverError:
    """``call()``'s result, or the ``HandoverError`` it refused with (checked by ``check_message``)."""
    with time_limit():
        try:
            return call()
        except HandoverError as error:
            check_message(error, place)
            return error


# --- hostile inputs --------------------------------------------------------------------------------

TOKENS = (
    ":",
    ": ",
    "- ",
    "-",
    "[",
    "]",
    "{",
    "}",
    ",",
    "&a ",
    "*a",
    "<<: *a",
    "!!python/object:os.system ",
    "!!binary ",
    "!!float ",
    "? ",
    "|",
    ">",
    "'",
    '"',
    "#",
    "\t",
    "\n",
    "\n  ",
    "    ",
    "\ufeff",
    "\x00",
    "\x85",
    "\ud7ff",
    "~",
    "null",
    "true",
    "off",
    ".nan",
    "-.inf",
    "1e999",
    "0x1F",
    "0o17",
    "1_000",
    "9" * 70,
    "1.5",
    "-0",
    "é",
)
"""Pieces that break YAML, JSON or CSV in interesting ways: syntax, tags, aliases, odd numbers and characters."""


def numbers_as_text() -> st.SearchStrategy[str]:
    """Numbers as a user might type them, extremes included."""
    return st.one_of(
        st.sampled_from(
            ["0", "-0", "-1", "1e-300", "1e308", "1e309", "inf", "-inf", "nan", "NaN", "1" * 5000, "0x10", "1_0"]
        ),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(min_value=-(10**30), max_value=10**30).map(str),
    )


@st.composite
def mutated(draw: st.DrawFn, texts: st.SearchStrategy[str]) -> str:
    """A valid text with a few random edits: spans cut, hostile tokens or random text put in."""
    text = draw(texts)
    for _ in range(draw(st.integers(0, 4))):
        at = draw(st.integers(0, len(text)))
        kind = draw(st.sampled_from(("cut", "token", "text", "number")))
        if kind == "cut":
            text = text[:at] + text[at + draw(st.integers(1, 40)) :]
        elif kind == "token":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at:]
        elif kind == "number":
            text = text[:at] + draw(numbers_as_text()) + text[at:]
        else:
            text = text[:at] + draw(st.text(max_size=12)) + text[at:]
    return text


@st.composite
def exhausting(draw: st.DrawFn, inside: str = "{value}") -> str:
    """One of the inputs that exhaust a parser, at a drawn size, placed where ``inside`` has ``{value}``.

    Deep flow and block nesting, an alias tower, a huge integer, a long string, a long line.
    """
    size = draw(st.integers(1, 20_000))
    kind = draw(st.sampled_from(("flow", "block", "aliases", "integer", "string", "json")))
    if kind == "flow":
        value = "[" * size + "]" * size
    elif kind == "block":
        depth = min(size, 2_000)
        value = "\n" + "".join("  " * level + "- \n" for level in range(depth))
    elif kind == "aliases":
        levels = min(size, 30)
        lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
        lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels)]
        return "\n".join(lines) + "\n" + inside.replace("{value}", f"*a{levels - 1}")
    elif kind == "integer":
        value = "9" * size
    elif kind == "string":
        value = "x" * (size * 10)
    else:
        value = '{"a": ' * size + "1" + "}" * size
    return inside.replace("{value}", value)
