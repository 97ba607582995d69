// Python bindings for the halfedge topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_halfedge(nb::module_& m) {}
