"""``boir demo`` keeps the built-in scenarios' fields in the field cache between runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.cli.main import main
from boir.cli.options import default_cache_dir
from boir.geometry import fields as fields_module
from boir.sim.arenas import builtin_arenas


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
