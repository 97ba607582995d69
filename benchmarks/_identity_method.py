"""A do-nothing plain-class method: run through run_isolated, its wall time is pure overhead."""


class Identity:
    version = "0"

    def remesh(self, vertices, faces, target_vertices=None):
        return vertices, faces, {}
