"""``boir demo``: its report, its refusals, and the field cache it keeps between runs."""

from __future__ import annotations

import contextlib
import csv
from pathlib import Path

import pytest

from boir.cli.main import main
from boir.cli.options import default_cache_dir
from boir.geometry import fields as fields_module
from boir.sim.arenas import builtin_arenas
from tests.builders import one_line_error

CSV_FILES = ("per_trial.csv", "table1.csv", "table2.csv", "effect_sizes.csv")


def _demo(out: Path, *extra: str) -> None:
    argv = ["demo", "--out", str(out), "--trials", "2", "--quiet", *extra]
    assert main(argv) == 0


def test_second_demo_loads_every_field_from_the_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cache = tmp_path / "cache"
    _demo(tmp_path / "one", "--cache-dir", str(cache))
    n_goals = sum(len(a.goals) for a in builtin_arenas())
    assert len(list(cache.glob("field-*.npz"))) == n_goals

    def no_solving(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("a field was solved although it is in the cache")

    monkeypatch.setattr(fields_module, "_solve_component", no_solving)
    _demo(tmp_path / "two", "--cache-dir", str(cache))
    for name in ("table1.csv", "per_trial.csv"):
        assert (tmp_path / "two" / name).read_text() == (tmp_path / "one" / name).read_text()


def test_no_cache_keeps_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BOIR_CACHE_DIR", str(tmp_path / "default"))
    _demo(tmp_path / "out", "--no-cache")
    assert not (tmp_path / "default").exists()


def test_default_cache_dir_follows_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BOIR_CACHE_DIR", "/somewhere/boir")
    assert default_cache_dir() == Path("/somewhere/boir")
    monkeypatch.delenv("BOIR_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", "/xdg")
    assert default_cache_dir() == Path("/xdg/boir/fields")
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert default_cache_dir() == Path.home() / ".cache" / "boir" / "fields"


def test_demo_refuses_a_non_empty_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "keep.txt").write_text("mine")
    one_line_error(capsys, ["demo", "--out", str(tmp_path)], "--force")
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_demo_small(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--trials", "3"]) == 0
    printed = capsys.readouterr().out
    assert "Table I" in printed
    assert "ECF-geometric" in printed
    for name in (
        *CSV_FILES,
        "index.html",
        "accuracy.png",
        "logloss.png",
        "map_4.png",
        "belief_4.png",
        "trials/manifest.json",
    ):
        assert (out / name).exists(), name
    # The demo's trials evaluate again with boir evaluate.
    assert main(["evaluate", str(out / "trials"), "--out", str(tmp_path / "re"), "--quiet"]) == 0
    assert (tmp_path / "re" / "table1.csv").read_text() == (out / "table1.csv").read_text()
    # --force writes into it again, keeping the user's other files.
    (out / "notes.txt").write_text("mine")
    assert main(["demo", "--out", str(out), "--trials", "3", "--force", "--quiet"]) == 0
    assert (out / "notes.txt").read_text() == "mine"


def test_demo_without_matplotlib_still_writes_tables(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import boir.cli.demo as demo
    import boir.report.figures as figures
    from boir.errors import MissingExtraError

    def missing() -> None:
        raise MissingExtraError("plots need matplotlib: pip install 'boir[plot]'")

    monkeypatch.setattr(figures, "figure", lambda *a, **k: missing())
    monkeypatch.setattr(figures, "bar_charts", lambda *a, **k: missing())
    # Without matplotlib no helper process draws either (figure_pool gives None).
    monkeypatch.setattr(demo, "figure_pool", lambda: contextlib.nullcontext(None))
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--trials", "2"]) == 0
    assert "boir[plot]" in capsys.readouterr().out
    assert (out / "table1.csv").exists()
    assert not (out / "map_1.png").exists()
    assert "boir[plot]" in (out / "index.html").read_text()


@pytest.mark.slow
def test_full_demo_writes_every_trial(tmp_path: Path) -> None:
    # How fast it is, is measured in benchmarks/bench_demo.py, not asserted here.
    assert main(["demo", "--out", str(tmp_path / "demo"), "--quiet"]) == 0
    with (tmp_path / "demo" / "per_trial.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len({(r["scenario"], r["trial"]) for r in rows}) == 80
