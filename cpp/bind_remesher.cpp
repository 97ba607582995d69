// Python bindings for the remesher topic (thin wrappers only; logic lives in the core files).
#include "bind_util.h"

namespace nb = nanobind;

void bind_remesher(nb::module_& m) {}
