"""index.html in a real headless browser (Debian's chromium): the DOM holds every table, figure
and section, the page is self-contained, and a screenshot is not blank. Skips without chromium."""

from __future__ import annotations

import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from _report_runs import handmade_run, real_run
from remeshbench.reports import write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")


def _chromium(tmp_path, *args, timeout=120):
    # a profile of our own: other chromium processes on the machine must not share its lock
    profile = tmp_path / "chromium-profile"
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               f"--user-data-dir={profile}", *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout)


class _Dom(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.tables, self.images, self.external = set(), 0, [], []
        self.cells = []
        self._in_td = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "table":
            self.tables += 1
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        for key in ("src", "href"):
            value = attrs.get(key) or ""
            if value.startswith(("http:", "https:", "//")) or (tag in ("script", "link")
                                                                and value):
                self.external.append(value)
        self._in_td = tag == "td"

    def handle_data(self, data):
        if self._in_td:
            self.cells.append(data.strip())


def _dump_dom(tmp_path, page):
    """(page source after chromium loaded it, parsed _Dom)."""
    result = _chromium(tmp_path, "--dump-dom", page.as_uri())
    assert result.returncode == 0, result.stderr[-2000:]
    dom = _Dom()
    dom.feed(result.stdout)
    return result.stdout, dom


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """index.html of the small real run and of the hand-made run (with failures)."""
    base = tmp_path_factory.mktemp("html")
    real = write_report(real_run(), base / "real")
    made = write_report(handmade_run(base / "made-run"), base / "made")
    return {"real": [p for p in real if p.name == "index.html"][0],
            "made": [p for p in made if p.name == "index.html"][0]}


@pytest.mark.slow
def test_dom_shows_tables_figures_and_sections(pages, tmp_path):
    source, dom = _dump_dom(tmp_path, pages["real"])
    for name in ("table1", "table2", "table3", "table4", "table5", "fig12", "fig13", "fig15",
                 "fig16", "claims", "failures", "environment"):
        assert name in dom.ids, name
    assert dom.tables >= 8  # the leaderboard too
    # the charts (leaderboard, Figs. 12, 13's histograms, 15, 16) embedded; the pictures of
    # meshes (Figs. 4, 9, 11, 13, 14, 17) are files next to the page
    embedded = [src for src in dom.images if src.startswith("data:image/png;base64,")]
    files = [src for src in dom.images if not src.startswith("data:")]
    assert len(embedded) == 5
    assert sorted(files) == ["fig11.png", "fig13.png", "fig14.png", "fig17.png", "fig4.png",
                             "fig9.png"]
    assert all((pages["real"].parent / name).is_file() for name in files)
    assert not dom.external  # nothing from elsewhere
    assert "leaderboard" in dom.ids
    assert "sphere" in dom.cells and "torus" in dom.cells
    assert "Which of the paper's claims hold here" in source


@pytest.mark.slow
def test_dom_of_failures_and_missing_methods(pages, tmp_path):
    source, dom = _dump_dom(tmp_path, pages["made"])
    assert "Nan" in dom.cells and "not run" in dom.cells
    assert "killed by signal 11 (SIGSEGV)" in source  # footnote and failures list
    assert "broken.obj" in source  # a mesh that could not be loaded
    assert "Computed on stand-ins" in source
    assert "<strong>0.005</strong>" in source  # hand: csf's Hd is the best of its row


@pytest.mark.slow
def test_screenshot_is_not_blank(pages, tmp_path):
    import matplotlib.image as mpimg

    shot = tmp_path / "shot.png"
    result = _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1400,5000",
                       pages["real"].as_uri())
    assert shot.exists(), result.stderr[-2000:]
    pixels = mpimg.imread(shot)[..., :3]
    assert pixels.shape[0] >= 2000 and pixels.shape[1] >= 1000
    assert pixels.std() > 0.05  # text, tables and plots, not a blank page
    dark = (pixels.mean(axis=2) < 0.5).mean()
    assert 0.005 < dark < 0.5
    # colour from the plots and styled cells (a page of black text only would have none)
    assert (np.ptp(pixels, axis=2) > 0.2).mean() > 0.001
