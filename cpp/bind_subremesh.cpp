// Python bindings for the subremesh topic (thin wrappers only; logic lives in subremesh.cpp).
#include <nanobind/stl/string.h>

#include <string>

#include "bind_util.h"
#include "errors.h"
#include "subremesh.h"

namespace nb = nanobind;
using namespace rb::bind;

namespace {

nb::dict subremesh(const VertsIn& V, const FacesIn& F, const std::string& variant, double ratio,
                   int max_passes, double e_ave, double fan_max_angle, double only_if_longer) {
  rb::TriMesh mesh = mesh_from_arrays(V, F);
  rb::Variant v = rb::parse_variant(variant);
  rb::SubremeshResult r;
  {
    nb::gil_scoped_release release;
    r = rb::subremesh(mesh, v, ratio, max_passes, e_ave, fan_max_angle, only_if_longer);
  }
  nb::dict d;
  d["ran"] = r.ran;
  if (!r.ran) return d;
  d["vertices"] = verts_to_numpy(r.mesh.V);
  d["faces"] = faces_to_numpy(r.mesh.F);
  d["e_ave"] = r.e_ave;
  d["long_edges"] = r.long_edges;
  d["inserted_vertices"] = r.inserted_vertices;
  d["passes"] = r.passes;
  d["remaining_long_edges"] = r.remaining_long_edges;
  return d;
}

bool has_long_edges(const VertsIn& V, const FacesIn& F, double ratio) {
  return rb::has_long_edges(mesh_from_arrays(V, F), ratio);
}

}  // namespace

void bind_subremesh(nb::module_& m) {
  m.def("subremesh", &subremesh, nb::arg("V"), nb::arg("F"), nb::arg("variant") = "paper",
        nb::arg("ratio") = 2.0, nb::arg("max_passes") = 8, nb::arg("e_ave") = 0.0,
        nb::arg("fan_max_angle") = 160.0, nb::arg("only_if_longer") = 0.0,
        "Sub-remeshing (paper Alg. 1). Returns dict(ran, vertices (n, 3), faces (m, 3) int32, e_ave,\n"
        "long_edges, inserted_vertices, passes, remaining_long_edges). variant: 'paper' or\n"
        "'authors-code'; e_ave > 0 overrides the variant's E_ave; fan_max_angle (degrees, 180 = off)\n"
        "lets near-flat faces pass points on to their other sides instead of fanning them;\n"
        "only_if_longer > 0 returns dict(ran=False) alone, without a copy, unless some edge is\n"
        "longer than only_if_longer x the mean edge (has_long_edges, in the same walk).");
  m.def("has_long_edges", &has_long_edges, nb::arg("V"), nb::arg("F"), nb::arg("ratio") = 2.0,
        "True when some edge is longer than ratio * mean edge length.");
}
