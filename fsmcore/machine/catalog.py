"""The catalog mechanism: ``Primitive`` describes a named action or guard, ``Catalog`` registers them.

An action runs once, when its state is entered; it may command the robot and
gripper and record events. A guard is evaluated at every control tick while its
state is active; it must only read. A guard that needs a reading the robot
does not have (``Episode.aperture`` raises ``MissingReadingError``) decides
nothing: no exit of the state is taken at that tick. Both receive the
``Episode`` and the parameters written in the declaration.

Each primitive carries what a validator needs to know about it: whether it
switches impedance control on or off, whether it belongs to the transfer (and
so needs impedance control on), whether it flies the robot (and so needs
impedance control off), the ranges its numeric parameters must lie in and
which of its parameters name a task target. ``Catalog.action`` and
``Catalog.guard`` are the decorators that register them; the built-in ones are
in ``fsmcore.machine.primitives``, and users extend a copy of that catalog
with their own functions (see ``docs/declaring.md``).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import partial
from typing import Any

from fsmcore.errors import UnknownNameError
from fsmcore.machine.context import Episode
from fsmcore.machine.declaration import Call

ActionFn = Callable[..., None]
GuardFn = Callable[..., bool]


@dataclass(frozen=True)
class Primitive:
    """A catalog entry.

    Attributes:
        name: the name declarations use.
        function: ``function(episode, **params)``.
        summary: one line, from the function's docstring.
        parameters: the keyword parameters it accepts.
        switches_ic: True if it switches impedance control on, False if off, None otherwise.
        needs_ic: it is a transfer step and must run with impedance control on.
        moves_robot: it flies the robot and must run with impedance control off.
        bounds: inclusive (low, high) range of numeric parameters, by parameter name.
        target_params: parameters whose value names one of the task's targets.
    """

    name: str
    function: Callable[..., Any]
    summary: str
    parameters: tuple[str, ...]
    switches_ic: bool | None = None
    needs_ic: bool = False
    moves_robot: bool = False
    bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    target_params: tuple[str, ...] = ()


def _describe(name: str, function: Callable[..., Any], **tags: Any) -> Primitive:
    signature = inspect.signature(function)
    parameters = tuple(signature.parameters)[1:]
    summary = (inspect.getdoc(function) or name).splitlines()[0]
    return Primitive(name, function, summary, parameters, **tags)


class Catalog:
    """Named actions and guards."""

    def __init__(self) -> None:
        self.actions: dict[str, Primitive] = {}
        self.guards: dict[str, Primitive] = {}

    def copy(self) -> Catalog:
        """An independent copy, to extend without changing this one."""
        other = Catalog()
        other.actions = dict(self.actions)
        other.guards = dict(self.guards)
        return other

    def action(
        self,
        name: str | None = None,
        *,
        switches_ic: bool | None = None,
        needs_ic: bool = False,
        moves_robot: bool = False,
        bounds: Mapping[str, tuple[float, float]] | None = None,
        target_params: tuple[str, ...] = (),
    ) -> Callable[[ActionFn], ActionFn]:
        """Decorator: register ``function(episode, **params)`` as an action (the tags are ``Primitive``'s)."""

        def register(function: ActionFn) -> ActionFn:
            key = name or function.__name__
            self.actions[key] = _describe(
                key,
                function,
                switches_ic=switches_ic,
                needs_ic=needs_ic,
                moves_robot=moves_robot,
                bounds=dict(bounds or {}),
                target_params=target_params,
            )
            return function

        return register

    def guard(
        self,
        name: str | None = None,
        *,
        needs_ic: bool = False,
        bounds: Mapping[str, tuple[float, float]] | None = None,
    ) -> Callable[[GuardFn], GuardFn]:
        """Decorator: register ``function(episode, **params) -> bool`` as a guard (the tags are ``Primitive``'s)."""

        def register(function: GuardFn) -> GuardFn:
            key = name or function.__name__
            self.guards[key] = _describe(key, function, needs_ic=needs_ic, bounds=dict(bounds or {}))
            return function

        return register

    def _bind(self, table: Mapping[str, Primitive], kind: str, use: Call) -> Callable[[Episode], Any]:
        primitive = table.get(use.name)
        if primitive is None:
            raise UnknownNameError(f"unknown {kind} {use.name!r}; the catalog has {', '.join(sorted(table))}")
        unknown = sorted(set(use.params) - set(primitive.parameters))
        if unknown:
            accepted = ", ".join(primitive.parameters) or "none"
            raise UnknownNameError(
                f"{kind} {use.name!r} takes no parameter {', '.join(unknown)}; it accepts: {accepted}"
            )
        return partial(primitive.function, **use.params)

    def bind_action(self, use: Call) -> Callable[[Episode], None]:
        """The action ``use`` names, with its parameters applied.

        Raises:
            UnknownNameError: for an unknown action or parameter, listing what exists.
        """
        return self._bind(self.actions, "action", use)

    def bind_guard(self, use: Call) -> Callable[[Episode], bool]:
        """The guard ``use`` names, with its parameters applied.

        Raises:
            UnknownNameError: for an unknown guard or parameter, listing what exists.
        """
        return self._bind(self.guards, "guard", use)
