"""A plug-in for the bad-input table's `check-method` row (loaded as "module:Class" in a child):
it returns, whatever it is asked, the arrays saved in the file its ``npz`` parameter names -- one
bad-input case as a method's output."""

import numpy as np

from remeshbench.methods.base import Method, RemeshOutput


class ReturnsSaved(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        with np.load(self.params["npz"]) as saved:
            return RemeshOutput(saved["vertices"], saved["faces"], {})
