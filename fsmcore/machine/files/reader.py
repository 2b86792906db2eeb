"""Reading a sequence file: its YAML composed with the line of every node, turned into a declaration.

The reader reads the core's keys (the sequence's name and description, its
``catalog``, ``phases`` and ``terminals``) and hands every key of a
``FileExtension`` to it, in the order of ``top_keys``; any other key is a
problem. Every problem of the file is collected with its line, and the file is
refused with all of them at once, sorted by line. When the phases and terminals
read cleanly, the problems validation finds in them are listed too, even though
a top-level key is missing or wrong: a missing ``terminals`` hides nothing else.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from fsmcore import inputs
from fsmcore.machine.catalog import Catalog
from fsmcore.machine.declaration import (
    SEPARATOR,
    Call,
    Exit,
    Phase,
    Retry,
    SequenceSpec,
    State,
    Terminal,
    TerminalKind,
    Timeout,
)
from fsmcore.machine.files.catalog_import import import_catalog
from fsmcore.machine.files.document import SequenceDocument
from fsmcore.machine.files.extension import CATALOG_KEY, CORE_TAIL, FileExtension, settings_keys, top_keys
from fsmcore.machine.files.nodes import NULL_TAG, Nodes, article, line_of
from fsmcore.machine.primitives import CATALOG
from fsmcore.machine.validation import Problem, SequenceError, locate, validate

_PHASE_KEYS = ("phase", "description", "children")
_STATE_KEYS = ("state", "description", "actions", "exits", "timeout")
_EXIT_KEYS = ("guard", "target", "emit", "retry")
_RETRY_KEYS = ("counter", "limit", "exhausted")
_TIMEOUT_KEYS = ("seconds", "target")


def read_file(
    path: Path, extension: FileExtension | None = None, targets: Collection[str] | None = None
) -> SequenceDocument:
    """Read a sequence file; ``extension`` reads the program's own top-level keys.

    ``targets`` (the names ``move_to`` may fly to) are checked when the file is refused anyway.

    Raises:
        SequenceError: the file cannot be read or is malformed; every problem is listed with its line.
    """
    try:
        text = inputs.read_text(path, inputs.MAX_YAML_BYTES)
    except inputs.BadInputError as refused:
        raise SequenceError(
            str(path), [Problem("the file", refused.reason, file=str(path), line=refused.line)]
        ) from None
    return read_text(text, str(path), path.parent, extension, targets)


def read_text(
    text: str,
    file: str = "<string>",
    folder: Path | None = None,
    extension: FileExtension | None = None,
    targets: Collection[str] | None = None,
) -> SequenceDocument:
    """Read a sequence from YAML ``text``.

    Args:
        text: the file's content.
        file: names it in messages.
        folder: searched first for the catalog.
        extension: reads the program's own top-level keys.
        targets: the names ``move_to`` may fly to, checked when the text is refused anyway.

    Raises:
        SequenceError: the text is malformed; every problem is listed with its line.
    """
    try:
        root = inputs.compose_yaml(text)
    except inputs.BadInputError as refused:
        raise SequenceError(file, [Problem("the file", refused.reason, file=file, line=refused.line)]) from None
    reader = _Reader(Nodes(file), folder, extension)
    document = reader.document(root)
    problems = list(reader.nodes.problems)
    if problems or document is None:
        if reader.partial is not None:
            # The whole sequence's own problems (no name, phases or terminals) repeat the missing keys.
            found = [problem for problem in validate(reader.partial, reader.catalog, targets=targets) if problem.key]
            problems.extend(locate(found, file, reader.nodes.lines))
        raise SequenceError(file, sorted(problems, key=lambda problem: problem.line or 0))
    return document


class _Reader:
    """Turns a composed YAML tree into declaration dataclasses, collecting every problem with its line."""

    def __init__(self, nodes: Nodes, folder: Path | None, extension: FileExtension | None) -> None:
        self.nodes = nodes
        self.folder = folder
        self.extension = extension
        self.catalog = CATALOG
        self.partial: SequenceSpec | None = None
        """The declaration as far as it could be read, when only top-level keys had problems."""

    def document(self, root: yaml.Node | None) -> SequenceDocument | None:
        nodes = self.nodes
        if root is None:
            nodes.problems.append(
                Problem("the file", "is empty; a sequence file starts with 'sequence: NAME'", file=nodes.file, line=1)
            )
            return None
        nodes.lines[""] = line_of(root)
        entries = nodes.mapping(root, "the file", top_keys(self.extension), ("sequence", *CORE_TAIL))
        if entries is None:
            return None
        name = nodes.text(entries["sequence"], "the file", "'sequence' (the name)") if "sequence" in entries else None
        description = self._optional_text(entries, "description", "the file")
        catalog_ref = None
        for key in settings_keys(self.extension):
            if key == CATALOG_KEY:
                self.catalog, catalog_ref = self._catalog(entries.get(key))
            elif key in entries and self.extension is not None:
                self.extension.read(key, entries[key], nodes)
        before = len(nodes.problems)
        phases = tuple(self._children(entries["phases"], "", "the file", "phases")) if "phases" in entries else ()
        terminals = self._terminals(entries["terminals"]) if "terminals" in entries else ()
        if nodes.problems or name is None:
            if len(nodes.problems) == before:
                # What was read is whole, so validating it finds real problems; a missing name is reported already.
                self.partial = SequenceSpec(name or "unnamed", phases, terminals, description)  # type: ignore[arg-type]
            return None
        sequence = SequenceSpec(name, phases, terminals, description)  # type: ignore[arg-type]
        return SequenceDocument(sequence, self.catalog, catalog_ref, nodes.file, dict(nodes.lines))

    def _optional_text(self, entries: Mapping[str, yaml.Node], key: str, subject: str) -> str:
        if key not in entries:
            return ""
        return self.nodes.text(entries[key], subject, repr(key)) or ""

    def _children(self, node: yaml.Node, prefix: str, subject: str, what: str) -> Iterator[State | Phase]:
        for item in self.nodes.items(node, subject, what):
            if isinstance(item, yaml.MappingNode) and any(key.value == "phase" for key, _ in item.value):
                phase = self._phase(item, prefix)
                if phase is not None:
                    yield phase
            elif isinstance(item, yaml.MappingNode) and any(key.value == "state" for key, _ in item.value):
                state = self._state(item, prefix)
                if state is not None:
                    yield state
            else:
                self.nodes.problem(
                    item, subject, f"each of {what} must be a mapping starting 'phase: NAME' or 'state: NAME'"
                )

    def _named(
        self, node: yaml.MappingNode, kind: str, keys: tuple[str, ...], required: tuple[str, ...], prefix: str
    ) -> tuple[dict[str, yaml.Node], str, str, str] | None:
        """The entries, name, path and subject of a ``phase: NAME`` or ``state: NAME`` mapping, its line marked."""
        entries = self.nodes.mapping(node, f"a {kind}", keys, required)
        if entries is None:
            return None
        name = self.nodes.text(entries[kind], f"a {kind}", f"'{kind}' (the name)")
        if name is None:
            return None
        path = f"{prefix}{name}"
        self.nodes.mark(path, node)
        return entries, name, path, f"{kind} {path!r}"

    def _phase(self, node: yaml.MappingNode, prefix: str) -> Phase | None:
        named = self._named(node, "phase", _PHASE_KEYS, ("phase", "children"), prefix)
        if named is None:
            return None
        entries, name, path, subject = named
        children = (
            tuple(self._children(entries["children"], f"{path}{SEPARATOR}", subject, "its children"))
            if "children" in entries
            else ()
        )
        return Phase(name, children, self._optional_text(entries, "description", subject))

    def _state(self, node: yaml.MappingNode, prefix: str) -> State | None:
        named = self._named(node, "state", _STATE_KEYS, ("state",), prefix)
        if named is None:
            return None
        entries, name, path, subject = named
        actions = []
        for index, item in enumerate(
            self.nodes.items(entries["actions"], subject, "'actions'") if "actions" in entries else ()
        ):
            self.nodes.mark(f"{path}/actions/{index}", item)
            actions.append(self._call(item, subject, f"{path}/actions/{index}", "an action"))
        exits = []
        for index, item in enumerate(
            self.nodes.items(entries["exits"], subject, "'exits'") if "exits" in entries else ()
        ):
            exits.append(self._exit(item, subject, f"{path}/exits/{index}"))
        timeout = self._timeout(entries["timeout"], subject, f"{path}/timeout") if "timeout" in entries else None
        description = self._optional_text(entries, "description", subject)
        return State(name, tuple(actions), tuple(exits), timeout, description)  # type: ignore[arg-type]

    def _call(self, node: yaml.Node, subject: str, key: str, what: str) -> Call | None:
        if isinstance(node, yaml.ScalarNode):
            name = self.nodes.text(node, subject, f"{what}'s name")
            return Call(name) if name is not None else None
        if not isinstance(node, yaml.MappingNode) or len(node.value) != 1:
            self.nodes.problem(
                node,
                subject,
                f"{what} must be a name or a one-key mapping {{name: {{parameter: value}}}}, got {article(node)}",
            )
            return None
        name_node, params_node = node.value[0]
        name = self.nodes.text(name_node, subject, f"{what}'s name")
        if isinstance(params_node, yaml.ScalarNode) and params_node.tag == NULL_TAG:
            return Call(name) if name is not None else None
        if not isinstance(params_node, yaml.MappingNode):
            self.nodes.problem(
                params_node,
                subject,
                f"the parameters of {what} must be a mapping {{parameter: value}}, got {article(params_node)}",
            )
            return None
        params: dict[str, Any] = {}
        for param_node, value_node in params_node.value:
            param = self.nodes.text(param_node, subject, "a parameter name")
            if param is not None:
                self.nodes.mark(f"{key}/{param}", param_node)
                params[param] = self.nodes.value(value_node)
        return Call(name, params) if name is not None else None

    def _exit(self, node: yaml.Node, subject: str, key: str) -> Exit | None:
        self.nodes.mark(key, node)
        entries = self.nodes.mapping(node, subject, _EXIT_KEYS, ("guard", "target"))
        if entries is None:
            return None
        for element in ("guard", "target", "emit", "retry"):
            if element in entries:
                self.nodes.mark(f"{key}/{element}", entries[element])
        guard = self._call(entries["guard"], subject, f"{key}/guard", "an exit's guard") if "guard" in entries else None
        target = self.nodes.text(entries["target"], subject, "an exit's 'target'") if "target" in entries else None
        emit = (
            tuple(
                self.nodes.text(item, subject, "an emitted event")
                for item in self.nodes.items(entries["emit"], subject, "'emit'")
            )
            if "emit" in entries
            else ()
        )
        retry = self._retry(entries["retry"], subject, f"{key}/retry") if "retry" in entries else None
        if guard is None or target is None or None in emit:
            return None
        return Exit(guard, target, emit, retry)  # type: ignore[arg-type]

    def _every_key(self, node: yaml.Node, subject: str, key: str, keys: tuple[str, ...]) -> dict[str, yaml.Node] | None:
        """The entries of a mapping that needs all of ``keys``, each one's line marked, or None after reporting."""
        entries = self.nodes.mapping(node, subject, keys, keys)
        if entries is None or len(entries) < len(keys):
            return None
        for element in keys:
            self.nodes.mark(f"{key}/{element}", entries[element])
        return entries

    def _retry(self, node: yaml.Node, subject: str, key: str) -> Retry | None:
        entries = self._every_key(node, subject, key, _RETRY_KEYS)
        if entries is None:
            return None
        counter = self.nodes.text(entries["counter"], subject, "a retry's 'counter'")
        limit = self.nodes.value(entries["limit"]) if isinstance(entries["limit"], yaml.ScalarNode) else None
        exhausted = self.nodes.text(entries["exhausted"], subject, "a retry's 'exhausted'")
        if counter is None or exhausted is None:
            return None
        return Retry(counter, limit, exhausted)  # type: ignore[arg-type]

    def _timeout(self, node: yaml.Node, subject: str, key: str) -> Timeout | None:
        self.nodes.mark(key, node)
        entries = self._every_key(node, subject, key, _TIMEOUT_KEYS)
        if entries is None:
            return None
        seconds = self.nodes.number(entries["seconds"], subject, "a timeout's 'seconds'")
        target = self.nodes.text(entries["target"], subject, "a timeout's 'target'")
        if seconds is None or target is None:
            return None
        return Timeout(seconds, target)

    def _terminals(self, node: yaml.Node) -> tuple[Terminal, ...]:
        self.nodes.mark("terminals", node)
        kinds = {kind.value: kind for kind in TerminalKind}
        if not isinstance(node, yaml.MappingNode):
            self.nodes.problem(
                node, "'terminals'", f"must be a mapping NAME: {' or '.join(kinds)}, got {article(node)}"
            )
            return ()
        terminals = []
        for name_node, kind_node in node.value:
            name = self.nodes.text(name_node, "'terminals'", "a terminal's name")
            kind = self.nodes.text(kind_node, "'terminals'", "a terminal's kind")
            if name is None or kind is None:
                continue
            self.nodes.mark(f"terminals/{name}", name_node)
            if kind not in kinds:
                self.nodes.problem(
                    kind_node, f"terminal {name!r}", f"unknown kind {kind!r}; valid kinds: {', '.join(kinds)}"
                )
                continue
            terminals.append(Terminal(name, kinds[kind]))
        return tuple(terminals)

    def _catalog(self, node: yaml.Node | None) -> tuple[Catalog, str | None]:
        if node is None:
            return CATALOG, None
        self.nodes.mark("catalog", node)
        reference = self.nodes.text(node, "'catalog'", "the catalog")
        if reference is None:
            return CATALOG, None
        catalog, message = import_catalog(reference, self.folder)
        if catalog is None:
            self.nodes.problem(node, "'catalog'", message)
            return CATALOG, None
        return catalog, reference
