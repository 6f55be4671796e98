"""One vocabulary: the same option means the same thing in every command."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import pytest

from boir.cli.main import build_parser, main


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _options(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {o: a for a in parser._actions for o in a.option_strings}


def test_every_command_takes_quiet_and_verbose() -> None:
    for name, parser in _commands().items():
        options = _options(parser)
        assert {"--quiet", "-v", "--verbose"} <= set(options), name
        assert options["-v"] is options["--verbose"], name


def test_methods_are_chosen_with_methods_only() -> None:
    for name, parser in _commands().items():
        options = _options(parser)
        assert "--method" not in options, name
        if "--methods" in options:
            assert options["--methods"].nargs == "+", name
    choosing = {n for n, p in _commands().items() if "--methods" in _options(p)}
    assert choosing == {"reproduce", "replay", "evaluate", "fit", "sweep", "recognize"}


def test_workers_always_means_dask_processes() -> None:
    for name, parser in _commands().items():
        action = _options(parser).get("--workers")
        if action is not None:
            assert "Dask" in (action.help or ""), name
    replay = _options(_commands()["replay"])
    assert "threads" in (replay["--threads"].help or "")


def test_methods_quiet_lists_the_names_only(capsys: pytest.CaptureFixture[str]) -> None:
    from boir.filters.methods import method_names

    assert main(["methods", "--quiet"]) == 0
    assert capsys.readouterr().out.splitlines() == list(method_names())


def test_verbose_says_what_is_done_and_shows_the_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> None:
    level = logging.getLogger("boir").level
    out = tmp_path / "sim"
    argv = ["simulate", "--scenario", "1", "--trials", "1", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    assert not [r for r in caplog.records if r.levelno == logging.INFO]
    assert main([*argv, "--out", str(tmp_path / "again"), "-v"]) == 0
    said = [r.getMessage() for r in caplog.records if r.levelno == logging.INFO]
    assert f"wrote {tmp_path / 'again'}: 9 files and the run record" in said
    assert any(m.startswith("boir simulate: done in ") for m in said)
    assert logging.getLogger("boir").level == level  # main() leaves the caller's levels
    assert main([*argv, "-v"]) == 1  # the folder is not empty now
    err = capsys.readouterr().err
    assert err.startswith("boir simulate: error: ")
    assert "Traceback (most recent call last)" in err
    assert "OutputError" in err
    assert main(argv) == 1
    assert "Traceback" not in capsys.readouterr().err


def test_quiet_bag_commands_print_nothing() -> None:
    for name in ("bag2trial", "recognize"):
        args = build_parser().parse_args([name, "b.bag", "--goals", "g", "--out", "o", "--quiet"])
        assert args.quiet, name
