"""Remeshing methods: our CSF remesher and adapters for competitors, behind one interface.

Use :func:`load` to get an adapter by name and :func:`list_methods` to see what is known;
adapters are imported lazily, so a missing competitor never breaks an import.
"""

from .base import Method, MethodInfo, RemeshOutput  # noqa: F401
from .registry import get_info, is_available, list_methods, load  # noqa: F401
