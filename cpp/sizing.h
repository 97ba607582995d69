// Sizing fields other than the CSF, on the same engine, so a table can isolate what the smoothed
// field contributes:
//   uniform: every target length = mean edge length l (all factors 1);
//   dunyach: Dunyach et al. 2013, h = sqrt(6 e / kappa - 3 e^2) with kappa = max |principal
//            curvature| (3 e^2 >= 6 e / kappa gives h = sqrt(3) e), clamped to [hmin, hmax].
// Both return per-vertex target lengths at scale 1, like FieldResult::target_length.
#pragma once
#include <vector>

#include "geometry.h"

namespace rb {

std::vector<double> uniform_sizing(const TriMesh& mesh);

struct DunyachParams {
  double error = 0;      // approximation error e, absolute; <= 0 means 0.001 * bbox diagonal
  double hmin = 0;       // <= 0 means 0.1 * l... see implementation docs
  double hmax = 0;       // <= 0 means 10 * l
  int smoothing = 1;     // passes of 1-ring averaging of kappa (PMP does a little smoothing)
  int threads = 0;
};
// Per-vertex max |principal curvature| from the cotan mean curvature and the angle-deficit
// Gaussian curvature (|H| + sqrt(max(H^2 - K, 0))).
std::vector<double> max_abs_curvature(const TriMesh& mesh, int threads);
std::vector<double> dunyach_sizing(const TriMesh& mesh, const DunyachParams& params);

}  // namespace rb
