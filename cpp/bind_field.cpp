// Python bindings for the field topic (thin wrappers only; logic lives in csf_field.cpp).
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "bind_util.h"
#include "csf_field.h"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using rb::bind::ScalarsIn;
using I64In = nb::ndarray<const int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using I32In = nb::ndarray<const int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using BoolIn = nb::ndarray<const bool, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using U8In = nb::ndarray<const uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

nb::dict field_to_dict(rb::FieldResult&& r) {
  using rb::bind::to_numpy;
  nb::dict d;
  d["raw"] = to_numpy(std::move(r.raw));
  d["smoothed"] = to_numpy(std::move(r.smoothed));
  d["intermediate"] = to_numpy(std::move(r.intermediate));
  d["trace"] = to_numpy(std::move(r.trace));
  d["thresholds"] = to_numpy(std::move(r.thresholds));
  d["class_counts"] = to_numpy(std::move(r.class_counts));
  d["vertex_class"] = to_numpy(std::vector<int32_t>(r.vertex_class.begin(), r.vertex_class.end()));
  d["factors"] = to_numpy(std::move(r.factor));
  d["target_length"] = to_numpy(std::move(r.target_length));
  d["histogram"] = to_numpy(std::move(r.histogram));
  d["fixed_vertices"] = to_numpy(std::vector<int32_t>(r.fixed_vertices.begin(), r.fixed_vertices.end()));
  d["mean_edge"] = r.mean_edge;
  d["base_value"] = r.base_value;
  d["base_bin"] = r.base_bin;
  d["base_rank"] = r.base_rank;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  return d;
}

nb::dict classes_to_dict(rb::Classification&& c) {
  using rb::bind::to_numpy;
  nb::dict d;
  d["thresholds"] = to_numpy(std::move(c.thresholds));
  d["class_counts"] = to_numpy(std::move(c.class_counts));
  d["vertex_class"] = to_numpy(std::vector<int32_t>(c.vertex_class.begin(), c.vertex_class.end()));
  d["factors"] = to_numpy(std::move(c.factor));
  d["histogram"] = to_numpy(std::move(c.histogram));
  d["base_value"] = c.base_value;
  d["base_bin"] = c.base_bin;
  d["base_rank"] = c.base_rank;
  return d;
}

template <class MaskIn>
nb::tuple smooth_graph(const ScalarsIn& values, const I64In& indptr, const I32In& indices,
                       const ScalarsIn& weights, const MaskIn& fixed, double mu, double tol,
                       int max_iter, int threads) {
  rb::WeightedGraph g;
  g.indptr.assign(indptr.data(), indptr.data() + indptr.shape(0));
  g.indices.assign(indices.data(), indices.data() + indices.shape(0));
  g.weights = rb::bind::vector_from_array(weights);
  rb::validate_graph(g);
  std::vector<uint8_t> mask(fixed.data(), fixed.data() + fixed.shape(0));
  rb::SmoothResult r;
  {
    nb::gil_scoped_release release;
    r = rb::smooth_field(g, rb::bind::vector_from_array(values), mask, mu, tol, max_iter, threads);
  }
  return nb::make_tuple(rb::bind::to_numpy(std::move(r.values)), rb::bind::to_numpy(std::move(r.trace)));
}

}  // namespace

void bind_field(nb::module_& m) {
  m.def(
      "csf_field",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, const std::string& variant, int k,
         std::vector<double> factors, double mu, double tol, int max_iter, double eta, int bins,
         int threads) {
        rb::FieldParams p;
        p.variant = rb::parse_variant(variant);
        p.k = k;
        p.factors = std::move(factors);
        p.mu = mu;
        p.tol = tol;
        p.max_iter = max_iter;
        p.eta = eta;
        p.bins = bins;
        p.threads = threads;
        rb::TriMesh mesh = rb::bind::mesh_from_arrays(V, F);
        rb::FieldResult r;
        {
          nb::gil_scoped_release release;
          r = rb::csf_field(mesh, p);
        }
        return field_to_dict(std::move(r));
      },
      "V"_a, "F"_a, "variant"_a = "paper", "k"_a = 5,
      "factors"_a = std::vector<double>{1.8, 1.4, 1.0, 0.8, 0.6}, "mu"_a = 0.5, "tol"_a = 0.005,
      "max_iter"_a = 100, "eta"_a = 1e-4, "bins"_a = 40, "threads"_a = 0,
      "Curvature smoothed field (Eqs. 1-6) of one variant; returns a dict of numpy arrays.");

  m.def(
      "vertex_normals",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, bool renormalize) {
        return rb::bind::verts_to_numpy(rb::vertex_normals(rb::bind::mesh_from_arrays(V, F), renormalize));
      },
      "V"_a, "F"_a, "renormalize"_a = true,
      "Area-weighted mean of unit face normals per vertex, (n, 3).");

  m.def(
      "curvature_eq1",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, const std::string& variant,
         int threads) {
        rb::Variant v = rb::parse_variant(variant);
        return rb::bind::to_numpy(rb::curvature_eq1(rb::bind::mesh_from_arrays(V, F), v, threads));
      },
      "V"_a, "F"_a, "variant"_a = "paper", "threads"_a = 0, "Eq. 1 per vertex (variant's form).");

  m.def(
      "mean_edge_length",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, const std::string& variant) {
        return rb::mean_edge_length(rb::bind::mesh_from_arrays(V, F), rb::parse_variant(variant));
      },
      "V"_a, "F"_a, "variant"_a = "paper", "l: mean edge length (variant's definition).");

  m.def(
      "cotan_graph",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, double eta, int threads) {
        if (!(eta >= 0)) throw rb::InvalidInput("eta must be >= 0, got " + std::to_string(eta));
        rb::WeightedGraph g = rb::cotan_graph(rb::bind::mesh_from_arrays(V, F), eta, threads);
        return nb::make_tuple(rb::bind::to_numpy(std::move(g.indptr)),
                              rb::bind::to_numpy(std::vector<int32_t>(g.indices.begin(), g.indices.end())),
                              rb::bind::to_numpy(std::move(g.weights)));
      },
      "V"_a, "F"_a, "eta"_a = 1e-4, "threads"_a = 0,
      "Eq. 3 weights as CSR (indptr, indices, weights), rows sorted by column.");

  m.def("smooth_graph", &smooth_graph<BoolIn>, "values"_a, "indptr"_a, "indices"_a, "weights"_a,
        "fixed"_a, "mu"_a = 0.5, "tol"_a = 0.005, "max_iter"_a = 100, "threads"_a = 0);
  m.def("smooth_graph", &smooth_graph<U8In>, "values"_a, "indptr"_a, "indices"_a, "weights"_a,
        "fixed"_a, "mu"_a = 0.5, "tol"_a = 0.005, "max_iter"_a = 100, "threads"_a = 0,
        "Eqs. 2 and 4 (Jacobi) on a CSR graph; returns (values, trace).");

  m.def(
      "classify",
      [](const ScalarsIn& values, int k, std::vector<double> factors, int bins,
         const std::string& variant) {
        rb::Variant v = rb::parse_variant(variant);
        return classes_to_dict(rb::classify_values(rb::bind::vector_from_array(values), k, factors, bins, v));
      },
      "values"_a, "k"_a = 5, "factors"_a = std::vector<double>{1.8, 1.4, 1.0, 0.8, 0.6},
      "bins"_a = 40, "variant"_a = "paper",
      "Histogram classes of Eqs. 5-6: base, thresholds, per-value class and factor.");
}
