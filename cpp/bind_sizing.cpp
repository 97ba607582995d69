// Python bindings for the sizing topic (thin wrappers only; logic lives in sizing.cpp).
#include <cstdint>
#include <string>

#include "bind_util.h"
#include "sizing.h"

namespace nb = nanobind;
using namespace nb::literals;

void bind_sizing(nb::module_& m) {
  m.def(
      "uniform_sizing",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F) {
        return rb::bind::to_numpy(rb::uniform_sizing(rb::bind::mesh_from_arrays(V, F)));
      },
      "V"_a, "F"_a, "Every vertex gets the mean edge length l, (n,).");
  m.def(
      "max_abs_curvature",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, int threads) {
        return rb::bind::to_numpy(rb::max_abs_curvature(rb::bind::mesh_from_arrays(V, F), threads));
      },
      "V"_a, "F"_a, "threads"_a = 0, "|H| + sqrt(max(H^2 - K, 0)) per vertex, (n,).");
  m.def(
      "dunyach_sizing",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F, double error, double hmin,
         double hmax, int smoothing, int threads) {
        rb::DunyachParams p;
        p.error = error;
        p.hmin = hmin;
        p.hmax = hmax;
        p.smoothing = smoothing;
        p.threads = threads;
        rb::TriMesh mesh = rb::bind::mesh_from_arrays(V, F);
        std::vector<double> h;
        {
          nb::gil_scoped_release release;
          h = rb::dunyach_sizing(mesh, p);
        }
        return rb::bind::to_numpy(std::move(h));
      },
      "V"_a, "F"_a, "error"_a = 0.0, "hmin"_a = 0.0, "hmax"_a = 0.0, "smoothing"_a = 1,
      "threads"_a = 0,
      "Dunyach et al. 2013 target lengths, clamped to [hmin, hmax]; <= 0 picks the defaults.");
  m.def(
      "vertex_areas",
      [](const rb::bind::VertsIn& V, const rb::bind::FacesIn& F) {
        const size_t nv = V.shape(0), nf = F.shape(0);
        if (nv > static_cast<size_t>(INT32_MAX) || nf > static_cast<size_t>(INT32_MAX / 3))
          throw rb::InvalidInput("mesh too large for 32-bit indices");
        const int32_t* f = F.data();
        for (size_t i = 0; i < 3 * nf; ++i)
          if (f[i] < 0 || static_cast<size_t>(f[i]) >= nv)
            throw rb::InvalidInput("face " + std::to_string(i / 3) + " has vertex index " +
                                   std::to_string(f[i]) + " outside [0, " + std::to_string(nv) + ")");
        return rb::bind::to_numpy(rb::vertex_areas(V.data(), static_cast<rb::Index>(nv), f,
                                                   static_cast<rb::Index>(nf)));
      },
      "V"_a, "F"_a,
      "Barycentric vertex areas, (n,): mesh.geometry.vertex_areas to the bit, without its "
      "temporaries.");
}
