"""``boir completion``: shell scripts walked from the parser, accepted by the shells."""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from boir.cli.main import build_parser, main


def _script(shell: str, capsys: pytest.CaptureFixture[str]) -> str:
    assert main(["completion", shell]) == 0
    return capsys.readouterr().out


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_bash_script_names_every_command_and_its_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = _script("bash", capsys)
    for name, parser in _commands().items():
        assert f"        {name})" in script, name
        block = script.split(f"        {name})", 1)[1].split("            ;;", 1)[0]
        offered = {w for words in re.findall(r"compgen -W '([^']*)'", block) for w in words.split()}
        for option in (o for a in parser._actions for o in a.option_strings):
            assert option in offered, (name, option)
    path = tmp_path / "boir.bash"
    path.write_text(script, "utf-8")
    checked = subprocess.run(["bash", "-n", str(path)], capture_output=True, text=True)
    assert checked.returncode == 0, checked.stderr


def _complete(script: Path, words: list[str]) -> list[str]:
    # What bash offers for the last word, with the script loaded as a user's shell loads it.
    line = " ".join(words)
    program = (
        f"source {script}\n"
        f"COMP_WORDS=({line}); COMP_CWORD={len(words) - 1}\n"
        '_boir; printf "%s\\n" "${COMPREPLY[@]}"\n'
    )
    result = subprocess.run(["bash", "-c", program], capture_output=True, text=True, check=True)
    return [w for w in result.stdout.splitlines() if w]


def test_bash_completes_commands_options_and_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = tmp_path / "boir.bash"
    script.write_text(_script("bash", capsys), "utf-8")
    assert _complete(script, ["boir", "fi"]) == ["fit"]
    assert _complete(script, ["boir", "fit", "--wei"]) == ["--weighting"]
    assert _complete(script, ["boir", "fit", "--weighting", ""]) == ["step", "trial"]
    assert _complete(script, ["boir", "replay", "--co"]) == ["--costmap", "--compare"]
    methods = _complete(script, ["boir", "evaluate", "t/", "--methods", "BOIR", "BOIR-"])
    assert methods == ["BOIR-AIRM", "BOIR-CTG"]


def test_zsh_script_describes_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    script = _script("zsh", capsys)
    assert script.startswith("#compdef boir\n")
    for name in _commands():
        assert f"\n    '{name}:" in script, name
        assert f"\n    {name})\n      _arguments" in script, name
    if shutil.which("zsh"):
        checked = subprocess.run(["zsh", "-n"], input=script, capture_output=True, text=True)
        assert checked.returncode == 0, checked.stderr


def test_an_unknown_shell_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["completion", "fish"])
    assert exit_info.value.code == 2
    assert "invalid choice: 'fish'" in capsys.readouterr().err
