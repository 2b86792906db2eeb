"""``handover list``: the tasks, backends, behaviors, participants and faults, one line each.

``handover list faults`` prints only the faults' names, one per line: each runs with its defaults as
``handover run --fault NAME``.
"""

from __future__ import annotations

import argparse

from fsmcore.engine.registry import registered_backends
from handover_tasks.behaviors import BEHAVIORS
from handover_tasks.cli.common import EXIT_SUCCESS
from handover_tasks.faults import FAULTS
from handover_tasks.objects import OBJECTS
from handover_tasks.participants import PARTICIPANTS
from handover_tasks.tasks import TASKS

FAULTS_SECTION = "faults"


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``handover list``."""
    parser = subparsers.add_parser(
        "list", help="list tasks, backends, behaviors, participants and faults", description=__doc__.splitlines()[0]
    )
    parser.add_argument("section", nargs="?", choices=[FAULTS_SECTION], help="print only the faults' names")
    parser.set_defaults(handler=handle)


def sections() -> dict[str, dict[str, str]]:
    """Each kind of thing, by name, with its one-line description."""
    return {
        "tasks": {
            entry.name: f"{entry.description} (default participant: {entry.value.default_participant})"
            for entry in TASKS.entries()
        },
        "backends": {name: entry.description for name, entry in registered_backends().items()},
        "behaviors": {entry.name: entry.description for entry in BEHAVIORS.entries()},
        "objects": {entry.name: entry.description for entry in OBJECTS.entries()},
        "participants": {
            **{entry.name: entry.description for entry in PARTICIPANTS.entries()},
            "replay:FILE": "replays a hand recording (every run writes one: OUT/hand.csv; docs/person.md)",
            "leap[:URL]": "a live hand tracked over the Leap Motion WebSocket protocol (default ws://localhost:6437/v6.json)",
        },
        FAULTS_SECTION: {entry.name: entry.description for entry in FAULTS.entries()},
    }


def handle(arguments: argparse.Namespace) -> int:
    """Print every section, or only the faults' names."""
    if arguments.section == FAULTS_SECTION:
        print("\n".join(FAULTS))
        return EXIT_SUCCESS
    for title, entries in sections().items():
        print(f"{title}:")
        width = max(len(name) for name in entries)
        for name, description in entries.items():
            print(f"  {name:<{width}}  {description}")
    return EXIT_SUCCESS
