"""The HTML reports: each page of the small run opens in headless chromium and every figure on it loads;
pages are self-contained and deterministic; a subject short of demonstrations shows a note."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from ergimit.reports.html import number, subject_page
from ergimit.study.select import Attempt, Selection

from small_pipeline import small_run

CHROMIUM = shutil.which("chromium")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
# appended to a copy of a page: after load, write how many images there are and how many failed
CHECK = """<script>window.addEventListener("load", () => {
  const images = [...document.images];
  const broken = images.filter(i => !i.complete || i.naturalWidth === 0).length;
  document.body.insertAdjacentHTML("beforeend", `<p id="image-check">IMAGES ${images.length} BROKEN ${broken}</p>`);
});</script>"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return small_run(tmp_path_factory) / "results" / "report"


def chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium; .ci/setup.sh does it)")
    return subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *args],
                          capture_output=True, text=True, timeout=120)


def loaded_images(page: Path, tmp_path: Path) -> tuple[int, int]:
    """(images, broken images) of a page as rendered by chromium."""
    probe = tmp_path / f"probe-{page.name}"
    probe.write_text(page.read_text().replace("</body>", CHECK + "\n</body>"))
    out = chromium(tmp_path, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri())
    assert out.returncode == 0, out.stderr[-2000:]
    m = re.search(r'<p id="image-check">IMAGES (\d+) BROKEN (\d+)</p>', out.stdout)
    assert m, f"{page.name}: the page did not finish loading in chromium:\n{out.stdout[:500]}"
    return int(m.group(1)), int(m.group(2))


def test_every_page_opens_and_shows_its_figures(report, tmp_path):
    pages = sorted(report.glob("*.html"))
    assert [p.name for p in pages if p.name == "index.html"] == ["index.html"]
    for page in pages:
        images, broken = loaded_images(page, tmp_path)
        assert (images, broken) == ((3, 0) if page.name == "index.html" else (2, 0)), page.name


def test_index_screenshot_renders(report, tmp_path):
    shot = tmp_path / "index.png"
    out = chromium(tmp_path, f"--screenshot={shot}", "--window-size=1200,2000", (report / "index.html").as_uri())
    assert out.returncode == 0, out.stderr[-2000:]
    assert shot.stat().st_size > 50_000          # figures and tables, not a blank page


def test_pages_are_self_contained_and_link_every_subject(report):
    index = (report / "index.html").read_text()
    for page in report.glob("*.html"):
        text = page.read_text()
        assert "<script" not in text and 'src="data:image/png;base64,' in text
        assert not re.search(r'src="(?!data:)', text)           # nothing fetched from elsewhere
        if page.name != "index.html":
            assert f'href="{page.name}"' in index
            assert 'href="index.html"' in text


def test_a_subject_page_shows_its_shortfall(tmp_path):
    png = tmp_path / "f.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n")
    sel = Selection("S05", positives=[Attempt(3, a, 2.0 + a, 30.0) for a in (1, 2, 3)],
                    rules={"positive": "best_of_set_3"},
                    notes={"negative": "only 1 unsuccessful attempts in set 1 (3 needed): no negative demonstrations"})
    metrics = pd.DataFrame({"subject": "S05", "source": ["demo_pos", "posonly"], "item": ["s3a1", "0"],
                            "success_time_s": [3.0, 4.5], "ergodic_metric": [0.004, 0.003]})
    page = subject_page(sel, metrics, [png, png])
    assert page == subject_page(sel, metrics, [png, png])          # deterministic
    assert page.count('class="note"') == 2                          # negonly and posneg skipped
    assert "negonly skipped</b>: only 1 unsuccessful attempts in set 1" in page
    assert "<td class=text>posonly</td>" in page and "<td>4.5</td>" in page


def test_numbers_in_tables():
    assert number(float("nan")) == "–" and number(None) == "–"
    assert number(0.000123) == "1.23e-04" and number(12.3456) == "12.3" and number(3) == "3"
