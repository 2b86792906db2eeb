"""One handover from names to result: the path ``handover run`` takes.

Parse nothing here: the CLI validates its arguments and calls ``run_handover``;
tests and benchmarks call it directly.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np

from fsmcore.control.impedance import ImpedanceBehavior, diagonal_stiffness
from fsmcore.control.propulsion import PROPULSIONS
from fsmcore.control.robot import Robot
from fsmcore.control.sampling import require_stable_at
from fsmcore.control.thrust_share import share_of
from fsmcore.engine.interfaces import FreeFlyer
from fsmcore.engine.registry import make_world
from fsmcore.engine.scene import Layout, SceneSpec
from fsmcore.episode.hand_source import HandSource
from fsmcore.episode.runner import EpisodeResult, EpisodeRunner, Monitor, RunConfig, TickObserver
from fsmcore.episode.safeguards import ApertureLoss, CheckedGripper, CheckedHandSource
from fsmcore.episode.summary import episode_summary
from fsmcore.errors import ConfigError
from fsmcore.machine.catalog import Catalog
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.context import Episode, Target, Thresholds
from fsmcore.machine.declaration import SequenceSpec
from fsmcore.machine.primitives import CATALOG
from fsmcore.machine.validation import compile_checked
from handover_tasks.arms import ARMS, IMPEDANCE_LAWS, aft_forward
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.faults import FaultChoice, injections
from handover_tasks.metrics import run_metrics
from handover_tasks.participants import make_hand_source
from handover_tasks.participants.recording import samples_from_trace, write_recording
from handover_tasks.run_folder import SUMMARY_FORMAT_VERSION
from handover_tasks.sequences import SequenceOptions
from handover_tasks.tasks import HANDOVER_POSE, MEETING_STANDOFF, TASKS, targets


@dataclass(frozen=True)
class HandoverRun:
    """The choices of one run; every name is one of the registered ones.

    Attributes:
        task: a name registered in ``TASKS``.
        backend: a registered backend name.
        behavior: a name registered in ``BEHAVIORS``.
        participant: a name registered in ``PARTICIPANTS`` that fits the task, ``replay:FILE`` or
            ``leap[:URL]``; None for the task's default.
        seed: draws the participant.
        thresholds: alpha, beta and the rest.
        options: the sequence's open choices.
        config: control rate and time budget.
        scene: the robot, object and hand (the task sets the layout).
        stiffness: overrides the behavior's ``k_D``: (linear N/m, angular N m/rad).
        damping_ratio: overrides the behavior's damping ratio.
        sequence: replaces the task's sequence: a user's declaration, or one already validated and
            compiled (a sequence file's, ``sequence_files.load(...).compiled``); the task still gives
            the layout, targets and success criterion.
        catalog: where a declared ``sequence``'s primitives come from (a compiled one has its own).
        propulsion: a key of ``fsmcore.control.propulsion.PROPULSIONS``: ideal (the paper's) or astrobee.
        arm: a name registered in ``ARMS``: the paper's fixed arm, or Astrobee's (deployed and stowed
            by the task's sequence, which ``options`` then asks for).
        impedance_law: a name registered in ``IMPEDANCE_LAWS``: the paper's fixed-arm law or whole-body.
        partner_sequence: replaces the partner robot's sequence in a task with one (robot-to-robot),
            e.g. the scripted miss ``sequences.robot_to_robot_receiver(impatient=True)``.
        saturation_aware: the saturation-aware impedance law (``fsmcore.control.thrust_share``): the
            behavior gets a share of the thrust in proportion to its stiffness, its wrench kept in direction.
        faults: injected into the run, in order (``handover_tasks.faults``; ``docs/faults.md``).
    """

    task: str = "robot-to-human"
    backend: str = "mujoco"
    behavior: str = "rigid"
    participant: str | None = None
    seed: int = 0
    thresholds: Thresholds = field(default_factory=Thresholds)
    options: SequenceOptions = field(default_factory=SequenceOptions)
    config: RunConfig = field(default_factory=RunConfig)
    scene: SceneSpec = field(default_factory=SceneSpec)
    stiffness: tuple[float, float] | None = None
    damping_ratio: float | None = None
    sequence: SequenceSpec | CompiledSequence | None = None
    catalog: Catalog = CATALOG
    propulsion: str = "ideal"
    arm: str = "paper"
    impedance_law: str = "fixed-arm"
    partner_sequence: SequenceSpec | None = None
    saturation_aware: bool = False
    faults: tuple[FaultChoice, ...] = ()

    def __post_init__(self) -> None:
        self.impedance()  # refuses, before anything runs, gains the control rate cannot hold
        ARMS.entry(self.arm)
        IMPEDANCE_LAWS.entry(self.impedance_law)

    @property
    def perching(self) -> bool:
        """The robot carries Astrobee's arm."""
        return ARMS[self.arm] is not None

    def robot_scene(self) -> SceneSpec:
        """``scene`` with the chosen arm on the robot (the layout is still the task's to set)."""
        if not self.perching:
            return self.scene
        return replace(self.scene, robot=replace(self.scene.robot, perching=ARMS[self.arm]))

    def sequence_options(self) -> SequenceOptions:
        """``options``, asking the task's sequence to deploy and stow Astrobee's arm when the robot has it."""
        return replace(self.options, perching_arm=True) if self.perching else self.options

    def layout(self) -> Layout:
        """The task's layout; with Astrobee's arm every robot turned to face with its aft bay (``aft_forward``)."""
        layout = TASKS[self.task].layout(self.scene.object)
        if not self.perching:
            return layout
        partners = tuple(aft_forward(start) for start in layout.partners)
        return replace(layout, robot_base=aft_forward(layout.robot_base), partners=partners)

    def targets(self) -> Mapping[str, Target]:
        """The task's named targets, for ``move_to``; two robots meet straight in (``MEETING_STANDOFF``)."""
        return targets(HANDOVER_POSE, self.options.retreat, self._standoff)

    @property
    def _standoff(self) -> float | None:
        return None if TASKS[self.task].partner is None else MEETING_STANDOFF

    @cached_property
    def compiled(self) -> CompiledSequence:
        """The sequence this run runs, validated against the task's targets and compiled, once per run.

        The given ``sequence`` (a compiled one as it is), else the task's with ``options``. The
        episode and a live diagram share it.

        Raises:
            SequenceError: the declaration does not validate.
        """
        if isinstance(self.sequence, CompiledSequence):
            return self.sequence
        declaration = self.sequence if self.sequence is not None else TASKS[self.task].build(self.sequence_options())
        return compile_checked(declaration, self.catalog, targets=self.targets().keys())

    @cached_property
    def compiled_partners(self) -> tuple[CompiledSequence, ...]:
        """The partner robots' sequences (the task's ``partner``), validated and compiled; none without one."""
        partner = TASKS[self.task].partner
        if partner is None:
            return ()
        declaration = self.partner_sequence or partner.build(self.sequence_options())
        return (compile_checked(declaration, self.catalog, targets=self.targets().keys()),)

    def partner_targets(self) -> Mapping[str, Target]:
        """The partner robot's named targets: the handover is its meeting point with the first robot."""
        partner = TASKS[self.task].partner
        if partner is None:
            raise ConfigError(f"task {self.task} has no partner robot")
        return targets(partner.meeting(HANDOVER_POSE, self.scene.object), self.options.retreat, self._standoff)

    def impedance(self) -> ImpedanceBehavior:
        """The behavior with this run's overrides applied, stable at the run's control rate.

        Raises:
            ConfigError: the stiffness breaks the sampling bound (``fsmcore.control.sampling``).
        """
        chosen = BEHAVIORS[self.behavior]
        if self.stiffness is not None or self.damping_ratio is not None:
            stiffness = chosen.stiffness if self.stiffness is None else diagonal_stiffness(*self.stiffness)
            chosen = ImpedanceBehavior(chosen.name, stiffness, None, self.damping_ratio or chosen.damping_ratio)
        if self.saturation_aware:
            chosen = replace(chosen, thrust_share=share_of(float(chosen.stiffness[0, 0])))
        require_stable_at(chosen, self.config.control_rate)
        return chosen

    @property
    def participant_name(self) -> str:
        """The participant used: the chosen one or the task's default."""
        return self.participant or TASKS[self.task].default_participant

    def labels(self) -> dict[str, object]:
        """The run's identity, as ``summary.json`` starts."""
        return {
            "task": self.task,
            "sequence": self.compiled.sequence.name,
            "backend": self.backend,
            "behavior": self.behavior,
            "participant": self.participant_name,
            "seed": self.seed,
            "stiffness_diagonal": np.diag(self.impedance().stiffness).tolist(),
            "alpha": self.thresholds.alpha,
            "beta": self.thresholds.beta,
            "release_rule": self.options.release_rule.value,
            "control_rate_hz": self.config.control_rate,
            "propulsion": self.propulsion,
            # Named only when not the paper's, so that the paper's runs keep their summaries.
            **({"arm": self.arm} if self.perching else {}),
            **({"impedance": self.impedance_law} if IMPEDANCE_LAWS[self.impedance_law] is not None else {}),
            "thrust_share": self.impedance().thrust_share,
            "faults": [fault.text for fault in self.faults],
        }


def run_handover(
    run: HandoverRun,
    hand_source: HandSource | None = None,
    observers: Sequence[TickObserver] = (),
    monitors: Sequence[Monitor] | None = None,
) -> EpisodeResult:
    """Build the scene in the chosen backend, run the run's compiled sequence once and judge it.

    Args:
        run: the choices.
        hand_source: drives the hand instead of the one ``run.participant`` names.
        observers: see every control tick (viewers, video).
        monitors: checked at every tick instead of the default ones (the hand-force limit and every
            invariant of ``fsmcore.episode.monitors``); they keep state, so pass fresh ones for each episode.

    The run's faults enter through their hooks (``handover_tasks.faults.hooks``), and the hand source
    and the gripper the sequence reads pass through the safeguards (``fsmcore.episode.safeguards``).

    Raises:
        SequenceError: the sequence does not validate (``HandoverRun.compiled``); nothing has run.
        HandSourceError: when the hand source cannot start (a tracker that does not answer).
        UnfitParticipantError: ``run.participant`` names a scripted participant that does not fit the task.
    """
    task = TASKS[run.task]
    faults = injections(run.faults, run.seed)
    spec = faults.scene(run.robot_scene().with_layout(run.layout()))
    compiled = run.compiled
    source = CheckedHandSource(faults.hand_source(hand_source or make_hand_source(run.participant_name, task=run.task)))
    world = make_world(run.backend, spec)
    try:

        def clock() -> float:
            return world.time

        plant = faults.plant(world.robot, clock)
        robot = Robot(plant, propulsion=faults.propulsion(PROPULSIONS[run.propulsion]()))
        whole_body = IMPEDANCE_LAWS[run.impedance_law]
        episode = Episode(world, robot, run.impedance(), run.thresholds, run.targets(), whole_body=whole_body)
        episode.gripper = gripper = CheckedGripper(faults.gripper(world.gripper, clock), clock)
        episode.pull_error = faults.pull_error(episode.pull_error, clock)
        partners = [
            (
                partner_compiled,
                Episode(
                    world,
                    Robot(partner.robot, propulsion=PROPULSIONS[run.propulsion]()),
                    run.impedance(),
                    run.thresholds,
                    run.partner_targets(),
                    whole_body=whole_body,
                    gripper=partner.gripper,
                    log=episode.log,
                    name=partner.name,
                ),
            )
            for partner, partner_compiled in zip(world.partners, run.compiled_partners, strict=True)
        ]
        runner = EpisodeRunner(
            world,
            compiled,
            episode,
            source,
            task.judge(HANDOVER_POSE, run.thresholds),
            HANDOVER_POSE,
            run.config,
            monitors=monitors,
            observers=observers,
            watches=(ApertureLoss(gripper),),
            seed=run.seed,
            partners=partners,
        )
        result = runner.run()
        result.extra.update(source.report())
        if run.perching:
            result.extra["arm_at_end"] = _arm_at_end(world.robot)
            if partners:
                arms = {partner.name: _arm_at_end(partner.robot) for partner in world.partners}
                result.extra["partner_arm_at_end"] = arms
        if partners:
            result.extra["object_held_by"] = sorted(world.holding())
            result.extra["partner_sequences"] = [compiled.sequence.name for compiled in run.compiled_partners]
        return result
    finally:
        world.close()


def _arm_at_end(robot: FreeFlyer) -> dict[str, float]:
    """A robot's arm angles (rad) when the episode ended, by joint name, as ``summary.json`` gives them."""
    return dict(zip(("tilt", "pan"), robot.arm_joint_positions().tolist(), strict=True))


def write_outputs(run: HandoverRun, result: EpisodeResult, out: Path) -> list[Path]:
    """Write ``summary.json``, ``trace.csv`` and ``hand.csv`` into ``out`` (created if needed); return the paths.

    A run with partner robots also writes their series, ``partners.csv`` (``fsmcore.episode.crew``).

    ``summary.json`` starts with its ``format_version`` and ends with the handovers' ``metrics`` (between
    two robots, the metrics that apply to two robots: ``handover_tasks.metrics.robots``).

    ``hand.csv`` is the hand's commanded motion as a recording (``participants.recording``):
    ``--participant replay:OUT/hand.csv`` replays the run's person.
    """
    out.mkdir(parents=True, exist_ok=True)
    summary = out / "summary.json"
    content = {"format_version": SUMMARY_FORMAT_VERSION, **episode_summary(result, run.labels())}
    content["metrics"] = run_metrics(result.trace, 1.0 / run.config.control_rate, result.crew)
    summary.write_text(json.dumps(content, indent=2) + "\n")
    series = out / "trace.csv"
    result.trace.write_csv(series)
    hand = out / "hand.csv"
    write_recording(hand, samples_from_trace(result.trace))
    if result.crew is None:
        return [summary, series, hand]
    crew = out / "partners.csv"
    result.crew.write_csv(crew)
    return [summary, series, hand, crew]
