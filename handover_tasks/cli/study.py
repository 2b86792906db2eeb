"""``handover study``: run a user study's sessions, mark rounds invalid, simulate, analyze and export it.

A study folder holds ``protocol.yaml`` (copy ``studies/paper.yaml`` to start), the database
``study.sqlite`` and the run folders under ``runs/``. ``docs/study.md`` describes the protocol, the
schema and every command.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from handover_tasks.arguments import InputError, nonnegative_int, number_in, output_folder, port, whole_in
from handover_tasks.cli.common import EXIT_BAD_INPUT, EXIT_SUCCESS, report_written
from handover_tasks.study.database import FILE_NAME, StudyDatabase, StudyDatabaseError, open_study
from handover_tasks.study.export import FORMATS, export
from handover_tasks.study.protocol import Protocol, ProtocolError, read
from handover_tasks.study.questionnaire import Questionnaire, QuestionnaireClosedError, TerminalQuestionnaire
from handover_tasks.study.runner import PROTOCOL_FILE, HandError, SessionSettings, parse_hand, run_session
from handover_tasks.study.schedule import ScheduleError
from handover_tasks.study.simulate import simulate
from handover_tasks.study.web import DEFAULT_PORT, WebQuestionnaire, WebQuestionnaireError

QUESTIONNAIRES = ("terminal", "web")
PRACTICE = number_in(0.0, 3600.0, "s", from_low=True)
"""``--practice-seconds``: zero to an hour."""


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover study`` and its sub-commands."""
    parser = subparsers.add_parser("study", help="run, simulate, analyze and export a user study", description=__doc__)
    commands = parser.add_subparsers(dest="study_command", required=True, parser_class=type(parser))

    check = commands.add_parser("check", help="check a protocol file (or a study folder's protocol.yaml)")
    check.add_argument("protocol", type=Path, help="a protocol file or a study folder")
    check.set_defaults(handler=_check)

    run = commands.add_parser("run", help="run one participant's session (practice, rounds, questionnaires)")
    _study_dir(run)
    run.add_argument("--participant-id", required=True, help="the participant's id, e.g. P07")
    run.add_argument("--hand", required=True, help="leap[:URL] (a live person), replay:RUN or person:SEED (simulated)")
    run.add_argument(
        "--questionnaire",
        choices=QUESTIONNAIRES,
        help="where the participant answers (default terminal for a live person; a replay asks only when given)",
    )
    run.add_argument("--port", type=port, default=DEFAULT_PORT, help=f"web page port (default {DEFAULT_PORT})")
    run.add_argument("--practice-seconds", type=PRACTICE, help="free practice before the rounds (default: protocol's)")
    run.add_argument(
        "--resume", action="store_true", help="continue an enrolled participant at the first unfinished round"
    )
    run.set_defaults(handler=_run)

    invalidate = commands.add_parser("invalidate", help="mark a finished round invalid; it is repeated at the end")
    _study_dir(invalidate)
    invalidate.add_argument("--participant-id", required=True)
    invalidate.add_argument("--round", type=nonnegative_int, required=True, help="the round's number in the schedule")
    invalidate.add_argument("--reason", required=True, help="why, kept in the database")
    invalidate.set_defaults(handler=_invalidate)

    simulate = commands.add_parser("simulate", help="run a whole study of simulated participants (P01 is person:1)")
    _study_dir(simulate)
    simulate.add_argument("--participants", type=whole_in(1, 10_000), required=True, help="how many")
    simulate.add_argument(
        "--first", type=whole_in(1, 1_000_000), default=1, help="number of the first participant (default 1)"
    )
    simulate.add_argument("--practice-seconds", type=PRACTICE, default=0.0, help="each one's practice (default 0)")
    simulate.set_defaults(handler=_simulate)

    analyze = commands.add_parser("analyze", help="Table I, Fig. 4, paired comparisons, H1 and H2: report.md")
    analyze.add_argument("study_dir", type=Path, metavar="DIR", help="the study folder")
    analyze.add_argument("--out", type=output_folder, help="report folder (default DIR/analysis)")
    analyze.set_defaults(handler=_analyze)

    export = commands.add_parser("export", help="tidy rounds and answers tables for R or pandas")
    export.add_argument("study_dir", type=Path, metavar="DIR", help="the study folder")
    export.add_argument("--format", choices=FORMATS, default="csv", help="csv (default) or parquet")
    export.add_argument("--out", type=output_folder, help="folder (default DIR/export)")
    export.set_defaults(handler=_export)


def _study_dir(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--study-dir", type=Path, required=True, help=f"the study folder (holds {PROTOCOL_FILE})")


def _problems(error: ProtocolError) -> int:
    for problem in error.problems:
        print(f"handover study: {problem}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _protocol(study_dir: Path) -> Protocol:
    path = study_dir / PROTOCOL_FILE
    if not path.is_file():
        raise InputError(f"{path} does not exist; copy a protocol there, e.g. cp studies/paper.yaml {path}")
    return read(path)


def _check(arguments: argparse.Namespace) -> int:
    path: Path = arguments.protocol
    try:
        protocol = read(path / PROTOCOL_FILE if path.is_dir() else path)
    except ProtocolError as error:
        return _problems(error)
    print(
        f"{protocol.name}: {len(protocol.conditions)} conditions x {protocol.repetitions} = "
        f"{protocol.rounds_per_participant} rounds per participant, {len(protocol.items)} items, "
        f"ordering {protocol.scheme}"
    )
    return EXIT_SUCCESS


def _questionnaire(arguments: argparse.Namespace, live: bool, simulated: bool) -> Questionnaire | None:
    chosen = arguments.questionnaire or ("terminal" if live else None)
    if chosen and simulated:
        raise InputError("a simulated person (--hand person:SEED) answers no questionnaire; drop --questionnaire")
    if chosen == "web":
        return WebQuestionnaire(arguments.participant_id, arguments.port)
    return TerminalQuestionnaire(sys.stdin, sys.stdout) if chosen == "terminal" else None


def _run(arguments: argparse.Namespace) -> int:
    try:
        protocol = _protocol(arguments.study_dir)
        hand = parse_hand(arguments.hand)
    except ProtocolError as error:
        return _problems(error)
    except HandError as error:
        raise InputError(str(error)) from None
    asks = _questionnaire(arguments, hand.live, hand.simulated)
    practice = protocol.practice_seconds if arguments.practice_seconds is None else arguments.practice_seconds
    settings = SessionSettings(
        arguments.study_dir, protocol, arguments.participant_id, hand, asks, arguments.resume, practice
    )
    try:
        with contextlib.ExitStack() as stack:
            if isinstance(asks, WebQuestionnaire):
                url = stack.enter_context(asks).url
                print(f"questionnaire: {url} (participant), {url}experimenter (experimenter)", flush=True)
            ran = run_session(settings)
    except (StudyDatabaseError, ScheduleError, QuestionnaireClosedError, WebQuestionnaireError) as error:
        raise InputError(str(error)) from None
    print(f"{arguments.participant_id}: {ran} rounds run; the schedule is complete")
    return EXIT_SUCCESS


def existing_study(study_dir: Path) -> StudyDatabase:
    """The database of a study that has begun.

    Raises:
        InputError: the folder holds no study database.
    """
    if not (study_dir / FILE_NAME).is_file():
        raise InputError(f"{study_dir} holds no {FILE_NAME}; run a participant first (handover study run)")
    return open_study(study_dir)


def _invalidate(arguments: argparse.Namespace) -> int:
    try:
        with existing_study(arguments.study_dir) as database:
            repeat = database.invalidate(arguments.participant_id, arguments.round, arguments.reason)
    except StudyDatabaseError as error:
        raise InputError(str(error)) from None
    print(f"{arguments.participant_id} round {arguments.round} is invalid; it is repeated as round {repeat}")
    return EXIT_SUCCESS


def _simulate(arguments: argparse.Namespace) -> int:
    try:
        protocol = _protocol(arguments.study_dir)
    except ProtocolError as error:
        return _problems(error)
    try:
        ran = simulate(
            arguments.study_dir,
            protocol,
            arguments.participants,
            arguments.first,
            arguments.practice_seconds,
        )
    except (StudyDatabaseError, ScheduleError) as error:
        raise InputError(str(error)) from None
    print(f"{arguments.participants} simulated participants: {ran} rounds run")
    return EXIT_SUCCESS


def _analyze(arguments: argparse.Namespace) -> int:
    # scipy takes seconds to import: only this sub-command pays for it, not every 'handover' command
    from handover_tasks.study.report import write_report

    with existing_study(arguments.study_dir) as database:
        paths = write_report(database, arguments.out or arguments.study_dir / "analysis")
    return report_written(paths)


def _export(arguments: argparse.Namespace) -> int:
    with existing_study(arguments.study_dir) as database:
        paths = export(database, arguments.out or arguments.study_dir / "export", arguments.format)
    return report_written(paths)
