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
