"""Parameter files of named variants: round trip and refusals."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from boir.errors import ParameterError
from boir.filters.params import BOIRParams
from boir.io.paramsfile import read_params_file, read_variants, write_variants
from tests.builders import sharp_variant_file


def test_variants_file_round_trips_and_refuses_bad_entries(tmp_path: Path) -> None:
    path = sharp_variant_file(tmp_path)
    (variant,) = read_variants(path)
    assert variant.name == "BOIR-sharp"
    assert variant.base == "BOIR"
    # Every parameter is written, so defaults changing later change nothing.
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert set(data["variants"][0]["params"]) == {s.name for s in BOIRParams.spec()}
    assert read_variants(write_variants(tmp_path / "again.yaml", [variant])) == (variant,)
    # The earlier form (built-ins only) still reads.
    old = tmp_path / "old.yaml"
    old.write_text("methods:\n  RBII-1: {rate_per_m: 2.0}\n", encoding="utf-8")
    assert read_params_file(old).params_for("RBII-1").rate_per_m == 2.0  # type: ignore[attr-defined]
    bad = [
        ("variants: [{name: BOIR, method: BOIR}]", "registered method"),
        ("variants: [{name: X, method: Kalman}]", "unknown method 'Kalman'"),
        ("variants: [{name: X, method: BOIR, params: {speed: 1}}]", "unknown parameter 'speed'"),
        ("variants: [{name: X, method: BOIR}, {name: X, method: ECF}]", "two variants"),
        ("variants: [{method: BOIR}]", "missing key 'name'"),
        ("variants: {X: 1}", "a list"),
        (
            "variants: [{name: X, method: RBII-1, scenarios: {'3': {rate_per_m: -1}}}]",
            r"RBII-1\.rate_per_m",
        ),
    ]
    for text, message in bad:
        f = tmp_path / "bad.yaml"
        f.write_text(text, encoding="utf-8")
        with pytest.raises(ParameterError, match=message) as info:
            read_params_file(f)
        assert str(f) in str(info.value)
