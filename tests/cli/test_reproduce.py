"""``boir reproduce`` end to end on small recordings: outputs, tables, errors, safety."""

from __future__ import annotations

import csv
import logging
import warnings
from collections.abc import Callable
from pathlib import Path

import pytest

from boir.cli.main import main
from boir.io.results import (
    EFFECT_SIZES_HEADER,
    PER_TRIAL_HEADER,
    TABLE1_HEADER,
    TABLE2_HEADER,
)


def _rows(path: Path) -> list[list[str]]:
    with path.open(newline="") as handle:
        return list(csv.reader(handle))


def test_writes_exactly_the_documented_files(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = recordings(n_trials=3)
    out = tmp_path / "out"
    assert main(["reproduce", str(root), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "boir-run.json",
        "effect_sizes.csv",
        "per_trial.csv",
        "segments.csv",  # earliness per segment
        "table1.csv",
        "table2.csv",
    ]
    per_trial = _rows(out / "per_trial.csv")
    assert tuple(per_trial[0]) == PER_TRIAL_HEADER
    methods = {(r[0], r[2]) for r in per_trial[1:]}
    # BOIR-AIRM only where the trials have clicks (scenario 3 here)
    assert ("3", "BOIR-AIRM") in methods
    assert ("1", "BOIR-AIRM") not in methods
    assert {m for _, m in methods} == {"BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric"}
    assert tuple(_rows(out / "table1.csv")[0]) == TABLE1_HEADER
    table2 = _rows(out / "table2.csv")
    assert tuple(table2[0]) == TABLE2_HEADER
    assert {r[4] for r in table2[1:]} <= {"t", "wilcoxon"}
    assert {r[3] for r in table2[1:]} == {"accuracy", "logloss", "earliness"}
    assert tuple(_rows(out / "effect_sizes.csv")[0]) == EFFECT_SIZES_HEADER
    printed = capsys.readouterr().out
    assert "Table I" in printed
    assert "Table II" in printed
    assert "BOIR-AIRM vs BOIR" in printed


def test_methods_option_and_paper_rounding(recordings: Callable[..., Path], tmp_path: Path) -> None:
    root = recordings()
    out = tmp_path / "out"
    assert (
        main(
            [
                "reproduce",
                str(root),
                "--out",
                str(out),
                "--methods",
                "BOIR,ECF",
                "--paper-rounding",
                "--quiet",
            ]
        )
        == 0
    )
    rows = _rows(out / "per_trial.csv")[1:]
    assert {r[2] for r in rows} == {"BOIR", "ECF"}
    for row in rows:
        assert float(row[4]) == int(float(row[4]))  # whole percent
        assert round(float(row[5]), 2) == float(row[5])


def test_unknown_method_is_a_one_line_usage_error(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "reproduce",
            str(recordings()),
            "--out",
            str(tmp_path / "o"),
            "--methods",
            "BOIR",
            "Kalman",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert "unknown method 'Kalman'" in err
    assert not (tmp_path / "o").exists()


def test_missing_data_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", str(tmp_path / "none"), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("boir reproduce: error:")
    assert "folder not found" in err
    assert err.count("\n") == 1


def test_bad_truth_file_names_the_field(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    truth = tmp_path / "truth.csv"
    truth.write_text("scenario,trial,goals\n1,1,2>9\n1,2,2>1\n3,1,1>2>3\n3,2,1>2>3\n")
    code = main(
        ["reproduce", str(recordings()), "--out", str(tmp_path / "o"), "--truth", str(truth)]
    )
    assert code == 1
    assert "names goal 9" in capsys.readouterr().err


def test_existing_output_needs_force_and_keeps_other_files(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = recordings()
    out = tmp_path / "out"
    out.mkdir()
    mine = out / "notes.txt"
    mine.write_text("keep me")
    assert main(["reproduce", str(root), "--out", str(out), "--quiet"]) == 1
    assert "--force" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert main(["reproduce", str(root), "--out", str(out), "--quiet", "--force"]) == 0
    assert mine.read_text() == "keep me"
    assert (out / "table1.csv").exists()


def test_failed_run_writes_nothing(recordings: Callable[..., Path], tmp_path: Path) -> None:
    root = recordings()
    (root / "data3" / "path" / "path2_02.text").write_text("\n1,x\n")
    out = tmp_path / "out"
    assert main(["reproduce", str(root), "--out", str(out), "--quiet"]) == 1
    assert not out.exists()
    assert not any(p.name.startswith(".boir-staging") for p in tmp_path.iterdir())


def test_plots_option_writes_pngs(recordings: Callable[..., Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    assert main(["reproduce", str(recordings()), "--out", str(out), "--plots", "--quiet"]) == 0
    for name in ("accuracy.png", "logloss.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_help_of_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    from boir.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in sub.choices:  # type: ignore[union-attr]
        with pytest.raises(SystemExit) as exit_info:
            main([name, "--help"])
        assert exit_info.value.code == 0
        assert "usage: boir" in capsys.readouterr().out


def test_usage_errors_are_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["reproduce"], ["nope"], ["reproduce", "x", "--out", "y", "--bogus"]):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert "error:" in err
        assert "--help" in err


def test_terminal_table_rounds_half_up_like_the_paper() -> None:
    from boir.cli.output import format_table1
    from boir.scoring.stats import EffectSize, Table1Row

    row = Table1Row("2", "ECF", 20, 54.005, 5.42, 0.4635, 0.1236)
    text = format_table1([row], [EffectSize("2", "accuracy", 0.9683)])
    # 0.4635 is stored as 0.46349999...; the paper's half-up rounding gives 0.464
    assert "54.01 (5.42)" in text
    assert "0.464 (0.124)" in text
    assert "0.968" in text


def test_force_with_a_clashing_destination_moves_nothing(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    (out / "table1.csv").mkdir(parents=True)  # a folder where a result file goes
    assert main(["reproduce", str(recordings()), "--out", str(out), "--quiet", "--force"]) == 1
    assert "table1.csv: exists and is not a file; nothing was written" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["table1.csv"]


def test_warnings_are_one_log_line_while_a_command_runs_and_restored_after(
    recordings: Callable[..., Path],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
) -> None:
    from boir.io.erl import discover

    def discover_with_a_warning(folder: Path) -> object:
        warnings.warn("a library warning\n  over two lines", UserWarning, stacklevel=1)
        return discover(folder)

    monkeypatch.setattr("boir.cli.reproduce.discover", discover_with_a_warning)
    with warnings.catch_warnings(), caplog.at_level(logging.WARNING, logger="boir"):
        warnings.simplefilter("always")
        before = warnings.showwarning
        assert main(["reproduce", str(recordings()), "--out", str(tmp_path / "o"), "--quiet"]) == 0
        # The caller's warning display is back once the command has returned ...
        assert warnings.showwarning is before
    # ... and while it ran, the warning was one log record, whitespace folded, no source line.
    assert [r.getMessage() for r in caplog.records] == ["a library warning over two lines"]


def test_new_output_folder_has_the_usual_permissions(
    recordings: Callable[..., Path], tmp_path: Path
) -> None:
    import os
    import stat

    out = tmp_path / "out"
    assert main(["reproduce", str(recordings()), "--out", str(out), "--quiet"]) == 0
    mask = os.umask(0o022)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~mask


def test_read_only_output_folder(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import os

    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        if os.access(out, os.W_OK):
            pytest.skip("running with permissions that ignore the mode (root)")
        assert main(["reproduce", str(recordings()), "--out", str(out), "--quiet"]) == 1
        assert "not writable" in capsys.readouterr().err
    finally:
        out.chmod(0o755)
