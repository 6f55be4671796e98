"""The README's table of every method is what benchmarks/readme_methods_table.py generates."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.builders import REPO, SHARED, load_benchmark

ROOT = REPO
DATA = SHARED / "erl" / "data_collection"


@pytest.mark.skipif(not DATA.is_dir(), reason="the shared recordings are not beside the checkout")
def test_readme_table_is_generated() -> None:
    gen = load_benchmark("readme_methods_table")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split(gen.START, 1)[1].split(gen.END, 1)[0]
    text = gen.tables(DATA)
    assert block.strip() == text.strip()
    for method in ("CTG", "BOIR-CTG"):
        assert f"| {method} |" in text or f" {method} |" in text


def test_the_generator_writes_between_the_markers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    gen = load_benchmark("readme_methods_table")
    monkeypatch.setattr(gen, "tables", lambda _data: "TABLE\n")
    readme = tmp_path / "README.md"
    readme.write_text(f"head\n{gen.START}\nold\n{gen.END}\ntail\n", encoding="utf-8")
    assert gen.main([str(tmp_path), "--write", str(readme)]) == 0
    assert readme.read_text() == f"head\n{gen.START}\nTABLE\n{gen.END}\ntail\n"
