"""Study protocols and sweep specs, fuzzed: the shipped ones mutated, exhausting inputs and any text.

Each is accepted or refused with every problem at ``<fuzz>:LINE``; never another exception,
never a hang (a spec's grid is bounded, so a typo cannot name a billion episodes).
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from handover_tasks.study import protocol
from handover_tasks.sweeps import spec
from tests.fuzz.hostile import FUZZ, exhausting, mutated, verdict

PROJECT = Path(__file__).resolve().parents[2]
PROTOCOL = (PROJECT / "studies" / "paper.yaml").read_text()
SPEC = (PROJECT / "examples" / "sweep.yaml").read_text()
SPECS = [
    SPEC,
    "options: {task: robot-to-human}\nepisodes:\n  - {seed: 1, alpha: 0.05}\n  - {behavior: compliant}\n",
    "sample: {count: 3, seed: 1, draw: {alpha: {from: 0.01, to: 0.1}, behavior: [rigid, compliant]}}\n",
]


@FUZZ
@given(
    st.one_of(
        mutated(st.just(PROTOCOL)),
        exhausting("study: x\ntasks: {value}\n"),
        exhausting(PROTOCOL.replace("repetitions: ", "repetitions: {value} #", 1)),
        st.text(max_size=300),
    )
)
def test_a_study_protocol_is_read_or_refused_at_its_lines(text: str) -> None:
    verdict(lambda: protocol.parse(text, "<fuzz>"), "<fuzz>")


@FUZZ
@given(
    st.one_of(
        mutated(st.sampled_from(SPECS)),
        exhausting("grid: {alpha: {value}}\n"),
        exhausting("episodes: {value}\n"),
        st.builds(
            lambda count, values: f"sample: {{count: {count}, seed: 0, draw: {{seed: {values}}}}}\n",
            st.sampled_from([0, 3, 1000, spec.MAX_EPISODES + 1, 10**12]),  # around the bound, not 1e5 draws each
            st.lists(st.integers(0, 9), min_size=1, max_size=3),
        ),
        st.builds(
            lambda seeds, retries: f"grid: {{seed: {{from: 0, to: {seeds}}}, retries: {{from: 0, to: {retries}}}}}\n",
            st.sampled_from([-5, 0, 7, 10**5, 10**6, 10**20]),
            st.sampled_from([-5, 0, 2]),
        ),
        st.text(max_size=300),
    )
)
def test_a_sweep_spec_is_read_or_refused_at_its_lines(text: str) -> None:
    verdict(lambda: spec.read_text(text, "<fuzz>", PROJECT / "examples"), "<fuzz>")
