"""Tests of boir.io.mapfile against hand-made map_server YAML + PGM files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from boir.errors import MapError
from boir.geometry.grid import OccupancyGrid
from boir.io.mapfile import read_map, read_pgm, write_map

# A 3 × 4 image, first row = top of the map. 0 black (occupied), 254 white (free),
# 205 grey (unknown for the default thresholds), 128 mid grey.
PIXELS = [
    [0, 254, 254, 205],
    [254, 128, 254, 254],
    [254, 254, 254, 0],
]


def _p5(path: Path, pixels: list[list[int]], maxval: int = 255, comment: bool = True) -> None:
    arr = np.asarray(pixels)
    header = b"P5\n" + (b"# made by hand\n" if comment else b"")
    header += f"{arr.shape[1]} {arr.shape[0]}\n{maxval}\n".encode()
    body = arr.astype(">u2").tobytes() if maxval > 255 else arr.astype(np.uint8).tobytes()
    path.write_bytes(header + body)


def _yaml(path: Path, extra: str = "", **fields: object) -> Path:
    lines: dict[str, object] = {
        "image": "m.pgm",
        "resolution": 0.5,
        "origin": "[-1.0, 2.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    lines.update(fields)
    text = "".join(f"{k}: {v}\n" for k, v in lines.items() if v is not None) + extra
    path.write_text(text)
    return path


def test_trinary_map_and_orientation(tmp_path: Path) -> None:
    _p5(tmp_path / "m.pgm", PIXELS)
    grid = read_map(_yaml(tmp_path / "m.yaml"))
    assert grid.shape == (3, 4)
    assert grid.resolution_m == 0.5
    assert (grid.origin_x_m, grid.origin_y_m) == (-1.0, 2.0)
    # row 0 of the grid is the bottom row of the image
    assert grid.occupancy.tolist() == [
        [0, 0, 0, 100],
        [0, -1, 0, 0],
        [100, 0, 0, -1],
    ]
    # the top-left pixel is the cell at the lowest x, highest y
    assert grid.occupancy[grid.world_to_cell(-0.9, 3.4)] == 100


def test_negate_and_thresholds(tmp_path: Path) -> None:
    _p5(tmp_path / "m.pgm", PIXELS)
    grid = read_map(_yaml(tmp_path / "m.yaml", negate=1))
    # negated: 0 → free, 254 → occupied, 205 → occ 0.80 > 0.65 → occupied, 128 → unknown
    assert grid.occupancy.tolist() == [
        [100, 100, 100, 0],
        [100, -1, 100, 100],
        [0, 100, 100, 100],
    ]
    loose = read_map(_yaml(tmp_path / "l.yaml", occupied_thresh=0.4, free_thresh=0.1))
    # 128 → occ 0.498 > 0.4 → occupied; 205 → 0.196 between → unknown
    assert loose.occupancy[1, 1] == 100
    assert loose.occupancy[2, 3] == -1


def test_scale_and_raw_modes(tmp_path: Path) -> None:
    _p5(tmp_path / "m.pgm", PIXELS)
    scaled = read_map(_yaml(tmp_path / "s.yaml", mode="scale"))
    occ = (255 - 128) / 255
    expected = int(1 + 98 * (occ - 0.196) / (0.65 - 0.196))
    assert scaled.occupancy[1, 1] == expected
    assert scaled.occupancy[0, 3] == 100
    _p5(tmp_path / "r.pgm", [[0, 50, 100, 255]])
    raw = read_map(_yaml(tmp_path / "r.yaml", image="r.pgm", mode="raw"))
    assert raw.occupancy.tolist() == [[0, 50, 100, -1]]
    _p5(tmp_path / "bad.pgm", [[0, 150]])
    with pytest.raises(MapError, match="raw mode"):
        read_map(_yaml(tmp_path / "b.yaml", image="bad.pgm", mode="raw"))


def test_ascii_and_16_bit_pgm(tmp_path: Path) -> None:
    (tmp_path / "a.pgm").write_text(
        "P2\n# comment\n4 3\n255\n"
        + "\n".join(" ".join(str(v) for v in row) for row in PIXELS)
        + "\n"
    )
    ascii_grid = read_map(_yaml(tmp_path / "a.yaml", image="a.pgm"))
    _p5(tmp_path / "m.pgm", PIXELS)
    assert ascii_grid == read_map(_yaml(tmp_path / "m.yaml"))
    wide = [[v * 257 for v in row] for row in PIXELS]
    _p5(tmp_path / "w.pgm", wide, maxval=65535, comment=False)
    assert (
        read_map(_yaml(tmp_path / "w.yaml", image="w.pgm")).occupancy.tolist()
        == ascii_grid.occupancy.tolist()
    )
    pixels, maxval = read_pgm(tmp_path / "w.pgm")
    assert maxval == 65535
    assert pixels[0, 1] == 254 * 257


def test_absolute_image_path_and_default_fields(tmp_path: Path) -> None:
    _p5(tmp_path / "m.pgm", PIXELS)
    other = tmp_path / "sub"
    other.mkdir()
    y = other / "m.yaml"
    y.write_text(f"image: {tmp_path / 'm.pgm'}\nresolution: 0.1\norigin: [0, 0, 0]\n")
    grid = read_map(y)
    assert grid.occupancy[0, 3] == 100


def test_write_read_round_trip(tmp_path: Path) -> None:
    grid = OccupancyGrid(
        np.array([[0, 100, -1, 30], [70, 0, 0, 10]], dtype=np.int8), 0.05, -3.0, 1.5
    )
    path = write_map(grid, tmp_path / "out.yaml")
    back = read_map(path)
    assert back.occupancy.tolist() == [[0, 100, -1, -1], [100, 0, 0, 0]]
    assert (back.resolution_m, back.origin_x_m, back.origin_y_m) == (0.05, -3.0, 1.5)
    assert (tmp_path / "out.pgm").exists()


@pytest.mark.parametrize(
    ("fields", "extra", "match"),
    [
        ({"image": None}, "", "missing field 'image'"),
        ({"resolution": None}, "", "missing field 'resolution'"),
        ({"origin": None}, "", "missing field 'origin'"),
        ({"resolution": -1}, "", "'resolution'"),
        ({"resolution": "abc"}, "", "'resolution'"),
        ({"origin": "[1, 2, 0.5]"}, "", "yaw"),
        ({"origin": "[1]"}, "", "'origin'"),
        ({"negate": 2}, "", "'negate'"),
        ({"occupied_thresh": 0.1, "free_thresh": 0.5}, "", "free_thresh"),
        ({"occupied_thresh": 1.5}, "", "occupied_thresh"),
        ({"mode": "fancy"}, "", "'mode'"),
        ({"image": "nothere.pgm"}, "", "nothere.pgm"),
    ],
)
def test_bad_yaml_fields(tmp_path: Path, fields: dict[str, object], extra: str, match: str) -> None:
    _p5(tmp_path / "m.pgm", PIXELS)
    path = _yaml(tmp_path / "m.yaml", extra, **fields)
    with pytest.raises(MapError, match=match) as info:
        read_map(path)
    assert "m.yaml" in str(info.value) or "nothere" in str(info.value)


def test_unreadable_yaml(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="cannot read"):
        read_map(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: [unclosed\n")
    with pytest.raises(MapError, match="not valid YAML"):
        read_map(bad)
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(MapError, match="mapping"):
        read_map(tmp_path / "list.yaml")
    (tmp_path / "bin.yaml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(MapError, match="UTF-8"):
        read_map(tmp_path / "bin.yaml")


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"P6\n2 2\n255\n" + bytes(12), "not a PGM"),
        (b"P5\n2 x\n255\n" + bytes(4), "height"),
        (b"P5\n2 2\n", "maxval"),
        (b"P5\n2 2\n0\n" + bytes(4), "maxval"),
        (b"P5\n0 2\n255\n", "positive"),
        (b"P5\n2 2\n255\n" + bytes(3), "size mismatch"),
        (b"P5\n2 2\n255\n" + bytes(5), "size mismatch"),
        (b"P2\n2 2\n255\n1 2 3\n", "size mismatch"),
        (b"P2\n2 2\n255\n1 2 3 x\n", "integers"),
        (b"P2\n2 1\n100\n1 200\n", "exceeds maxval"),
    ],
)
def test_bad_pgm(tmp_path: Path, content: bytes, match: str) -> None:
    (tmp_path / "m.pgm").write_bytes(content)
    with pytest.raises(MapError, match=match) as info:
        read_map(_yaml(tmp_path / "m.yaml"))
    assert "m.pgm" in str(info.value)
    assert isinstance(info.value.__cause__, (ValueError, type(None)))
