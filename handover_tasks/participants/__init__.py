"""The people of a handover: scripted participants, recordings and live trackers.

``PARTICIPANTS`` maps the names ``handover run --participant`` takes to the
scripted people; ``hand_sources`` resolves the other forms (``replay:FILE``,
``leap[:URL]``).
"""

from __future__ import annotations

from handover_tasks.participants.adversarial import Bumper, EarlyLetGo, EarlyPuller, OffCentreGiver, TugAndLetGo
from handover_tasks.participants.defaults import Absent, Giver, Partner, Receiver, WithdrawingGiver
from handover_tasks.participants.population import POPULATION, Person, Population
from handover_tasks.participants.scripted import Script, ScriptedParticipant, Timing

PARTICIPANTS: dict[str, type[ScriptedParticipant]] = {
    cls.name: cls
    for cls in (
        Receiver,
        Giver,
        WithdrawingGiver,
        Absent,
        Partner,
        Person,
        EarlyPuller,
        EarlyLetGo,
        Bumper,
        TugAndLetGo,
        OffCentreGiver,
    )
}
"""Every scripted participant by name."""

ADVERSARIAL: tuple[type[ScriptedParticipant], ...] = (EarlyPuller, EarlyLetGo, Bumper, TugAndLetGo, OffCentreGiver)

__all__ = [
    "ADVERSARIAL",
    "PARTICIPANTS",
    "POPULATION",
    "Absent",
    "Bumper",
    "EarlyLetGo",
    "EarlyPuller",
    "Giver",
    "OffCentreGiver",
    "Partner",
    "Person",
    "Population",
    "Receiver",
    "Script",
    "ScriptedParticipant",
    "Timing",
    "TugAndLetGo",
    "WithdrawingGiver",
]
