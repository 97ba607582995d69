// Conversions between numpy arrays and the core's types, shared by every bind_*.cpp.
// Shapes and dtypes are validated in Python (remeshbench/_validate.py) before any call; these
// helpers only re-check what would make C++ read out of bounds.
#pragma once
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstring>
#include <vector>

#include "errors.h"
#include "geometry.h"

namespace rb::bind {

namespace nb = nanobind;

using VertsIn = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using FacesIn = nb::ndarray<const int32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using ScalarsIn = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using F64Array = nb::ndarray<nb::numpy, double>;
using I32Array = nb::ndarray<nb::numpy, int32_t>;
using I64Array = nb::ndarray<nb::numpy, int64_t>;

inline TriMesh mesh_from_arrays(const VertsIn& V, const FacesIn& F) {
  TriMesh m;
  size_t nv = V.shape(0), nf = F.shape(0);
  m.V.resize(nv);
  const double* v = V.data();
  for (size_t i = 0; i < nv; ++i) m.V[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  m.F.resize(nf);
  const int32_t* f = F.data();
  for (size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      int32_t x = f[3 * i + k];
      if (x < 0 || static_cast<size_t>(x) >= nv)
        throw InvalidInput("face " + std::to_string(i) + " has vertex index " + std::to_string(x) +
                           " outside [0, " + std::to_string(nv) + ")");
      m.F[i][k] = x;
    }
  }
  return m;
}

inline std::vector<double> vector_from_array(const ScalarsIn& a) {
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

// Moves a vector into a numpy array that owns it (no copy of the data).
template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& values, std::initializer_list<size_t> shape = {}) {
  auto* heap = new std::vector<T>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  std::vector<size_t> sh(shape);
  if (sh.empty()) sh.push_back(heap->size());
  return nb::ndarray<nb::numpy, T>(heap->data(), sh.size(), sh.data(), owner);
}
template <class T>
nb::ndarray<nb::numpy, T> to_numpy(const std::vector<T>& values) {
  return to_numpy(std::vector<T>(values));
}

inline F64Array verts_to_numpy(const std::vector<Vec3>& V) {
  std::vector<double> flat(3 * V.size());
  for (size_t i = 0; i < V.size(); ++i) {
    flat[3 * i] = V[i].x; flat[3 * i + 1] = V[i].y; flat[3 * i + 2] = V[i].z;
  }
  size_t n = V.size();
  return to_numpy(std::move(flat), {n, 3});
}
inline I32Array faces_to_numpy(const std::vector<std::array<Index, 3>>& F) {
  std::vector<int32_t> flat(3 * F.size());
  std::memcpy(flat.data(), F.data(), sizeof(int32_t) * flat.size());
  size_t n = F.size();
  return to_numpy(std::move(flat), {n, 3});
}

}  // namespace rb::bind
