"""The report opened in a real browser (headless chromium): every image loads.

Skips when chromium is not installed. The screenshot is kept at
``<pytest tmp>/report-screenshot.png`` (and in ``$BOIR_SCREENSHOT_DIR`` if that is set) for a
person to look at.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from boir.cli.main import main

pytest.importorskip("matplotlib")

CHROMIUM = next(
    (
        p
        for p in (shutil.which("chromium"), shutil.which("chromium-browser"), "/usr/bin/chromium")
        if p and Path(p).exists()
    ),
    None,
)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")

# Written into the test's copy of the page: after load, report how many images there are and
# which did not load (naturalWidth 0), in an element --dump-dom shows.
CHECK_SCRIPT = """
<script>
window.addEventListener("load", function () {
  var images = Array.prototype.slice.call(document.images);
  var bad = images.filter(function (im) { return !(im.complete && im.naturalWidth > 0); })
                  .map(function (im) { return im.getAttribute("src"); });
  var out = document.createElement("pre");
  out.id = "boir-check";
  out.textContent = "IMAGES " + images.length + " BAD " + JSON.stringify(bad);
  document.body.appendChild(out);
});
</script>
"""


def _chromium(*args: str, profile: Path) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    command = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        f"--user-data-dir={profile}",
        *args,
    ]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("browser") / "demo"
    assert main(["demo", "--out", str(out), "--trials", "3", "--quiet"]) == 0
    return out


def test_every_image_loads(report: Path, tmp_path: Path) -> None:
    page = (report / "index.html").read_text(encoding="utf-8")
    n_images = len(re.findall(r"<img ", page))
    assert n_images == 11  # 3 bar charts (accuracy, log-loss, earliness) + 4 maps + 4 belief plots
    check = report / "_check.html"
    check.write_text(page.replace("</body>", CHECK_SCRIPT + "</body>"), encoding="utf-8")
    try:
        result = _chromium(
            "--virtual-time-budget=15000",
            "--dump-dom",
            check.as_uri(),
            profile=tmp_path / "profile",
        )
    finally:
        check.unlink()
    found = re.search(r"IMAGES (\d+) BAD (\[.*?\])", result.stdout)
    assert found, f"no check result in the DOM; stderr: {result.stderr[-2000:]}"
    assert int(found.group(1)) == n_images
    assert found.group(2) == "[]", f"images that did not load: {found.group(2)}"


def test_screenshot(report: Path, tmp_path: Path) -> None:
    shot = tmp_path / "report-screenshot.png"
    result = _chromium(
        f"--screenshot={shot}",
        "--window-size=1280,2000",
        "--virtual-time-budget=15000",
        (report / "index.html").as_uri(),
        profile=tmp_path / "profile",
    )
    assert shot.exists(), result.stderr[-2000:]
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 20_000
    keep = os.environ.get("BOIR_SCREENSHOT_DIR")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(keep) / shot.name)


def test_page_shows_the_new_columns_and_intervals(report: Path, tmp_path: Path) -> None:
    # Earliness, switches, intervals in Table I; raw p, family, better, effect in II.
    result = _chromium(
        "--virtual-time-budget=5000",
        "--dump-dom",
        (report / "index.html").as_uri(),
        profile=tmp_path / "profile",
    )
    dom = result.stdout
    for header in (
        "earliness mean (SD)",
        "switches",
        "accuracy 95% CI",
        "log-loss 95% CI",
        "earliness 95% CI",
        "p (raw)",
        "family",
        "better",
        "effect",
    ):
        assert f"<th>{header}</th>" in dom, header
    assert re.search(r'<td class="num">\[\d+\.\d\d, \d+\.\d\d\]</td>', dom)
    assert re.search(r'<td class="num">r_rb = -?\d\.\d\d</td>|<td class="num">d_z = ', dom)
    assert "<td>earliness</td>" in dom
