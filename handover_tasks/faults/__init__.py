"""Faults on purpose: the catalog of named faults a run or a sweep injects (``docs/faults.md``).

``FAULTS`` holds every fault, registered by the modules below as they are
imported; ``parse_fault`` reads ``NAME[:KEY=VALUE,...]``; ``injections`` turns
a run's choices into the hooks ``session.run_handover`` passes each part of the
run through (``hooks``).
"""

from __future__ import annotations

from collections.abc import Sequence

from handover_tasks.faults import person, robot, sensing, tracker
from handover_tasks.faults.catalog import FAULTS, Fault, FaultChoice, FaultError, Param, parse_fault
from handover_tasks.faults.hooks import Injection, Injections

_REGISTERING = (tracker, sensing, robot, person)
"""Imported for their registrations (``handover list faults`` prints them in the order imported)."""


def injections(choices: Sequence[FaultChoice], seed: int) -> Injections:
    """The injections of a run's faults; each draws from the run's ``seed`` (``FaultChoice.injection``)."""
    return Injections([choice.injection(seed, index) for index, choice in enumerate(choices)])


__all__ = [
    "FAULTS",
    "Fault",
    "FaultChoice",
    "FaultError",
    "Injection",
    "Injections",
    "Param",
    "injections",
    "parse_fault",
]
