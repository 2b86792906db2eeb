"""The command line, fuzzed in process through ``handover_tasks.cli.main``: every option of ``handover run``
and ``handover validate-impedance`` given hostile values, and the cheap commands given hostile files.

What runs a simulation is replaced by a stub that raises ``Reached``: an argv that gets that far
was accepted, with every option checked and every output location found writable. Otherwise the
command must exit 2 with exactly one line on standard error (``handover check`` lists one line
per problem) and no traceback; or, for a cheap command, finish with 0 or 1.
"""

from __future__ import annotations

import contextlib
import io

import pytest
from hypothesis import given
from hypothesis import strategies as st

from handover_tasks.cli import main
from tests.fuzz.hostile import FUZZ, numbers_as_text, time_limit


class Reached(Exception):  # noqa: N818 (a signal of success, not an error)
    """The command got past every check to the point where it would simulate."""


def _reached(*_: object, **__: object) -> object:
    raise Reached


@pytest.fixture(scope="module")
def places(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Output and input locations, good and bad, all under one temporary folder."""
    root = tmp_path_factory.mktemp("cli")
    (root / "a-file").write_text("x")
    (root / "a-folder").mkdir()
    (root / "deep.yaml").write_text("sequence: x\nphases: " + "[" * 5000 + "]" * 5000 + "\n")
    (root / "hand.csv").write_text("\ufefft,x,y,z,qw,qx,qy,qz,closure\n0,1e300,0,0,1,0,0,0,0\n")
    return {
        "new": str(root / "new" / "out"),
        "file": str(root / "a-file"),
        "folder": str(root / "a-folder"),
        "under-file": str(root / "a-file" / "below"),
        "video": str(root / "v.gif"),
        "bad-video": str(root / "v.avi"),
        "deep": str(root / "deep.yaml"),
        "hand": str(root / "hand.csv"),
        "missing": str(root / "missing.yaml"),
        "empty": "",
    }


TEXT = st.one_of(st.text(max_size=8), st.sampled_from(["", " ", "rigid", "mujoco", "person", "x", "\x00"]))
RUN_OPTIONS: dict[str, st.SearchStrategy[str] | str] = {
    "--alpha": numbers_as_text(),
    "--beta": numbers_as_text(),
    "--damping-ratio": numbers_as_text(),
    "--wait-timeout": numbers_as_text(),
    "--retries": numbers_as_text(),
    "--seed": numbers_as_text(),
    "--video-speed": numbers_as_text(),
    "--live-speed": numbers_as_text(),
    "--live-foxglove": numbers_as_text(),
    "--stiffness": st.builds(lambda a, b: f"{a},{b}", numbers_as_text(), numbers_as_text()),
    "--task": TEXT,
    "--behavior": TEXT,
    "--backend": TEXT,
    "--release-rule": TEXT,
    "--propulsion": TEXT,
    "--participant": st.one_of(TEXT, st.sampled_from(["replay:hand", "replay:missing", "leap:ws://127.0.0.1:99999"])),
    "--out": "place",
    "--video": "place",
    "--mcap": "place",
    "--live-diagram": "place",
    "--sequence": "place",
}
IMPEDANCE_OPTIONS: dict[str, st.SearchStrategy[str] | str] = {
    "--force": numbers_as_text(),
    "--duration": numbers_as_text(),
    "--control-rate": numbers_as_text(),
    "--axis": TEXT,
    "--behavior": TEXT,
    "--out": "place",
    "--figure": "place",
}


@st.composite
def argvs(draw: st.DrawFn, places: dict[str, str]) -> list[str]:
    command = draw(st.sampled_from(("run", "validate-impedance")))
    options = RUN_OPTIONS if command == "run" else IMPEDANCE_OPTIONS
    argv = [command, "--quiet"] if command == "run" else [command]
    chosen = draw(st.lists(st.sampled_from(sorted(options)), max_size=5, unique=True))
    if "--out" not in chosen:
        chosen.append("--out")
    for option in chosen:
        values = options[option]
        value = places[draw(st.sampled_from(sorted(places)))] if isinstance(values, str) else draw(values)
        if option == "--participant" and value.startswith("replay:"):
            value = "replay:" + places[value.removeprefix("replay:")]
        argv += [f"{option}={value}"]
    return argv


def assert_refusal(err: str) -> None:
    """One line; or, for a file with several problems, one line per problem (under a header saying how many)."""
    first, *problems = err.strip("\n").split("\n")  # not splitlines: an argument may hold \x1e or \x85
    assert first.startswith(("handover ", "handover:")), err
    if problems and first.endswith(("problem:", "problems:")):
        assert len(problems) == int(first.rsplit(" has ", 1)[1].split(" ")[0]), err
        assert all(line.startswith("  ") and line.strip() for line in problems), err
    else:
        assert all(line.startswith(("handover ", "handover:")) for line in problems), err


def run_main(argv: list[str]) -> tuple[int | str, str]:
    """``main(argv)``'s exit code (``"reached"`` past every check) and what it wrote on standard error."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()), time_limit():
        try:
            code: int | str = main(argv)
        except Reached:
            code = "reached"
        except SystemExit as exit_:
            code = int(exit_.code or 0)
    return code, err.getvalue()


@FUZZ
@given(st.data())
def test_any_option_values_are_accepted_or_refused_in_one_line(places: dict[str, str], data: st.DataObject) -> None:
    argv = data.draw(argvs(places))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("handover_tasks.cli.run.run_handover", _reached)
        patch.setattr("handover_tasks.cli.validate_impedance.run_validation", _reached)
        code, err = run_main(argv)
    assert "Traceback" not in err
    if code != "reached":
        assert code == 2, (argv, code, err)
        assert_refusal(err)


@FUZZ
@given(st.data())
def test_the_cheap_commands_accept_or_refuse_any_file_in_lines(places: dict[str, str], data: st.DataObject) -> None:
    place = places[data.draw(st.sampled_from(sorted(places)))]
    argv = data.draw(
        st.sampled_from(
            [
                ["check", place],
                ["export", "--task", data.draw(TEXT), "--out", place],
                ["diagram", "--sequence", place],
                ["diagram", "--task", "robot-to-human", "--format", data.draw(TEXT), "--out", place],
                ["report", place],
                ["study", "check", place],
                ["list", data.draw(TEXT)],
            ]
        )
    )
    code, err = run_main(argv)
    assert "Traceback" not in err
    assert code in (0, 1, 2), (argv, code, err)
    if code == 2:
        assert_refusal(err)


def test_an_unwritable_output_is_refused_before_any_work(places: dict[str, str]) -> None:
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("handover_tasks.cli.run.run_handover", _reached)
        for option, place in (("--out", "file"), ("--out", "under-file"), ("--video", "folder")):
            code, err = run_main(["run", "--out", places["new"], f"{option}={places[place]}"])
            assert code == 2
            assert err.startswith(f"handover run: error: argument {option}: "), err


def test_an_empty_participant_is_refused_not_read_as_the_default(places: dict[str, str]) -> None:
    code, err = run_main(["run", "--participant", "", "--out", places["new"]])
    assert (code, err) == (
        2,
        "handover run: error: argument --participant: must not be empty; give a name (see 'handover list')\n",
    )
