"""Readings of a world's physics state, computed at most once between two steps."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from fsmcore.geometry import Vector

_T = TypeVar("_T")


class Readings(dict[str, object]):
    """The readings taken since the last physics step, by name.

    A world clears it after every step (and whenever it changes the state
    otherwise); within a control tick, the controller, the machine's guards,
    the monitors and the trace then share one computation of each reading.
    """

    def get_or(self, key: str, compute: Callable[[], _T]) -> _T:
        """The reading ``key``, computed by ``compute`` if this state has not been read yet."""
        if key not in self:
            self[key] = compute()
        return self[key]  # type: ignore[return-value]

    def array(self, key: str, compute: Callable[[], Vector]) -> Vector:
        """Like ``get_or``, for an array, returned read-only so that no reader changes what the next one reads."""

        def frozen() -> Vector:
            value = compute()
            value.flags.writeable = False
            return value

        return self.get_or(key, frozen)

    def scoped(self, prefix: str) -> ReadingScope:
        """The readings of one robot of several: the same store, each key prefixed (nothing for the first robot)."""
        return ReadingScope(self, prefix)


class ReadingScope:
    """A robot's view of a world's ``Readings``: its keys prefixed, so that two robots never share a reading."""

    def __init__(self, readings: Readings, prefix: str) -> None:
        self._readings = readings
        self._prefix = prefix

    def get_or(self, key: str, compute: Callable[[], _T]) -> _T:
        """``Readings.get_or`` under this robot's prefix."""
        return self._readings.get_or(self._prefix + key, compute)

    def array(self, key: str, compute: Callable[[], Vector]) -> Vector:
        """``Readings.array`` under this robot's prefix."""
        return self._readings.array(self._prefix + key, compute)
