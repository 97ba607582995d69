// The curvature smoothed field (paper Sec. 3 and Sec. 4.2 steps 1-3) in two variants:
//   Variant::Paper       what the paper states (Eq. 1 max, cotan weights with eta, Eq. 4 with two
//                        fixed vertices per component, quantile classes of Eqs. 5-6);
//   Variant::AuthorsCode what the authors' released code does (mean curvature per face, tan-based
//                        weights, 3+3 passes, rank thresholds). See docs/csf-method.md and
//                        docs/csf-field.md (every detail found by matching the authors' dumps).
//
// Preconditions: a cleaned triangle mesh (no degenerate faces), >= 1 vertex and >= 1 face.
// Throws InvalidInput on parameter errors (even k, factors.size() != k, mu outside (0,1), tol <= 0,
// max_iter < 1, eta < 0, bins < 1, non-positive factors), on an empty mesh and on non-finite
// coordinates. Results are bit-identical for any `threads`.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "geometry.h"

namespace rb {

enum class Variant { Paper, AuthorsCode };

// "paper" / "authors-code"; anything else throws InvalidInput naming the accepted values. The one
// spelling of a variant for every binding (field, sub-remeshing, remesher).
Variant parse_variant(const std::string& name);
const char* variant_name(Variant variant);  // the inverse of parse_variant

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
// Throws InvalidInput with a message naming the bad parameter.
void validate_field_params(const FieldParams& params);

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
  int64_t base_rank = 0;              // number of values strictly below the base value
  int iterations = 0;                 // smoothing iterations run
  bool converged = false;             // last trace entry < tol
};

FieldResult csf_field(const TriMesh& mesh, const FieldParams& params);

// ---- Building blocks, exposed for tests and for the other sizings. ----

// Area-weighted mean of the unit face normals at each vertex; unit length when `renormalize`.
// Zero-area faces get weight 0; a vertex with no area around it gets the zero vector.
std::vector<Vec3> vertex_normals(const TriMesh& mesh, bool renormalize, int threads = 0);
// Eq. 1 per vertex. Paper: max over 1-ring neighbours of arccos(N_i . N_j) with unit normals.
// AuthorsCode: coordinates rounded to float first, mean per incident face with non-renormalised
// normals. A vertex without neighbours gets 0.
std::vector<double> curvature_eq1(const TriMesh& mesh, Variant variant, int threads);
// Paper: mean over unique edges. AuthorsCode: mean over faces of the face's mean edge length
// (on float-rounded coordinates).
double mean_edge_length(const TriMesh& mesh, Variant variant);
// The authors' code stores coordinates as float: a copy with every coordinate rounded to float.
TriMesh single_precision_copy(const TriMesh& mesh);

// A symmetric weighted graph in CSR form (row i: neighbours indices[indptr[i]..indptr[i+1]),
// sorted ascending, no self loops, no duplicates).
struct WeightedGraph {
  std::vector<int64_t> indptr{0};
  std::vector<Index> indices;
  std::vector<double> weights;
  Index n() const { return static_cast<Index>(indptr.size()) - 1; }
};
// Edge graph of the mesh. corner_weights (3 per face, or empty for all zero): the weight of
// corner c of face f is added to the edge opposite that corner, in both directions, summed in
// face order. Throws InvalidInput if corner_weights has the wrong size.
WeightedGraph edge_graph(const TriMesh& mesh, const std::vector<double>& corner_weights, int threads);
// Eq. 3: w_ij = (cot a + cot b)/2 (boundary edge: cot a / 2) when > 0, else eta.
WeightedGraph cotan_graph(const TriMesh& mesh, double eta, int threads);
// Checks the CSR arrays (sizes, monotone indptr, indices in range, finite weights >= 0).
void validate_graph(const WeightedGraph& g);

struct SmoothResult {
  std::vector<double> values;
  std::vector<double> trace;  // mean |ds_i| over non-fixed vertices, one entry per iteration
  int iterations = 0;
  bool converged = false;     // trace.back() < tol
};
// Eqs. 2 and 4 with Jacobi updates: ds_i = sum_j (w_ij / w_i) s_j - s_i, s_i += (1 - mu) ds_i for
// every vertex with fixed[i] == 0 (a vertex with w_i == 0 has ds_i = 0). Stops after the first
// iteration whose mean |ds| is < tol, or after max_iter. fixed: empty (none fixed) or n entries.
// Throws InvalidInput on size mismatches, mu outside (0,1), max_iter < 1, tol < 0.
SmoothResult smooth_field(const WeightedGraph& g, std::vector<double> values,
                          const std::vector<uint8_t>& fixed, double mu, double tol, int max_iter,
                          int threads);
// Paper: per connected component, v_max = largest s, v_min = smallest s among the component's
// vertices outside v_max's closed 1-ring (ties: lowest index). Components in order of their lowest
// vertex; a component whose vertices all lie in v_max's 1-ring contributes v_max only.
std::vector<Index> fixed_pair_per_component(const WeightedGraph& g, const std::vector<double>& s);

struct Classification {
  std::vector<double> thresholds;     // k-1 ascending
  std::vector<int64_t> class_counts;  // k
  std::vector<int> vertex_class;      // per value
  std::vector<double> factor;         // factors[vertex_class]
  std::vector<int64_t> histogram;     // bins
  double base_value = 0;
  int base_bin = 0;
  int64_t base_rank = 0;
};
// Eqs. 5-6 (see csf_field.cpp for the rank rules of each variant). Throws InvalidInput on empty
// or non-finite values, even k, factors.size() != k, bins < 1.
Classification classify_values(const std::vector<double>& values, int k,
                               const std::vector<double>& factors, int bins, Variant variant);

}  // namespace rb
