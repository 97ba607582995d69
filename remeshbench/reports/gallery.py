"""The gallery of ``index.html``: one section per model, the grid of its pictures (click one for
the full image), colour-map toggles (plain / Q / area / curvature: separate images, swapped by a
few lines of inline script; without script the plain pictures show) and the model's row of
Tables 1 and 2 beside it, turned to one line per method so it fits.

Images are files next to the page (``pictures/<model>/<method>-<map>.png``), so the page opens
from disk without a server and stays small.
"""

from __future__ import annotations

import html

from .mesh_maps import MAPS, MAP_TITLES
from .pictures import ORIGINAL, cell_label
from .tables import decorate

__all__ = ["gallery_html", "GALLERY_STYLE", "GALLERY_SCRIPT"]

GALLERY_STYLE = """
section.model{border-top:1px solid #ddd;margin-top:1.4em;padding-top:.4em}
.modelrow{display:flex;gap:1.2em;align-items:flex-start;flex-wrap:wrap}
.thumbs{display:grid;grid-template-columns:repeat(auto-fill,minmax(190px,1fr));gap:.5em;
flex:1 1 760px}
.thumb{border:1px solid #ddd;padding:3px;background:#fff;font-size:.74em;line-height:1.25}
.thumb img{width:100%;display:block}
.thumb .empty{aspect-ratio:1/1;display:flex;align-items:center;justify-content:center;
background:#f6f6f6;color:#b00;font-weight:600}
.thumb.failed{border-color:#d33}
.fail{color:#c81414;font-weight:600}
.toggles{margin:.3em 0;font-size:.85em}.toggles label{margin-right:.8em}
.rowtable{flex:0 1 420px}
.swatch{display:inline-block;width:.8em;height:.8em;margin-right:.3em;border:1px solid #555;
vertical-align:baseline}
tr.ours td{background:#fff4e0}
td.bad{color:#b00}
"""

# one radio group per model: swap every thumbnail's src and link to the chosen map
GALLERY_SCRIPT = """
<script>
// one radio group per model: swap every thumbnail's src and link to the chosen map
document.addEventListener('change', function (ev) {
  var input = ev.target;
  if (!input.matches('input.map')) return;
  var section = input.closest('section.model');
  section.querySelectorAll('img[data-plain]').forEach(function (img) {
    var src = img.getAttribute('data-' + input.value) || img.getAttribute('data-plain');
    img.src = src; img.parentNode.href = src;
  });
});
// once loaded, the page says how many of its images are broken (a missing picture file)
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (img) { return !(img.complete && img.naturalWidth > 0); });
  document.body.setAttribute('data-images', images.length);
  document.body.setAttribute('data-images-broken', broken.length);
  broken.forEach(function (img) { img.classList.add('broken'); });
  var gallery = document.getElementById('gallery');  // where it is, for a screenshot of it
  if (gallery) document.body.setAttribute('data-gallery-top',
    Math.round(gallery.getBoundingClientRect().top + window.scrollY));
});
</script>
"""


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _thumb(cell, styles) -> str:
    lines = cell_label(cell)
    label = "<br>".join((f'<span class="fail">{_e(t)}</span>' if bad else _e(t))
                        for t, bad in lines)
    if cell.method != ORIGINAL:
        label = label.replace(_e(cell.method), f'<span class="swatch" style="background:'
                              f'{styles[cell.method].color}"></span>{_e(cell.method)}', 1)
    klass = "thumb failed" if cell.failed else "thumb"
    plain = cell.files.get("plain")
    if plain:
        data = " ".join(f'data-{kind}="{_e(cell.files[kind])}"' for kind in MAPS
                        if kind in cell.files)
        picture = (f'<a href="{_e(plain)}"><img alt="{_e(cell.method)}" loading="lazy" '
                   f'src="{_e(plain)}" {data}></a>')
    else:
        picture = f'<div class="empty">{_e(cell.status if cell.failed else "no picture")}</div>'
    return f'<div class="{klass}" data-method="{_e(cell.method)}">{picture}{label}</div>'


def _table_columns(table):
    """[(method, metric)] of a quality table's columns, in cell order."""
    return [(group, sub) for group, subs in table.groups for sub in subs]


def _row_table(model, tables, styles, methods) -> str:
    """The model's row of Tables 1 and 2, one line per method."""
    found = {}
    for table in tables:
        if table.name not in ("table1", "table2", "table3", "table4"):
            continue
        columns = _table_columns(table)
        for row in table.rows:
            if row.kind == "ours" and row.label == model.mesh:
                for (method, metric), cell in zip(columns, row.cells):
                    found.setdefault(metric, {}).setdefault(method, (table, cell))
    metrics = [m for m in ("Hd", "Md", "Q_avg", "Q_min") if m in found]
    if not metrics:
        return '<p class="notes">No row of Tables 1-4 for this model.</p>'
    sources = sorted({found[m][next(iter(found[m]))][0].name for m in metrics})
    out = [f'<p class="tcap">{_e(model.mesh)} in {_e(", ".join(sources))} (Hd, Md as the tables: '
           "sampled, absolute units)</p>", '<table class="rb"><thead><tr><th class="label">'
           "method</th>" + "".join(f"<th>{_e(m)}</th>" for m in metrics) + "</tr></thead><tbody>"]
    notes = {}
    for method in methods:
        if not any(method in found[m] for m in metrics):
            continue
        klass = ' class="ours"' if method.startswith("csf") else ""
        cells = []
        for metric in metrics:
            entry = found[metric].get(method)
            if entry is not None and entry[1].mark:
                notes.update({m: t for m, t in entry[0].footnotes if m == entry[1].mark})
            cells.append("<td></td>" if entry is None else
                         f"<td>{decorate(entry[1], _e, '<strong>{}</strong>', '<sup>{}</sup>')}"
                         "</td>")
        out.append(f'<tr{klass}><td class="label"><span class="swatch" style="background:'
                   f'{styles[method].color}"></span>{_e(method)}</td>' + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    if notes:
        out.append('<ul class="notes">' + "".join(f"<li><sup>{_e(m)}</sup> {_e(t)}</li>"
                                                  for m, t in notes.items()) + "</ul>")
    return "\n".join(out)


def gallery_html(pictures, tables, styles) -> str:
    """The gallery: a note when pictures are missing, then one section per model."""
    out = []
    if pictures.note:
        out.append(f'<div class="banner">{_e(pictures.note)}</div>')
    out.append("<p>One camera per model, chosen from its original's principal axes and the same "
               "for every method; flat shading, edges drawn. Click a picture for the full "
               "image; the colour maps use one scale per model: quality Q on [0, 1] (red = "
               "sliver), face area / mean face area on a log scale, the original's curvature "
               "(Eq. 1) read at each face, on the original's range.</p>")
    for index, model in enumerate(pictures.models):
        anchor = f"model-{index}"
        toggles = "".join(
            f'<label><input type="radio" class="map" name="{anchor}-map" value="{kind}"'
            f'{" checked" if kind == "plain" else ""}> {_e(MAP_TITLES[kind])}</label>'
            for kind in MAPS)
        thumbs = "".join(_thumb(cell, styles) for cell in model.cells)
        out.append(f'<section class="model" id="{anchor}"><h3>{_e(model.mesh)}</h3>'
                   f'<div class="toggles">colour map: {toggles}</div>'
                   f'<div class="modelrow"><div class="thumbs">{thumbs}</div>'
                   f'<div class="rowtable">{_row_table(model, tables, styles, pictures.methods)}'
                   "</div></div></section>")
    return "\n".join(out) + GALLERY_SCRIPT
