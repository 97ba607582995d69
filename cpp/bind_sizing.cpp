// Python bindings for the sizing topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_sizing(nb::module_& m) {}
