"""The template of every engine's world: ``step``, the grasp protocol and the start pose, written once.

``EngineWorld`` owns the order of things, as py_trees' ``Behaviour.tick`` owns a
tick and dm_control's composer environment owns its loop; an engine's world
subclasses it and implements only the hooks below, each a small engine-specific
piece that the template calls at one point and for one purpose.

A world is built in this order: the spec's engine-neutral model
(``backends.model.build_model``), ``_build`` (the engine's bodies and the three
parts), ``_sync``, the start pose (the hand at rest, a giver's pads closed on the object:
``_place_pads``; the hand's first command reads its pose), ``_sync``, then the first contacts
(``_touching_pads``).

``step(steps)`` then runs, every control tick:

1. the grasps (``backends.grasping``): each grasper's latch is updated from the
   contacts and loads of the last step and from whether it squeezes;
   ``_disengage`` and then ``_engage`` make or break the constraints it decides,
   and its changes (engage, release, slip, break) become ``latch_events``;
2. ``_advance(steps)``: the engine steps with the commands held;
3. the loads: ``_grasp_load`` for each engaged grasper;
4. ``_sync``, and the readings of the last state are forgotten;
5. the contacts: ``_touching_pads``;
6. the stability check: ``_engine_warning``, then ``_speeds``.

Hooks may touch the engine's state only where their docstring says so; all the
others only read it.
"""

from __future__ import annotations

import math
from abc import abstractmethod

import numpy as np
from typing_extensions import override

from backends.grasping import Grasps
from backends.hand import ServoHand
from backends.model import build_model, pad_opening_on_object
from backends.palm import PalmSensor
from backends.readings import Readings
from fsmcore.engine.interfaces import FreeFlyer, HandCommand, Holder, LatchEvent, World
from fsmcore.engine.scene import SceneSpec
from fsmcore.geometry import Vector

UNSTABLE_SPEED = 50.0
"""Any speed the engine reports faster than this (m/s or rad/s) means the simulation has blown up."""


class EngineWorld(World):
    """A handover scene in one engine, built from a ``SceneSpec``; the engine implements the hooks.

    Attributes:
        spec: the scene.
        neutral: the scene as the engine-neutral model every engine translates.
        palm: the palm's placement sensor, built from ``neutral``.
        readings: the readings of the current state, shared by the world and its parts; cleared by ``step``.
    """

    hand: ServoHand
    speeds_of = "a body or joint"
    """What ``_speeds`` measures, as the report of a blow-up names it (``"a joint"``, ...)."""

    def __init__(self, spec: SceneSpec) -> None:
        self.spec = spec
        self.neutral = build_model(spec)
        self.palm = PalmSensor(self.neutral, spec)
        self.readings = Readings()
        self._grasps = Grasps.of_scene(spec)
        self._unstable: str | None = None
        self._latch_events: list[LatchEvent] = []
        self._build()
        self._sync()
        self._start_hand()
        self._sync()
        self.readings.clear()
        self._grasps.touching(self._touching_pads())

    def _start_hand(self) -> None:
        """Hold the hand at its rest pose; a giver's hand starts closed around the object."""
        layout = self.spec.layout
        closure = 0.0
        if layout.hand_holds_object:
            self._place_pads(pad_opening_on_object(self.spec))
            closure = 1.0
        self.hand.command(HandCommand(0.0, layout.hand, closure))

    @override
    def step(self, steps: int) -> None:
        if steps < 1:
            raise ValueError(f"steps must be at least 1, got {steps}")
        self._update_grasps()
        self._advance(steps)
        for grasper, latch in self._grasps.latches.items():
            self._grasps.loads[grasper] = self._grasp_load(grasper) if latch.engaged else 0.0
        self._sync()
        self.readings.clear()
        self._grasps.touching(self._touching_pads())
        self._check_stability()

    def _update_grasps(self) -> None:
        squeezing = {"robot": self.gripper.commanded_closed(), "human": self.hand.commanded_closure() > 0.0}
        squeezing.update({partner.name: partner.gripper.commanded_closed() for partner in self.partners})
        engage, release, self._latch_events = self._grasps.update(squeezing, self.time)
        for grasper in release:
            self._disengage(grasper)
        for grasper in engage:
            self._engage(grasper)

    def _check_stability(self) -> None:
        if self._unstable is not None:
            return
        warning = self._engine_warning()
        fastest = float(np.abs(self._speeds()).max())  # NaN propagates, so a non-finite state is seen
        if warning is not None:
            self._unstable = warning
        elif not math.isfinite(fastest):
            self._unstable = f"non-finite state at t={self.time:.3f} s"
        elif fastest > UNSTABLE_SPEED:
            self._unstable = f"{self.speeds_of} moves faster than {UNSTABLE_SPEED} m/s or rad/s at t={self.time:.3f} s"

    @property
    @override
    def timestep(self) -> float:
        return self.spec.timestep

    @override
    def holder(self) -> Holder:
        return self._grasps.holder()

    @override
    def holding(self) -> frozenset[str]:
        return self._grasps.holding()

    @override
    def latch_events(self) -> tuple[LatchEvent, ...]:
        return tuple(self._latch_events)

    @override
    def instability(self) -> str | None:
        return self._unstable

    def object_in_palm(self, robot: FreeFlyer | None = None) -> bool:
        """The palm's sensor of ``robot`` (default the first) sees the object (``backends.palm``).

        Every engine's ``Gripper.object_detected``.
        """
        return self.palm.sees((robot or self.robot).ee_pose(), self.object_pose())

    # The hooks, in the order a world calls them.

    @abstractmethod
    def _build(self) -> None:
        """Make the engine's scene from ``self.neutral`` and set ``robot``, ``gripper``, ``hand`` and ``partners``.

        Runs once, first in the constructor (``spec``, ``neutral`` and ``readings`` are set); it owns
        the engine's state.
        """

    @abstractmethod
    def _place_pads(self, opening: float) -> None:
        """Put both of the hand's pad joints at ``opening`` (m), at rest: a giver's grip on the object.

        Runs once, in the constructor after ``_build``, when the layout has the hand hold the object.
        May set the pads' joint positions and whatever the engine must recompute so that the next
        ``_touching_pads`` sees the pads on the object.
        """

    def _sync(self) -> None:
        """Bring what the readings read up to date with the state; nothing by default.

        Runs in the constructor before the first contacts are read, and in every step after the loads.
        May run the engine's position and velocity stages (MuJoCo's ``mj_step1``), not advance time.
        """

    @abstractmethod
    def _touching_pads(self) -> frozenset[str]:
        """The pads (``backends.model.PAD_GRASPER``'s names) in contact with the object now.

        Runs after every ``_sync`` (each step and in the constructor). Reads the engine's contacts only.
        """

    @abstractmethod
    def _engage(self, grasper: str) -> None:
        """Fix the object to ``grasper`` (``"robot"``, ``"human"`` or a partner's name) where it is now.

        Runs at the start of a step, when the grasper's latch engages, after any ``_disengage``. May
        create or switch on the engine's grasp constraint.
        """

    @abstractmethod
    def _disengage(self, grasper: str) -> None:
        """Remove ``grasper``'s grasp constraint.

        Runs at the start of a step when the latch lets go (a pad lost contact, the grasper stopped
        squeezing, or the load broke it). May remove or switch off the constraint only.
        """

    @abstractmethod
    def _advance(self, steps: int) -> None:
        """Advance the engine by ``steps`` physics steps with the commands held since the last tick.

        Runs once per step after the grasps are updated. May step the engine, apply again what the
        engine forgets between its steps (external forces, servo torques) and keep the clock; must
        leave the constraint forces of the last physics step readable by ``_grasp_load``.
        """

    @abstractmethod
    def _grasp_load(self, grasper: str) -> float:
        """The force (N) that ``grasper``'s engaged constraint carried in the last physics step.

        Runs after ``_advance``, for each engaged grasper. Reads the constraint's solution only.
        """

    def _engine_warning(self) -> str | None:
        """Why the engine itself reported the state untrustworthy in the last step, or None (the default).

        Runs at the end of every step until the world has been found unstable. Reads only.
        """
        return None

    @abstractmethod
    def _speeds(self) -> Vector:
        """The speeds (m/s, rad/s) whose size tells a blow-up: bodies, joints, whatever the engine integrates.

        Runs at the end of every step until the world has been found unstable. Reads only.
        """
