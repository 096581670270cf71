"""Headless Chromium for the report tests: lay a page out at a given width and measure it (images loaded,
anchors that exist, every table's columns inside the viewport, the banner's text), and take screenshots.

Regenerate the screenshots of docs/img/ from a report folder (of the default study, `snakemake --cores all`):

    python tests/browser.py results/report docs/img
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHROMIUM = shutil.which("chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--hide-scrollbars",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WIDTH = 1280

# appended to a copy of a page: after load, measure the layout and write it into the DOM as JSON
PROBE = """<script>window.addEventListener("load", () => {
  const view = document.documentElement.clientWidth;
  const images = [...document.images];
  const tables = [...document.querySelectorAll("table")].map(t => {
    const heads = [...t.querySelectorAll("thead th, tr:first-child th")].map(th => {
      const r = th.getBoundingClientRect();
      return {text: th.textContent.trim(), left: r.left, right: r.right, width: r.width};
    });
    return {heads, width: t.getBoundingClientRect().width, right: t.getBoundingClientRect().right,
            scroll: t.scrollWidth, parent: t.parentElement.clientWidth};
  });
  const anchors = [...document.querySelectorAll("a[href]")].map(a => a.getAttribute("href"));
  const missing = anchors.filter(h => h.startsWith("#") && !document.getElementById(h.slice(1)));
  const banner = document.getElementById("banner");
  const out = {view, page_scroll: document.documentElement.scrollWidth, images: images.length,
               broken: images.filter(i => !i.complete || i.naturalWidth === 0).length,
               tables, anchors, missing_anchors: missing, banner: banner ? banner.textContent : null};
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});</script>"""


def chromium(profile: Path, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Chromium with the test flags and a fresh profile folder."""
    if CHROMIUM is None:
        raise FileNotFoundError("chromium is not installed (apt-get install -y chromium; .ci/setup.sh does it)")
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=timeout)


def measure(page: Path, work: Path, width: int = WIDTH) -> dict:
    """The layout of `page` at `width` px as measured by PROBE in Chromium (a probed copy lives in `work`)."""
    probe = page.with_name(f".probe-{page.name}")         # beside the page: its relative links still resolve
    probe.write_text(page.read_text().replace("</body>", PROBE + "\n</body>"))
    try:
        out = chromium(work / f"profile-{page.stem}", f"--window-size={width},900", "--virtual-time-budget=10000",
                       "--dump-dom", probe.as_uri())
    finally:
        probe.unlink()
    if out.returncode != 0:
        raise RuntimeError(f"chromium failed on {page}:\n{out.stderr[-2000:]}")
    m = re.search(r'<pre id="probe">(.*?)</pre>', out.stdout, re.DOTALL)
    if not m:
        raise RuntimeError(f"{page.name}: the page did not finish loading in chromium:\n{out.stdout[:500]}")
    import html

    return json.loads(html.unescape(m.group(1)))


def screenshot(page: Path, out: Path, work: Path, width: int = WIDTH, height: int = 2400) -> Path:
    """A PNG of the top `height` px of `page` laid out `width` px wide."""
    out.parent.mkdir(parents=True, exist_ok=True)
    done = chromium(work / f"shot-{page.stem}", f"--screenshot={out}", f"--window-size={width},{height}",
                    "--virtual-time-budget=10000", page.as_uri())
    if done.returncode != 0 or not out.exists():
        raise RuntimeError(f"chromium could not screenshot {page}:\n{done.stderr[-2000:]}")
    return out


def screenshots(report: Path, out_dir: Path, work: Path) -> list[Path]:
    """The documentation's screenshots: the index and the first subject's page of a report folder."""
    first = sorted(p for p in report.glob("S*.html"))[0]
    return [screenshot(report / "index.html", out_dir / "report-index.png", work),
            screenshot(first, out_dir / "report-subject.png", work, height=2000)]


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        for p in screenshots(Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve(), Path(tmp)):
            print(f"wrote {p}")
