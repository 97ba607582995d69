"""Remeshing methods behind one interface: our CSF engine and adapters for other remeshers.

Use :func:`load` to get an adapter by name and :func:`list_methods` to see what is registered;
:func:`is_available` says whether a method's requirements are installed here. Adapters are
imported lazily, so a missing third-party remesher never breaks an import: it is reported as
unavailable. Ours (``remeshbench.methods.ours``): ``csf``, ``csf-authors-code``,
``isotropic-ours``, ``adaptive-dunyach``, ``csf-nosmooth``; the other names of the registry wrap
third-party code or our stand-ins for methods without an installable implementation (each
entry's description says which).
"""

from .base import Method, MethodInfo, RemeshOutput  # noqa: F401
from .registry import get_info, is_available, list_methods, load  # noqa: F401
