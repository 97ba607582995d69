"""Contact sheets: pictures of meshes laid out in a labelled grid, as one image (Pillow).

The mesh figures (Figs. 4, 9/10, 11, 14, 17) are grids of renders with a few lines of text under
each; drawing them with Pillow instead of matplotlib keeps a 20-method grid at a fraction of a
second. Failure labels are red, as the paper's.
"""

from __future__ import annotations

import dataclasses
import textwrap

import numpy as np

__all__ = ["Tile", "sheet", "FAIL_RED"]

FAIL_RED = (200, 20, 20)
_TEXT = (25, 25, 25)
_GREY = (150, 150, 150)


@dataclasses.dataclass
class Tile:
    """One grid cell: a picture (``(h, w, 3)`` uint8, or None for an empty frame), its lines
    of text, each ``(text, is_failure)``, and for an empty frame a word in its middle (a failed
    task's status, in red)."""

    pixels: np.ndarray | None
    lines: list = dataclasses.field(default_factory=list)
    center: str = ""
    center_failed: bool = True


def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _hex(color: str):
    color = color.lstrip("#")
    return tuple(int(color[i:i + 2], 16) for i in (0, 2, 4))


def _fit(draw, text: str, font, width: int) -> str:
    """``text`` cut (with an ellipsis) to ``width`` pixels."""
    if draw.textlength(text, font=font) <= width:
        return text
    while text and draw.textlength(text + "…", font=font) > width:
        text = text[:-1]
    return text + "…"


def sheet(title: str, rows, *, columns=(), row_colors=None, caption: str = "",
          tile: int = 220, label_width: int = 0, lines_per_tile: int = 3):
    """A grid of tiles as one picture.

    Parameters
    ----------
    title : str
    rows : list of (row label, list of Tile)
    columns : sequence of str
        Column headers (empty: none).
    row_colors : dict, optional
        Row label -> hex colour of a swatch beside the label (the method's colour).
    caption : str
        Wrapped under the grid.
    tile : int
        Side of a tile's picture in pixels (pictures are scaled to it).
    label_width : int
        Width of the row-label column (0: no row labels).

    Returns
    -------
    PIL.Image.Image
    """
    from PIL import Image, ImageDraw

    title_font, head_font, text_font = _font(18), _font(14), _font(12)
    line_h = 15
    text_h = lines_per_tile * line_h + 6
    pictures = [c.pixels for _, tiles in rows for c in tiles if c.pixels is not None]
    tile_h = max([int(tile * len(p) / len(p[0])) for p in pictures] or [tile])
    ncols = max([len(tiles) for _, tiles in rows] + [len(columns), 1])
    head_h = 38 if columns else 0
    width = label_width + ncols * (tile + 6) + 12
    wrapped = textwrap.wrap(caption, width=max(40, int(width / 6.6))) if caption else []
    height = 34 + head_h + len(rows) * (tile_h + text_h + 6) + len(wrapped) * 15 + 12
    image = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    draw.text((10, 8), title, fill=_TEXT, font=title_font)
    y = 34
    chars = max(12, int(tile / 7.2))
    for i, name in enumerate(columns):
        for k, part in enumerate(textwrap.wrap(str(name), chars)[:2]):
            draw.text((label_width + i * (tile + 6) + 8, y + 16 * k), part, fill=_TEXT,
                      font=head_font)
    y += head_h
    for label, tiles in rows:
        if label_width:
            x0 = 8
            if row_colors and label in row_colors:
                draw.rectangle([x0, y + 4, x0 + 12, y + 16], fill=_hex(row_colors[label]))
                x0 += 18
            for k, part in enumerate(textwrap.wrap(str(label), 16)[:3]):
                draw.text((x0, y + 2 + 16 * k), part, fill=_TEXT, font=head_font)
        for i, cell in enumerate(tiles):
            x = label_width + i * (tile + 6) + 6
            if cell.pixels is not None:
                picture = Image.fromarray(np.asarray(cell.pixels, dtype=np.uint8))
                picture.thumbnail((tile, tile_h), Image.Resampling.LANCZOS)
                image.paste(picture, (x + (tile - picture.width) // 2, y))
            else:
                draw.rectangle([x, y, x + tile - 1, y + tile_h - 1], outline=_GREY, width=1)
                if cell.center:
                    box = draw.textbbox((0, 0), cell.center, font=head_font)
                    draw.text((x + (tile - box[2]) // 2, y + tile_h // 2 - 8), cell.center,
                              fill=FAIL_RED if cell.center_failed else _GREY, font=head_font)
            for k, (text, failed) in enumerate(cell.lines[:lines_per_tile]):
                draw.text((x + 2, y + tile_h + 3 + k * line_h),
                          _fit(draw, str(text), text_font, tile - 4),
                          fill=FAIL_RED if failed else _TEXT, font=text_font)
        y += tile_h + text_h + 6
    for k, part in enumerate(wrapped):
        draw.text((10, y + 4 + 15 * k), part, fill=_TEXT, font=text_font)
    return image
