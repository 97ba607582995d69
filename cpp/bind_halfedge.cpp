// Python bindings for the halfedge topic (thin wrappers only; logic lives in halfedge.cpp).
// The operations are exposed for property tests; each checks its index and its is_*_ok()
// precondition first, so a Python caller can never corrupt the connectivity.
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <string>

#include "bind_util.h"
#include "halfedge.h"

namespace nb = nanobind;
using namespace rb::bind;
using rb::HalfedgeMesh;
using rb::Index;

namespace {

void check_edge(const HalfedgeMesh& m, Index e) {
  if (e < 0 || e >= m.edges_capacity() || m.is_deleted_edge(e))
    throw rb::InvalidInput("edge " + std::to_string(e) + " is not a live edge");
}
void check_halfedge(const HalfedgeMesh& m, Index h) {
  if (h < 0) throw rb::InvalidInput("halfedge " + std::to_string(h) + " is not a live halfedge");
  check_edge(m, HalfedgeMesh::edge(h));
}
rb::Vec3 point(const std::tuple<double, double, double>& p) {
  return {std::get<0>(p), std::get<1>(p), std::get<2>(p)};
}

}  // namespace

void bind_halfedge(nb::module_& m) {
  m.def("check_manifold", [](const VertsIn& V, const FacesIn& F) { rb::check_manifold(mesh_from_arrays(V, F)); },
        nb::arg("vertices"), nb::arg("faces"),
        "Raises TopologyError (non-manifold edge / vertex, inconsistent orientation) or "
        "InvalidInputError (index out of range, repeated index) for a bad face list.");

  nb::class_<HalfedgeMesh>(m, "HalfedgeMesh")
      .def("__init__", [](HalfedgeMesh* self, const VertsIn& V, const FacesIn& F) {
            new (self) HalfedgeMesh(mesh_from_arrays(V, F));
          }, nb::arg("vertices"), nb::arg("faces"))
      .def("n_vertices", &HalfedgeMesh::n_vertices)
      .def("n_faces", &HalfedgeMesh::n_faces)
      .def("n_edges", &HalfedgeMesh::n_edges)
      .def("edges_capacity", &HalfedgeMesh::edges_capacity)
      .def("is_deleted_edge", [](const HalfedgeMesh& s, Index e) {
            if (e < 0 || e >= s.edges_capacity()) throw rb::InvalidInput("edge index out of range");
            return s.is_deleted_edge(e);
          })
      .def("is_boundary_edge", [](const HalfedgeMesh& s, Index e) { check_edge(s, e); return s.is_boundary_edge(e); })
      .def("edge_vertices", [](const HalfedgeMesh& s, Index e) {
            check_edge(s, e);
            return std::make_tuple(s.from_vertex(2 * e), s.to_vertex(2 * e));
          }, "(from, to) of halfedge 2e")
      .def("split_edge", [](HalfedgeMesh& s, Index e, std::tuple<double, double, double> p) {
            check_edge(s, e);
            return s.split(e, point(p));
          }, nb::arg("e"), nb::arg("p"), "Splits edge e at p; returns the new vertex.")
      .def("collapse_ok", [](const HalfedgeMesh& s, Index h) { check_halfedge(s, h); return s.is_collapse_ok(h); })
      .def("collapse", [](HalfedgeMesh& s, Index h, std::tuple<double, double, double> p) {
            check_halfedge(s, h);
            if (!s.is_collapse_ok(h)) throw rb::TopologyError("collapse of halfedge " + std::to_string(h) + " is not allowed");
            s.collapse(h, point(p));
          }, nb::arg("h"), nb::arg("p"), "Removes from_vertex(h); to_vertex(h) moves to p.")
      .def("flip_ok", [](const HalfedgeMesh& s, Index e) { check_edge(s, e); return s.is_flip_ok(e); })
      .def("flip", [](HalfedgeMesh& s, Index e) {
            check_edge(s, e);
            if (!s.is_flip_ok(e)) throw rb::TopologyError("flip of edge " + std::to_string(e) + " is not allowed");
            s.flip(e);
          })
      .def("garbage_collection", [](HalfedgeMesh& s) { s.garbage_collection(); })
      .def("reorder", &HalfedgeMesh::reorder, nb::arg("order"),
          "Renumbers the mesh: vertex k becomes old vertex order[k]; edges and faces follow "
          "(HalfedgeMesh::reorder).")
      .def("positions", [](const HalfedgeMesh& s) { return verts_to_numpy(s.positions()); },
           "(n, 3) float64 per vertex index, deleted ones included")
      .def("is_valid", &HalfedgeMesh::check_consistency,
           "List of consistency problems (empty when the connectivity is valid).")
      .def("to_arrays", [](const HalfedgeMesh& s) {
            rb::TriMesh t = s.to_trimesh();
            return nb::make_tuple(verts_to_numpy(t.V), faces_to_numpy(t.F));
          }, "(V (n, 3) float64, F (m, 3) int32), compacted");
}
