"""The options of ``handover run`` a sweep varies, read and checked as ``handover run`` reads them.

An episode is a mapping from ``handover run``'s long option names (without the
dashes) to values. It becomes the arguments ``handover run`` would be given,
which a parser of ``handover run``'s run-choosing options reads
(``handover_tasks.run_options``) and ``run_choices`` turns into a
``HandoverRun``: every value is checked exactly as ``handover run`` checks it,
and an option added to ``handover run`` can be swept without a change here.
"""

from __future__ import annotations

import argparse
import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn

from handover_tasks import run_options
from handover_tasks.arguments import InputError, numeric_kind
from handover_tasks.participants.sources import REPLAY, is_live
from handover_tasks.session import HandoverRun


class _Refusing(argparse.ArgumentParser):
    """Raises the message of a refused argument instead of exiting."""

    def error(self, message: str) -> NoReturn:
        raise InputError(message)


def _run_parser() -> argparse.ArgumentParser:
    parser = _Refusing(prog="handover run")
    run_options.add_arguments(parser)
    return parser


_PARSER = _run_parser()


@dataclass(frozen=True)
class Option:
    """One option of ``handover run`` a sweep may set.

    Attributes:
        name: the long option name without its dashes (``wait-timeout``).
        switch: takes no value (``true`` sets it).
        whole: its values are whole numbers (a ``{from, to}`` range lists them).
        real: its values are real numbers (a sample draws them uniformly from a range).
        path: its value is a file, resolved against the spec's folder.
        repeated: may be given more than once (``--fault``): a list of values gives it once per value.
    """

    name: str
    switch: bool
    whole: bool
    real: bool
    path: bool
    repeated: bool = False

    def arguments(self, value: object, folder: Path) -> list[str]:
        """The command-line arguments that give this option ``value`` (none for ``null``: the default).

        Raises:
            InputError: for a value no argument can carry (a mapping, a switch given a number, ...).
        """
        if value is None:
            return []
        if self.switch:
            if not isinstance(value, bool):
                raise InputError(f"--{self.name} is a switch: true or false, got {value!r}")
            return [f"--{self.name}"] if value else []
        if self.repeated and isinstance(value, list) and all(isinstance(item, str) for item in value):
            return [argument for item in value for argument in (f"--{self.name}", item)]
        if isinstance(value, bool | dict) or (isinstance(value, list) and not all(_scalar(item) for item in value)):
            raise InputError(f"--{self.name} takes a number, a name or a list of numbers, got {value!r}")
        text = ",".join(str(item) for item in value) if isinstance(value, list) else str(value)
        if self.path:
            text = str(folder / text)
        elif self.name == "participant" and text.startswith(REPLAY):
            text = REPLAY + str(folder / text.removeprefix(REPLAY))
        return [f"--{self.name}", text]


def _scalar(value: object) -> bool:
    return isinstance(value, int | float | str) and not isinstance(value, bool)


OPTIONS: Mapping[str, Option] = {
    name: Option(
        name,
        switch=action.nargs == 0,
        whole=numeric_kind(action.type) == "whole",
        real=numeric_kind(action.type) == "real",
        path=action.type is Path,
        repeated=isinstance(action, argparse._AppendAction),
    )
    for action in _PARSER._actions
    for name in [action.option_strings[-1].removeprefix("--")]
    if action.option_strings[-1].startswith("--") and name != "help"
}
"""Every option of ``handover run`` that chooses the run, by name: a sweep may set each.

The options of one interactive run (outputs, viewers, a tracker's calibration) are not among them: a
sweep places the outputs, and viewers and trackers need a person."""


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """``handover run ARGV``'s parsed arguments.

    Raises:
        InputError: for a value ``handover run`` refuses, in its words.
    """
    return _PARSER.parse_args(list(argv))


def build_run(argv: Sequence[str]) -> HandoverRun:
    """The run ``handover run ARGV`` makes.

    Raises:
        InputError: for a value or a combination ``handover run`` refuses, or a live tracker.
        ValueError: for a sequence file that does not load (``SequenceError``).
    """
    run = run_options.run_choices(parse(argv))
    if is_live(run.participant_name):
        raise InputError("a live tracker cannot be swept; record it and sweep --participant replay:FILE")
    return run


def check(option: Option, value: object, folder: Path) -> None:
    """Refuse ``value`` of ``option`` as ``handover run`` refuses it, alone in an episode of the default task.

    The task is given so that a sequence file without a ``task`` of its own is checked too: whether
    its episodes name one is their own check (``plan``).

    Raises:
        InputError: for a value or a combination ``handover run`` refuses, or a live tracker.
        ValueError: for a sequence file that does not load (``SequenceError``).
    """
    build_run(["--task", run_options.DEFAULT_TASK, *option.arguments(value, folder)])


def identity(argv: Sequence[str]) -> dict[str, object]:
    """Every sweepable option's value, defaults included, with each file named by its content's SHA-256.

    Two episodes with the same identity run the same: the same values, the same files wherever they are.
    """
    arguments = vars(parse(argv))
    chosen: dict[str, object] = {}
    for option in OPTIONS.values():
        value = arguments[option.name.replace("-", "_")]
        if option.path and value is not None:
            value = _digest(Path(value))
        elif option.name == "participant" and isinstance(value, str) and value.startswith(REPLAY):
            value = REPLAY + _digest(Path(value.removeprefix(REPLAY)))
        chosen[option.name] = list(value) if isinstance(value, tuple) else value
    return chosen


def _digest(path: Path) -> str:
    return "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
