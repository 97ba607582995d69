"""Headless pictures of meshes: one fixed camera per model, flat shading with edges, colour maps
with a colour bar, and highlighted elements drawn on top.

Drawn with VTK's own Python modules (``vtkmodules``, installed with pyvista by the
``competitors`` extra, or ``pip install vtk``) in an off-screen window: VTK picks an EGL or OSMesa
window when there is no X server, so this runs on a headless machine. pyvista's wrapper is not
used: its import costs about 2 s and its ``add_mesh`` 0.1-0.2 s per mesh, and a report draws
hundreds of pictures; here one window, one surface actor and one overlay layer are reused, and
multisampling is off (it makes Mesa's software rasteriser four times slower).

VTK is optional: :func:`vtk_missing` says why it cannot be used ("" when it can), and
:class:`Renderer` raises :class:`RenderUnavailable` with that reason, so callers skip their
pictures with a note instead of a traceback.

Colours are computed here (matplotlib colour maps applied in numpy) and handed to VTK per face,
so a picture and its colour bar always use the same map.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import struct
import zlib
from pathlib import Path

import numpy as np

from ..errors import RemeshError

__all__ = ["RenderUnavailable", "vtk_missing", "Camera", "ColorMap", "Overlay", "Renderer",
           "save_png", "without_bar", "PLAIN_COLOR"]

#: Surface colour of a plain (no colour map) picture, RGB in [0, 1].
PLAIN_COLOR = (0.78, 0.82, 0.88)
_EDGE_COLOR = (0.18, 0.2, 0.26)
#: Shares of the picture's height kept for the colour bar (bottom) and the title (top).
_BAR_BAND, _TITLE_BAND = 0.15, 0.05


class RenderUnavailable(RemeshError):
    """Pictures of meshes cannot be drawn here (VTK missing or no off-screen window); the
    message says why."""


def vtk_missing() -> str:
    """Why VTK cannot draw here, or "" when it can (the modules import)."""
    try:
        import vtkmodules.vtkRenderingCore  # noqa: F401 -- optional dependency, imported lazily
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
    except ImportError as exc:
        return (f"VTK is not installed ({exc}); pictures of meshes need it: pip install vtk "
                "(or the competitors extra, which brings pyvista and VTK)")
    return ""


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


@dataclasses.dataclass(frozen=True)
class Camera:
    """A parallel-projection camera.

    Attributes
    ----------
    focal : (3,) float
        The point at the centre of the picture.
    eye : (3,) float
        Unit vector from ``focal`` towards the viewer.
    up : (3,) float
        Unit vector pointing up in the picture (orthogonal to ``eye``).
    scale : float
        Half the picture's height in world units.
    """

    focal: tuple
    eye: tuple
    up: tuple
    scale: float

    @classmethod
    def from_mesh(cls, vertices, *, elevation: float = 25.0, azimuth: float = -30.0,
                  aspect: float = 1.0, margin: float = 1.06) -> "Camera":
        """The camera of a model, chosen from its (original) vertices: the principal axes, the
        largest across the picture, the second up, looking along the smallest, turned by
        ``elevation`` / ``azimuth`` degrees so the relief shows. Axis signs follow the third
        moment along each axis, so the same vertices always give the same camera.

        Parameters
        ----------
        vertices : (n, 3) float
        aspect : float
            Picture width / height (the frame fits the projected mesh).
        """
        v = np.asarray(vertices, dtype=np.float64)
        centre = v.mean(axis=0)
        d = v - centre
        _, vectors = np.linalg.eigh(d.T @ d)
        axes = []
        for k in (2, 1):  # largest, second
            e = vectors[:, k]
            skew = np.sum((d @ e) ** 3)
            if skew < 0 or (skew == 0 and e[np.argmax(np.abs(e))] < 0):
                e = -e
            axes.append(e)
        e1, e2 = axes
        e3 = np.cross(e1, e2)
        el, az = math.radians(elevation), math.radians(azimuth)
        eye = e3 * math.cos(el) + e2 * math.sin(el)
        eye = _unit(eye * math.cos(az) + e1 * math.sin(az))
        up = _unit(e2 - eye * (e2 @ eye))
        return cls.fit(v, eye, up, aspect=aspect, margin=margin)

    @classmethod
    def fit(cls, vertices, eye, up, *, aspect: float = 1.0, margin: float = 1.06) -> "Camera":
        """A camera looking from ``eye`` with ``up``, framing ``vertices``."""
        v = np.asarray(vertices, dtype=np.float64)
        eye, up = _unit(eye), _unit(up)
        right = np.cross(up, eye)
        x, y = v @ right, v @ up
        cx, cy = (x.min() + x.max()) / 2, (y.min() + y.max()) / 2
        depth = v @ eye
        focal = right * cx + up * cy + eye * (depth.min() + depth.max()) / 2
        half = max((y.max() - y.min()) / 2, (x.max() - x.min()) / 2 / aspect, 1e-12) * margin
        return cls(tuple(focal), tuple(eye), tuple(up), float(half))

    def close_up(self, point, radius: float, normal=None) -> "Camera":
        """A camera on ``point`` showing a disc of ``radius``, from the side of ``normal`` when
        given (so that the spot faces the viewer), else from this camera's side."""
        eye = np.asarray(self.eye)
        if normal is not None and np.linalg.norm(normal) > 0:
            eye = _unit(normal) if np.dot(normal, eye) >= 0 else -_unit(normal)
            eye = _unit(eye + 0.25 * np.asarray(self.eye))
        up = np.asarray(self.up)
        up = up - eye * (up @ eye)
        if np.linalg.norm(up) < 1e-6:
            up = np.cross(eye, [1.0, 0.0, 0.0]) if abs(eye[0]) < 0.9 else np.cross(eye, [0, 1, 0])
        return Camera(tuple(np.asarray(point, float)), tuple(eye), tuple(_unit(up)),
                      float(radius))

    def project(self, points, size) -> np.ndarray:
        """Pixel positions ``(k, 2)`` (x right, y down from the top-left) of world ``points``
        in a picture of ``size = (width, height)``."""
        p = np.atleast_2d(np.asarray(points, dtype=np.float64)) - np.asarray(self.focal)
        eye, up = np.asarray(self.eye), np.asarray(self.up)
        right = np.cross(up, eye)
        width, height = size
        pixels = (height / 2) / self.scale
        return np.column_stack([width / 2 + (p @ right) * pixels,
                                height / 2 - (p @ up) * pixels])


@dataclasses.dataclass(frozen=True)
class ColorMap:
    """How a per-face scalar becomes a colour.

    Attributes
    ----------
    name : str
        A matplotlib colour map.
    low, high : float
        The range of the colour bar (values outside are clipped).
    log : bool
        Logarithmic scale (``low`` > 0).
    title : str
        The colour bar's title.
    """

    name: str
    low: float
    high: float
    log: bool = False
    title: str = ""

    def normalise(self, values):
        v = np.asarray(values, dtype=np.float64)
        if self.log:
            lo, hi = math.log10(self.low), math.log10(self.high)
            v = np.log10(np.clip(v, self.low, self.high))
        else:
            lo, hi = self.low, self.high
        t = (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)
        return np.clip(np.nan_to_num(t, nan=0.0), 0.0, 1.0)

    def colors(self, values) -> np.ndarray:
        """``(k, 3)`` uint8 RGB of ``values``."""
        rgba = _matplotlib_colormap(self.name)(self.normalise(values))
        return (rgba[:, :3] * 255).round().astype(np.uint8)

    def table(self, entries: int = 256) -> np.ndarray:
        """``(entries, 3)`` float RGB in [0, 1] from low to high."""
        return _matplotlib_colormap(self.name)(np.linspace(0.0, 1.0, entries))[:, :3]


@functools.lru_cache(maxsize=None)
def _matplotlib_colormap(name: str):
    """One matplotlib colour map per name, used read-only: the registry hands out a copy per
    lookup, which builds its lookup table again (~3 ms, six times per coloured picture)."""
    from matplotlib import colormaps  # start-up cost: only the pictures need matplotlib here

    return colormaps[name]


@dataclasses.dataclass(frozen=True)
class Overlay:
    """Elements drawn on top of the surface (never hidden by it).

    Attributes
    ----------
    kind : {"lines", "points", "faces"}
    data : array
        ``lines``: (k, 2, 3) segment end points; ``points``: (k, 3); ``faces``: (k, 3, 3)
        triangle corners.
    color : (3,) float in [0, 1]
    width : float
        Line width or point size in pixels.
    """

    kind: str
    data: np.ndarray
    color: tuple
    width: float = 3.0


class Renderer:
    """One off-screen VTK window reused for every picture.

    Parameters
    ----------
    size : (width, height) int

    Raises
    ------
    RenderUnavailable
        VTK is missing or no off-screen window can be opened (the message says which).
    """

    def __init__(self, size=(560, 560)):
        why = vtk_missing()
        if why:
            raise RenderUnavailable(why)
        # ColorMap -> the pixels of its colour-bar band, drawn by VTK once: the band holds the
        # bar alone (the scene's viewport starts above it), and VTK's bar with its text is
        # half the cost of a coloured picture; a report draws each model's bar ~20 times
        self._bands = {}
        try:
            self._open(tuple(int(s) for s in size))
        except Exception as exc:  # noqa: BLE001 -- any VTK/driver failure: no pictures, a note
            raise RenderUnavailable(f"VTK cannot open an off-screen window here: "
                                    f"{type(exc).__name__}: {exc}") from None

    def _open(self, size):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkUnsignedCharArray
        from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
        from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderer,
                                                 vtkRenderWindow, vtkTextActor)
        import vtkmodules.vtkRenderingFreeType  # noqa: F401 -- text of titles and colour bars
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401 -- the OpenGL window factories

        # VTK tries an X window first and logs a warning when there is none; the off-screen
        # EGL/OSMesa window it falls back to is what we want
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
        self.size = size
        self.window = vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetMultiSamples(0)
        self.window.SetSize(*size)
        self.window.SetNumberOfLayers(2)
        # the mesh in the middle band; the same band in every picture (plain or coloured), so
        # that pictures of one model toggle without the mesh moving
        self.scene = vtkRenderer()
        self.scene.SetBackground(1.0, 1.0, 1.0)
        self.scene.SetLayer(0)
        self.scene.SetViewport(0.0, _BAR_BAND, 1.0, 1.0 - _TITLE_BAND)
        self.top = vtkRenderer()  # overlays: same camera, drawn after the scene's depth is gone
        self.top.SetLayer(1)
        self.top.SetViewport(0.0, _BAR_BAND, 1.0, 1.0 - _TITLE_BAND)
        self.top.SetActiveCamera(self.scene.GetActiveCamera())
        self.frame = vtkRenderer()  # the whole window, cleared first: title and colour bar
        self.frame.SetLayer(0)
        self.frame.SetBackground(1.0, 1.0, 1.0)
        self.frame.InteractiveOff()
        self.window.AddRenderer(self.frame)
        self.window.AddRenderer(self.scene)
        self.window.AddRenderer(self.top)
        self.mapper = vtkPolyDataMapper()
        self.mapper.SetScalarModeToUseCellData()
        self.mapper.SetColorModeToDirectScalars()
        self.actor = vtkActor()
        self.actor.SetMapper(self.mapper)
        prop = self.actor.GetProperty()
        prop.SetInterpolationToFlat()
        prop.SetEdgeColor(*_EDGE_COLOR)
        prop.SetAmbient(0.25)
        prop.SetDiffuse(0.8)
        self.scene.AddActor(self.actor)
        self.bar = vtkScalarBarActor()
        self.bar.SetOrientationToHorizontal()
        self.bar.SetPosition(0.1, 0.0)
        self.bar.SetWidth(0.8)
        self.bar.SetHeight(_BAR_BAND * 0.72)
        self.bar.SetTextPositionToPrecedeScalarBar()  # labels under the bar
        self.bar.SetNumberOfLabels(5)
        self.bar.SetMaximumNumberOfColors(256)
        self.bar.SetBarRatio(0.3)
        self.bar.UnconstrainedFontSizeOn()
        for text in (self.bar.GetTitleTextProperty(), self.bar.GetLabelTextProperty()):
            text.SetColor(0.1, 0.1, 0.1)
            text.SetFontSize(13)
            text.ShadowOff()
            text.ItalicOff()
            text.BoldOff()
        self.bar.GetTitleTextProperty().SetFontSize(14)
        self.frame.AddViewProp(self.bar)
        # the bar's own title would sit on its labels: a text of our own above the bar
        self.bar_title = vtkTextActor()
        self.bar_title.SetPosition(int(0.1 * size[0]) + 4, int(size[1] * _BAR_BAND * 0.72))
        bt = self.bar_title.GetTextProperty()
        bt.SetFontSize(13)
        bt.SetColor(0.1, 0.1, 0.1)
        self.frame.AddViewProp(self.bar_title)
        self.title = vtkTextActor()
        self.title.SetPosition(8, size[1] - 20)
        tp = self.title.GetTextProperty()
        tp.SetFontSize(15)
        tp.SetColor(0.05, 0.05, 0.05)
        self.frame.AddViewProp(self.title)
        self._pixels = vtkUnsignedCharArray()
        self._overlays = []

    @property
    def aspect(self) -> float:
        """Width / height of the band the mesh is drawn in (give it to :meth:`Camera.from_mesh`)."""
        return self.size[0] / (self.size[1] * (1.0 - _BAR_BAND - _TITLE_BAND))

    def project(self, camera: Camera, points) -> np.ndarray:
        """Pixel positions ``(k, 2)`` (x right, y down) of world ``points`` in this renderer's
        pictures."""
        band = self.size[1] * (1.0 - _BAR_BAND - _TITLE_BAND)
        xy = camera.project(points, (self.size[0], band))
        xy[:, 1] += self.size[1] * _TITLE_BAND
        return xy

    def draw(self, vertices, faces, camera: Camera, *, values=None, colormap: ColorMap = None,
             face_colors=None, edges: bool = True, overlays=(), title: str = "") -> np.ndarray:
        """One picture of a mesh.

        Parameters
        ----------
        vertices : (n, 3) float
        faces : (m, 3) int
        camera : Camera
        values : (m,) float, optional
            A scalar per face, coloured by ``colormap`` (with its colour bar).
        face_colors : (m, 3) uint8, optional
            Colours per face (no colour bar); default the plain surface colour.
        edges : bool
            Draw the edges.
        overlays : sequence of Overlay
        title : str
            Text at the top left.

        Returns
        -------
        (height, width, 3) uint8
        """
        from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

        faces = np.asarray(faces, dtype=np.int64)
        coloured = values is not None and colormap is not None
        band = self._bands.get(colormap) if coloured else None
        if coloured:
            colors = colormap.colors(values)
        else:
            colors = (np.asarray(face_colors, dtype=np.uint8) if face_colors is not None else
                      np.tile((np.asarray(PLAIN_COLOR) * 255).astype(np.uint8), (len(faces), 1)))
        if coloured and band is None:
            self._bar(colormap)
        else:  # no bar, or its band pasted from the first picture that drew it
            self.bar.SetVisibility(0)
            self.bar_title.SetVisibility(0)
        poly = _polydata(vertices, faces)
        rgb = numpy_to_vtk(np.ascontiguousarray(colors, dtype=np.uint8), deep=True)
        rgb.SetName("colors")
        poly.GetCellData().SetScalars(rgb)
        self.mapper.SetInputData(poly)
        self.actor.GetProperty().SetEdgeVisibility(bool(edges))
        self._set_overlays(overlays)
        self.title.SetInput(title or "")
        self._camera(camera)
        self.window.Render()
        width, height = self.size
        self.window.GetPixelData(0, 0, width - 1, height - 1, 0, self._pixels, 0)
        pixels = np.ascontiguousarray(vtk_to_numpy(self._pixels).reshape(height, width, -1)
                                      [::-1, :, :3])
        if coloured:
            rows = height - len(without_bar(pixels))
            if band is None:
                self._bands[colormap] = pixels[height - rows:].copy()
            else:
                pixels[height - rows:] = band
        return pixels

    def _camera(self, camera: Camera):
        cam = self.scene.GetActiveCamera()
        cam.ParallelProjectionOn()
        focal = np.asarray(camera.focal)
        distance = camera.scale * 40.0
        cam.SetFocalPoint(*focal)
        cam.SetPosition(*(focal + np.asarray(camera.eye) * distance))
        cam.SetViewUp(*camera.up)
        cam.SetParallelScale(camera.scale)
        cam.SetClippingRange(distance * 0.5, distance * 1.5)

    def _bar(self, colormap: ColorMap):
        from vtkmodules.vtkCommonCore import vtkLookupTable

        table = colormap.table()
        lut = vtkLookupTable()
        lut.SetNumberOfTableValues(len(table))
        for i, (r, g, b) in enumerate(table):
            lut.SetTableValue(i, r, g, b, 1.0)
        lut.SetRange(colormap.low, colormap.high)
        if colormap.log:
            lut.SetScaleToLog10()
        lut.Build()
        self.bar.SetLookupTable(lut)
        self.bar_title.SetInput(colormap.title)
        self.bar_title.SetVisibility(1)
        self.bar.SetLabelFormat("%.2g" if colormap.log or colormap.high < 0.1 else "%.2f")
        self.bar.SetVisibility(1)

    def _set_overlays(self, overlays):
        from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

        for actor in self._overlays:
            self.top.RemoveActor(actor)
        self._overlays = []
        for overlay in overlays:
            data = np.asarray(overlay.data, dtype=np.float64)
            if not data.size:
                continue
            poly = _overlay_polydata(overlay.kind, data)
            mapper = vtkPolyDataMapper()
            mapper.SetInputData(poly)
            actor = vtkActor()
            actor.SetMapper(mapper)
            prop = actor.GetProperty()
            prop.SetColor(*overlay.color)
            prop.LightingOff()
            if overlay.kind == "lines":
                prop.SetLineWidth(overlay.width)
            elif overlay.kind == "points":
                prop.SetPointSize(overlay.width)
                prop.RenderPointsAsSpheresOn()
            self.top.AddActor(actor)
            self._overlays.append(actor)

    def close(self) -> None:
        """Free the window (the renderer cannot draw afterwards)."""
        window, self.window = getattr(self, "window", None), None
        if window is not None:
            window.Finalize()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _cells(connectivity: np.ndarray, per_cell: int):
    from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonDataModel import vtkCellArray

    cells = vtkCellArray()
    offsets = np.arange(0, per_cell * len(connectivity) + 1, per_cell, dtype=np.int64)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(np.ascontiguousarray(connectivity, np.int64).ravel(),
                                          deep=True))
    return cells


def _polydata(vertices, faces):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPolyData

    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(vertices, dtype=np.float64), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetPolys(_cells(faces, 3))
    return poly


def _overlay_polydata(kind: str, data: np.ndarray):
    per = {"lines": 2, "points": 1, "faces": 3}[kind]
    points = data.reshape(-1, 3)
    connectivity = np.arange(len(points), dtype=np.int64).reshape(-1, per)
    poly = _polydata(points, np.zeros((0, 3), np.int64))
    cells = _cells(connectivity, per)
    if kind == "lines":
        poly.SetLines(cells)
    elif kind == "points":
        poly.SetVerts(cells)
    else:
        poly.SetPolys(cells)
    return poly


def without_bar(pixels) -> np.ndarray:
    """A picture without its colour-bar band (a plain picture's empty bottom)."""
    height = len(pixels)
    return pixels[: height - int(round(height * _BAR_BAND))]


def save_png(pixels, path, *, compress_level: int = 1) -> None:
    """Write an ``(h, w, 3)`` uint8 picture as an 8-bit RGB PNG (no date or software stamp, so
    the same picture gives the same file).

    Written here rather than by Pillow: rows unfiltered and deflated at ``compress_level``
    take half of Pillow's time for these pictures (its per-row filters buy nothing on flat
    shading against white) and the files are no larger; a report writes hundreds.
    """
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    if pixels.ndim != 3 or pixels.shape[2] != 3:
        raise ValueError(f"save_png: expected (h, w, 3) uint8 pixels, got {pixels.shape}")
    height, width, _ = pixels.shape
    rows = np.zeros((height, 1 + 3 * width), np.uint8)  # filter byte 0 ("none") per row
    rows[:, 1:] = pixels.reshape(height, -1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8 bits, RGB, no interlace
    Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                           + chunk(b"IDAT", zlib.compress(rows.tobytes(), compress_level))
                           + chunk(b"IEND", b""))
