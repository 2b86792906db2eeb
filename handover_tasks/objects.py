"""The objects a run can hand over, by name (``--object``): the paper's bar and a cargo bag."""

from __future__ import annotations

from fsmcore.engine.scene import CARGO_BAG, ObjectSpec
from handover_tasks.registry import Registry

DEFAULT_OBJECT = "bar"

OBJECTS: Registry[ObjectSpec] = Registry("object")
"""Every object ``--object`` names, in the order ``handover list`` shows them."""

OBJECTS.add(DEFAULT_OBJECT, "a 0.20 m bar of 0.25 kg, grasped at its ends (the paper's object)", ObjectSpec())
OBJECTS.add(
    "cargo-bag",
    "a 0.30 x 0.20 x 0.20 m cargo bag of 3 kg with a 6 cm handle at each end, grasped by its handles",
    CARGO_BAG,
)
