"""One session per participant at a time: a lock the operating system releases when its process ends.

A session holds an exclusive ``flock`` on ``runs/PARTICIPANT/.session.lock`` from before it enrolls
or resumes the participant until it ends. A second ``handover study run`` (or ``study simulate``)
for the same participant while the first is alive is refused: the two would otherwise run the same
round at once, each store it, and write into the same run folder. A killed session (even by
SIGKILL) holds nothing, so ``--resume`` after a crash never waits; that is also what lets a new
session treat a round found ``running`` as interrupted. The file stays (removing it would race with
a session taking it); it holds nothing.
"""

from __future__ import annotations

import fcntl
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from handover_tasks.study.database import StudyDatabaseError

LOCK_NAME = ".session.lock"


class SessionRunningError(StudyDatabaseError):
    """The participant has a session alive in another process."""


@contextmanager
def session_lock(folder: Path, participant_id: str) -> Iterator[None]:
    """Hold the participant's session lock in ``folder`` (their run folders' parent, made if missing).

    Raises:
        SessionRunningError: another process holds it.
    """
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    with path.open("a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SessionRunningError(
                f"participant {participant_id} has a session running in another process (it holds {path}); "
                "let it end, or stop it, before starting another"
            ) from None
        yield
