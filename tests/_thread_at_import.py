"""A plug-in module that starts a Python thread when imported (a fork would not keep it)."""

import threading
import time

from remeshbench.methods.base import Method, RemeshOutput

_IMPORT_THREAD = threading.Thread(target=time.sleep, args=(3600,), name="plugin-heartbeat",
                                  daemon=True)
_IMPORT_THREAD.start()


class ThreadAtImport(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        return RemeshOutput(vertices, faces, {"thread_alive": _IMPORT_THREAD.is_alive()})
