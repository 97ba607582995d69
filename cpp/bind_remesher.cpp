// Python bindings for the remesher topic (thin wrappers only; logic lives in remesher.cpp).
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bind_util.h"
#include "remesher.h"

namespace nb = nanobind;
using namespace rb::bind;

namespace {

using P = rb::RemeshParams;
using I32In = nb::ndarray<const int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// The bound fields of RemeshParams, in declaration order (the class's __dict__ keeps it): the
// properties are the one list of parameter names, so Remesher(**kwargs) and .params go through them.
std::vector<std::pair<std::string, nb::object>> param_properties() {
  std::vector<std::pair<std::string, nb::object>> out;
  nb::object items = nb::type<P>().attr("__dict__").attr("items")();
  for (nb::handle item : items) {
    nb::tuple kv = nb::borrow<nb::tuple>(item);
    if (PyObject_IsInstance(kv[1].ptr(), reinterpret_cast<PyObject*>(&PyProperty_Type)) == 1)
      out.emplace_back(nb::cast<std::string>(kv[0]), nb::borrow(kv[1]));
  }
  return out;
}

P params_from_kwargs(const nb::kwargs& kwargs) {
  nb::object obj = nb::type<P>()();
  const auto props = param_properties();
  for (auto [key, value] : kwargs) {
    const std::string name = nb::cast<std::string>(key);
    bool known = false;
    for (const auto& pr : props) known = known || pr.first == name;
    if (!known)
      throw nb::type_error(("Remesher() got an unexpected keyword argument '" + name + "'").c_str());
    try {
      nb::setattr(obj, key, value);
    } catch (nb::python_error& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      throw nb::type_error(("Remesher() parameter '" + name + "' does not take a " +
                            nb::cast<std::string>(nb::str(value.type().attr("__name__")))).c_str());
    }
  }
  return nb::cast<P>(obj);
}

nb::dict params_dict(const P& p) {
  nb::object obj = nb::cast(p);  // a copy
  nb::dict d;
  for (const auto& pr : param_properties()) d[pr.first.c_str()] = nb::getattr(obj, pr.first.c_str());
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
  // Each field as it is in remesher.h (its default and meaning are there); None = the variant's
  // default for the optional ones.
  nb::class_<P>(m, "RemeshParams",
                "The remesher's parameters (cpp/remesher.h documents each). Remesher(**kwargs) "
                "sets these fields by name.")
      .def(nb::init<>())
      .def_prop_rw("variant", [](const P& p) { return std::string(rb::variant_name(p.variant)); },
                   [](P& p, const std::string& v) { p.variant = rb::parse_variant(v); })
      .def_rw("iterations", &P::iterations)
      .def_rw("threads", &P::threads)
      .def_rw("split_ratio", &P::split_ratio, nb::arg().none())
      .def_rw("collapse_ratio", &P::collapse_ratio, nb::arg().none())
      .def_rw("relax_lambda", &P::relax_lambda, nb::arg().none())
      .def_rw("project", &P::project, nb::arg().none())
      .def_rw("reject_obtuse_flips", &P::reject_obtuse_flips, nb::arg().none())
      .def_rw("max_split_passes", &P::max_split_passes)
      .def_rw("max_collapse_passes", &P::max_collapse_passes)
      .def_rw("max_flip_passes", &P::max_flip_passes)
      .def_rw("relax_weighting", &P::relax_weighting, nb::arg().none())
      .def_rw("relax_steps", &P::relax_steps, nb::arg().none())
      .def_rw("graded_ratio", &P::graded_ratio)
      .def_rw("relax_turn_start", &P::relax_turn_start, nb::arg().none())
      .def_rw("relax_turn_stop", &P::relax_turn_stop, nb::arg().none())
      .def_rw("relax_project_each", &P::relax_project_each, nb::arg().none())
      .def_rw("relax_project_turn", &P::relax_project_turn)
      .def_rw("flip_max_angle", &P::flip_max_angle)
      .def_rw("min_normal_cos", &P::min_normal_cos)
      .def_rw("min_input_cos", &P::min_input_cos)
      .def_rw("collapse_min_quality", &P::collapse_min_quality)
      .def_rw("final_cleanup", &P::final_cleanup, nb::arg().none())
      .def_rw("cleanup_quality", &P::cleanup_quality)
      .def_rw("cleanup_round_share", &P::cleanup_round_share)
      .def_rw("collapse_no_worse", &P::collapse_no_worse, nb::arg().none())
      .def_rw("initial_collapse_ratio", &P::initial_collapse_ratio)
      .def_rw("cache_ring_sums", &P::cache_ring_sums)
      .def_rw("collapse_skip_unchanged", &P::collapse_skip_unchanged)
      .def_rw("guard_skip_still", &P::guard_skip_still)
      .def_rw("spatial_renumbering", &P::spatial_renumbering)
      .def_rw("collapse_max_deviation", &P::collapse_max_deviation, nb::arg().none())
      .def_rw("max_vertices", &P::max_vertices);

  nb::class_<rb::Remesher>(m, "Remesher")
      .def("__init__",
           [](rb::Remesher* self, const VertsIn& V, const FacesIn& F,
              const std::optional<ScalarsIn>& sizing, const nb::kwargs& kwargs) {
             const P p = params_from_kwargs(kwargs);
             rb::TriMesh mesh = mesh_from_arrays(V, F);
             if (!sizing) {
               nb::gil_scoped_release release;
               new (self) rb::Remesher(std::move(mesh), p);
               return;
             }
             std::vector<double> s = vector_from_array(*sizing);
             nb::gil_scoped_release release;
             new (self) rb::Remesher(std::move(mesh), std::move(s), p);
           },
           nb::arg("vertices"), nb::arg("faces"), nb::arg("sizing").none(), nb::arg("kwargs"),
           "Edge-reconnection remesher over a fixed input surface and per-vertex sizing (scale 1). "
           "sizing None: the same structures, set_sizing() to follow before run() (the GIL is "
           "released meanwhile, so the sizing can be computed on another thread). "
           "Keyword arguments: the fields of RemeshParams (None = the variant's default). "
           "Raises InvalidInputError / TopologyError; TypeError for an unknown keyword.")
      .def("set_sizing",
           [](rb::Remesher& r, const ScalarsIn& sizing) { r.set_sizing(vector_from_array(sizing)); },
           nb::arg("sizing"),
           "Target length per input vertex at scale 1 (finite, > 0), replacing any set before. "
           "Raises InvalidInputError.")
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
      .def("closest_points",
           [](const rb::Remesher& r, const VertsIn& P, const I32In& hints) {
             const size_t k = P.shape(0);
             if (hints.shape(0) != k)
               throw rb::InvalidInput("closest_points: " + std::to_string(hints.shape(0)) +
                                      " hints for " + std::to_string(k) + " points");
             std::vector<double> pts(3 * k), bary(3 * k), d2(k);
             std::vector<int32_t> faces(k);
             {
               nb::gil_scoped_release release;
               for (size_t i = 0; i < k; ++i) {
                 const double* q = P.data() + 3 * i;
                 const rb::ClosestHit h = r.closest(rb::Vec3(q[0], q[1], q[2]), hints.data()[i]);
                 for (int c = 0; c < 3; ++c) {
                   pts[3 * i + c] = h.point[c];
                   bary[3 * i + c] = h.bary[c];
                 }
                 faces[i] = h.face;
                 d2[i] = h.sqdist;
               }
             }
             return nb::make_tuple(to_numpy(std::move(pts), {k, 3}), to_numpy(std::move(faces)),
                                   to_numpy(std::move(bary), {k, 3}), to_numpy(std::move(d2)));
           },
           nb::arg("points"), nb::arg("hints"),
           "Closest input points as the runs query them (walk from each hint face, -1 = none; "
           "ties at distance 0 answered locally; else the tree): (points, faces, bary, sqdist) "
           "like closest_points. For tests.")
      .def_prop_ro("params", [](const rb::Remesher& r) { return params_dict(r.params()); },
                   "The parameters with every variant default resolved.");
}
