// The curvature smoothed field (paper Sec. 3 and Sec. 4.2 steps 1-3) in two variants:
//   Variant::Paper       what the paper states (Eq. 1 max, cotan weights with eta, Eq. 4 with two
//                        fixed vertices per component, quantile classes of Eqs. 5-6);
//   Variant::AuthorsCode what the authors' released code does (mean curvature per face, tan-based
//                        weights, 3+3 passes, rank thresholds). See docs/csf-method.md.
//
// Preconditions: a cleaned, manifold triangle mesh (no degenerate faces), >= 1 face.
// Throws InvalidInput on parameter errors (even k, factors.size() != k, mu outside (0,1)).
#pragma once
#include <string>
#include <vector>

#include "geometry.h"

namespace rb {

enum class Variant { Paper, AuthorsCode };

struct FieldParams {
  Variant variant = Variant::Paper;
  int k = 5;                                            // number of classes (odd)
  std::vector<double> factors{1.8, 1.4, 1.0, 0.8, 0.6};  // m_1..m_k, low to high curvature
  double mu = 0.5;                                      // Eq. 4 update weight
  double tol = 0.005;                                   // stop when mean |ds| < tol
  int max_iter = 100;                                   // smoothing iteration cap
  double eta = 1e-4;                                    // Eq. 3 replacement for non-positive weights
  int bins = 40;                                        // histogram bins for the base value
  int threads = 0;                                      // 0 = all cores; results do not depend on it
};

struct FieldResult {
  std::vector<double> raw;            // Eq. 1 per vertex (variant's curvature)
  std::vector<double> smoothed;       // CSF per vertex
  std::vector<double> intermediate;   // authors-code: after the first 3 passes; paper: empty
  std::vector<double> trace;          // mean |ds| per smoothing iteration (Figure 15)
  std::vector<double> thresholds;     // k-1 class boundaries on the smoothed values, ascending
  std::vector<int64_t> class_counts;  // vertices per class (k entries, low to high curvature)
  std::vector<int> vertex_class;      // class 0..k-1 per vertex
  std::vector<double> factor;         // m per vertex
  std::vector<double> target_length;  // m * l per vertex (scale 1)
  std::vector<int64_t> histogram;     // the `bins` bin counts used for the base value
  std::vector<Index> fixed_vertices;  // paper: v_max, v_min per component
  double mean_edge = 0;               // l (variant's definition)
  double base_value = 0;              // centre of the fullest bin
  int base_bin = 0;
  int64_t base_rank = 0;              // authors-code: rank of the base in the sorted values
  int iterations = 0;                 // smoothing iterations run
  bool converged = false;             // trace fell below tol (paper variant)
};

FieldResult csf_field(const TriMesh& mesh, const FieldParams& params);

// Building blocks, exposed for tests and for the other sizings.
std::vector<Vec3> vertex_normals(const TriMesh& mesh, bool renormalize);
std::vector<double> curvature_eq1(const TriMesh& mesh, Variant variant, int threads);
double mean_edge_length(const TriMesh& mesh, Variant variant);

}  // namespace rb
