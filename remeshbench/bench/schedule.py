"""The order in which tasks run: the most expensive first, a bounded number of meshes at a time.

With two cores, a run whose longest task starts last ends with one core idle while the other
finishes it. So tasks run longest first (their expected cost from
:meth:`~remeshbench.bench.knob_cache.KnobTable.expected_costs`: what the task cost before, else
the mesh's size times the method's seconds per vertex). Sorting a whole ModelNet-sized run that
way would interleave every mesh and keep them all loaded, so meshes are taken in **windows**
(most expensive meshes first; a window holds up to :data:`WINDOW_MESHES` meshes or
:data:`WINDOW_VERTICES` input vertices) and the tasks of one window are sorted by cost; a
window's meshes are released after their last task (:mod:`~remeshbench.bench.mesh_store`).
Tasks of ``timing`` groups keep the spec's order (they run one at a time anyway).
"""

from __future__ import annotations

__all__ = ["WINDOW_MESHES", "WINDOW_VERTICES", "order_by_cost"]

WINDOW_MESHES = 64
WINDOW_VERTICES = 2_000_000


def order_by_cost(tasks, costs: dict, *, window_meshes: int = WINDOW_MESHES,
                  window_vertices: int = WINDOW_VERTICES) -> list:
    """``tasks`` reordered: mesh windows by total cost, longest task first inside each.

    Parameters
    ----------
    tasks : list of Task
    costs : dict
        Task key -> expected seconds.

    Returns
    -------
    list of Task
        The same tasks; ties keep their order.
    """
    tasks = list(tasks)
    by_mesh: dict = {}
    for t in tasks:
        by_mesh.setdefault(t.mesh, []).append(t)
    mesh_cost = {m: sum(costs.get(t.key, 0.0) for t in ts) for m, ts in by_mesh.items()}
    meshes = sorted(by_mesh, key=lambda m: -mesh_cost[m])
    out, window, vertices = [], [], 0
    for m in meshes:
        window.append(m)
        vertices += by_mesh[m][0].mesh_vertices
        if len(window) >= window_meshes or vertices >= window_vertices:
            out += _longest_first(window, by_mesh, costs)
            window, vertices = [], 0
    return out + _longest_first(window, by_mesh, costs)


def _longest_first(window, by_mesh, costs) -> list:
    members = [t for m in window for t in by_mesh[m]]
    return sorted(members, key=lambda t: -costs.get(t.key, 0.0))
