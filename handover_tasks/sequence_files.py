"""Sequence files for the handover tasks: which task a file runs with, and every check before it runs.

A file's ``task:`` key (or the ``--task`` option, which wins) picks the task
whose scene layout, targets (``object``, ``handover``, ``retreat``), success
criterion and default participant the file's sequence runs with; the
sequence replaces the task's own. Loading reads the file with its run settings
(``handover_tasks.run_settings``), checks the task name and the declaration
(``fsmcore.machine.validation``, with the task's target names), and reports
every problem at its line.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from fsmcore.engine.scene import partner_name
from fsmcore.machine.compiler import CompiledSequence
from fsmcore.machine.declaration import SequenceSpec
from fsmcore.machine.files import SequenceDocument, dumps, read_file
from fsmcore.machine.validation import Problem, SequenceError, did_you_mean
from handover_tasks.run_settings import RunSettings, RunSettingsKeys
from handover_tasks.sequences import SequenceOptions
from handover_tasks.tasks import HANDOVER_POSE, TASKS, targets

TARGET_NAMES = frozenset(targets(HANDOVER_POSE, SequenceOptions().retreat))
"""The targets every task provides to ``move_to`` and ``follow_object``."""


@dataclass(frozen=True)
class TaskSequence:
    """A checked sequence file, its run settings and the task it runs with (None when none was named).

    Attributes:
        document: the file's declaration and catalog.
        settings: the file's run settings (its own ``task`` among them).
        task: the task it runs with: ``--task`` if given, else the file's (None e.g. for a diagram).
    """

    document: SequenceDocument
    settings: RunSettings
    task: str | None

    @property
    def sequence(self) -> SequenceSpec:
        """The file's declaration."""
        return self.document.sequence

    @cached_property
    def compiled(self) -> CompiledSequence:
        """The file's declaration compiled with its catalog, once; ``load`` has validated it."""
        return CompiledSequence(self.document.sequence, self.document.catalog)


def load(path: Path, task: str | None = None, *, need_task: bool = True) -> TaskSequence:
    """Read and check a sequence file.

    Args:
        path: the file.
        task: overrides the file's ``task``.
        need_task: a missing task is a problem (running needs one; drawing does not).

    Raises:
        SequenceError: listing every problem, each with the file and line.
    """
    keys = RunSettingsKeys()
    document = read_file(path, keys, TARGET_NAMES)
    chosen = task or keys.settings.task
    problems: list[Problem] = []
    if chosen is None and need_task:
        problems.append(
            Problem(
                "the file",
                f"names no task; add 'task: NAME' or pass --task (tasks: {', '.join(TASKS)})",
                file=document.file,
                line=1,
            )
        )
    elif chosen is not None and chosen not in TASKS:
        line = document.line("task") if task is None else None
        problems.append(
            Problem(
                "'task'",
                f"unknown task {chosen!r}{did_you_mean(chosen, TASKS)}; valid tasks: {', '.join(TASKS)}",
                file=document.file,
                line=line,
            )
        )
    problems.extend(document.problems(TARGET_NAMES))
    if problems:
        raise SequenceError(document.file, problems)
    return TaskSequence(document, keys.settings, chosen)


HEADER = (
    "# {task}: the shipped sequence, exported by 'handover export --task {task}'.\n"
    "# Copy it to start a sequence of your own; docs/declaring.md describes every key.\n"
)
PARTNER_HEADER = (
    "# {task}: the shipped sequence of the partner robot {robot}, exported by 'handover export --all'.\n"
    "# It names no task: it runs beside the first robot's machine (HandoverRun.partner_sequence,\n"
    "# docs/robot_to_robot.md); docs/declaring.md describes every key.\n"
)


def export_partner(task: str, options: SequenceOptions | None = None) -> str | None:
    """The shipped sequence of ``task``'s partner robot in the file format, or None for a task without one.

    The file names no task: run as ``--sequence`` it would replace the first robot's machine. It is
    there to read, copy and change, and to give ``HandoverRun.partner_sequence`` (``load(...).sequence``).
    """
    partner = TASKS[task].partner
    if partner is None:
        return None
    header = PARTNER_HEADER.format(task=task, robot=partner_name(0))
    return dumps(SequenceDocument(partner.build(options or SequenceOptions())), header, RunSettingsKeys(RunSettings()))


PERCHING_HEADER = (
    "# {task} with Astrobee's arm: the shipped sequence, exported by 'handover export --task {task} --arm astrobee'.\n"
    "# It deploys and stows the arm: run it with 'handover run --arm astrobee --sequence FILE' (docs/arm.md).\n"
)


def export(task: str, options: SequenceOptions | None = None) -> str:
    """The shipped sequence of ``task`` in the file format, with the task named so that it runs as it is."""
    chosen = options or SequenceOptions()
    sequence = TASKS[task].build(chosen)
    header = (PERCHING_HEADER if chosen.perching_arm else HEADER).format(task=task)
    return dumps(SequenceDocument(sequence), header, RunSettingsKeys(RunSettings(task=task)))
