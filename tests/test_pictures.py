"""Pictures of meshes: the headless renderer, the camera per model, the colour maps, Fig. 17's
highlighted defects, and a report without VTK or without kept meshes. Skips without VTK."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from _picture_methods import fin
from _report_runs import handmade_run, pictures_run
from remeshbench.datasets import procedural
from remeshbench.metrics.validity import defects
from remeshbench.reports import write_report
from remeshbench.reports.mesh_figures import DEFECT_COLORS, defect_overlays
from remeshbench.reports.mesh_maps import colormap, face_values
from remeshbench.reports.render import Camera, Renderer, RenderUnavailable, vtk_missing

pytestmark = pytest.mark.skipif(bool(vtk_missing()), reason="VTK is not installed")


@pytest.fixture(scope="module")
def renderer():
    with Renderer((320, 320)) as r:
        yield r


def _coverage(pixels) -> float:
    """Share of pixels that are not the white background."""
    return float((pixels.min(axis=2) < 245).mean())


def test_sphere_and_cube_are_drawn_and_differ(renderer):
    sphere = procedural.sphere(800)
    box = procedural.cad_box(800)
    shots = {}
    for name, (v, f) in (("sphere", sphere), ("box", box)):
        shots[name] = renderer.draw(v, f, Camera.from_mesh(v, aspect=renderer.aspect))
        assert shots[name].shape == (320, 320, 3) and shots[name].dtype == np.uint8
        assert 0.15 < _coverage(shots[name]) < 0.9  # a mesh fills the frame, not all of it
        assert shots[name].std() > 20  # shading and edges, not a flat blob
    assert np.abs(shots["sphere"].astype(int) - shots["box"].astype(int)).mean() > 10


def test_a_colour_map_differs_from_the_plain_picture(renderer):
    v, f = procedural.cad_box(800)  # long thin triangles: red in the quality map
    camera = Camera.from_mesh(v, aspect=renderer.aspect)
    plain = renderer.draw(v, f, camera)
    q = face_values("quality", v, f)
    coloured = renderer.draw(v, f, camera, values=q, colormap=colormap("quality"))
    assert np.abs(plain.astype(int) - coloured.astype(int)).mean() > 10
    red = (coloured[..., 0] > 150) & (coloured[..., 1] < 90) & (coloured[..., 2] < 90)
    assert red.mean() > 0.01 and q.min() < 0.1  # the slivers show in red
    # nothing of the plain picture is red
    assert ((plain[..., 0] > 150) & (plain[..., 1] < 90) & (plain[..., 2] < 90)).mean() == 0


def test_a_reused_colour_bar_gives_the_pixels_of_a_fresh_drawing(renderer):
    """The bar band is drawn once per colour map and pasted afterwards: every picture must be
    the one a fresh renderer draws (a band pasted from another map, or over the mesh, differs)."""
    meshes = [procedural.torus_knot(1200), procedural.cad_box(800)]
    camera = Camera.from_mesh(meshes[0][0], aspect=renderer.aspect)
    maps = [colormap("quality"), colormap("area")]
    shots = [(v, f, cmap, renderer.draw(v, f, camera, values=face_values(kind, v, f),
                                       colormap=cmap))
             for cmap, kind in zip(maps, ("quality", "area")) for v, f in meshes]
    for v, f, cmap, pixels in shots:
        kind = "quality" if cmap is maps[0] else "area"
        with Renderer((320, 320)) as fresh:
            assert np.array_equal(pixels, fresh.draw(v, f, camera, colormap=cmap,
                                                     values=face_values(kind, v, f)))
    assert not np.array_equal(shots[0][3][-40:], shots[2][3][-40:])  # two maps, two bars


def test_pictures_are_written_as_pngs_any_reader_decodes(tmp_path):
    from PIL import Image

    from remeshbench.reports.render import save_png

    rng = np.random.default_rng(0)
    for shape in ((320, 320, 3), (7, 13, 3), (1, 1, 3)):
        pixels = rng.integers(0, 256, size=shape, dtype=np.uint8)
        save_png(pixels, tmp_path / "p.png")
        assert np.array_equal(np.asarray(Image.open(tmp_path / "p.png")), pixels)
    with pytest.raises(ValueError, match=r"expected \(h, w, 3\) uint8"):
        save_png(np.zeros((4, 4)), tmp_path / "q.png")


def test_one_camera_per_model_whatever_the_vertex_order():
    v, _ = procedural.torus(900)
    order = np.random.default_rng(1).permutation(len(v))
    a, b = Camera.from_mesh(v), Camera.from_mesh(v[order])
    for x, y in ((a.focal, b.focal), (a.eye, b.eye), (a.up, b.up)):
        assert np.allclose(x, y, atol=1e-9)
    assert a.scale == pytest.approx(b.scale)


def test_a_non_manifold_edge_is_highlighted_where_it_projects(renderer):
    v, f = fin(*procedural.cad_box(600))
    found = defects(v, f)
    assert len(found["nonmanifold_edges"]) == 1
    edge = v[found["nonmanifold_edges"][0]]
    camera = Camera.from_mesh(v, aspect=renderer.aspect)
    with_overlay = renderer.draw(v, f, camera, overlays=defect_overlays(v, f, found))
    without = renderer.draw(v, f, camera)
    red = np.asarray(DEFECT_COLORS["nonmanifold_edges"]) * 255
    # along the projected edge, not only at one end
    points = renderer.project(camera, edge[0] + np.linspace(0.2, 0.8, 5)[:, None] *
                              (edge[1] - edge[0]))

    def reddish(pixels, x, y):
        patch = pixels[max(0, int(y) - 3):int(y) + 4, max(0, int(x) - 3):int(x) + 4].astype(int)
        return (np.abs(patch - red).sum(axis=2) < 90).any()

    assert all(reddish(with_overlay, x, y) for x, y in points)
    assert not any(reddish(without, x, y) for x, y in points)


def test_fig17_and_the_pictures_of_a_run(tmp_path):
    from PIL import Image

    paths = write_report(pictures_run(), tmp_path / "report", formats=("md", "html"))
    names = {p.name for p in paths}
    for name in ("fig4", "fig9", "fig11", "fig13", "fig14", "fig17"):
        assert f"{name}.png" in names
    assert "fig10.png" not in names  # no ModelNet model in this run
    fig17 = np.asarray(Image.open(tmp_path / "report" / "fig17.png").convert("RGB")).astype(int)
    red = np.asarray(DEFECT_COLORS["nonmanifold_edges"]) * 255
    assert (np.abs(fig17 - red).sum(axis=2) < 60).sum() > 30  # the fins' edges, in red
    pictures = sorted((tmp_path / "report" / "pictures").rglob("*.png"))
    # 2 models x (original + csf + adaptive-dunyach + fin) x 4 maps
    assert len(pictures) == 2 * 4 * 4
    html = (tmp_path / "report" / "index.html").read_text()
    assert "pictures/sphere/csf-quality.png" in html and 'id="gallery"' in html


def test_report_without_vtk_says_why_and_still_writes_everything(tmp_path, monkeypatch):
    # VTK "not installed": every import of it fails from here on in this test
    for name in [m for m in sys.modules if m.startswith("vtkmodules")] + ["vtkmodules"]:
        monkeypatch.setitem(sys.modules, name, None)
    assert "VTK is not installed" in vtk_missing()
    with pytest.raises(RenderUnavailable, match="pip install vtk"):
        Renderer()
    paths = write_report(pictures_run(), tmp_path / "report", formats=("html",))
    names = {p.name for p in paths}
    assert {"fig4.png", "fig9.png", "fig17.png", "index.html"} <= names
    html = (tmp_path / "report" / "index.html").read_text()
    assert "VTK is not installed" in html
    assert not (tmp_path / "report" / "pictures").exists()
    assert "invalid_output" in html  # the labels are still there


def test_report_of_a_run_without_kept_meshes(tmp_path):
    paths = write_report(handmade_run(tmp_path / "run"), tmp_path / "report", formats=("html",))
    html = (tmp_path / "report" / "index.html").read_text()
    assert "holds no kept meshes" in html
    assert "fig9.png" in {p.name for p in paths}
