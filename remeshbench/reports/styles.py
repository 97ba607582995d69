"""One colour per method, the same in every figure of a report, and which methods are drawn
strong.

The paper's methods (those :func:`~.paper_values.paper_method` maps to a paper column) and ours
(labels starting with ``csf``) are *strong*: thick lines, large markers, in front, named first in
legends. The others are thin and light, so twenty methods stay readable. Colours of the methods
usually met are fixed (a report of another run shows csf in the same red); any other label gets
the next free colour of a spare palette in the order of the run's method list, so each figure
of one report agrees as long as it is handed the same :class:`MethodStyles`.
"""

from __future__ import annotations

import dataclasses

from .paper_values import paper_method

__all__ = ["MethodStyle", "MethodStyles", "method_styles", "is_ours", "is_strong"]

# strong methods: saturated colours; others: a distinct but lighter set
_FIXED = {
    "csf": "#d62728", "csf-1thread": "#ff7f0e", "csf-authors-code": "#e377c2",
    "csf-nosmooth": "#8c564b", "adaptive-dunyach": "#1f77b4", "cvt-lloyd": "#2ca02c",
    "particle": "#9467bd", "delaunay-gpu": "#17becf",
    "isotropic-ours": "#7f7f7f", "cvt-lloyd-adaptive": "#98df8a",
    "particle-adaptive": "#c5b0d5", "meshlab-isotropic": "#bcbd22", "qem-fast": "#dbdb8d",
    "qem-open3d": "#9edae5", "qem-meshlab": "#c7c7c7", "acvd": "#aec7e8",
    "acvd-adaptive": "#ffbb78", "mmg": "#ff9896", "pyacvd": "#c49c94", "cgal-isotropic": "#f7b6d2",
    "botsch": "#393b79", "instant-meshes": "#637939",
}
_SPARE = ["#8c6d31", "#843c39", "#7b4173", "#3182bd", "#31a354", "#756bb1", "#e6550d",
          "#636363", "#5254a3", "#8ca252", "#bd9e39", "#ad494a", "#a55194", "#6baed6",
          "#74c476", "#9e9ac8", "#fd8d3c", "#969696"]


def is_ours(label: str) -> bool:
    """Our CSF remesher's labels (``csf``, ``csf-1thread``, ``csf-authors-code`` ...)."""
    return str(label).startswith("csf")


def is_strong(label: str) -> bool:
    """Ours or one of the paper's methods."""
    return is_ours(label) or paper_method(str(label)) is not None


@dataclasses.dataclass(frozen=True)
class MethodStyle:
    """How one method is drawn: ``color`` (hex), ``strong``, line width, marker size, z-order
    and alpha for matplotlib."""

    color: str
    strong: bool

    @property
    def linewidth(self) -> float:
        return 2.2 if self.strong else 0.9

    @property
    def markersize(self) -> float:
        return 7.0 if self.strong else 4.5

    @property
    def zorder(self) -> int:
        return 3 if self.strong else 2

    @property
    def alpha(self) -> float:
        return 1.0 if self.strong else 0.75


class MethodStyles(dict):
    """label -> :class:`MethodStyle`; an unknown label gets a style on first use (so a figure
    never fails on a method the report did not list)."""

    def __missing__(self, label):
        used = {s.color for s in self.values()}
        color = _FIXED.get(label) or next((c for c in _SPARE if c not in used),
                                          _SPARE[len(self) % len(_SPARE)])
        self[label] = MethodStyle(color, is_strong(label))
        return self[label]

    def colors(self) -> dict:
        """label -> hex colour."""
        return {label: style.color for label, style in self.items()}

    def order(self, labels) -> list:
        """``labels`` with the strong ones first (in the given order), then the others."""
        labels = list(dict.fromkeys(labels))
        return [m for m in labels if self[m].strong] + [m for m in labels if not self[m].strong]


def method_styles(labels) -> MethodStyles:
    """Styles of ``labels`` (the run's whole method list, so that every figure agrees)."""
    styles = MethodStyles()
    for label in labels:
        styles[label]  # noqa: B018 -- assigns in order
    return styles
