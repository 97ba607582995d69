"""Markdown report of a result document: one table per mesh (methods as rows), environment and
failures listed, every number read from the document (nothing computed here but formatting)."""

from __future__ import annotations

import math

__all__ = ["COLUMNS", "render_markdown"]

# (metric key, column title, format)
COLUMNS = [
    ("vertices", "V", "{:.0f}"),
    ("Hd", "Hd/diag", "{:.5f}"),
    ("Md", "Md/diag", "{:.6f}"),
    ("Hd_vertex", "Hd_vertex/diag", "{:.5f}"),
    ("Q_avg", "Q_avg", "{:.3f}"),
    ("Q_min", "Q_min", "{:.3f}"),
    ("min_angle_deg", "min angle", "{:.1f}"),
    ("share_angle_lt30", "<30°", "{:.3f}"),
    ("spearman_area_curvature", "ρ(area, curv)", "{:+.3f}"),
]


def _fmt(value, pattern: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "Nan"
    try:
        return pattern.format(value)
    except (TypeError, ValueError):
        return str(value)


def render_markdown(document: dict, *, title: str = "remeshbench report") -> str:
    env = document.get("environment", {})
    git = env.get("git", {}) or {}
    lines = [f"# {title}", ""]
    lines.append(f"Computed {env.get('timestamp', '?')} on {env.get('cpu', '?')} "
                 f"({env.get('cores', '?')} cores, {env.get('memory_gb', '?')} GB), Python "
                 f"{env.get('python', '?')}, remeshbench "
                 f"{env.get('packages', {}).get('remeshbench', '?')} (git "
                 f"{(git.get('commit') or 'unknown')[:10]}{' dirty' if git.get('dirty') else ''}).")
    lines.append("Distances are divided by the original's bounding-box diagonal; `Hd`/`Md` are "
                 "sampled (both surfaces), `Hd_vertex` is the paper's vertex-to-surface version. "
                 "`Nan` = no value (see status).")
    lines.append("")
    by_mesh: dict[str, list] = {}
    for row in document.get("rows", []):
        by_mesh.setdefault(row["mesh"], []).append(row)
    for mesh_id, rows in by_mesh.items():
        meta = document.get("meshes", {}).get(mesh_id, {})
        lines.append(f"## {mesh_id}")
        lines.append("")
        checksum = meta.get("sha256_bytes")
        lines.append(f"{meta.get('vertices', '?')} vertices, {meta.get('faces', '?')} faces; "
                     f"target {rows[0].get('target_vertices', '?')} vertices"
                     + (f"; input sha256 {checksum[:16]}…" if checksum else "") + ".")
        lines.append("")
        header = ["method", "status", "seconds"] + [title for _, title, _ in COLUMNS]
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        for row in rows:
            m = row.get("metrics", {})
            cells = [row["method"], row["status"], _fmt(row.get("seconds"), "{:.2f}")]
            cells += [_fmt(m.get(key), pattern) for key, _, pattern in COLUMNS]
            lines.append("| " + " | ".join(cells) + " |")
        errors = [r for r in rows if r.get("error")]
        if errors:
            lines.append("")
            for r in errors:
                lines.append(f"- {r['method']}: {r['status']}: {r['error']}")
        lines.append("")
    failures = document.get("mesh_failures") or []
    if failures:
        lines.append("## Meshes that could not be loaded")
        lines.append("")
        for failure in failures:
            lines.append(f"- {failure.get('id', '?')}: {failure.get('reason', '?')}")
        lines.append("")
    return "\n".join(lines)
