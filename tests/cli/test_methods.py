"""``boir methods``: what it calls fitted is what ``boir fit`` fits, in the same names."""

from __future__ import annotations

import pytest

from boir.cli.main import main
from boir.filters.methods import get_method, method_names, registered
from boir.fitting.plan import fit
from boir.trial import Click
from tests.builders import heading_trial, toy_method


def _listed(text: str) -> dict[str, tuple[list[str], dict[str, str]]]:
    """Per method of ``boir methods``'s output: the fitted names, and each field's "fitted as"."""
    out = {}
    for block in text.strip().split("\n\n"):
        lines = block.splitlines()
        name = lines[0].split(" (")[0]
        fitted = lines[-1].removeprefix("fitted: ").split(", ")
        # Columns by the spans of the dashes under the header.
        spans, start = [], 0
        for dashes in lines[2].split("  "):
            spans.append((start, start + len(dashes)))
            start += len(dashes) + 2
        cells = [[row[a:b].strip() for a, b in spans] for row in lines[3:-1]]
        columns = {c[0]: c[4].split(" = ")[0] for c in cells}
        out[name] = (fitted, columns)
    return out


def test_boir_methods_lists_as_fitted_what_fit_fits_for_every_method(
    capsys: pytest.CaptureFixture[str],
) -> None:
    clicks = (Click(0, 0), Click(6, 0))
    trials = [heading_trial(k, clicks=clicks) for k in (1, 2, 3)]
    with registered(toy_method()):
        assert main(["methods"]) == 0
        listed = _listed(capsys.readouterr().out)
        assert list(listed) == list(method_names())
        for name in method_names():
            fitted, columns = listed[name]
            [result] = fit(trials, [name], starts=1)
            assert list(result.values) == fitted, name
            # A field listed as not fitted stays at its default; a fitted one is reported in
            # the method's own terms too.
            defaults = get_method(name).defaults()
            for field, fitted_as in columns.items():
                if fitted_as == "no":
                    assert result.params.get(field) == defaults.get(field), (name, field)
                else:
                    assert fitted_as in fitted, (name, field)
                    assert field in result.params, (name, field)
