"""The paper's handover sequences, declared with ``fsmcore``'s public API.

Robot-to-human and human-to-robot follow the state tables of Section II-A/B
(see ``docs/sequences.md``); the collaborative task of the user study chains
them: the person hands the object to the robot, which hands it back.

What the paper leaves open, and is chosen here: a robot waiting for the person
gives up after ``wait_timeout`` seconds and retracts (still holding the object
in robot-to-human); a failed grasp check is retried ``grasp_retries`` times,
then the robot retracts; the flashlight goes off when the gripper re-opens
after a failed grasp, so that signalling again is visible to the person; a move
that has not arrived after ``move_timeout`` seconds (a person holding on to the
object can keep the robot from its goal) ends the episode as ``aborted``; when
robot-to-human's grasp of the floating object closes on nothing, the robot fetches
it again ``grasp_retries`` times, following it as it drifts, unless it moves too
fast to follow or has left the workspace (then aborted).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

from fsmcore.checks import require_positive_finite
from fsmcore.errors import ConfigError
from fsmcore.machine.declaration import Call, Exit, Phase, Retry, SequenceSpec, State, Timeout, call
from fsmcore.machine.events import Event


class ReleaseRule(enum.StrEnum):
    """When the giving robot opens its gripper: the guard that ends ``wait_for_receiver``."""

    SPEED = "speed"
    """The paper's: gripping and the end-effector faster than alpha (``receiver_pulling``)."""
    PULL = "pull"
    """The paper's plus a sensed pull away from the robot for a dwell (``receiver_pulling_away``)."""

    @property
    def guard(self) -> str:
        """The catalog guard of this rule."""
        return "receiver_pulling" if self is ReleaseRule.SPEED else "receiver_pulling_away"

    @property
    def summary(self) -> str:
        """What the robot waits for, in words."""
        speed = "end-effector speed above alpha while gripping"
        return speed if self is ReleaseRule.SPEED else f"{speed}, with a sustained pull away from the robot"


@dataclass(frozen=True)
class SequenceOptions:
    """Choices the paper leaves open.

    Attributes:
        wait_timeout: seconds the robot waits for the person before retracting.
        move_timeout: seconds a move may take before the robot gives up and stops (aborted): a person
            holding on to the object it carries can keep it from ever arriving.
        grasp_retries: failed grasp checks, and missed fetches of the floating object, each retried this many
            times before the robot gives up.
        retreat: how far (m) the robot backs away from the handover location.
        release_rule: when the giving robot lets go of the object (see ``ReleaseRule``).
        perching_arm: the robot carries Astrobee's arm, which is deployed at the start of the approach
            and stowed at the end of the retraction.
    """

    wait_timeout: float = 20.0
    move_timeout: float = 60.0
    grasp_retries: int = 3
    retreat: float = 0.4
    release_rule: ReleaseRule = ReleaseRule.SPEED
    perching_arm: bool = False

    def __post_init__(self) -> None:
        for name in ("wait_timeout", "move_timeout"):
            require_positive_finite(getattr(self, name), name, unit="seconds")
        if not (isinstance(self.grasp_retries, int) and self.grasp_retries >= 0):
            raise ConfigError(f"grasp_retries must be a whole number >= 0, got {self.grasp_retries!r}")
        require_positive_finite(self.retreat, "retreat", unit="metres")
        if self.release_rule not in tuple(ReleaseRule):
            rules = ", ".join(rule.value for rule in ReleaseRule)
            raise ConfigError(f"release_rule must be one of {rules}, got {self.release_rule!r}")
        object.__setattr__(self, "release_rule", ReleaseRule(self.release_rule))


def _state(name: str, action: str | None, guard: str, then: str, description: str, **params: object) -> State:
    """A state with at most one action (with ``params``) and one exit, to ``then``."""
    actions = (call(action, **params),) if action else ()
    return State(name, actions, (Exit(call(guard), then),), description=description)


def _move(name: str, target: str, then: tuple[Exit, ...], description: str, options: SequenceOptions) -> State:
    """Fly to ``target``; a move that has not arrived after ``move_timeout`` ends the episode as aborted."""
    return State(name, (call("move_to", target=target),), then, Timeout(options.move_timeout, "aborted"), description)


def _activate_and_signal(then: str, *, grab_first: bool = False) -> tuple[State, State]:
    """Impedance control on, then the signal; ``grab_first``: impedance control on leads to ``grab_early`` instead."""
    return (
        _state(
            "activate_ic",
            "impedance_on",
            "ic_on",
            "grab_early" if grab_first else "signal",
            "switch impedance control on",
        ),
        _state("signal", "signal", "signalled", then, "signal the person (flashlight)"),
    )


def _deploying(first: str, options: SequenceOptions) -> tuple[State, ...]:
    """Astrobee's arm deploys before ``first``, the approach's first state; nothing for the paper's fixed arm."""
    if not options.perching_arm:
        return ()
    return (_state("deploy_arm", "deploy_arm", "arm_deployed", first, "deploy the arm from its bay"),)


def _retraction(then: tuple[Exit, ...], options: SequenceOptions) -> Phase:
    """Switch IC off and move away; with Astrobee's arm, every way to ``done`` stows the arm first."""
    stowing: tuple[State, ...] = ()
    if options.perching_arm:
        then = tuple(replace(exit_, target="stow_arm") if exit_.target == "done" else exit_ for exit_ in then)
        stowing = (_state("stow_arm", "stow_arm", "arm_stowed", "done", "stow the arm in its bay"),)
    return Phase(
        "retraction",
        (
            State(
                "deactivate_ic",
                (call("impedance_off"), call("signal_off")),
                (Exit(call("ic_off"), "move_away"),),
                description="switch impedance control off",
            ),
            _move("move_away", "retreat", then, "move away", options),
            *stowing,
        ),
        "retraction",
    )


def _to_handover(options: SequenceOptions) -> State:
    """The last state of every approach: fly to the handover location, then begin the transfer."""
    return _move(
        "move_to_handover", "handover", (Exit(call("arrived"), "transfer"),), "move to the handover location", options
    )


def _following(
    name: str, actions: tuple[Call, ...], then: tuple[Exit, ...], description: str, options: SequenceOptions
) -> State:
    """A state of the fetch again: it gives up (aborted) once the object is out of reach, or after ``move_timeout``."""
    lost = Exit(call("object_out_of_reach"), "aborted", emit=(Event.OBJECT_OUT_OF_REACH,))
    return State(name, actions, (lost, *then), Timeout(options.move_timeout, "aborted"), description)


def _refetching(options: SequenceOptions) -> tuple[State, ...]:
    """After a missed grasp: back off to the pre-grasp pose on the drifting object, open, close in on it.

    Every move follows the object as it drifts (``follow_object``): the robot matches its motion
    instead of flying to where it was, so the gripper does not shove it; the gripper opens only
    at the pre-grasp standoff, clear of the object.
    """
    return (
        _following(
            "back_off",
            (call("follow_object", target="pregrasp"),),
            # The gripper opens only on nothing; an object that slipped between the fingers is handed over.
            (Exit(call("arrived_holding"), "move_to_handover"), Exit(call("arrived_empty"), "reopen_gripper")),
            "back off to the pre-grasp pose, following the object",
            options,
        ),
        _following(
            "reopen_gripper",
            (call("open_gripper"),),
            (Exit(call("gripper_open"), "close_in"),),
            "open the gripper, still following the object",
            options,
        ),
        _following(
            "close_in",
            (call("follow_object", target="object"),),
            (Exit(call("arrived"), "grasp_object"),),
            "close in on the object as it drifts",
            options,
        ),
    )


def robot_to_human_phases(
    options: SequenceOptions, *, fetch: bool = True, then: str = "done", to_robot: bool = False
) -> tuple[Phase, ...]:
    """The robot gives: approach (fetch the object unless already holding it), transfer, retraction.

    ``to_robot``: the receiver is another robot, whose grasp confirmation (``peer_grasp_confirmed``)
    also releases the object: a robot retracting under motion control pulls no faster than a
    rigid giver lets it.
    """
    handed = (Exit(call("peer_grasp_confirmed"), "release"),) if to_robot else ()
    fetching = (
        _state("open_gripper", "open_gripper", "gripper_open", "move_to_object", "open the gripper"),
        _move("move_to_object", "object", (Exit(call("arrived"), "grasp_object"),), "move to the object", options),
        State(
            "grasp_object",
            (call("close_gripper"),),
            (
                Exit(call("grasp_held"), "move_to_handover"),
                # A missed grasp (a bump knocked the object, it drifts): fetch it again, following it as it moves.
                Exit(
                    call("missed_within_reach"),
                    "back_off",
                    emit=(Event.GRASP_MISSED,),
                    retry=Retry("fetch", options.grasp_retries, "aborted"),
                ),
                Exit(call("closed_empty"), "aborted", emit=(Event.GRASP_MISSED, Event.OBJECT_OUT_OF_REACH)),
            ),
            description="grasp the object",
        ),
        *_refetching(options),
    )
    steps = (*(fetching if fetch else ()), _to_handover(options))
    approach = Phase("approach", (*(_deploying(steps[0].name, options) if fetch else ()), *steps), "approach")
    transfer = Phase(
        "transfer",
        (
            *_activate_and_signal("wait_for_receiver"),
            State(
                "wait_for_receiver",
                (),
                (Exit(call(options.release_rule.guard), "release"), *handed),
                Timeout(options.wait_timeout, "retraction"),
                f"wait for the receiver: {options.release_rule.summary}"
                + (", or its grasp confirmed" if to_robot else ""),
            ),
            _state("release", "release", "gripper_open", "retraction", "open the gripper (release)"),
        ),
        "transfer",
    )
    return approach, transfer, _retraction((Exit(call("arrived"), then),), options)


def human_to_robot_phases(
    options: SequenceOptions,
    *,
    then: tuple[Exit, ...] | None = None,
    from_robot: bool = False,
    impatient: bool = False,
) -> tuple[Phase, ...]:
    """The robot receives: approach with the gripper open, transfer with grasp check and retry, retraction.

    ``from_robot``: the giver is another robot, whose signal (``peer_signalled``) says the object is
    offered; the receiver waits for it after signalling its own readiness. ``impatient`` (with
    ``from_robot``, a scripted failure): the receiver first closes its gripper as soon as impedance
    control is on, before anything is offered, so that its grasp check fails and it retries.
    """
    waiting = (
        _state("wait_for_giver", None, "peer_signalled", "wait_for_object", "wait for the giving robot's signal"),
    )
    grabbing = (
        _state("grab_early", "close_gripper", "gripper_closed", "check_grasp", "close before the object is offered"),
    )
    approach = Phase(
        "approach",
        (
            *_deploying("open_gripper", options),
            _state(
                "open_gripper",
                "open_gripper",
                "gripper_open",
                "move_to_handover",
                "open the gripper (intent to receive)",
            ),
            _to_handover(options),
        ),
        "approach",
    )
    transfer = Phase(
        "transfer",
        (
            *_activate_and_signal("wait_for_giver" if from_robot else "wait_for_object", grab_first=impatient),
            *(waiting if from_robot else ()),
            *(grabbing if impatient else ()),
            State(
                "wait_for_object",
                (),
                (Exit(call("object_placed"), "close_gripper"),),
                Timeout(options.wait_timeout, "retraction"),
                "detect the object placed in the end-effector",
            ),
            _state("close_gripper", "close_gripper", "gripper_closed", "check_grasp", "close the gripper"),
            State(
                "check_grasp",
                (),
                (
                    Exit(call("grasp_ok"), "retraction", emit=(Event.GRASP_OK,)),
                    Exit(
                        call("grasp_failed"),
                        "reopen_gripper",
                        emit=(Event.GRASP_FAILED,),
                        retry=Retry("grasp", options.grasp_retries, "retraction"),
                    ),
                ),
                description="check the grasp: aperture above beta",
            ),
            State(
                "reopen_gripper",
                (call("open_gripper"), call("signal_off")),
                (Exit(call("gripper_open"), "signal"),),
                description="re-open the gripper after a failed grasp",
            ),
        ),
        "transfer",
    )
    return approach, transfer, _retraction(then or (Exit(call("arrived"), "done"),), options)


def robot_to_human(options: SequenceOptions | None = None) -> SequenceSpec:
    """Robot-to-human handover (the paper's Fig. 1, green)."""
    return SequenceSpec(
        "robot-to-human",
        robot_to_human_phases(options or SequenceOptions()),
        description="the robot fetches the object and hands it to the person",
    )


def human_to_robot(options: SequenceOptions | None = None) -> SequenceSpec:
    """Human-to-robot handover (the paper's Fig. 1, blue), with failed-grasp detection and retry."""
    return SequenceSpec(
        "human-to-robot",
        human_to_robot_phases(options or SequenceOptions()),
        description="the person hands the object to the robot, which checks its grasp",
    )


def collaborative(options: SequenceOptions | None = None) -> SequenceSpec:
    """The user study's collaborative task: the person gives the object, the robot hands it back."""
    chosen = options or SequenceOptions()
    received = (Exit(call("arrived_holding"), "give"), Exit(call("arrived"), "done"))
    return SequenceSpec(
        "collaborative",
        (
            Phase("receive", human_to_robot_phases(chosen, then=received), "human-to-robot"),
            Phase("give", robot_to_human_phases(chosen, fetch=False), "robot-to-human"),
        ),
        description="the person hands the object to the robot, and the robot hands it back",
    )


def robot_to_robot(options: SequenceOptions | None = None) -> SequenceSpec:
    """Robot-to-robot handover, the giving robot's machine: fetch the object, offer it, release on the pull.

    The receiving robot's pull as it retracts with the object is what the giver's release rule
    senses, as a person's pull in robot-to-human.
    """
    return SequenceSpec(
        "robot-to-robot",
        robot_to_human_phases(options or SequenceOptions(), to_robot=True),
        description="the giving robot fetches the object and hands it to the receiving robot",
    )


def robot_to_robot_receiver(options: SequenceOptions | None = None, *, impatient: bool = False) -> SequenceSpec:
    """Robot-to-robot handover, the receiving robot's machine: human-to-robot's, with its grasp check and retry.

    ``impatient``: the scripted failure, a receiver that first closes on nothing (``human_to_robot_phases``).
    """
    return SequenceSpec(
        "robot-to-robot-receiver" + ("-impatient" if impatient else ""),
        human_to_robot_phases(options or SequenceOptions(), from_robot=True, impatient=impatient),
        description="the receiving robot takes the object from the giving robot, checks its grasp and pulls it away",
    )
