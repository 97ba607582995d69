// Python bindings for the remesher topic (thin wrappers only; logic lives in remesher.cpp).
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <optional>
#include <string>

#include "bind_util.h"
#include "remesher.h"

namespace nb = nanobind;
using namespace rb::bind;

namespace {

int tri(std::optional<bool> b) { return b ? (*b ? 1 : 0) : -1; }

nb::dict params_dict(const rb::RemeshParams& p) {
  nb::dict d;
  d["variant"] = rb::variant_name(p.variant);
  d["iterations"] = p.iterations;
  d["threads"] = p.threads;
  d["split_ratio"] = p.split_ratio;
  d["collapse_ratio"] = p.collapse_ratio;
  d["relax_lambda"] = p.relax_lambda;
  d["project"] = p.project == 1;
  d["reject_obtuse_flips"] = p.reject_obtuse_flips == 1;
  d["max_split_passes"] = p.max_split_passes;
  d["max_collapse_passes"] = p.max_collapse_passes;
  d["max_flip_passes"] = p.max_flip_passes;
  d["relax_weighting"] = p.relax_weighting;
  d["relax_steps"] = p.relax_steps;
  d["graded_ratio"] = p.graded_ratio;
  d["flip_max_angle"] = p.flip_max_angle;
  d["min_normal_cos"] = p.min_normal_cos;
  d["min_input_cos"] = p.min_input_cos;
  d["collapse_min_quality"] = p.collapse_min_quality;
  d["final_cleanup"] = p.final_cleanup == 1;
  d["cleanup_quality"] = p.cleanup_quality;
  d["collapse_no_worse"] = p.collapse_no_worse;
  d["initial_collapse_ratio"] = p.initial_collapse_ratio;
  d["max_vertices"] = p.max_vertices;
  return d;
}

nb::dict result_dict(rb::RemeshResult&& r) {
  nb::dict d;
  d["vertices"] = verts_to_numpy(r.mesh.V);
  d["faces"] = faces_to_numpy(r.mesh.F);
  d["target_length"] = to_numpy(std::move(r.target_length));
  nb::list its;
  for (const auto& s : r.iterations) {
    nb::dict x;
    x["splits"] = s.splits;
    x["collapses"] = s.collapses;
    x["flips"] = s.flips;
    x["vertices"] = s.vertices;
    x["faces"] = s.faces;
    x["length_ratio_sq"] = s.length_ratio_sq;
    x["seconds"] = s.seconds;
    its.append(x);
  }
  d["iterations"] = its;
  nb::dict sec;
  sec["split"] = r.seconds_split;
  sec["collapse"] = r.seconds_collapse;
  sec["flip"] = r.seconds_flip;
  sec["relax"] = r.seconds_relax;
  sec["project"] = r.seconds_project;
  sec["cleanup"] = r.seconds_cleanup;
  sec["total"] = r.seconds_total;
  d["seconds"] = sec;
  d["cleanup_flips"] = r.cleanup_flips;
  d["cleanup_collapses"] = r.cleanup_collapses;
  d["scale"] = r.scale;
  d["scale_trace"] = to_numpy(std::move(r.scale_trace));
  return d;
}

}  // namespace

void bind_remesher(nb::module_& m) {
  nb::class_<rb::Remesher>(m, "Remesher")
      .def("__init__",
           [](rb::Remesher* self, const VertsIn& V, const FacesIn& F, const ScalarsIn& sizing,
              const std::string& variant, int iterations, int threads, std::optional<double> split_ratio,
              std::optional<double> collapse_ratio, std::optional<double> relax_lambda,
              std::optional<bool> project, std::optional<bool> reject_obtuse_flips,
              int max_split_passes, int max_collapse_passes, int max_flip_passes,
              std::optional<int> relax_weighting, double min_normal_cos, double min_input_cos, double collapse_min_quality,
              std::optional<bool> final_cleanup, double cleanup_quality,
              std::optional<int> collapse_no_worse, double initial_collapse_ratio,
              int64_t max_vertices, std::optional<int> relax_steps, double flip_max_angle,
              double graded_ratio) {
             rb::RemeshParams p;
             p.variant = rb::parse_variant(variant);
             p.iterations = iterations;
             p.threads = threads;
             p.split_ratio = split_ratio.value_or(-1);
             p.collapse_ratio = collapse_ratio.value_or(-1);
             p.relax_lambda = relax_lambda.value_or(-1);
             p.project = tri(project);
             p.reject_obtuse_flips = tri(reject_obtuse_flips);
             p.max_split_passes = max_split_passes;
             p.max_collapse_passes = max_collapse_passes;
             p.max_flip_passes = max_flip_passes;
             p.relax_weighting = relax_weighting.value_or(-1);
             p.min_normal_cos = min_normal_cos;
             p.min_input_cos = min_input_cos;
             p.collapse_min_quality = collapse_min_quality;
             p.final_cleanup = tri(final_cleanup);
             p.cleanup_quality = cleanup_quality;
             p.collapse_no_worse = collapse_no_worse.value_or(-1);
             p.initial_collapse_ratio = initial_collapse_ratio;
             p.max_vertices = max_vertices;
             p.relax_steps = relax_steps.value_or(-1);
             p.flip_max_angle = flip_max_angle;
             p.graded_ratio = graded_ratio;
             rb::TriMesh mesh = mesh_from_arrays(V, F);
             std::vector<double> s = vector_from_array(sizing);
             nb::gil_scoped_release release;
             new (self) rb::Remesher(std::move(mesh), std::move(s), p);
           },
           nb::arg("vertices"), nb::arg("faces"), nb::arg("sizing"), nb::arg("variant") = "paper",
           nb::arg("iterations") = 5, nb::arg("threads") = 0, nb::arg("split_ratio") = nb::none(),
           nb::arg("collapse_ratio") = nb::none(), nb::arg("relax_lambda") = nb::none(),
           nb::arg("project") = nb::none(), nb::arg("reject_obtuse_flips") = nb::none(),
           nb::arg("max_split_passes") = 10, nb::arg("max_collapse_passes") = 10,
           nb::arg("max_flip_passes") = 10, nb::arg("relax_weighting") = nb::none(),
           nb::arg("min_normal_cos") = 0.5, nb::arg("min_input_cos") = 0.2,
           nb::arg("collapse_min_quality") = 0.1,
           nb::arg("final_cleanup") = nb::none(), nb::arg("cleanup_quality") = 0.5,
           nb::arg("collapse_no_worse") = nb::none(), nb::arg("initial_collapse_ratio") = 0.5,
           nb::arg("max_vertices") = 0,
           nb::arg("relax_steps") = nb::none(), nb::arg("flip_max_angle") = 120.0,
           nb::arg("graded_ratio") = 3.0,
           "Edge-reconnection remesher over a fixed input surface and per-vertex sizing (scale 1). "
           "None = the variant's default. Raises InvalidInputError / TopologyError.")
      .def("run",
           [](const rb::Remesher& r, double scale, int64_t target_vertices, int adjust_iterations) {
             rb::RemeshResult res;
             {
               nb::gil_scoped_release release;
               res = r.run(scale, target_vertices, adjust_iterations);
             }
             return result_dict(std::move(res));
           },
           nb::arg("scale") = 1.0, nb::arg("target_vertices") = 0, nb::arg("adjust_iterations") = 2,
           "Remeshes at target length sizing * scale. target_vertices > 0: in-loop target control "
           "(see remesher.h). Returns a dict: vertices (n, 3) float64, faces (m, 3) int32, "
           "target_length (n,), iterations (list of dicts), seconds (dict per stage), scale, "
           "scale_trace.")
      .def_prop_ro("params", [](const rb::Remesher& r) { return params_dict(r.params()); },
                   "The parameters with every variant default resolved.");
}
