"""The groups CSV of ``boir fit --groups``: read back what is written, refuse the rest."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.errors import DataError
from boir.io.groupsfile import read_groups_csv, write_groups_csv


def test_groups_round_trip_and_a_byte_order_mark(tmp_path: Path) -> None:
    groups = {("1", 1): "ann", ("1", 2): "bob", ("x", 3): "ann"}
    path = write_groups_csv(tmp_path / "groups.csv", groups)
    assert read_groups_csv(path) == groups
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())  # as spreadsheets save it
    assert read_groups_csv(path) == groups


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("scenario,trial\n1,1\n", "missing column 'group'"),
        ("scenario,trial,group\n1,one,A\n", "groups.csv, line 2: trial: expected an integer"),
        ("scenario,trial,group\n1,1,A\n1\n", "line 3: trial: expected an integer, got None"),
        ("scenario,trial,group\n1,1,\n", "line 2: group: expected a name"),
        ("scenario,trial,group\n1,1,A\n1,1,B\n", "line 3: scenario 1 trial 1 appears twice"),
    ],
)
def test_groups_errors_name_the_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "groups.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataError, match=message):
        read_groups_csv(path)


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_groups_file_is_never_read_from_a_device(tmp_path: Path) -> None:
    (tmp_path / "groups.csv").symlink_to("/dev/zero")
    with pytest.raises(DataError, match="cannot read groups file: not a regular file"):
        read_groups_csv(tmp_path / "groups.csv")
