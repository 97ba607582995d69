// Sizing fields other than the CSF, on the same engine, so a table can isolate what the smoothed
// field contributes:
//   uniform: every target length = mean edge length l (all factors 1);
//   dunyach: Dunyach et al. 2013, h = sqrt(6 e / kappa - 3 e^2) with kappa = max |principal
//            curvature|; for e >= 1/kappa it is continued by sqrt(3) e (its value at e = 1/kappa);
//            kappa = 0 gives hmax; clamped to [hmin, hmax].
// Both return per-vertex target lengths at scale 1, like FieldResult::target_length.
#pragma once
#include <vector>

#include "geometry.h"

namespace rb {

std::vector<double> uniform_sizing(const TriMesh& mesh);

struct DunyachParams {
  double error = 0;      // approximation error e, absolute; <= 0 means 0.001 * bbox diagonal
  double hmin = 0;       // <= 0 means 0.1 * l (l = mean edge length)
  double hmax = 0;       // <= 0 means 10 * l
  int smoothing = 1;     // passes of kappa += 0.5 (cotan mean of neighbours - kappa), weights >= 0
  int threads = 0;
};
// Throws InvalidInput on non-finite values, smoothing < 0 or hmin > hmax (after defaults).
DunyachParams resolved_dunyach_params(const TriMesh& mesh, const DunyachParams& params);
// The unclamped Dunyach length for curvature kappa and error e (+inf when kappa <= 0).
double dunyach_length(double kappa, double e);
// Per-vertex max |principal curvature| from the cotan mean curvature and the angle-deficit
// Gaussian curvature (|H| + sqrt(max(H^2 - K, 0))), mixed (Meyer) areas. Boundary vertices take
// the mean of their interior neighbours (0 if none). Throws InvalidInput on an empty mesh.
std::vector<double> max_abs_curvature(const TriMesh& mesh, int threads);
std::vector<double> dunyach_sizing(const TriMesh& mesh, const DunyachParams& params);

// One third of the incident faces' areas per vertex, on raw (nv, 3) / (nf, 3) arrays (indices
// in range: the caller checks): the arithmetic of remeshbench.mesh.geometry.vertex_areas
// operation for operation -- u = p1 - p0, w = p2 - p0, the cross product's components, 0.5 *
// sqrt((c0^2 + c1^2) + c2^2), area / 3 added to the three corners in face order, as
// numpy.bincount does -- so the result is the same to the bit, without numpy's ~10 temporary
// (nf, 3) / (nf,) arrays (~300 MB at 1M vertices). The output guard's density estimate.
std::vector<double> vertex_areas(const double* V, Index nv, const Index* F, Index nf);

}  // namespace rb
