"""Read and write ROS map_server maps (YAML + PGM) as :class:`~boir.geometry.grid.OccupancyGrid`.

The YAML holds ``image`` (relative to the YAML's folder, or absolute), ``resolution``,
``origin: [x, y, yaw]``, and optionally ``negate`` (0), ``occupied_thresh`` (0.65),
``free_thresh`` (0.196) and ``mode`` (``trinary``, ``scale`` or ``raw``). Pixel values are
interpreted as map_server's ``image_loader`` does: ``p = value / maxval · 255`` (inverted by
``negate``), ``occ = (255 − p) / 255``; ``occ > occupied_thresh`` → 100, ``occ < free_thresh``
→ 0, otherwise −1 (trinary) or ``1 + 98·(occ − free)/(occupied − free)`` (scale). In ``raw``
mode the pixel value is the cell value (255 → −1).

A PGM's first row is the top of the map; the grid's row 0 is the bottom (OccupancyGrid
convention), so rows are flipped on reading and writing.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from boir.geometry.grid import OccupancyGrid
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> grid = OccupancyGrid([[0, 100, -1]], resolution_m=0.05, origin_x_m=-1.0)
>>> path = write_map(grid, folder / "tiny.yaml")
>>> read_map(path).occupancy.tolist()
[[0, 100, -1]]
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from boir.errors import MapError, short_repr
from boir.geometry.grid import OccupancyGrid
from boir.io.files import MAX_INPUT_FILE_BYTES, read_regular_file
from boir.io.yamlfile import load_yaml_file

__all__ = ["MAX_P2_BYTES", "read_map", "read_pgm", "write_map", "write_pgm"]

#: The largest ASCII (P2) map image boir reads (32 MiB, some 16 million pixels). Parsing text
#: takes some 40 bytes of memory per pixel; larger maps are saved as binary P5 (map_server's
#: map_saver writes P5), which is read up to :data:`boir.io.files.MAX_INPUT_FILE_BYTES`.
MAX_P2_BYTES = 32 * 1024 * 1024

_MODES = ("trinary", "scale", "raw")
_TOKEN = re.compile(rb"\s*(?:#[^\n]*\n\s*)*(\S+)")


def read_pgm(path: str | Path) -> tuple[npt.NDArray[np.int64], int]:
    """Read a PGM image (P5 binary or P2 ASCII, 8 or 16 bit) with numpy.

    Returns
    -------
    pixels : ndarray of int64, shape (height, width)
        As stored: row 0 is the top of the image.
    maxval : int

    Raises
    ------
    MapError
        The file is missing, not a regular file or larger than
        :data:`boir.io.files.MAX_INPUT_FILE_BYTES`, unknown magic number, bad header, or too
        few / too many pixels, or a pixel value beyond ``maxval``.
    """
    pixels, maxval = _read_pgm_pixels(path)
    return pixels.astype(np.int64), maxval


def _read_pgm_pixels(path: str | Path) -> tuple[npt.NDArray[np.integer[Any]], int]:
    """:func:`read_pgm`'s pixels in their own type (a view of the file's bytes for P5)."""
    p = Path(path)
    raw = read_regular_file(p, error=MapError, what="map image", max_bytes=MAX_INPUT_FILE_BYTES)
    magic = raw[:2]
    if magic not in (b"P5", b"P2"):
        raise MapError(f"{p}: not a PGM image (magic number {magic!r}, expected b'P5' or b'P2')")
    pos = 2
    header: list[int] = []
    for name in ("width", "height", "maxval"):
        m = _TOKEN.match(raw, pos)
        if m is None:
            raise MapError(f"{p}: PGM header ends before the {name} field")
        try:
            header.append(int(m.group(1)))
        except ValueError as err:
            raise MapError(
                f"{p}: PGM header field {name}: expected an integer, got {m.group(1)[:20]!r}"
            ) from err
        pos = m.end()
    width, height, maxval = header
    if width < 1 or height < 1:
        raise MapError(f"{p}: PGM header: width and height must be positive, got {width}×{height}")
    if not 1 <= maxval <= 65535:
        raise MapError(f"{p}: PGM header field maxval: expected 1..65535, got {maxval}")
    count = width * height
    if magic == b"P5":
        data = raw[pos + 1 :]  # exactly one whitespace byte after maxval
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        expected = count * dtype.itemsize
        if len(data) != expected:
            raise MapError(
                f"{p}: PGM size mismatch: header says {width}×{height} pixels "
                f"({expected} bytes), the file holds {len(data)} bytes of pixels"
            )
        # no copy: a view of the file's bytes, in their own (8- or 16-bit) type
        pixels: npt.NDArray[np.integer[Any]] = np.frombuffer(data, dtype=dtype)
    else:
        if len(raw) > MAX_P2_BYTES:
            raise MapError(
                f"{p}: an ASCII (P2) PGM of {len(raw)} bytes, more than the limit of "
                f"{MAX_P2_BYTES} bytes for ASCII images; save the map as binary P5"
            )
        body = re.sub(rb"#[^\n]*", b" ", raw[pos:])
        try:
            pixels = np.array(body.split(), dtype=np.int64)
        except (ValueError, OverflowError) as err:
            # OverflowError: a value beyond int64, which no maxval (<= 65535) allows.
            raise MapError(f"{p}: P2 PGM pixels: expected integers 0..{maxval}") from err
        if pixels.size != count:
            raise MapError(
                f"{p}: PGM size mismatch: header says {width}×{height} = {count} "
                f"pixels, the file holds {pixels.size}"
            )
    if pixels.size and pixels.max() > maxval:
        raise MapError(f"{p}: PGM pixel value {int(pixels.max())} exceeds maxval {maxval}")
    return pixels.reshape(height, width), maxval


def _field(
    doc: dict[str, Any], key: str, where: Path, default: Any = None, required: bool = False
) -> Any:
    if key not in doc or doc[key] is None:
        if required:
            raise MapError(f"{where}: missing field {key!r}")
        return default
    return doc[key]


def _number(value: Any, key: str, where: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapError(f"{where}: field {key!r}: expected a finite number, got {short_repr(value)}")
    return float(value)


def read_map(path: str | Path) -> OccupancyGrid:
    """Read a map_server YAML and its image into an :class:`~boir.geometry.grid.OccupancyGrid`.

    Parameters
    ----------
    path : str or Path
        The YAML file.

    Raises
    ------
    MapError
        Naming the file and the field for every problem: missing or unreadable file, bad YAML,
        missing or malformed field, bad thresholds, unknown mode, bad PGM, rotated origin.
    """
    p = Path(path)
    doc = load_yaml_file(p, error=MapError, what="map file")
    if not isinstance(doc, dict):
        raise MapError(f"{p}: expected a YAML mapping with fields image, resolution, origin")
    image = _field(doc, "image", p, required=True)
    if not isinstance(image, str) or not image:
        raise MapError(f"{p}: field 'image': expected a file name, got {short_repr(image)}")
    if "\0" in image:
        raise MapError(f"{p}: field 'image': the file name {short_repr(image)} holds a NUL byte")
    resolution = _number(_field(doc, "resolution", p, required=True), "resolution", p)
    if resolution <= 0:
        raise MapError(f"{p}: field 'resolution': must be > 0, got {resolution}")
    origin = _field(doc, "origin", p, required=True)
    if not isinstance(origin, list) or len(origin) not in (2, 3):
        raise MapError(f"{p}: field 'origin': expected [x, y, yaw], got {short_repr(origin)}")
    ox, oy = (_number(v, "origin", p) for v in origin[:2])
    oyaw = _number(origin[2], "origin", p) if len(origin) == 3 else 0.0
    if abs(math.remainder(oyaw, 2 * math.pi)) > 1e-9:
        raise MapError(f"{p}: field 'origin': yaw {oyaw} is not supported (only 0)")
    negate = _field(doc, "negate", p, default=0)
    if isinstance(negate, bool):
        negate = int(negate)
    if negate not in (0, 1):
        raise MapError(f"{p}: field 'negate': expected 0 or 1, got {short_repr(negate)}")
    occ_th = _number(_field(doc, "occupied_thresh", p, default=0.65), "occupied_thresh", p)
    free_th = _number(_field(doc, "free_thresh", p, default=0.196), "free_thresh", p)
    if not 0.0 <= free_th <= occ_th <= 1.0:
        raise MapError(
            f"{p}: fields 'free_thresh' ({free_th}) and 'occupied_thresh' "
            f"({occ_th}): expected 0 <= free_thresh <= occupied_thresh <= 1"
        )
    mode = _field(doc, "mode", p, default="trinary")
    if mode not in _MODES:
        raise MapError(
            f"{p}: field 'mode': expected one of {', '.join(_MODES)}, got {short_repr(mode)}"
        )
    image_path = Path(image) if Path(image).is_absolute() else p.parent / image
    try:
        pixels, maxval = _read_pgm_pixels(image_path)
    except MapError as err:
        raise MapError(f"{p}: field 'image' ({short_repr(image)}): {err}") from err
    # Every pixel value 0..maxval is converted once, into a table, and the image looked up in
    # it: a few bytes per cell, however large the map (float arrays of the whole image took
    # 30 bytes per cell).
    table = _cell_table(maxval, negate=bool(negate), mode=mode, occ_th=occ_th, free_th=free_th)
    if mode == "raw":
        bad_values = np.flatnonzero((table < -1) | (table > 100))
        if bad_values.size:
            bad = np.isin(pixels, bad_values)
            if bad.any():
                cell = int(table[int(pixels[np.nonzero(bad)][0])])
                raise MapError(
                    f"{image_path}: raw mode: pixel value {cell} is not a "
                    "cell value (0..100, or 255 for unknown)"
                )
    cells = np.clip(table, -1, 100).astype(np.int8)[pixels[::-1]]
    return OccupancyGrid(cells, resolution, ox, oy, 0.0, source=str(p))


def _cell_table(
    maxval: int, *, negate: bool, mode: str, occ_th: float, free_th: float
) -> npt.NDArray[np.int64]:
    """The cell value of every pixel value ``0..maxval``, by map_server's rules."""
    pixels = np.arange(maxval + 1, dtype=np.int64)
    # map_server works on 8-bit values; scale 16-bit images to 0..255.
    value = (
        pixels.astype(np.float64) * (255.0 / maxval) if maxval != 255 else pixels.astype(np.float64)
    )
    if negate:
        value = 255.0 - value
    if mode == "raw":
        cells = np.rint(value).astype(np.int64)
        cells[cells == 255] = -1
        return cells
    occ = (255.0 - value) / 255.0
    cells = np.full(value.shape, -1, dtype=np.int64)
    if mode == "scale":
        span = occ_th - free_th
        if span > 0:
            cells = np.trunc(1 + 98 * (occ - free_th) / span).astype(np.int64)
    cells[occ > occ_th] = 100
    cells[occ < free_th] = 0
    return cells


def write_pgm(path: str | Path, pixels: npt.ArrayLike, comment: str = "") -> None:
    """Write an 8-bit P5 PGM; ``pixels[0]`` is the top row."""
    arr = np.asarray(pixels)
    if arr.ndim != 2 or arr.size == 0 or arr.min() < 0 or arr.max() > 255:
        raise MapError(f"{path}: PGM pixels must be a non-empty 2-d array of 0..255")
    header = b"P5\n"
    if comment:
        header += b"# " + comment.replace("\n", " ").encode("ascii", "replace") + b"\n"
    header += f"{arr.shape[1]} {arr.shape[0]}\n255\n".encode()
    try:
        Path(path).write_bytes(header + arr.astype(np.uint8).tobytes())
    except OSError as err:
        raise MapError(f"{path}: cannot write map image: {err.strerror or err}") from err


def write_map(
    grid: OccupancyGrid,
    path: str | Path,
    image: str | None = None,
    occupied_threshold: int = 65,
    free_threshold: int = 25,
) -> Path:
    """Write ``grid`` as map_server YAML + trinary PGM, like map_saver.

    Cells ``>= occupied_threshold`` are written black (0, occupied), known cells
    ``<= free_threshold`` white (254, free), everything else grey (205, unknown); the YAML says
    ``occupied_thresh: 0.65``, ``free_thresh: 0.196`` and ``negate: 0`` so that
    :func:`read_map` gives back 100 / 0 / −1.

    Parameters
    ----------
    grid : OccupancyGrid
    path : str or Path
        The YAML to write; the PGM goes next to it.
    image : str, optional
        PGM file name; defaults to the YAML's stem + ``.pgm``.

    Returns
    -------
    Path
        The YAML path.
    """
    p = Path(path)
    name = image or p.with_suffix(".pgm").name
    occ = grid.occupancy
    pixels = np.full(occ.shape, 205, dtype=np.uint8)
    pixels[(occ >= 0) & (occ <= free_threshold)] = 254
    pixels[occ >= occupied_threshold] = 0
    write_pgm(p.parent / name, pixels[::-1], comment="written by boir")
    doc = {
        "image": name,
        "resolution": grid.resolution_m,
        "origin": [grid.origin_x_m, grid.origin_y_m, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    try:
        p.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    except OSError as err:
        raise MapError(f"{p}: cannot write map file: {err.strerror or err}") from err
    return p
