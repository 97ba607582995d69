// Python bindings for the subremesh topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_subremesh(nb::module_& m) {}
