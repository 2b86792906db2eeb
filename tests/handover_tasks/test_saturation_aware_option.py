"""``--saturation-aware``: the behavior's thrust share follows its stiffness; off, the law is Eq. 13 as it is."""

from __future__ import annotations

import pytest

from handover_tasks.sweeps.options import build_run


@pytest.mark.parametrize(
    ("arguments", "share"),
    [
        ([], None),
        (["--behavior", "compliant"], None),
        (["--saturation-aware"], 1.0),
        (["--behavior", "compliant", "--saturation-aware"], 0.1),
        (["--stiffness", "50,5", "--saturation-aware"], 0.25),
        (["--stiffness", "400,40", "--saturation-aware"], 1.0),
    ],
)
def test_the_thrust_share_is_the_stiffness_over_the_rigid_one_at_most_1(
    arguments: list[str], share: float | None
) -> None:
    run = build_run(["--propulsion", "astrobee", *arguments])
    assert run.impedance().thrust_share == (None if share is None else pytest.approx(share))
    assert run.labels()["thrust_share"] == run.impedance().thrust_share
