// Python bindings for the aabb topic (thin wrappers only; logic lives in aabb.cpp).
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include <optional>

#include "aabb.h"
#include "bind_util.h"

namespace nb = nanobind;
using namespace rb::bind;

namespace {

std::vector<rb::Vec3> points_from_array(const VertsIn& P) {
  std::vector<rb::Vec3> out(P.shape(0));
  const double* p = P.data();
  for (size_t i = 0; i < out.size(); ++i) out[i] = rb::Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return out;
}

using IndicesIn = nb::ndarray<const int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

nb::tuple closest_points(const VertsIn& V, const FacesIn& F, const VertsIn& P, int threads,
                         std::optional<IndicesIn> hints, double max_refs_per_face) {
  rb::TriMesh mesh = mesh_from_arrays(V, F);
  std::vector<rb::Vec3> queries = points_from_array(P);
  std::vector<rb::Index> hint_faces;
  if (hints) hint_faces.assign(hints->data(), hints->data() + hints->shape(0));
  std::vector<rb::ClosestHit> hits;
  {
    nb::gil_scoped_release release;
    rb::AABBTree tree(mesh.V, mesh.F, max_refs_per_face);
    hits = rb::closest_points(tree, queries, threads, hint_faces);
  }
  size_t k = hits.size();
  std::vector<double> pts(3 * k), bary(3 * k), d2(k);
  std::vector<int32_t> faces(k);
  for (size_t i = 0; i < k; ++i) {
    for (int c = 0; c < 3; ++c) {
      pts[3 * i + c] = hits[i].point[c];
      bary[3 * i + c] = hits[i].bary[c];
    }
    faces[i] = hits[i].face;
    d2[i] = hits[i].sqdist;
  }
  return nb::make_tuple(to_numpy(std::move(pts), {k, 3}), to_numpy(std::move(faces)),
                        to_numpy(std::move(bary), {k, 3}), to_numpy(std::move(d2)));
}

int aabb_references(const VertsIn& V, const FacesIn& F, double max_refs_per_face) {
  rb::TriMesh mesh = mesh_from_arrays(V, F);
  nb::gil_scoped_release release;
  return rb::AABBTree(mesh.V, mesh.F, max_refs_per_face).references();
}

I32Array nearest_vertices(const VertsIn& V, const VertsIn& P, int threads) {
  std::vector<rb::Vec3> pts = points_from_array(V), queries = points_from_array(P);
  std::vector<rb::Index> idx;
  {
    nb::gil_scoped_release release;
    rb::PointKdTree tree(pts);
    idx = rb::nearest_points(tree, queries, threads);
  }
  return to_numpy(std::move(idx));
}

I32Array sides_near(const VertsIn& V, const FacesIn& F, const VertsIn& P, const VertsIn& N,
                    const ScalarsIn& bound_sqdist, double cos_min, const VertsIn& face_normals) {
  rb::TriMesh mesh = mesh_from_arrays(V, F);
  std::vector<rb::Vec3> queries = points_from_array(P), normals = points_from_array(N),
                        face_normal = points_from_array(face_normals);
  std::vector<double> bounds(bound_sqdist.data(), bound_sqdist.data() + bound_sqdist.shape(0));
  std::vector<int> sides;
  {
    nb::gil_scoped_release release;
    rb::AABBTree tree(mesh.V, mesh.F);
    sides = rb::sides_near(tree, queries, normals, bounds, cos_min, face_normal);
  }
  return to_numpy(std::vector<int32_t>(sides.begin(), sides.end()));
}

}  // namespace

void bind_aabb(nb::module_& m) {
  m.def("closest_points", &closest_points, nb::arg("V"), nb::arg("F"), nb::arg("P"),
        nb::arg("threads") = 0, nb::arg("hints") = nb::none(),
        nb::arg("max_refs_per_face") = rb::AABBTree::kDefaultMaxRefsPerFace,
        "Closest points on the triangles (V, F) to the query points P (k, 3).\n"
        "Returns (points (k, 3), faces (k,) int32, bary (k, 3), sqdist (k,)); ties resolve to the\n"
        "lowest face index. hints (k,) int32 optionally seeds each query with a nearby face (same\n"
        "result, faster). max_refs_per_face bounds the tree's split clipping of long triangles\n"
        "(1: off; the result does not depend on it). Raises InvalidInputError on an empty F or\n"
        "non-finite input.");
  m.def("sides_near", &sides_near, nb::arg("V"), nb::arg("F"), nb::arg("P"), nb::arg("N"),
        nb::arg("bound_sqdist"), nb::arg("cos_min"), nb::arg("face_normals"),
        "For each query point P[i] (k, 3) with test normal N[i] (k, 3): +1 when every triangle of\n"
        "(V, F) that may lie within sqrt(bound_sqdist[i]) of P[i] has dot(N[i], face_normals[f]) >\n"
        "cos_min, -1 when none has, 0 when both kinds may be there (the remesher's crease test;\n"
        "face_normals (m, 3) unit normals). Returns (k,) int32. Raises InvalidInputError on\n"
        "non-finite input or sizes that do not match.");
  m.def("aabb_references", &aabb_references, nb::arg("V"), nb::arg("F"),
        nb::arg("max_refs_per_face") = rb::AABBTree::kDefaultMaxRefsPerFace,
        "Number of leaf entries of the closest-point tree over (V, F) (>= the face count; more\n"
        "when long triangles are split across leaves).");
  m.def("nearest_vertices", &nearest_vertices, nb::arg("V"), nb::arg("P"), nb::arg("threads") = 0,
        "Index (k,) int32 of the nearest point of V to each query point (ties: lowest index).");
}
