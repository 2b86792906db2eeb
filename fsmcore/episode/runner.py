"""Run one episode: tick the machine, the controller and the person at the control rate.

One control tick, in order: the hand source commands the hand; the machine
steps (a state timeout, else the first exit whose guard holds, whose target's
actions then run); the robot's controller applies its wrench; the trace records
the row; each monitor checks, then the robot's watches (its propulsion watch,
``fsmcore.episode.propulsion_watch``, and any the run adds, such as a lost sensor's,
``fsmcore.episode.safeguards``; the first violation or fault aborts the episode); each tick
observer sees the episode. Between two ticks the physics advances by a whole
number of its own steps with every command held. A scene with partner robots (``World.partners``)
runs one machine per robot: each steps after the first robot's, each robot's controller after the
first's, and the partners' series is recorded after the trace's row (``fsmcore.episode.crew``); the
runtime monitors watch the first robot's machine, then each partner's invariants
(``fsmcore.episode.monitors.invariants`` of its sequence: its arm's limits too) watch its own.
All times are simulated: state timeouts, the episode's time budget and the trace count
``World.time``; the wall clock only reports how long the run took. After every step the
world's grip changes (``World.latch_events``) join the episode's event log. Every episode ends with a cause
(``fsmcore.episode.causes.Cause``, the first that applies; ``docs/outcomes.md``)
and the outcome it implies:

* ``aborted`` (cause ``aborted``): a terminal of kind ABORTED was reached, a
  runtime monitor fired, the propulsion watch saw a fault, the physics went unstable, or a
  controller hit a singularity;
* ``timeout`` (cause ``timeout``): a state or the whole episode ran out of time;
* ``success`` (cause ``success``): the sequence reached a finished terminal along
  its declared path (no state timed out, no retry limit ran out), no grip was torn
  open, and the task's criterion, read from the physics, holds;
* ``failed``: any other cause.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from fsmcore.checks import require_positive_finite
from fsmcore.control.rate import ASTROBEE_CONTROL_RATE, steps_per_tick
from fsmcore.engine.interfaces import Holder, World
from fsmcore.episode.causes import Cause, forced_extraction, grip_detail
from fsmcore.episode.crew import CrewTrace
from fsmcore.episode.hand_source import HandSource, SceneView
from fsmcore.episode.monitors import HandForceLimit, invariants
from fsmcore.episode.propulsion_watch import PropulsionWatch
from fsmcore.episode.trace import COLUMNS, Trace
from fsmcore.geometry import Pose
from fsmcore.machine.compiler import RETRY_LIMIT_TRIGGER, TIMEOUT_TRIGGER, CompiledExit, CompiledSequence
from fsmcore.machine.context import Episode, MissingReadingError
from fsmcore.machine.declaration import TerminalKind
from fsmcore.machine.events import Event

LOST_DISTANCE = 0.10
"""An object nobody holds counts as lost once it is this far (m) from both graspers."""


class Outcome(enum.StrEnum):
    """How an episode ended."""

    SUCCESS = "success"
    FAILED = "failed"
    TIMEOUT = "timeout"
    ABORTED = "aborted"


@dataclass(frozen=True)
class Verdict:
    """A task's judgement of the final physical state."""

    success: bool
    reasons: tuple[str, ...] = ()
    wanted_holder: Holder | None = None
    """Who the task wants to hold the object at the end, if it says: tells the cause ``wrong_holder``."""


OUTCOMES = {
    Cause.SUCCESS: Outcome.SUCCESS,
    Cause.TIMEOUT: Outcome.TIMEOUT,
    Cause.ABORTED: Outcome.ABORTED,
}
"""The outcome of each cause that is not ``failed``."""


SuccessCriterion = Callable[[World, Trace], Verdict]
"""The task's judgement: called once, after the last tick (not when the physics went unstable).

It may read the world and the trace; it must not change the world.
"""


class Monitor(Protocol):
    """A runtime invariant, checked at every control tick (see the module's tick order)."""

    @property
    def name(self) -> str:
        """Identifies the invariant in the abort reason and the trace."""
        ...

    def check(self, episode: Episode) -> str | None:
        """A description of the violation, or None while the invariant holds.

        Called once per tick in the runner's order of monitors, after the machine has
        stepped, the controller has run and the trace has recorded the tick's row; not
        called again in a tick once an earlier monitor has found a violation. It may read
        the episode (world, robot, gripper, events, counters) and keep its own state
        between ticks; it must not change the world, the robot or the event log: the
        runner records the abort.
        """
        ...


class TickObserver(Protocol):
    """Sees the episode at every control tick: viewers, video, loggers, a live diagram."""

    def on_tick(self, episode: Episode) -> None:
        """Called once per tick, last: after the monitors, and only if none has aborted the episode.

        It may read anything, render and keep its own state; it must not change the world,
        the robot or the event log. Wall-clock pacing belongs here, never in the episode's time.
        """
        ...


@dataclass(frozen=True)
class RunConfig:
    """Rates and budgets of an episode.

    Attributes:
        control_rate: ticks of machine, controller and hand source per simulated second
            (Astrobee's GNC runs at 62.5 Hz).
        time_budget: simulated seconds after which the episode ends as a timeout.
    """

    control_rate: float = ASTROBEE_CONTROL_RATE
    time_budget: float = 240.0

    def __post_init__(self) -> None:
        for name in ("control_rate", "time_budget"):
            require_positive_finite(getattr(self, name), name)

    def steps_per_tick(self, timestep: float) -> int:
        """Physics steps between two control ticks (``fsmcore.control.rate.steps_per_tick``)."""
        return steps_per_tick(self.control_rate, timestep)


@dataclass
class EpisodeResult:
    """Everything a run produced."""

    outcome: Outcome
    cause: Cause
    reason: str
    verdict: Verdict
    trace: Trace
    sim_time: float
    wall_time: float
    ticks: int
    retries: int
    holder_at_end: Holder
    object_lost: bool
    max_hand_force: float
    extra: dict[str, object] = field(default_factory=dict)
    crew: CrewTrace | None = None
    """The partner robots' series, in a run with partners (``World.partners``)."""

    @property
    def success(self) -> bool:
        """The outcome is success."""
        return self.outcome is Outcome.SUCCESS


class _Model:
    """The object whose ``state`` the ``transitions`` machine keeps."""

    state: str
    trigger: Callable[[str], bool]
    """Added by the machine: fires the named trigger."""


class EpisodeRunner:
    """Runs one compiled sequence on one world with one hand source.

    Args:
        world: a freshly built world (the runner steps and finally closes nothing: the caller owns it).
        sequence: the compiled sequence.
        episode: the context primitives act on (its world must be ``world``).
        hand_source: the person.
        success: the task's criterion.
        handover_pose: where the handover happens, shown to the hand source.
        config: rates and budget.
        monitors: invariants checked at every tick, in order, after the trace row; by default the
            hand-force limit and every invariant of ``fsmcore.episode.monitors``, fresh for this episode.
        watches: checked at every tick after the propulsion watch, for faults rather than violations
            (their aborts count as no invariant's): the first robot's alone.
        observers: called at every tick after the monitors, in order.
        seed: seeds the hand source's random generator.
        partners: a machine for each of the world's further robots (``World.partners``, in order): its
            compiled sequence and its episode (named after the partner, sharing ``episode``'s log). Each
            tick every machine steps, the first robot's first, then every robot's controller; the
            episode ends once every machine is in a terminal, and a partner's abort, timeout or
            exhausted retries are the episode's. Each partner's invariants watch it after ``monitors``
            (none when ``monitors`` is given: those replace the defaults for the first robot alone).
    """

    def __init__(
        self,
        world: World,
        sequence: CompiledSequence,
        episode: Episode,
        hand_source: HandSource,
        success: SuccessCriterion,
        handover_pose: Pose,
        config: RunConfig | None = None,
        monitors: Sequence[Monitor] | None = None,
        observers: Sequence[TickObserver] = (),
        watches: Sequence[Monitor] = (),
        seed: int = 0,
        partners: Sequence[tuple[CompiledSequence, Episode]] = (),
    ) -> None:
        self.world = world
        self.sequence = sequence
        self.episode = episode
        self.hand_source = hand_source
        self.success = success
        self.config = config or RunConfig()
        self.monitors = tuple(monitors) if monitors is not None else (HandForceLimit(), *invariants(sequence))
        self.observers = tuple(observers)
        self.watches = (PropulsionWatch(), *watches)
        """This robot's fault detectors (its propulsion's first), judged after the monitors (their aborts are no
        violations)."""
        self.view = SceneView(world, handover_pose)
        self.rng = np.random.default_rng(seed)
        self._model = _Model()
        self._machine = sequence.build(self._model, self._entered)
        self._state = sequence.states[sequence.initial]
        self._abort_reason: str | None = None
        self._timed_out = False
        self._unstable = False
        self.trace = Trace(episode.log, int(self.config.time_budget * self.config.control_rate) // 4)
        # A partner's own invariants watch its machine and its arm; monitors given instead of the
        # defaults (a test's) are the first robot's alone.
        self.partners = tuple(
            EpisodeRunner(
                world,
                compiled,
                crewmate,
                hand_source,
                success,
                handover_pose,
                self.config,
                invariants(compiled) if monitors is None else (),
            )
            for compiled, crewmate in partners
        )
        self.crew = CrewTrace([(runner.episode.name, runner.episode.robot) for runner in self.partners])
        """The partners' series (empty without partners)."""

    @property
    def state(self) -> str:
        """The current leaf or terminal's path."""
        return self._state.path

    def _entered(self, path: str) -> None:
        episode = self.episode
        episode.entered(path)
        self._state = self.sequence.states[path]
        for action in self._state.actions:
            action(episode)

    def _fire(self, trigger: str) -> None:
        self._model.trigger(trigger)

    def _take(self, exit_: CompiledExit) -> None:
        episode = self.episode
        for event in exit_.emit:
            episode.emit(event)
        if exit_.retry is not None:
            count = episode.counters.get(exit_.retry.counter, 0) + 1
            if count > exit_.retry.limit:
                episode.emit(Event.RETRY_LIMIT, f"{exit_.retry.counter} tried {exit_.retry.limit} times")
                self._fire(RETRY_LIMIT_TRIGGER)
                return
            episode.counters[exit_.retry.counter] = count
            episode.emit(Event.RETRY, f"{exit_.retry.counter} {count}/{exit_.retry.limit}")
        self._fire(exit_.trigger)

    def _step_machine(self) -> None:
        state = self._state
        episode = self.episode
        if state.timeout is not None and episode.time_in_state >= state.timeout:
            episode.emit(Event.TIMEOUT, f"{state.path} after {state.timeout:g} s")
            self._timed_out = True
            self._fire(TIMEOUT_TRIGGER)
            return
        try:
            taken = next((exit_ for exit_ in state.exits if exit_.guard(episode)), None)
        except MissingReadingError:
            return  # undecided: the state waits for the next reading (or its timeout, or the sensor's loss)
        if taken is not None:
            self._take(taken)

    def _abort(self, reason: str) -> None:
        self._abort_reason = reason
        self.episode.emit(Event.ABORT, reason)

    def _tick(self) -> None:
        command = self.hand_source.command(self.view)
        self.world.hand.command(command)
        self._step_machine()
        for partner in self.partners:
            if partner._state.terminal is None:
                partner._step_machine()
        self.episode.robot.tick(self.world.time)
        for partner in self.partners:
            partner.episode.robot.tick(self.world.time)
        self.trace.record(self.world, self.episode.robot, command)
        if self.partners:
            self.crew.record(self.world)
        for runner in (self, *self.partners):
            for monitor in (*runner.monitors, *runner.watches):
                violation = monitor.check(runner.episode)
                if violation is not None:
                    robot = f"{runner.episode.name}: " if runner.episode.name else ""
                    self._abort(f"{monitor.name}: {robot}{violation}")
                    return
        for observer in self.observers:
            observer.on_tick(self.episode)

    def run(self) -> EpisodeResult:
        """Run the episode to its end and judge it."""
        world = self.world
        steps = self.config.steps_per_tick(world.timestep)
        max_ticks = math.ceil(self.config.time_budget * self.config.control_rate)
        started = time.perf_counter()
        self.hand_source.start(self.view, self.rng)
        ticks = 0
        try:
            self._entered(self.sequence.initial)
            for partner in self.partners:
                partner._entered(partner.sequence.initial)
            while ticks < max_ticks:
                ticks += 1
                self._tick()
                if self._abort_reason is not None or self._all_terminal():
                    break
                world.step(steps)
                for change in world.latch_events():
                    self.episode.log.emit(change.t, change.change, grip_detail(change.grasper, change.detail))
                instability = world.instability()
                if instability is not None:
                    self._unstable = True
                    self._abort(f"unstable simulation: {instability}")
                    break
        except (ArithmeticError, np.linalg.LinAlgError) as error:
            self._abort(f"{type(error).__name__} in state {self.state}: {error}")
        finally:
            self.hand_source.stop()
        out_of_time = self._abort_reason is None and not self._all_terminal()
        if out_of_time:
            self.episode.emit(Event.TIMEOUT, f"episode budget of {self.config.time_budget:g} s")
        return self._judge(ticks, time.perf_counter() - started, out_of_time)

    def _all_terminal(self) -> bool:
        """Every machine (the first robot's and each partner's) is in a terminal."""
        return self._state.terminal is not None and all(p._state.terminal is not None for p in self.partners)

    def _judge(self, ticks: int, wall_time: float, out_of_time: bool) -> EpisodeResult:
        world = self.world
        trace = self.trace
        stable = not self._unstable
        verdict = self.success(world, trace) if stable else Verdict(False, ("the physics went unstable",))
        holder = world.holder() if stable else Holder.NONE
        lost = stable and _object_lost(world, holder)
        cause, reason = self._cause(out_of_time, verdict, holder, lost)
        forces = trace.series[:, COLUMNS.index("hand_force_x") : COLUMNS.index("hand_force_z") + 1]
        return EpisodeResult(
            outcome=OUTCOMES.get(cause, Outcome.FAILED),
            cause=cause,
            reason=reason,
            verdict=verdict,
            trace=trace,
            sim_time=world.time,
            wall_time=wall_time,
            ticks=ticks,
            retries=sum(sum(runner.episode.counters.values()) for runner in (self, *self.partners)),
            holder_at_end=holder,
            object_lost=lost,
            max_hand_force=float(np.linalg.norm(forces, axis=1).max()) if len(forces) else 0.0,
            crew=self.crew if self.partners else None,
        )

    def _cause(self, out_of_time: bool, verdict: Verdict, holder: Holder, lost: bool) -> tuple[Cause, str]:
        """The first cause that applies, in ``Cause``'s order, and the reason given with it."""
        log = self.episode.log
        torn = forced_extraction(log.events, self.trace.column("t"), self.trace.column("hand_target_closure"))
        machines = (self, *self.partners)
        exhausted = next(
            (found for runner in machines if (found := log.first(runner.episode.prefix + Event.RETRY_LIMIT))), None
        )
        judged = "; ".join(verdict.reasons)
        if self._abort_reason is not None:
            return Cause.ABORTED, self._abort_reason
        for runner in machines:
            if runner.sequence.terminal_kind(runner.state) is TerminalKind.ABORTED:
                return Cause.ABORTED, runner._aborted_detail()
        if torn is not None:
            return Cause.FORCED_EXTRACTION, f"the grip was torn open at {torn.t:.3f} s ({torn.detail}); {judged}"
        if out_of_time:
            return Cause.TIMEOUT, f"no terminal within {self.config.time_budget:g} s"
        if any(runner._timed_out for runner in machines):
            return Cause.TIMEOUT, self._timeout_detail()
        if exhausted is not None:
            return Cause.SEQUENCE_INCOMPLETE, f"gave up: {exhausted.detail}; {judged}"
        if verdict.success:
            return Cause.SUCCESS, judged
        if lost:
            return Cause.OBJECT_LOST, judged
        if verdict.wanted_holder is not None and holder is not verdict.wanted_holder:
            return Cause.WRONG_HOLDER, judged
        return Cause.CRITERION_FAILED, judged

    def _aborted_detail(self) -> str:
        """Which state led to the aborted terminal, and the event that took it there."""
        trace = self.trace
        came_from = trace.timeline[-2].path if len(trace.timeline) > 1 else "the start"
        last = trace.events[-1] if trace.events else None
        why = ""
        if last is not None and last.t >= trace.timeline[-1].t:
            why = f" on {last.event}" + (f" ({last.detail})" if last.detail else "")
        return f"reached terminal {self.state} from {came_from}{why}"

    def _timeout_detail(self) -> str:
        timeouts = [entry.detail for entry in self.episode.log.events if entry.event.endswith(Event.TIMEOUT)]
        return f"timed out in {timeouts[0]}" if timeouts else "timed out"


def _object_lost(world: World, holder: Holder) -> bool:
    if holder is not Holder.NONE:
        return False
    pose = world.object_pose()
    graspers = (world.robot.ee_pose(), world.hand.pose(), *(partner.robot.ee_pose() for partner in world.partners))
    nearest = min(pose.distance_to(grasper) for grasper in graspers)
    return nearest > LOST_DISTANCE
