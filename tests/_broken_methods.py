"""Methods for the check-method tests, loaded as "module:Class" (tests/ on PYTHONPATH): one good
Method subclass, one good duck-typed plug-in, and one deliberately broken method per checklist
item. The broken ones wrap the good one and break exactly one thing."""

import os
import signal

import numpy as np

from remeshbench.methods.base import Method, RemeshOutput
from remeshbench.methods.ours import IsotropicOurs


class Good(IsotropicOurs):
    """Our isotropic remesher under another name: passes every item."""


class DuckGood:
    """A plug-in as docs/plugins.md describes it: no remeshbench base class, returns a tuple."""

    version = "9.9.9"

    def __init__(self, **params):
        self.params = params

    def remesh(self, vertices, faces, target_vertices=None):
        out = IsotropicOurs().remesh(vertices, faces, target_vertices=target_vertices)
        return out.vertices, out.faces, {}


class _Wrapped(Method):
    def good(self, vertices, faces, target_vertices):
        return IsotropicOurs().remesh(vertices, faces, target_vertices=target_vertices)


class WrongShape(_Wrapped):
    """Drops the z coordinate: 'valid output' must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        out = self.good(vertices, faces, target_vertices)
        return RemeshOutput(out.vertices[:, :2], out.faces, {})


class NaNOutput(_Wrapped):
    """One NaN vertex in every output: 'valid output' must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        out = self.good(vertices, faces, target_vertices)
        v = out.vertices.copy()
        v[0] = np.nan
        return RemeshOutput(v, out.faces, {})


class MisWound(_Wrapped):
    """Turns every other face around (still manifold, finite and in range): 'valid output'
    must fail on its orientation."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        out = self.good(vertices, faces, target_vertices)
        f = out.faces.copy()
        f[::2] = f[::2, ::-1]
        return RemeshOutput(out.vertices, f, {})


class Crash(Method):
    """Segfaults: every 'runs' item and the bad-input items must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        os.kill(os.getpid(), signal.SIGSEGV)


class Nondeterministic(_Wrapped):
    """Jitters its output by an unseeded amount: 'deterministic' must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        out = self.good(vertices, faces, target_vertices)
        jitter = np.random.default_rng().normal(scale=1e-4, size=out.vertices.shape)
        return RemeshOutput(out.vertices + jitter, out.faces, {})


class MissesTarget(_Wrapped):
    """Delivers half the asked size: 'target window' must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        return self.good(vertices, faces, target_vertices // 2)


class Unvalidated(_Wrapped):
    """Passes a bad input straight through: the 'rejects' items must fail."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        if not np.isfinite(vertices).all() or faces.max() >= len(vertices):
            return RemeshOutput(vertices, faces, {})
        return self.good(vertices, faces, target_vertices)


class Unavailable(Good):
    """Says it cannot run here: 'available' fails, the runs are skipped."""

    @staticmethod
    def available():
        return False, "libfoo is not installed"
