// The extension module remeshbench._core. Each topic binds its own functions in bind_<topic>.cpp
// (thin wrappers, no logic); this file only assembles them and maps the core's typed errors onto
// the Python exception classes of remeshbench.errors.
#include <nanobind/nanobind.h>

#include "errors.h"

namespace nb = nanobind;

void bind_field(nb::module_& m);
void bind_sizing(nb::module_& m);
void bind_aabb(nb::module_& m);
void bind_subremesh(nb::module_& m);
void bind_halfedge(nb::module_& m);
void bind_remesher(nb::module_& m);
void bind_validate(nb::module_& m);

namespace {
void raise_as(const char* cls_name, const char* what) {
  nb::object cls = nb::module_::import_("remeshbench.errors").attr(cls_name);
  PyErr_SetString(cls.ptr(), what);
}
}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "remeshbench C++ core: halfedge mesh, CSF field, sub-remeshing, remesher, AABB tree";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const rb::OutputSizeError& e) {
      raise_as("OutputSizeError", e.what());
    } catch (const rb::InvalidInput& e) {
      raise_as("InvalidInputError", e.what());
    } catch (const rb::TopologyError& e) {
      raise_as("TopologyError", e.what());
    } catch (const rb::SolverError& e) {
      raise_as("SolverError", e.what());
    }
  });
  bind_field(m);
  bind_sizing(m);
  bind_aabb(m);
  bind_subremesh(m);
  bind_halfedge(m);
  bind_remesher(m);
  bind_validate(m);
}
