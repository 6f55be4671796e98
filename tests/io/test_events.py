"""Events CSV files: errors name the file and the line."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.errors import TrajectoryError


def test_events_csv_errors_name_the_file_and_line(tmp_path: Path) -> None:
    from boir.io.events import read_events_csv

    path = tmp_path / "e.csv"
    for text, message in [
        ("trial,t,kind\n", "missing column 'goal'"),
        ("trial,t,kind,goal\n1,0,jump,a\n", "line 2, column kind"),
        ("trial,t,kind,goal\n1,x,change,a\n", "line 2, column t"),
        ("trial,t,kind,goal\n1,0,change,\n", "needs the new goal"),
        ("trial,t,kind,goal,x,y\n1,0,click,,1.0,\n", "goal name or the point"),
    ]:
        path.write_text(text, encoding="utf-8")
        with pytest.raises(TrajectoryError, match=message) as info:
            read_events_csv(path)
        assert str(path) in str(info.value)
