"""``index.html``: the report page, from tables and figures; self-contained and offline.

The page uses no script, no web font and no external address: styles are inline, images are
referenced by paths relative to the page, so the folder can be zipped, mailed or opened from a
USB stick.

Examples
--------
>>> import tempfile, pathlib
>>> from boir.scoring.stats import Table1Row
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> rows = [Table1Row("1", "BOIR", 20, 85.3, 3.8, 0.22, 0.03)]
>>> page = write_index(folder, table1=rows)
>>> "BOIR" in page.read_text(encoding="utf-8")
True
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from pathlib import Path
from typing import TypedDict, Unpack

from boir.errors import OutputError
from boir.report.figures import Figure
from boir.report.tables import (
    table1_cells,
    table1_extra_cells,
    table2_cells,
    table2_extra_cells,
)
from boir.scoring.stats import EffectSize, Table1Row, Table2Row

__all__ = ["PageContent", "render_index", "write_index"]

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       max-width: 1100px; padding: 1.5em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 1.8em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { padding: 0.25em 0.7em; border-bottom: 1px solid #e2e2e2; text-align: left; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.best td.num { font-weight: bold; }
figure { margin: 1em 0 1.6em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; margin-top: 0.3em; }
.note { background: #fff8e1; border: 1px solid #f0d98c; padding: 0.6em 0.9em; }
.grid { display: flex; flex-wrap: wrap; gap: 1em; }
.grid figure { flex: 1 1 480px; }
"""


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], numeric: Sequence[bool]) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{escape(c)}</td>' if num else f"<td>{escape(c)}</td>"
            for c, num in zip(row, numeric, strict=True)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _table1(rows: Sequence[Table1Row], effects: Sequence[EffectSize]) -> str:
    out = table1_cells(rows, effects)
    header = [
        "scenario",
        "method",
        "trials",
        "accuracy % mean (SD)",
        "log-loss mean (SD)",
        "η² accuracy",
        "η² log-loss",
    ]
    numeric = [False, False, True, True, True, True, True]
    extra = table1_extra_cells(rows)
    # The newer columns (earliness, switches, intervals) only where they were computed.
    shown = [k for k in range(5) if any(cells[k] for cells in extra)]
    names = [
        "earliness mean (SD)",
        "switches",
        "accuracy 95% CI",
        "log-loss 95% CI",
        "earliness 95% CI",
    ]
    header += [names[k] for k in shown]
    numeric += [True] * len(shown)
    out = [[*cells, *(more[k] for k in shown)] for cells, more in zip(out, extra, strict=True)]
    return _table(header, out, numeric)


def _table2(rows: Sequence[Table2Row]) -> str:
    out = table2_cells(rows)
    header = ["scenario", "comparison", "metric", "statistic", "p (Bonferroni)"]
    numeric = [False, False, False, True, True]
    if any(r.family_size for r in rows):
        header += ["p (raw)", "family", "better", "effect"]
        numeric += [True, True, False, True]
        out = [[*cells, *more] for cells, more in zip(out, table2_extra_cells(rows), strict=True)]
    return _table(header, out, numeric)


def _figure(fig: Figure, folder: Path) -> str:
    try:
        src = fig.path.relative_to(folder).as_posix()
    except ValueError:
        src = fig.path.name
    return (
        f'<figure><img src="{escape(src)}" alt="{escape(fig.caption)}">'
        f"<figcaption>{escape(fig.caption)}</figcaption></figure>"
    )


class PageContent(TypedDict, total=False):
    """What a report page shows (the keyword arguments of :func:`render_index`)."""

    title: str
    intro: str
    table1: Sequence[Table1Row]
    table2: Sequence[Table2Row]
    effect_sizes: Sequence[EffectSize]
    figures: Sequence[Figure]
    notes: Sequence[str]
    files: Sequence[str]


def render_index(
    folder: Path,
    *,
    title: str = "boir report",
    intro: str = "",
    table1: Sequence[Table1Row] = (),
    table2: Sequence[Table2Row] = (),
    effect_sizes: Sequence[EffectSize] = (),
    figures: Sequence[Figure] = (),
    notes: Sequence[str] = (),
    files: Sequence[str] = (),
) -> str:
    """The HTML text of the report page (see :func:`write_index`)."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{escape(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{escape(title)}</h1>",
    ]
    if intro:
        parts.append(f"<p>{escape(intro)}</p>")
    for note in notes:
        parts.append(f'<p class="note">{escape(note)}</p>')
    summary = [f for f in figures if f.section == "summary"]
    if table1:
        parts.append("<h2>Table I: accuracy and log-loss per scenario and method</h2>")
        parts.append(
            "<p>Mean (SD) over trials. Accuracy: percentage of steps at which the most "
            "probable goal is the true one. Log-loss: mean −log10 P(true goal); lower "
            "is better. η²: share of the variance explained by the method. Earliness: "
            "mean over a trial's segments of the fraction of the segment that passed "
            "before the method settled on the true goal for good (0 at once, 1 never); "
            "switches: changes of the most probable goal per trial. Intervals: 95 % BCa "
            "bootstrap intervals of the means.</p>"
        )
        parts.append(_table1(table1, effect_sizes))
    if summary:
        parts.append('<div class="grid">')
        parts += [_figure(f, folder) for f in summary]
        parts.append("</div>")
    sections = list(dict.fromkeys(f.section for f in figures if f.section != "summary"))
    for section in sections:
        parts.append(f"<h2>Scenario {escape(section)}</h2>")
        parts += [_figure(f, folder) for f in figures if f.section == section]
    if table2:
        parts.append("<h2>Table II: paired comparisons</h2>")
        parts.append(
            "<p>Paired t-test where both methods' per-trial values look normal "
            "(Shapiro–Wilk), else Wilcoxon signed-rank (Z); p-values Bonferroni-"
            "corrected over the family of pairs compared in the scenario. Better: the "
            "method with the better mean (accuracy higher, log-loss and earliness lower). "
            "Effect: Cohen's d_z for t, the matched-pairs rank-biserial correlation r_rb "
            "for Wilcoxon (of A − B).</p>"
        )
        parts.append(_table2(table2))
    if files:
        parts.append("<h2>Files</h2><ul>")
        parts += [f'<li><a href="{escape(name)}">{escape(name)}</a></li>' for name in files]
        parts.append("</ul>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_index(folder: Path, **content: Unpack[PageContent]) -> Path:
    """Write ``index.html`` into ``folder``: the tables, then the figures by section.

    Parameters
    ----------
    folder : Path
        Where the page goes; figure paths are written relative to it.
    **content
        What the page shows (:class:`PageContent`, all optional), as for :func:`render_index`:
    title, intro : str
        The heading (default "boir report") and a paragraph under it.
    table1, table2, effect_sizes : sequences of rows
        As :func:`boir.scoring.evaluation.evaluate` computes them.
    figures : sequence of Figure
        ``section == "summary"`` goes beside Table I, the others under a heading per section.
    notes : sequence of str
        Highlighted remarks (for example that figures need ``boir[plot]``).
    files : sequence of str
        Other files of the folder to link (relative names).

    Returns
    -------
    Path
        The page.
    """
    page = folder / "index.html"
    text = render_index(folder, **content)
    try:
        page.write_text(text, encoding="utf-8")
    except OSError as err:
        raise OutputError(f"{page}: cannot write the report page ({err})") from err
    return page
