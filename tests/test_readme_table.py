"""The README's table of every method is what benchmarks/readme_methods_table.py generates."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "erl" / "data_collection"


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "readme_methods_table", ROOT / "benchmarks" / "readme_methods_table.py"
    )
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.skipif(not DATA.is_dir(), reason="the shared recordings are not beside the checkout")
def test_readme_table_is_generated() -> None:
    gen = _generator()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split(gen.START, 1)[1].split(gen.END, 1)[0]
    text = gen.tables(DATA)
    assert block.strip() == text.strip()
    for method in ("CTG", "BOIR-CTG"):
        assert f"| {method} |" in text or f" {method} |" in text


def test_the_generator_writes_between_the_markers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    gen = _generator()
    monkeypatch.setattr(gen, "tables", lambda _data: "TABLE\n")
    readme = tmp_path / "README.md"
    readme.write_text(f"head\n{gen.START}\nold\n{gen.END}\ntail\n", encoding="utf-8")
    assert gen.main([str(tmp_path), "--write", str(readme)]) == 0
    assert readme.read_text() == f"head\n{gen.START}\nTABLE\n{gen.END}\ntail\n"
