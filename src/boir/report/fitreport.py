"""The report of a parameter fit or sweep: profile curves, heat-maps and ``index.html``.

Plain data in (tables of strings, arrays), files out. Figures use ``matplotlib.figure.Figure``
directly, never pyplot, so the caller's backend is left alone; without matplotlib,
:class:`~boir.errors.MissingExtraError` says what to install and the page is written without
figures.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> page = write_fit_index(folder, title="fit", sections=[("Parameters", ["name", "value"],
...                        [["angle_rate", "0.02"]])])
>>> "angle_rate" in page.read_text(encoding="utf-8")
True
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import MissingExtraError, OutputError

__all__ = ["heatmap_figure", "profile_figure", "write_fit_index"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 1100px; padding: 1.5em;
       color: #222; line-height: 1.45; }
h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.92em; }
th, td { padding: 0.25em 0.7em; border-bottom: 1px solid #e2e2e2; text-align: left; }
th { background: #f3f3f3; }
.note { background: #fff8e1; border: 1px solid #f0d98c; padding: 0.6em 0.9em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
"""


def _figure_class() -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError as err:
        raise MissingExtraError("figures need matplotlib: pip install 'boir[plot]'") from err
    return Figure


def profile_figure(
    path: Path,
    values: npt.ArrayLike,
    objective: npt.ArrayLike,
    *,
    parameter: str,
    fitted: float,
    default: float | None = None,
    title: str = "",
) -> Path:
    """The training objective along one parameter, the fitted (and default) value marked."""
    fig = _figure_class()(figsize=(6.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(np.asarray(values), np.asarray(objective), color="#1f77b4", label="objective")
    ax.axvline(fitted, color="#d62728", linestyle="--", label=f"fitted {fitted:.4g}")
    if default is not None:
        ax.axvline(default, color="#555555", linestyle=":", label=f"default {default:.4g}")
    grid = np.asarray(values, dtype=np.float64)
    if grid.size > 2 and not np.allclose(np.diff(grid), grid[1] - grid[0]):
        ax.set_xscale("log")  # a log-spaced grid
    ax.set_xlabel(parameter)
    ax.set_ylabel("log-loss (training)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    fig.savefig(path, dpi=110)
    return path


def heatmap_figure(
    path: Path,
    x_values: Sequence[float],
    y_values: Sequence[float],
    z: npt.ArrayLike,
    *,
    x_name: str,
    y_name: str,
    metric: str,
    title: str = "",
) -> Path:
    """A heat-map of ``z[iy, ix]`` over two swept parameters, the best cell marked."""
    grid = np.asarray(z, dtype=np.float64)
    fig = _figure_class()(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis_r")
    ax.set_xticks(range(len(x_values)), [f"{v:.3g}" for v in x_values], rotation=45)
    ax.set_yticks(range(len(y_values)), [f"{v:.3g}" for v in y_values])
    ax.set_xlabel(x_name)
    ax.set_ylabel(y_name)
    best = np.unravel_index(
        np.nanargmin(grid) if metric != "accuracy" else np.nanargmax(grid), grid.shape
    )
    ax.plot(best[1], best[0], marker="*", color="#d62728", markersize=14, linestyle="none")
    fig.colorbar(image, ax=ax, label=metric)
    ax.set_title(title)
    fig.savefig(path, dpi=110)
    return path


def write_fit_index(
    folder: Path,
    *,
    title: str,
    intro: str = "",
    sections: Sequence[tuple[str, Sequence[str], Sequence[Sequence[str]]]] = (),
    figures: Sequence[tuple[str, str]] = (),
    notes: Sequence[str] = (),
) -> Path:
    """``index.html``: tables (``(heading, header, rows)``) then figures (``(file, caption)``)."""
    parts = [f"<h1>{escape(title)}</h1>"]
    if intro:
        parts.append(f"<p>{escape(intro)}</p>")
    parts += [f'<p class="note">{escape(n)}</p>' for n in notes]
    for heading, header, rows in sections:
        head = "".join(f"<th>{escape(h)}</th>" for h in header)
        body = "".join(
            "<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row) + "</tr>" for row in rows
        )
        parts.append(
            f"<h2>{escape(heading)}</h2><table><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>"
        )
    if figures:
        parts.append("<h2>Figures</h2>")
        parts += [
            f'<figure><img src="{escape(src)}" alt="{escape(cap)}">'
            f"<figcaption>{escape(cap)}</figcaption></figure>"
            for src, cap in figures
        ]
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{escape(title)}</title><style>{_STYLE}</style></head><body>"
        + "\n".join(parts)
        + "</body></html>\n"
    )
    path = folder / "index.html"
    try:
        path.write_text(page, encoding="utf-8")
    except OSError as err:
        raise OutputError(f"{path}: cannot write the report ({err})") from err
    return path
