"""One participant's session: the practice, then each round of their schedule, each followed by the questionnaire.

Every round is a real episode run by the same machinery as ``handover run``
(``handover_tasks.session.run_handover`` and ``write_outputs``), its files kept under
``STUDY/runs/PARTICIPANT/round-NN``. The run folder is written under a temporary name and renamed
when complete; the round is then committed with its answers in one transaction. A session killed
at any moment resumes (``resume=True``) at the first unfinished round: a round that was running is
run again, from scratch.

The hand is ``leap[:URL]`` (a live person: the questionnaire is always asked), ``replay:RUN`` (a
recorded hand, a run folder or its ``hand.csv``: asked only when a questionnaire is given, for a
rehearsal) or ``person:SEED`` (a simulated person of the seeded population: never asked; the
software does not invent subjective data). A simulated person is the same person in every round, so
its two repetitions of a condition are the same episode.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from fsmcore.episode.runner import EpisodeResult, RunConfig
from fsmcore.errors import HandoverError
from fsmcore.machine import Episode, Exit, Phase, SequenceSpec, State, Terminal, Thresholds, call
from handover_tasks.participants import is_live, make_hand_source
from handover_tasks.sequences import ReleaseRule, SequenceOptions
from handover_tasks.session import HandoverRun, run_handover, write_outputs
from handover_tasks.study.database import RoundResult, StudyDatabase, StudyDatabaseError, open_study
from handover_tasks.study.lock import session_lock
from handover_tasks.study.protocol import Protocol
from handover_tasks.study.questionnaire import Progress, Questionnaire
from handover_tasks.study.schedule import schedule

PERSON = "person:"
REPLAY = "replay:"
PROTOCOL_FILE = "protocol.yaml"
"""The study folder's protocol; the database keeps the text it started with."""
PRACTICE_TASK = "human-to-robot"
"""The practice's scene: the person starts with the object in hand, to play with."""


class HandError(HandoverError, ValueError):
    """A ``--hand`` that names no hand; the message lists the forms."""


@dataclass(frozen=True)
class Hand:
    """Who plays the person.

    Attributes:
        text: as given (``person:3``, ``replay:runs/x``, ``leap``), stored with the participant.
        participant: what ``make_hand_source`` takes.
        seed: the episode seed (the simulated person's number).
        simulated: a simulated person, who answers no questionnaire.
        live: a live person, who always answers it.
    """

    text: str
    participant: str
    seed: int = 0
    simulated: bool = False
    live: bool = False


def parse_hand(text: str) -> Hand:
    """The hand ``--hand`` names: ``leap[:URL]``, ``replay:RUN`` or ``person:SEED``.

    Raises:
        HandError: for anything else, or a seed that is not a whole number.
    """
    if text.startswith(PERSON):
        seed = text.removeprefix(PERSON)
        if not seed.isdigit():
            raise HandError(f"--hand person:SEED needs a whole number >= 0 as SEED, got {seed!r}")
        return Hand(text, "person", int(seed), simulated=True)
    if text.startswith(REPLAY):
        path = Path(text.removeprefix(REPLAY))
        recording = path / "hand.csv" if path.is_dir() else path
        return Hand(text, f"replay:{recording}")
    if is_live(text):
        return Hand(text, text, live=True)
    raise HandError(
        f"unknown hand {text!r}; valid hands: leap[:URL], replay:RUN (a run folder or hand.csv), person:SEED"
    )


def round_run(protocol: Protocol, task: str, behavior: str, hand: Hand) -> HandoverRun:
    """The run of one round: the protocol's options, the round's condition, the hand."""
    options = protocol.run
    chosen = protocol.behavior(behavior)
    given = {name: getattr(options, name) for name in ("alpha", "beta") if getattr(options, name) is not None}
    return HandoverRun(
        task=task,
        backend=options.backend,
        behavior=behavior,
        participant=hand.participant,
        seed=hand.seed,
        thresholds=Thresholds(**given),
        options=SequenceOptions(
            wait_timeout=options.wait_timeout,
            move_timeout=options.move_timeout,
            grasp_retries=options.retries,
            release_rule=ReleaseRule(options.release_rule),
        ),
        config=RunConfig(control_rate=options.control_rate, time_budget=options.time_budget),
        stiffness=chosen.stiffness,
        damping_ratio=chosen.damping_ratio,
    )


def practice_sequence(seconds: float) -> SequenceSpec:
    """The free practice: the robot holds station with impedance control on for ``seconds``, then switches it off."""
    hold = State(
        "hold_station",
        (call("impedance_on"),),
        (Exit(call("elapsed", seconds=seconds), "station_off"),),
        description="hold station with impedance control on while the person plays with the hand",
    )
    off = State("station_off", (call("impedance_off"),), (Exit(call("ic_off"), "done"),), description="IC off")
    return SequenceSpec("practice", (Phase("practice", (hold, off), "free practice"),), (Terminal("done"),))


class _Countdown:
    """Prints the practice's remaining time every ``every`` simulated seconds."""

    def __init__(self, seconds: float, say: Callable[[str], None], every: float = 30.0) -> None:
        self.seconds = seconds
        self.say = say
        self.every = every
        self._next = 0.0

    def on_tick(self, episode: Episode) -> None:
        """Print when the next mark is passed; reads the episode's time only."""
        if episode.now >= self._next and episode.now < self.seconds:
            self.say(f"practice: {self.seconds - episode.now:.0f} s left")
            self._next += self.every


def print_line(line: str) -> None:
    """Print a progress line at once (a session's output is often a pipe)."""
    print(line, flush=True)


@dataclass(frozen=True)
class SessionSettings:
    """How a session runs.

    Attributes:
        study_dir: the study folder.
        protocol: the study's protocol.
        participant_id: who.
        hand: who plays the person.
        questionnaire: where the participant answers; None asks nothing (a simulated person).
        resume: continue an enrolled participant's session.
        practice_seconds: the practice's length (the protocol's unless given; 0 skips it).
        say: where progress lines go.
    """

    study_dir: Path
    protocol: Protocol
    participant_id: str
    hand: Hand
    questionnaire: Questionnaire | None
    resume: bool
    practice_seconds: float
    say: Callable[[str], None] = field(default=print_line)


def _enroll_or_resume(database: StudyDatabase, settings: SessionSettings) -> None:
    known = database.has_participant(settings.participant_id)
    if known and not settings.resume:
        raise StudyDatabaseError(
            f"participant {settings.participant_id} is already in {database.path}; "
            "continue their session with --resume, or choose another id"
        )
    if not known and settings.resume:
        raise StudyDatabaseError(
            f"participant {settings.participant_id} is not in {database.path}; drop --resume to enroll them"
        )
    if not known:
        database.enroll(
            settings.participant_id, settings.hand.text, schedule(settings.protocol, settings.participant_id)
        )


def _write_run(run: HandoverRun, result: EpisodeResult, folder: Path) -> None:
    """Write the run's files under a temporary name, then rename it into ``folder`` (replacing a stale one).

    A session killed while writing leaves only ``.NAME.partial``, removed by the next write, never a
    ``folder`` that looks finished with a table cut short.
    """
    written = folder.with_name(f".{folder.name}.partial")
    for stale in (written, folder):
        if stale.exists():
            shutil.rmtree(stale)
    write_outputs(run, result, written)
    written.rename(folder)


def _practice(settings: SessionSettings, folder: Path) -> None:
    seconds = settings.practice_seconds
    settings.say(f"practice: {seconds:.0f} s of free play with the hand; the robot holds station")
    base = round_run(settings.protocol, PRACTICE_TASK, settings.protocol.behaviors[0].name, settings.hand)
    run = dataclasses.replace(
        base, sequence=practice_sequence(seconds), config=RunConfig(base.config.control_rate, seconds + 30.0)
    )
    result = run_handover(run, make_hand_source(run.participant_name), [_Countdown(seconds, settings.say)])
    _write_run(run, result, folder / "practice")
    settings.say("practice: over")


def _round_result(run_dir: Path, study_dir: Path) -> RoundResult:
    """What the round stores, read from the run's ``summary.json`` (``cause`` and ``metrics`` when it has them)."""
    summary = json.loads((run_dir / "summary.json").read_text())
    cause, metrics = summary.get("cause"), summary.get("metrics")
    return RoundResult(
        run_dir=str(run_dir.relative_to(study_dir)),
        outcome=str(summary["outcome"]),
        cause=None if cause is None else str(cause),
        reason=str(summary["reason"]),
        metrics=metrics if isinstance(metrics, dict) else None,
        sim_time_s=float(summary["sim_time_s"]),
    )


def _run_round(settings: SessionSettings, task: str, behavior: str, folder: Path) -> RoundResult:
    """Run the episode and write its folder (``_write_run``)."""
    run = round_run(settings.protocol, task, behavior, settings.hand)
    result = run_handover(run, make_hand_source(run.participant_name))
    _write_run(run, result, folder)
    return _round_result(folder, settings.study_dir)


def run_session(settings: SessionSettings) -> int:
    """Run the participant's remaining rounds; return how many ran in this session.

    Raises:
        StudyDatabaseError: the participant is known and ``resume`` is off, or unknown and it is on;
            or the study's protocol changed; or (``SessionRunningError``) the participant has a
            session alive in another process.
        QuestionnaireClosedError: the answers ended; the round is not stored and runs again on resume.
    """
    protocol, pid, asks = settings.protocol, settings.participant_id, settings.questionnaire

    def report(progress: Progress) -> None:
        settings.say(progress.line())
        if asks is not None:
            asks.report(progress)

    folder = settings.study_dir / "runs" / pid
    with session_lock(folder, pid), open_study(settings.study_dir) as database:
        database.bind_protocol(protocol.text, str(settings.study_dir / PROTOCOL_FILE))
        _enroll_or_resume(database, settings)
        session = database.start_session(pid, settings.hand.text, asks.name if asks else "none", settings.resume)
        ran, how = 0, "stopped"
        try:
            if settings.practice_seconds > 0 and not settings.resume:
                _practice(settings, folder)
            while (row := database.next_round(pid)) is not None:
                index = int(row["round"])
                progress = Progress(pid, index, database.total_rounds(pid), str(row["label"]))
                report(progress)
                database.begin_round(pid, index, session)
                result = _run_round(settings, str(row["task"]), str(row["behavior"]), folder / f"round-{index:02d}")
                answers = asks.ask(progress, protocol.items) if asks and protocol.items else {}
                database.finish_round(pid, index, session, result, answers)
                report(dataclasses.replace(progress, outcome=result.outcome))
                ran += 1
            how = "completed"
        finally:
            database.end_session(session, pid, how)
    return ran
