// Python bindings for input cleaning (thin wrappers only; logic lives in validate.cpp). The
// binding re-checks what would make C++ read out of bounds.
#include <nanobind/stl/string.h>

#include <cmath>
#include <string>

#include "bind_util.h"
#include "validate.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace rb::bind;

namespace {

rb::MeshView view_of(const VertsIn& V, const FacesIn& F) {
  if (V.shape(0) > static_cast<size_t>(INT32_MAX) || F.shape(0) > static_cast<size_t>(INT32_MAX / 3))
    throw rb::InvalidInput("mesh too large for 32-bit indices");
  rb::MeshView m{V.data(), static_cast<rb::Index>(V.shape(0)), F.data(), static_cast<rb::Index>(F.shape(0))};
  for (size_t i = 0; i < 3 * F.shape(0); ++i)
    if (m.F[i] < 0 || m.F[i] >= m.nv)
      throw rb::InvalidInput("face " + std::to_string(i / 3) + " has vertex index " + std::to_string(m.F[i]) +
                             " outside [0, " + std::to_string(m.nv) + ")");
  return m;
}

nb::dict clean_and_check(const VertsIn& V, const FacesIn& F, double area_eps, const std::string& merge,
                         int threads) {
  const rb::MergeMode mode = rb::merge_mode_from(merge);
  if (!(area_eps >= 0 && std::isfinite(area_eps))) throw rb::InvalidInput("area_eps must be finite and >= 0");
  const rb::MeshView mesh = view_of(V, F);
  rb::CleanResult r;
  {
    nb::gil_scoped_release release;
    r = rb::clean_and_check(mesh, area_eps, mode, threads);
  }
  nb::dict out;
  out["duplicate_vertices"] = r.duplicate_vertices;
  out["repeated_index_faces"] = r.repeated_index_faces;
  out["zero_area_faces"] = r.zero_area_faces;
  out["duplicate_faces"] = r.duplicate_faces;
  out["unreferenced_vertices"] = r.unreferenced_vertices;
  out["coincident_vertices_kept"] = r.coincident_kept;
  out["changed"] = r.changed;
  if (!r.topology_error.empty()) out["topology_error"] = r.topology_error;
  if (r.changed) {
    size_t nf = r.F.size() / 3;
    out["faces"] = to_numpy(std::move(r.F), {nf, 3});
    out["vertex_map"] = to_numpy(std::move(r.vertex_map));
    out["face_origin"] = to_numpy(std::move(r.face_origin));
    if (!r.V.empty()) {
      size_t nv = r.V.size() / 3;
      out["vertices"] = to_numpy(std::move(r.V), {nv, 3});
    }
  }
  return out;
}

}  // namespace

void bind_validate(nb::module_& m) {
  m.def("clean_and_check", &clean_and_check, "vertices"_a, "faces"_a, "area_eps"_a, "merge"_a,
        "threads"_a = 0,
        "Cleans a validated mesh (coincident vertices merged per `merge`: 'safe', 'all' or "
        "'none'; repeated-corner, zero-area and duplicate faces and unreferenced vertices dropped) "
        "and checks it is manifold and oriented. Returns the counts, `changed`, when changed "
        "`faces`, `vertex_map`, `face_origin` and (if renumbered) `vertices`, and when not "
        "manifold `topology_error` (check_manifold's message, in the result's numbering). "
        "threads (<= 0: all cores) parallelises the per-face and per-vertex stages; the result "
        "does not depend on it.");
}
