"""Sweep specs: which episodes a sweep runs, read from YAML with the line of every value.

A spec names episodes by ``handover run``'s long options (``docs/sweeps.md``)::

    options: {wait-timeout: 5}          # every episode, unless a block below sets it
    grid:                               # every combination; a list of such mappings is their union
      task: [robot-to-human, human-to-robot]
      behavior: [rigid, compliant]
      seed: {from: 0, to: 9}            # whole numbers 0..9
    episodes:                           # explicit episodes
      - {task: collaborative, alpha: 0.05}
    sample:                             # random episodes, the same ones for the same seed
      count: 20
      seed: 1
      draw:
        alpha: {from: 0.02, to: 0.2}    # uniform in the range
        behavior: [rigid, compliant]    # one of the list

Every value is checked here by ``handover run``'s parser, one problem per
value at its line, before anything runs (``plan`` then checks each whole
episode).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fsmcore import inputs
from fsmcore.errors import HandoverError
from fsmcore.machine.files import Nodes
from fsmcore.machine.validation import Problem, did_you_mean
from handover_tasks.sweeps.options import OPTIONS, Option, check

_TOP_KEYS = ("description", "options", "grid", "episodes", "sample")
_SAMPLE_KEYS = ("count", "seed", "draw")
_RANGE_KEYS = ("from", "to")
MAX_EPISODES = 100_000
"""The most episodes one block (a grid or a sample) may name: beyond it a spec is a typo, not a sweep."""


class SpecError(HandoverError, ValueError):
    """A sweep spec was refused; ``problems`` lists every reason, one per line of the message."""

    def __init__(self, file: str, problems: list[Problem]) -> None:
        self.problems = tuple(sorted(problems, key=lambda problem: problem.line or 0))
        count = len(self.problems)
        header = f"{file} has {count} problem{'' if count == 1 else 's'}:"
        super().__init__("\n".join([header, *(f"  {problem}" for problem in self.problems)]))


@dataclass(frozen=True)
class Choice:
    """One episode as the spec names it.

    Attributes:
        values: option name to YAML value (``None``: the option's default).
        origin: the block that named it (``grid``, ``grid[1]``, ``episodes[3]``, ``sample``).
        line: the block's line in the spec.
    """

    values: Mapping[str, object]
    origin: str
    line: int


@dataclass(frozen=True)
class Spec:
    """A sweep spec, read: its episodes in order, and the folder its relative paths start from."""

    file: str
    folder: Path
    choices: tuple[Choice, ...] = field(default_factory=tuple)


def read_spec(path: Path) -> Spec:
    """Read and check a spec file.

    Raises:
        SpecError: the file cannot be read or is malformed; every problem is listed with its line.
    """
    return _read(lambda: inputs.read_text(path, inputs.MAX_YAML_BYTES), str(path), path.resolve().parent)


def read_text(text: str, file: str = "<string>", folder: Path | None = None) -> Spec:
    """Read a spec from YAML ``text``; ``file`` names it in messages, relative paths start from ``folder``.

    Raises:
        SpecError: every problem, each with its line.
    """
    return _read(lambda: text, file, folder or Path.cwd())


def _read(text: Callable[[], str], file: str, folder: Path) -> Spec:
    try:
        root = inputs.compose_yaml(text())
    except inputs.BadInputError as refused:
        raise SpecError(file, [Problem("the file", refused.reason, file=file, line=refused.line)]) from None
    reader = _Reader(file, folder)
    choices = reader.spec(root)
    if reader.problems:
        raise SpecError(file, reader.problems)
    return Spec(file, folder, tuple(choices))


def _line(node: yaml.Node) -> int:
    return int(node.start_mark.line) + 1


@dataclass(frozen=True)
class _Value:
    """One checked value of one option (``None`` is a value: the option's default)."""

    value: object


class _Reader:
    """Turns a composed YAML tree into the spec's episodes, collecting every problem with its line."""

    def __init__(self, file: str, folder: Path) -> None:
        self.file = file
        self.folder = folder
        self.nodes = Nodes(file)
        self.problems: list[Problem] = self.nodes.problems

    def problem(self, node: yaml.Node, subject: str, message: str) -> None:
        self.problems.append(Problem(subject, message, file=self.file, line=_line(node)))

    def spec(self, root: yaml.Node | None) -> list[Choice]:
        if root is None:
            self.problems.append(
                Problem("the file", "is empty; a spec has grid:, episodes: or sample:", file=self.file, line=1)
            )
            return []
        top = self.mapping(root, "the spec", _TOP_KEYS)
        if top is None:
            return []
        common = self.values(top["options"], "options") if "options" in top else {}
        choices = [
            *self.grids(top.get("grid")),
            *self.episodes(top.get("episodes")),
            *self.sample(top.get("sample")),
        ]
        if not choices and not self.problems:
            self.problem(root, "the spec", "names no episode; give a grid:, episodes: or sample: with values")
        return [Choice({**common, **choice.values}, choice.origin, choice.line) for choice in choices]

    # --- structure --------------------------------------------------------------------

    def mapping(self, node: yaml.Node, subject: str, keys: tuple[str, ...] | None) -> dict[str, yaml.Node] | None:
        """The entries of a mapping node by key; ``keys`` the allowed ones (None: option names)."""
        if not isinstance(node, yaml.MappingNode):
            self.problem(node, subject, "must be a mapping")
            return None
        entries: dict[str, yaml.Node] = {}
        allowed = keys if keys is not None else tuple(OPTIONS)
        for key_node, value_node in node.value:
            key = str(key_node.value)
            if key not in allowed:
                what = "key" if keys is not None else "parameter"
                valid = "valid keys" if keys is not None else "parameters are the options of 'handover run'"
                hint = did_you_mean(key, allowed) or f"; {valid}: {', '.join(allowed)}"
                self.problem(key_node, subject, f"unknown {what} {key!r}{hint}")
            elif key in entries:
                self.problem(key_node, subject, f"{key!r} is given twice")
            else:
                entries[key] = value_node
        return entries

    def items(self, node: yaml.Node, subject: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            self.problem(node, subject, "must be a list")
            return []
        return list(node.value)

    # --- values -----------------------------------------------------------------------

    def value(self, node: yaml.Node, option: Option, subject: str) -> _Value | None:
        """One value, checked as ``handover run`` checks it (``options.check``)."""
        value: Any = self.nodes.plain(node)
        try:
            check(option, value, self.folder)
        except (HandoverError, ValueError) as error:  # a SequenceError lists its problems on lines of their own
            self.problem(node, subject, str(error).replace("\n", " "))
            return None
        return _Value(value)

    def values(self, node: yaml.Node, subject: str) -> dict[str, object]:
        """A mapping of option to one value each (``options:``, an explicit episode)."""
        entries = self.mapping(node, subject, None) or {}
        checked = {name: self.value(value, OPTIONS[name], subject) for name, value in entries.items()}
        return {name: value.value for name, value in checked.items() if value is not None}

    def listed(self, node: yaml.Node, option: Option, subject: str) -> list[_Value]:
        """An option's values in a grid: a non-empty list, or ``{from, to}`` for a whole-number option."""
        if isinstance(node, yaml.MappingNode):
            bounds = self.range(node, option, subject)
            if bounds is None:
                return []
            if not option.whole:
                self.problem(node, subject, f"a grid lists the values of {option.name!r}; ranges are for whole numbers")
                return []
            low, high = bounds
            if high - low + 1 > MAX_EPISODES:
                self.problem(node, subject, f"the range of {option.name!r} has more than {MAX_EPISODES} values")
                return []
            return [_Value(number) for number in range(int(low), int(high) + 1)]
        values = [self.value(item, option, subject) for item in self.items(node, subject)]
        if isinstance(node, yaml.SequenceNode) and not node.value:
            self.problem(node, subject, f"{option.name!r} has no values; give a list of one or more")
        return [value for value in values if value is not None]

    def range(self, node: yaml.MappingNode, option: Option, subject: str) -> tuple[float, float] | None:
        """``{from: LOW, to: HIGH}``, both values of ``option`` and LOW <= HIGH."""
        entries = self.mapping(node, subject, _RANGE_KEYS)
        if entries is None or set(entries) != set(_RANGE_KEYS):
            if entries is not None:
                self.problem(node, subject, f"a range of {option.name!r} needs both 'from' and 'to'")
            return None
        if not (option.whole or option.real):
            self.problem(node, subject, f"{option.name!r} takes names, not a range; list its values")
            return None
        low, high = (self.value(entries[key], option, subject) for key in _RANGE_KEYS)
        if low is None or high is None:
            return None
        if not isinstance(low.value, int | float) or not isinstance(high.value, int | float):
            self.problem(node, subject, f"a range of {option.name!r} needs numbers")
            return None
        if low.value > high.value:
            self.problem(node, subject, f"the range of {option.name!r} runs from {low.value} down to {high.value}")
            return None
        return float(low.value), float(high.value)

    # --- blocks -----------------------------------------------------------------------

    def grids(self, node: yaml.Node | None) -> Iterator[Choice]:
        if node is None:
            return
        if isinstance(node, yaml.SequenceNode):
            if not node.value:
                self.problem(node, "grid", "is an empty list; give one or more mappings of option to values")
            for index, item in enumerate(node.value):
                yield from self.grid(item, f"grid[{index}]")
        else:
            yield from self.grid(node, "grid")

    def grid(self, node: yaml.Node, subject: str) -> Iterator[Choice]:
        entries = self.mapping(node, subject, None)
        if entries is None:
            return
        if not entries:
            self.problem(node, subject, "is empty; give a mapping of option to a list of values")
            return
        axes = {name: self.listed(value, OPTIONS[name], subject) for name, value in entries.items()}
        if math.prod(len(values) for values in axes.values()) > MAX_EPISODES:
            self.problem(node, subject, f"names more than {MAX_EPISODES} episodes; split the sweep")
            return
        for combination in product(*axes.values()):
            yield Choice(
                {name: value.value for name, value in zip(axes, combination, strict=True)}, subject, _line(node)
            )

    def episodes(self, node: yaml.Node | None) -> Iterator[Choice]:
        if node is None:
            return
        items = self.items(node, "episodes")
        if isinstance(node, yaml.SequenceNode) and not items:
            self.problem(node, "episodes", "is an empty list; give one or more mappings of option to value")
        for index, item in enumerate(items):
            subject = f"episodes[{index}]"
            yield Choice(self.values(item, subject), subject, _line(item))

    def sample(self, node: yaml.Node | None) -> Iterator[Choice]:
        if node is None:
            return
        entries = self.mapping(node, "sample", _SAMPLE_KEYS)
        if entries is None:
            return
        missing = [key for key in _SAMPLE_KEYS if key not in entries]
        if missing:
            self.problem(node, "sample", f"needs {', '.join(missing)} (count: N, seed: S, draw: {{OPTION: ...}})")
            return
        count, seed = (self.whole(entries[key], f"sample.{key}") for key in ("count", "seed"))
        draws = self.draws(entries["draw"])
        if count is not None and count > MAX_EPISODES:
            self.problem(entries["count"], "sample.count", f"must be at most {MAX_EPISODES}, got {count}")
            return
        if count is None or seed is None or draws is None:
            return
        generator = np.random.default_rng(seed)
        for _ in range(count):
            yield Choice({name: draw(generator) for name, draw in draws.items()}, "sample", _line(node))

    def whole(self, node: yaml.Node, subject: str) -> int | None:
        value = self.nodes.plain(node)
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            self.problem(node, subject, f"must be a whole number >= 0, got {value!r}")
            return None
        return value

    def draws(self, node: yaml.Node) -> dict[str, _Draw] | None:
        entries = self.mapping(node, "sample.draw", None)
        if entries is None:
            return None
        if not entries:
            self.problem(node, "sample.draw", "is empty; give a mapping of option to a list or a {from, to} range")
            return None
        draws: dict[str, _Draw] = {}
        for name, value in entries.items():
            option = OPTIONS[name]
            if isinstance(value, yaml.MappingNode):
                bounds = self.range(value, option, "sample.draw")
                if bounds is not None:
                    draws[name] = _Draw(bounds=bounds, whole=option.whole)
            else:
                listed = self.listed(value, option, "sample.draw")
                if listed:
                    draws[name] = _Draw(values=tuple(item.value for item in listed))
        return draws if len(draws) == len(entries) else None


@dataclass(frozen=True)
class _Draw:
    """How a sample draws one option: uniformly from ``values``, or from ``bounds`` (whole numbers or reals)."""

    values: tuple[object, ...] = ()
    bounds: tuple[float, float] | None = None
    whole: bool = False

    def __call__(self, generator: np.random.Generator) -> object:
        if self.bounds is None:
            return self.values[int(generator.integers(len(self.values)))]
        low, high = self.bounds
        if self.whole:
            return int(generator.integers(int(low), int(high) + 1))
        return float(generator.uniform(low, high))
