"""The gallery of index.html in headless Chromium: every image loads, the failed task's red
label is there, every colour map a toggle switches to exists, and a screenshot of the gallery is
not blank. Skips without chromium or VTK."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from _report_runs import pictures_run
from remeshbench.reports import write_report
from remeshbench.reports.render import vtk_missing

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed"),
              pytest.mark.skipif(bool(vtk_missing()), reason="VTK is not installed"),
              pytest.mark.slow]


def _chromium(profile, *args, timeout=180):
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               f"--user-data-dir={profile}", *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    out = tmp_path_factory.mktemp("gallery")
    paths = write_report(pictures_run(), out / "report", formats=("html",))
    return [p for p in paths if p.name == "index.html"][0]


def test_every_image_loads_and_the_failure_is_labelled(page, tmp_path):
    result = _chromium(tmp_path / "profile", "--dump-dom", page.as_uri())
    assert result.returncode == 0, result.stderr[-2000:]
    dom = result.stdout
    body = re.search(r"<body([^>]*)>", dom).group(1)
    images = int(re.search(r'data-images="(\d+)"', body).group(1))
    assert images >= 2 * 4 + 6  # 2 models x 4 cells, the mesh figures
    assert 'data-images-broken="0"' in body
    gallery = dom[dom.index('id="gallery"'):dom.index('id="figures"')]
    assert gallery.count('class="model"') == 2  # a section per model
    # fin's output is invalid_output: its thumbnail is marked and its label red
    assert re.search(r'class="thumb failed" data-method="fin".*?<span class="fail">'
                     r"invalid_output</span>", gallery, re.S)
    # every colour map a toggle can switch to is a file next to the page
    maps = re.findall(r'data-(?:plain|quality|area|curvature)="([^"]+)"', gallery)
    assert len(maps) == 2 * 4 * 4
    assert all((page.parent / m).is_file() for m in maps)
    assert gallery.count('type="radio"') == 2 * 4


def test_screenshot_of_the_gallery_is_not_blank(page, tmp_path):
    from PIL import Image

    dom = _chromium(tmp_path / "profile", "--dump-dom", page.as_uri()).stdout
    top = int(re.search(r'data-gallery-top="(\d+)"', dom).group(1))
    shot = tmp_path / "gallery.png"
    result = _chromium(tmp_path / "profile", f"--screenshot={shot}",
                       f"--window-size=1400,{top + 1400}", page.as_uri())
    assert shot.exists(), result.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"))[top:top + 1400].astype(int)
    assert pixels.shape[0] > 1000
    assert pixels.std() > 20  # pictures and text, not a blank region
    # the meshes' grey-blue surface, shaded (what a plain picture is made of)
    surface = (pixels[..., 2] > pixels[..., 0] + 8) & (pixels.mean(axis=2) > 90)
    assert surface.mean() > 0.03
    shutil.copy(shot, page.parent / "gallery-screenshot.png")  # for a person to look at
