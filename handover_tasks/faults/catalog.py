"""The fault catalog: named, parameterised faults, and the choice of one with its values (``NAME:KEY=VALUE,...``).

A fault is registered in ``FAULTS`` where it is defined (``tracker``,
``sensing``, ``robot``, ``person``), with what it does (its registration's
description), what the robot is expected to do about it, and its parameters,
each with a default and a range. ``parse_fault`` reads the text
``handover run --fault`` and a sweep's ``fault`` axis take; every value is
range-checked there, before anything runs. ``docs/faults.md`` lists them all.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from fsmcore.errors import HandoverError
from handover_tasks.faults.hooks import Injection
from handover_tasks.registry import Registry


class FaultError(HandoverError, ValueError):
    """A fault choice was refused: an unknown name or parameter, or a value out of its range."""


@dataclass(frozen=True)
class Param:
    """One parameter of a fault.

    Attributes:
        name: the key of ``NAME:KEY=VALUE``.
        default: its value when not given.
        low: the smallest value allowed.
        high: the largest value allowed.
        meaning: what it is, with its unit.
        whole: a whole number (an index, a count of ticks).
    """

    name: str
    default: float
    low: float
    high: float
    meaning: str
    whole: bool = False

    def read(self, text: str) -> float:
        """``text`` as this parameter's value.

        Raises:
            FaultError: not a number, not whole where it must be, or outside ``low..high``.
        """
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (self.low <= value <= self.high) or (self.whole and not value.is_integer()):
            kind = "a whole number" if self.whole else "a number"
            raise FaultError(
                f"{self.name} must be {kind} in {self.low:g}..{self.high:g} ({self.meaning}), got {text!r}"
            )
        return value


Make = Callable[[Mapping[str, float], np.random.Generator], Injection]
"""Makes one run's injection from the fault's values and the fault's own random generator."""


@dataclass(frozen=True)
class Fault:
    """A registered fault (its name and what it does are its ``FAULTS`` registration's).

    Attributes:
        expected: what the robot is expected to do about it.
        params: its parameters, in the order ``docs/faults.md`` lists them.
        make: builds the injection of one run.
    """

    expected: str
    params: tuple[Param, ...]
    make: Make

    def param(self, name: str, fault: str) -> Param:
        """The parameter ``name``.

        Raises:
            FaultError: naming the fault's parameters.
        """
        for param in self.params:
            if param.name == name:
                return param
        known = ", ".join(param.name for param in self.params) or "none"
        raise FaultError(f"fault {fault!r} has no parameter {name!r}; its parameters: {known}")


WHEN = (
    Param("after", 1.0, 0.0, 240.0, "earliest start, s of simulated time"),
    Param("before", 15.0, 0.0, 240.0, "latest start, s of simulated time (the start is drawn uniformly between)"),
)
"""The parameters of a fault that starts at a random moment of the episode."""

FAULTS: Registry[Fault] = Registry("fault")
"""Every fault by name, in the order ``handover list faults`` prints them."""


def fault(name: str, description: str, expected: str, *params: Param) -> Callable[[Make], Make]:
    """Register the decorated ``make`` as fault ``name`` (``description``: what it does)."""

    def register(make: Make) -> Make:
        FAULTS.add(name, description, Fault(expected, params, make))
        return make

    return register


@dataclass(frozen=True)
class FaultChoice:
    """One fault chosen for a run, with every parameter's value (the given ones, the rest defaults).

    Attributes:
        name: a name registered in ``FAULTS``.
        given: the values given, by parameter name, in the order given.
    """

    name: str
    given: tuple[tuple[str, float], ...] = ()

    @property
    def values(self) -> dict[str, float]:
        """Every parameter's value, defaults included."""
        chosen = dict(self.given)
        return {param.name: chosen.get(param.name, param.default) for param in FAULTS[self.name].params}

    @property
    def text(self) -> str:
        """The choice as ``--fault`` takes it, parameters in the fault's order (``parse_fault(text) == self``)."""
        chosen = dict(self.given)
        parts = [
            f"{param.name}={chosen[param.name]:.12g}" for param in FAULTS[self.name].params if param.name in chosen
        ]
        return self.name + (":" + ",".join(parts) if parts else "")

    def injection(self, seed: int, index: int) -> Injection:
        """This fault's injection into the run of ``seed``, the ``index``-th fault of the run.

        Its random generator comes from the run's seed, the fault's place and its name, so the same
        run draws the same fault, and two faults of one run draw independently.
        """
        stream = np.random.default_rng([seed, index, zlib.crc32(self.name.encode())])
        return FAULTS[self.name].make(self.values, stream)


def parse_fault(text: str) -> FaultChoice:
    """``NAME[:KEY=VALUE,...]`` as a fault choice, canonical (parameters in the fault's order).

    Raises:
        FaultError: an unknown fault (``UnknownNameError``, listing them) or parameter, a parameter given
            twice, or a value out of its range.
    """
    name, _, rest = text.strip().partition(":")
    try:
        chosen = FAULTS[name]
    except KeyError as error:  # UnknownNameError: a KeyError naming the faults
        raise FaultError(str(error)) from None
    given: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        key, equals, value = item.partition("=")
        if not equals:
            raise FaultError(f"fault {name!r}: {item!r} must be KEY=VALUE")
        param = chosen.param(key.strip(), name)
        if param.name in given:
            raise FaultError(f"fault {name!r}: {param.name} is given twice")
        given[param.name] = param.read(value.strip())
    order = [param.name for param in chosen.params]
    return FaultChoice(name, tuple(sorted(given.items(), key=lambda item: order.index(item[0]))))
