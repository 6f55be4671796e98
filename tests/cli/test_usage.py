"""Usage errors: one line, exit code 2, and the closest known word for a near miss."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.cli.main import main


def _usage_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


@pytest.mark.parametrize(
    ("argv", "hint"),
    [
        (["fitt"], "did you mean 'fit'?"),
        (["reproduce", "d", "--out", "o", "--paper-rouding"], "did you mean '--paper-rounding'?"),
        (
            ["recognize", "b.bag", "--goals", "g", "--out", "o", "--method", "BOIR"],
            "--method is now --methods",
        ),
        (
            ["replay", "p.csv", "--map", "m", "--goals", "g", "--out", "o", "--workers", "2"],
            "--workers is now --threads",
        ),
        (
            ["replay", "p.csv", "--map", "m", "--goals", "g", "--out", "o", "--costmap", "rso"],
            "did you mean 'ros'?",
        ),
        (["fit", "d", "--out", "o", "--metods", "BOIR"], "did you mean '--methods'?"),
        # A misspelt option can be why a required one looks missing: both are said.
        (["fit", "d", "--oot", "o"], "required: --out; unrecognized --oot; did you mean '--out'?"),
    ],
)
def test_near_misses_name_the_closest_word(
    argv: list[str], hint: str, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _usage_error(argv, capsys)
    assert err.startswith("boir"), err
    assert hint in err
    assert f"see 'boir{' ' + argv[0] if argv[0] != 'fitt' else ''} --help'" in err


def test_an_option_is_never_abbreviated(capsys: pytest.CaptureFixture[str]) -> None:
    # --method would otherwise be taken for --methods without a word
    err = _usage_error(["evaluate", "t", "--out", "o", "--method", "BOIR"], capsys)
    assert "did you mean '--methods'?" in err


def test_a_near_miss_of_a_method_name_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Checked before any input is read: the trial folder need not exist.
    argv = ["evaluate", str(tmp_path / "none"), "--out", str(tmp_path / "o"), "--methods", "boir"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("boir evaluate: error: --methods: unknown method 'boir'; did you mean "
                          "'BOIR'?")  # fmt: skip
    assert err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_bad_input_stays_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", str(tmp_path / "none"), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("boir evaluate: error: ")
    assert "--help" not in err
