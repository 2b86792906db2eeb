"""Checks of configuration values, raising errors that name the value and what would be right."""

from __future__ import annotations

import math


def require_positive_finite(value: float, label: str, shown: object = None) -> None:
    """Refuse ``value`` unless it is a finite number above zero.

    Args:
        value: the number to check.
        label: what the number is, as the message should name it.
        shown: what the message reports as given (``value`` when None), e.g. the tuple ``value`` is from.

    Raises:
        ValueError: ``value`` is zero, negative, infinite or NaN.
    """
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{label} must be a positive finite number, got {value if shown is None else shown!r}")
