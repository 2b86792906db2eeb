"""A user study's protocol as a YAML file: practice, conditions, repetitions, ordering, questionnaire.

``studies/paper.yaml`` is the paper's Section IV; ``docs/study.md`` describes every key. The file is
read with PyYAML's ``compose`` so that every node keeps its line: each problem is reported as
``FILE:LINE: subject: what is wrong and what would be right``, all of them at once, as sequence files
are (``fsmcore.machine.sequence_file``). Only plain data is read (the safe loader's scalars).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from fsmcore import inputs
from fsmcore.engine.registry import registered_backends
from fsmcore.errors import HandoverError
from fsmcore.machine import Problem
from fsmcore.machine.files import Nodes
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.sequences import ReleaseRule
from handover_tasks.tasks import TASKS

SCHEMES = ("random", "latin-square")
"""Ordering schemes: seeded random per participant (the paper's randomized trials), or a balanced Latin square."""

BETTER = ("high", "low")
"""Which end of an item's scale is the better experience (S1-S3: high; NASA-TLX workload: low)."""

T = TypeVar("T")


class ProtocolError(HandoverError, ValueError):
    """A protocol file was refused; ``problems`` lists every reason, one per line of the message."""

    def __init__(self, file: str, problems: list[Problem]) -> None:
        self.problems = tuple(problems)
        super().__init__("\n".join(str(problem) for problem in self.problems) or f"{file}: refused")


@dataclass(frozen=True)
class Scale:
    """A rating scale: whole numbers from ``minimum`` to ``maximum``, some of them named."""

    minimum: int = 1
    maximum: int = 9
    anchors: Mapping[int, str] = field(default_factory=dict)

    def accepts(self, value: int) -> bool:
        """``value`` is on the scale."""
        return self.minimum <= value <= self.maximum

    def describe(self) -> str:
        """``1 (fully disagree) .. 9 (fully agree)``: the range with its end anchors."""

        def end(value: int) -> str:
            return f"{value} ({self.anchors[value]})" if value in self.anchors else str(value)

        return f"{end(self.minimum)} .. {end(self.maximum)}"


@dataclass(frozen=True)
class Item:
    """One questionnaire statement.

    Attributes:
        id: short name stored with each answer (``S1``).
        text: the statement shown to the participant.
        scale: its rating scale.
        construct: what it measures (fluency, satisfaction, ...), for the report.
        better: ``high`` or ``low``: which end a better-perceived behavior scores (H1's direction).
    """

    id: str
    text: str
    scale: Scale
    construct: str = ""
    better: str = "high"


@dataclass(frozen=True)
class Behavior:
    """One impedance behavior of the study, with the label the participant sees and optional gains.

    Attributes:
        name: a key of ``handover_tasks.behaviors.BEHAVIORS``.
        label: shown instead of the name (blinded: ``A``, ``B``).
        stiffness: overrides the behavior's k_D: (linear N/m, angular N m/rad).
        damping_ratio: overrides the behavior's damping ratio.
    """

    name: str
    label: str
    stiffness: tuple[float, float] | None = None
    damping_ratio: float | None = None


@dataclass(frozen=True)
class RunOptions:
    """The run's options every round uses (the same as ``handover run``'s)."""

    backend: str = "mujoco"
    release_rule: str = ReleaseRule.SPEED.value
    wait_timeout: float = 20.0
    move_timeout: float = 60.0
    retries: int = 3
    alpha: float | None = None
    beta: float | None = None
    time_budget: float = 240.0
    control_rate: float = 62.5


@dataclass(frozen=True)
class Condition:
    """One cell of the design: a task with a behavior."""

    task: str
    behavior: str


@dataclass(frozen=True)
class Protocol:
    """A study protocol, read and checked.

    Attributes:
        name: the study's name.
        description: one paragraph.
        practice_seconds: free practice with the hand before the first round (0 skips it).
        tasks: the tasks, in the order conditions are numbered.
        behaviors: exactly two; the comparison is the first against the second (H1, H2 favour the first).
        repetitions: rounds of each condition per participant.
        scheme: ``random`` or ``latin-square``.
        seed: seeds the random scheme (with the participant id).
        run: the run's options for every round.
        items: the questionnaire.
        significance: the alpha of the paired comparisons.
        text: the file's text, as stored in the study database.
    """

    name: str
    description: str
    practice_seconds: float
    tasks: tuple[str, ...]
    behaviors: tuple[Behavior, ...]
    repetitions: int
    scheme: str
    seed: int
    run: RunOptions
    items: tuple[Item, ...]
    significance: float
    text: str = ""

    @property
    def conditions(self) -> tuple[Condition, ...]:
        """Tasks x behaviors, task-major."""
        return tuple(Condition(task, behavior.name) for task in self.tasks for behavior in self.behaviors)

    def behavior(self, name: str) -> Behavior:
        """The behavior called ``name``."""
        return next(behavior for behavior in self.behaviors if behavior.name == name)

    @property
    def rounds_per_participant(self) -> int:
        """Conditions times repetitions."""
        return len(self.conditions) * self.repetitions


def _closest(value: str, valid: list[str] | tuple[str, ...]) -> str:
    close = difflib.get_close_matches(value, list(valid), n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{hint}; valid: {', '.join(valid)}"


class _Reader(Nodes):
    """``Nodes``, the sequence files' reader of YAML nodes, with the checked scalars of a protocol."""

    def mapping(
        self, node: yaml.Node, subject: str, keys: tuple[str, ...], required: tuple[str, ...] = ()
    ) -> dict[str, yaml.Node]:
        """The mapping's values by key (none when it is not a mapping); unknown and missing keys are problems."""
        return super().mapping(node, subject, keys, required) or {}

    def scalar(
        self, node: yaml.Node | None, subject: str, check: Callable[[Any], T | None], want: str, default: T
    ) -> T:
        """``check(value)`` of a scalar node, or ``default`` (a problem saying ``want``) when it gives None."""
        if node is None:
            return default
        value = self.plain(node) if isinstance(node, yaml.ScalarNode) else None
        checked = check(value) if isinstance(node, yaml.ScalarNode) else None
        if checked is None:
            shown = repr(value) if isinstance(node, yaml.ScalarNode) else "a collection"
            self.problem(node, subject, f"must be {want}, got {shown}")
            return default
        return checked


def _text(value: Any) -> str | None:
    return value if isinstance(value, str) and value.strip() else None


def _whole(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    return float(value)


def _between(low: float, high: float = math.inf, *, from_low: bool = False) -> Callable[[Any], float | None]:
    """A check of a number above ``low`` (or from it, with ``from_low``) and below ``high``."""

    def check(value: Any) -> float | None:
        number = _number(value)
        if number is None or not (low <= number if from_low else low < number) or not number < high:
            return None
        return number

    return check


def _whole_from(low: int) -> Callable[[Any], int | None]:
    """A check of a whole number ``low`` or more."""

    def check(value: Any) -> int | None:
        whole = _whole(value)
        return whole if whole is not None and whole >= low else None

    return check


_positive = _between(0.0)
_nonnegative = _between(0.0, from_low=True)
_probability = _between(0.0, 1.0)
_positive_whole = _whole_from(1)
_nonnegative_whole = _whole_from(0)


def _one_of(valid: tuple[str, ...] | list[str]) -> Callable[[Any], str | None]:
    return lambda value: value if isinstance(value, str) and value in valid else None


_TOP_KEYS = (
    "study",
    "description",
    "practice",
    "tasks",
    "behaviors",
    "repetitions",
    "ordering",
    "run",
    "questionnaire",
    "analysis",
)
_RUN_KEYS = tuple(RunOptions.__dataclass_fields__)


def _scale(reader: _Reader, node: yaml.Node | None, subject: str, default: Scale) -> Scale:
    if node is None:
        return default
    found = reader.mapping(node, subject, ("min", "max", "anchors"), ("min", "max"))
    minimum = reader.scalar(found.get("min"), f"{subject} min", _whole, "a whole number", default.minimum)
    maximum = reader.scalar(found.get("max"), f"{subject} max", _whole, "a whole number", default.maximum)
    if "min" in found and "max" in found and maximum <= minimum:
        reader.problem(found["max"], f"{subject} max", f"must be above min ({minimum}), got {maximum}")
    anchors: dict[int, str] = {}
    anchor_node = found.get("anchors")
    if isinstance(anchor_node, yaml.MappingNode) and maximum > minimum:
        for key_node, value_node in anchor_node.value:
            point = _whole(reader.plain(key_node))
            if point is None or not minimum <= point <= maximum:
                reader.problem(key_node, f"{subject} anchors", f"must be points of {minimum}..{maximum}")
                continue
            anchors[point] = reader.scalar(value_node, f"{subject} anchor {point}", _text, "a text", "")
    elif anchor_node is not None and not isinstance(anchor_node, yaml.MappingNode):
        reader.problem(anchor_node, f"{subject} anchors", "must be a mapping from points to words, e.g. {1: no}")
    return Scale(minimum, maximum, anchors)


def _questionnaire(reader: _Reader, node: yaml.Node | None) -> tuple[Item, ...]:
    if node is None:
        return ()
    found = reader.mapping(node, "questionnaire", ("scale", "items"), ("items",))
    scale = _scale(reader, found.get("scale"), "questionnaire scale", Scale())
    items: list[Item] = []
    for item_node in reader.items(found["items"], "questionnaire items", "the value") if "items" in found else []:
        parts = reader.mapping(item_node, "questionnaire item", ("id", "text", "construct", "better", "scale"))
        item_id = reader.scalar(parts.get("id"), "questionnaire item id", _text, "a short name such as S1", "")
        subject = f"item {item_id!r}" if item_id else "questionnaire item"
        if "id" not in parts or "text" not in parts:
            reader.problem(item_node, subject, "needs an 'id' and a 'text'")
        if item_id and any(item.id == item_id for item in items):
            reader.problem(parts["id"], subject, "is given twice; ids must be unique")
        items.append(
            Item(
                item_id,
                reader.scalar(parts.get("text"), f"{subject} text", _text, "the statement's text", ""),
                _scale(reader, parts.get("scale"), f"{subject} scale", scale),
                reader.scalar(parts.get("construct"), f"{subject} construct", _text, "a text", ""),
                reader.scalar(parts.get("better"), f"{subject} better", _one_of(BETTER), "high or low", "high"),
            )
        )
    return tuple(items)


def _gains(reader: _Reader, node: yaml.Node | None, subject: str) -> tuple[float, float] | None:
    if node is None:
        return None
    values = [
        reader.scalar(part, subject, _positive, "a positive number", 0.0)
        for part in reader.items(node, subject, "the value")
    ]
    if len(values) != 2:
        reader.problem(node, subject, f"must be [LINEAR, ANGULAR] (N/m, N m/rad), got {len(values)} numbers")
        return None
    return values[0], values[1]


def _behaviors(reader: _Reader, node: yaml.Node | None, root: yaml.Node) -> tuple[Behavior, ...]:
    if not isinstance(node, yaml.MappingNode) or len(node.value) != 2:
        reader.problem(node or root, "behaviors", "must map exactly two behaviors to their options, e.g. rigid: {}")
        return ()
    behaviors: list[Behavior] = []
    for index, (key_node, value_node) in enumerate(node.value):
        name = str(key_node.value)
        if name not in BEHAVIORS:
            reader.problem(key_node, "behaviors", f"unknown behavior {name!r}{_closest(name, list(BEHAVIORS))}")
        subject = f"behavior {name!r}"
        empty = isinstance(value_node, yaml.ScalarNode) and reader.plain(value_node) is None
        found = {} if empty else reader.mapping(value_node, subject, ("label", "stiffness", "damping_ratio"))
        label = reader.scalar(found.get("label"), f"{subject} label", _text, "a text", "AB"[index])
        ratio = reader.scalar(found.get("damping_ratio"), f"{subject} damping_ratio", _positive, "positive", 0.0)
        behaviors.append(
            Behavior(name, label, _gains(reader, found.get("stiffness"), f"{subject} stiffness"), ratio or None)
        )
    if behaviors[0].label == behaviors[1].label:
        reader.problem(node, "behaviors", f"both are labelled {behaviors[0].label!r}; labels must differ")
    return tuple(behaviors)


def _tasks(reader: _Reader, node: yaml.Node | None, root: yaml.Node) -> tuple[str, ...]:
    if node is None:
        reader.problem(root, "the protocol", "needs the key 'tasks'")
        return ()
    tasks: list[str] = []
    for task_node in reader.items(node, "tasks", "the value"):
        task = reader.scalar(task_node, "tasks", _one_of(list(TASKS)), f"one of {', '.join(TASKS)}", "")
        if task and task in tasks:
            reader.problem(task_node, "tasks", f"{task!r} is given twice")
        elif task:
            tasks.append(task)
    if isinstance(node, yaml.SequenceNode) and not node.value:
        reader.problem(node, "tasks", "needs at least one task")
    return tuple(tasks)


def _run(reader: _Reader, node: yaml.Node | None) -> RunOptions:
    if node is None:
        return RunOptions()
    found = reader.mapping(node, "run", _RUN_KEYS)
    defaults = RunOptions()
    rules = [rule.value for rule in ReleaseRule]
    positive = (_positive, "a positive number")
    checks: dict[str, tuple[Callable[[Any], Any], str]] = {
        "backend": (_one_of(sorted(registered_backends())), f"one of {', '.join(sorted(registered_backends()))}"),
        "release_rule": (_one_of(rules), f"one of {', '.join(rules)}"),
        "wait_timeout": positive,
        "move_timeout": positive,
        "retries": (_nonnegative_whole, "a whole number >= 0"),
        "alpha": positive,
        "beta": (_probability, "a number between 0 and 1"),
        "time_budget": positive,
        "control_rate": positive,
    }
    values = {
        key: reader.scalar(found.get(key), f"run {key}", check, want, getattr(defaults, key))
        for key, (check, want) in checks.items()
    }
    return RunOptions(**values)


def parse(text: str, file: str = "<string>") -> Protocol:
    """Read a protocol from YAML ``text``; ``file`` names it in messages.

    Raises:
        ProtocolError: listing every problem with its line.
    """
    reader = _Reader(file)
    try:
        root = inputs.compose_yaml(text)
    except inputs.BadInputError as refused:
        raise ProtocolError(file, [Problem("the file", refused.reason, file=file, line=refused.line)]) from None
    if root is None:
        raise ProtocolError(file, [Problem("the file", "is empty; start from studies/paper.yaml", file=file, line=1)])
    found = reader.mapping(root, "the protocol", _TOP_KEYS, ("study", "tasks", "behaviors", "questionnaire"))
    practice = reader.mapping(found["practice"], "practice", ("seconds",)) if "practice" in found else {}
    ordering = reader.mapping(found["ordering"], "ordering", ("scheme", "seed")) if "ordering" in found else {}
    analysis = reader.mapping(found["analysis"], "analysis", ("significance",)) if "analysis" in found else {}
    schemes = _one_of(SCHEMES)
    protocol = Protocol(
        name=reader.scalar(found.get("study"), "study", _text, "the study's name", ""),
        description=reader.scalar(found.get("description"), "description", _text, "a text", ""),
        practice_seconds=reader.scalar(practice.get("seconds"), "practice seconds", _nonnegative, "seconds >= 0", 0.0),
        tasks=_tasks(reader, found.get("tasks"), root),
        behaviors=_behaviors(reader, found.get("behaviors"), root),
        repetitions=reader.scalar(found.get("repetitions"), "repetitions", _positive_whole, "a whole number > 0", 1),
        scheme=reader.scalar(ordering.get("scheme"), "ordering scheme", schemes, " or ".join(SCHEMES), "random"),
        seed=reader.scalar(ordering.get("seed"), "ordering seed", _nonnegative_whole, "a whole number >= 0", 0),
        run=_run(reader, found.get("run")),
        items=_questionnaire(reader, found.get("questionnaire")),
        significance=reader.scalar(
            analysis.get("significance"), "analysis significance", _probability, "a number between 0 and 1", 0.05
        ),
        text=text,
    )
    if reader.problems:
        raise ProtocolError(file, sorted(reader.problems, key=lambda problem: problem.line or 0))
    return protocol


def read(path: Path) -> Protocol:
    """Read and check a protocol file.

    Raises:
        ProtocolError: the file cannot be read, or every problem it has, each with its line.
    """
    try:
        text = inputs.read_text(path, inputs.MAX_YAML_BYTES)
    except inputs.BadInputError as refused:
        problem = Problem("the file", refused.reason, file=str(path), line=refused.line)
        raise ProtocolError(str(path), [problem]) from None
    return parse(text, str(path))
