// Python bindings for the aabb topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_aabb(nb::module_& m) {}
