"""The people of a handover: scripted participants, recordings and live trackers.

``PARTICIPANTS`` maps names to the scripted people; ``make_hand_source``
resolves every form ``handover run --participant`` takes (a name,
``replay:FILE``, ``leap[:URL]``).
"""

from __future__ import annotations

from handover_tasks.participants.adversarial import Bumper, EarlyLetGo, EarlyPuller, OffCentreGiver, TugAndLetGo
from handover_tasks.participants.defaults import Absent, Giver, Partner, Receiver, WithdrawingGiver
from handover_tasks.participants.population import POPULATION, Person, Population
from handover_tasks.participants.scripted import Script, ScriptedParticipant, Timing
from handover_tasks.participants.sources import (
    ADVERSARIAL,
    FORMS,
    PARTICIPANTS,
    UnknownParticipantError,
    is_live,
    make_hand_source,
)

__all__ = [
    "ADVERSARIAL",
    "FORMS",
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
    "UnknownParticipantError",
    "WithdrawingGiver",
    "is_live",
    "make_hand_source",
]
