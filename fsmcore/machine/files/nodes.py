"""``Nodes``: the values of a composed YAML file, each problem reported at its line, each element's line kept.

The sequence reader reads the declaration with it, and a ``FileExtension``
reads its own top-level keys with the same helpers, so that every problem of a
file reads alike and lands in one list, sorted by line.
"""

from __future__ import annotations

from typing import Any

import yaml

from fsmcore.machine.validation import Problem, did_you_mean

NULL_TAG = "tag:yaml.org,2002:null"
"""The tag of an empty value (``~``, ``null`` or nothing)."""


def line_of(node: yaml.Node) -> int:
    """The 1-based line where ``node`` starts."""
    return int(node.start_mark.line) + 1


def article(node: yaml.Node) -> str:
    """What ``node`` is, for a message: ``a mapping``, ``a list`` or the scalar as written."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    return repr(node.value)


def _frozen_value(value: Any) -> Any:
    """YAML lists as tuples, so that a declaration read from a file is hashable and compares equal."""
    if isinstance(value, list):
        return tuple(_frozen_value(item) for item in value)
    if isinstance(value, dict):
        return {key: _frozen_value(item) for key, item in value.items()}
    return value


class Nodes:
    """Reads the nodes of one file, collecting every problem with its line and the line of each element.

    Args:
        file: the file name used in messages.

    Attributes:
        problems: what is wrong so far, each with ``file`` and its line.
        lines: the line of each element read, by ``Problem.key``.
    """

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []
        self.lines: dict[str, int] = {}
        self._constructor = yaml.SafeLoader("")

    def problem(self, node: yaml.Node, subject: str, message: str) -> None:
        """Report that ``subject`` is wrong at ``node``'s line: ``message`` says how and what would be right."""
        self.problems.append(Problem(subject, message, file=self.file, line=line_of(node)))

    def mark(self, key: str, node: yaml.Node) -> None:
        """Record ``node``'s line as the line of element ``key`` (the first record of a key stays)."""
        self.lines.setdefault(key, line_of(node))

    def plain(self, node: yaml.Node) -> Any:
        """The plain YAML value of ``node`` (safe types only); None after reporting one it refuses.

        The safe constructor refuses tags that would build objects (``!!python/...``), keys that
        cannot be a dict's (a list as a key) and explicit tags its text does not fit (``!!int x``):
        a problem at the node's line, like every other.
        """
        try:
            return self._constructor.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, TypeError, OverflowError) as error:
            # An explicit tag that does not fit its text (``!!float s3``) fails in Python's own conversion.
            reason = getattr(error, "problem", None) or str(error).splitlines()[0]
            self.problem(node, "a value", f"cannot be read as plain data: {reason}")
            return None

    def value(self, node: yaml.Node) -> Any:
        """``plain``, with lists as tuples (so that a declaration read from a file is hashable)."""
        return _frozen_value(self.plain(node))

    def mapping(
        self, node: yaml.Node, subject: str, keys: tuple[str, ...], required: tuple[str, ...]
    ) -> dict[str, yaml.Node] | None:
        """The entries of a mapping node with known string keys, or None after reporting why not."""
        if not isinstance(node, yaml.MappingNode):
            self.problem(node, subject, f"must be a mapping with keys {', '.join(keys)}, got {article(node)}")
            return None
        entries: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if key not in keys:
                shown = repr(key) if key is not None else article(key_node)
                self.problem(
                    key_node,
                    subject,
                    f"unknown key {shown}{did_you_mean(key or '', keys)}; valid keys: {', '.join(keys)}",
                )
            elif key in entries:
                self.problem(key_node, subject, f"key {key!r} is given twice; keep one")
            else:
                entries[key] = value_node
        for key in required:
            if key not in entries:
                self.problem(node, subject, f"key {key!r} is missing")
        return entries

    def items(self, node: yaml.Node, subject: str, what: str) -> list[yaml.Node]:
        """The items of a list node, or none after reporting that it is not a list."""
        if not isinstance(node, yaml.SequenceNode):
            self.problem(node, subject, f"{what} must be a list, got {article(node)}")
            return []
        return list(node.value)

    def text(self, node: yaml.Node, subject: str, what: str) -> str | None:
        """A scalar as written: names and targets are text, so ``off`` is a state, not YAML 1.1's false."""
        if not isinstance(node, yaml.ScalarNode) or node.tag == NULL_TAG:
            shown = "nothing" if isinstance(node, yaml.ScalarNode) else article(node)
            self.problem(node, subject, f"{what} must be a string, got {shown}")
            return None
        return str(node.value)

    def number(self, node: yaml.Node, subject: str, what: str) -> float | None:
        """An int or float scalar, or None after reporting what it is instead."""
        value = self.value(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(value, bool) or not isinstance(value, int | float):
            hint = " (YAML reads 5e-2 as a string: write 0.05 or 5.0e-2)" if isinstance(value, str) else ""
            shown = repr(value) if isinstance(node, yaml.ScalarNode) else article(node)
            self.problem(node, subject, f"{what} must be a number, got {shown}{hint}")
            return None
        return value
