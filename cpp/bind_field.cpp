// Python bindings for the field topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_field(nb::module_& m) {}
