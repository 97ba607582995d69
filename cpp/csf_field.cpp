// The curvature smoothed field, paper Sec. 3 (Eqs. 1-4) and Sec. 4.2 steps 1-3 (Eqs. 5-6), in the
// variants `paper` and `authors-code`. docs/csf-field.md lists every choice made here and every
// detail of the authors' code that was found by matching its per-vertex dumps on hand.obj.
#include "csf_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "errors.h"
#include "parallel.h"

namespace rb {

namespace {

void check_mesh(const TriMesh& mesh) {
  if (mesh.nv() == 0) throw InvalidInput("csf_field: the mesh has no vertices");
  if (mesh.nf() == 0) throw InvalidInput("csf_field: the mesh has no faces");
  for (Index i = 0; i < mesh.nv(); ++i) {
    const Vec3& p = mesh.V[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InvalidInput("csf_field: vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (Index f = 0; f < mesh.nf(); ++f)
    for (int c = 0; c < 3; ++c)
      if (mesh.F[f][c] < 0 || mesh.F[f][c] >= mesh.nv())
        throw InvalidInput("csf_field: face " + std::to_string(f) + " has vertex index " +
                           std::to_string(mesh.F[f][c]) + " outside [0, " +
                           std::to_string(mesh.nv()) + ")");
}

// Faces around each vertex, in face order (CSR by counting sort).
struct VertexFaces {
  std::vector<int64_t> indptr;
  std::vector<Index> faces;
  std::vector<int8_t> corner;  // which corner of the face the vertex is
  explicit VertexFaces(const TriMesh& m) : indptr(m.nv() + 1, 0) {
    for (const auto& f : m.F)
      for (int c = 0; c < 3; ++c) ++indptr[f[c] + 1];
    for (Index i = 0; i < m.nv(); ++i) indptr[i + 1] += indptr[i];
    faces.resize(indptr.back());
    corner.resize(indptr.back());
    std::vector<int64_t> pos(indptr.begin(), indptr.end() - 1);
    for (Index fi = 0; fi < m.nf(); ++fi)
      for (int c = 0; c < 3; ++c) {
        int64_t p = pos[m.F[fi][c]]++;
        faces[p] = fi;
        corner[p] = static_cast<int8_t>(c);
      }
  }
};

// Neumaier's compensated sum: the mean edge length of a 1M-edge mesh stays exact to ~1 ulp.
struct CompensatedSum {
  double sum = 0, c = 0;
  void add(double x) {
    double t = sum + x;
    c += std::fabs(sum) >= std::fabs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + c; }
};

double safe_acos(double d) { return std::acos(std::clamp(d, -1.0, 1.0)); }

// The authors' smoothing weight of the angle at corner a of (a, b, c): 1 / clamp(tan, 0.1, 10).
// An obtuse angle has a negative tangent, which the clamp turns into 0.1, hence weight 10.
double authors_corner_weight(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 u = b - a, v = c - a;
  double s = norm(cross(u, v)), d = dot(u, v);
  double t = d != 0 ? s / d : std::numeric_limits<double>::infinity();
  return 1.0 / std::clamp(t, 0.1, 10.0);
}

// Replaces each weight of g by fn(i, j, w) (row-local, parallel).
template <class Fn>
void map_weights(WeightedGraph& g, int threads, Fn&& fn) {
  parallel_for(0, g.n(), threads, [&](int64_t i) {
    for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p)
      g.weights[p] = fn(static_cast<Index>(i), g.indices[p], g.weights[p]);
  });
}

// Divides every row by its weight sum (rows summing to 0 are left as they are).
void normalize_rows(WeightedGraph& g, int threads) {
  parallel_for(0, g.n(), threads, [&](int64_t i) {
    double sum = 0;
    for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p) sum += g.weights[p];
    if (sum > 0)
      for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p) g.weights[p] /= sum;
  });
}

// Eq. 1 as the paper states it, over the neighbours of a graph with the mesh's edges.
std::vector<double> max_normal_angle(const TriMesh& mesh, const WeightedGraph& g, int threads) {
  std::vector<Vec3> N = vertex_normals(mesh, true, threads);
  std::vector<double> s(mesh.nv(), 0.0);
  // The largest angle is the acos of the smallest cosine (acos decreases): one acos per vertex
  // instead of one per neighbour (6 per vertex), the same values.
  parallel_for(0, mesh.nv(), threads, [&](int64_t i) {
    double least = 1.0;
    for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p)
      least = std::min(least, dot(N[i], N[g.indices[p]]));
    s[i] = safe_acos(least);
  });
  return s;
}

// Mean length over the unique edges of a graph with the mesh's edges (row order, compensated).
double mean_graph_edge(const TriMesh& mesh, const WeightedGraph& g) {
  CompensatedSum sum;
  int64_t count = 0;
  for (Index i = 0; i < g.n(); ++i)
    for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p)
      if (g.indices[p] > i) {
        sum.add(distance(mesh.V[i], mesh.V[g.indices[p]]));
        ++count;
      }
  return count > 0 ? sum.value() / count : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Histogram classes (Eqs. 5-6).
class HistogramClassifier {
 public:
  HistogramClassifier(const std::vector<double>& s, int k, const std::vector<double>& factors,
                      int bins, Variant variant)
      : s_(s), k_(k), factors_(factors), bins_(bins), variant_(variant) {}

  Classification run() {
    build_histogram();
    pick_base();
    select_ranks(boundary_ranks());
    if (variant_ == Variant::Paper)
      assign_by_rank();
    else
      assign_by_value();
    out_.factor.resize(s_.size());
    for (size_t i = 0; i < s_.size(); ++i) out_.factor[i] = factors_[out_.vertex_class[i]];
    return std::move(out_);
  }

 private:
  // Rank order: by value, ties by vertex index ((value, index) pairs: the values are finite, so
  // the order is total). Only the k - 1 boundary ranks are read, so the pairs there are selected
  // (nth_element, rank after rank on what lies above the last) instead of sorting all of them:
  // the sort was ~0.1 s of the field's ~0.65 s at 1M vertices, on the pre-loop's critical path.
  // key_[c]: the pair at ranks[c]; index -1 for a rank past the end (no vertex is that far).
  void select_ranks(const std::vector<int64_t>& ranks) {
    const int64_t n = static_cast<int64_t>(s_.size());
    std::vector<std::pair<double, Index>> keyed(n);
    for (int64_t i = 0; i < n; ++i) keyed[i] = {s_[i], static_cast<Index>(i)};
    key_.assign(ranks.size(), {0.0, -1});
    int64_t from = 0;  // [0, from) holds the pairs below the last rank selected, in no order
    for (size_t c = 0; c < ranks.size(); ++c) {
      const int64_t r = ranks[c];
      if (r >= n) continue;
      if (r >= from) {
        std::nth_element(keyed.begin() + from, keyed.begin() + r, keyed.end());
        from = r + 1;
      }
      key_[c] = keyed[r];
    }
  }

  // `bins` equal-width bins on [min, max], closed at both ends (the max lands in the last bin).
  void build_histogram() {
    const auto [lo, hi] = std::minmax_element(s_.begin(), s_.end());
    lo_ = *lo;
    hi_ = *hi;
    width_ = (hi_ - lo_) / bins_;
    out_.histogram.assign(bins_, 0);
    for (double v : s_) ++out_.histogram[bin_of(v)];
  }
  int bin_of(double v) const {
    if (!(width_ > 0)) return 0;
    int b = static_cast<int>((v - lo_) / width_);
    return std::clamp(b, 0, bins_ - 1);
  }

  // Fullest bin. Paper: among tied bins the middle one (lower middle for an even tie count).
  // Authors' code: the first (assumed; no tie occurs in the reference data).
  void pick_base() {
    int64_t best = *std::max_element(out_.histogram.begin(), out_.histogram.end());
    std::vector<int> tied;
    for (int b = 0; b < bins_; ++b)
      if (out_.histogram[b] == best) tied.push_back(b);
    out_.base_bin = variant_ == Variant::Paper ? tied[(tied.size() - 1) / 2] : tied.front();
    out_.base_value = lo_ + (out_.base_bin + 0.5) * width_;
    // the rank of the first value >= the base value: the count of values below it
    out_.base_rank = std::count_if(s_.begin(), s_.end(), [&](double v) { return v < out_.base_value; });
  }

  // k-1 ascending ranks where classes 1..k-1 start.
  std::vector<int64_t> boundary_ranks() const {
    const int64_t n = static_cast<int64_t>(s_.size()), h = (k_ - 1) / 2, idx = out_.base_rank;
    std::vector<int64_t> r;
    if (variant_ == Variant::Paper) {
      // T_l values below the base, T_r above; each outer class takes 2T/k of its side, the middle
      // class the rest (T_l/k + the values equal to the base + T_r/k). Cumulative floors.
      int64_t tl = idx;
      int64_t tr = std::count_if(s_.begin(), s_.end(), [&](double v) { return v > out_.base_value; });
      for (int64_t g = 1; g <= h; ++g) r.push_back(g * 2 * tl / k_);
      for (int64_t g = h; g >= 1; --g) r.push_back(n - g * 2 * tr / k_);
    } else {
      // The authors' integer arithmetic (k = 5: idx/5*2, idx/5*4, idx+(n-idx)/5, idx+(n-idx)/5*3).
      for (int64_t g = 1; g <= h; ++g) r.push_back(idx / k_ * 2 * g);
      for (int64_t g = 1; g <= h; ++g) r.push_back(idx + (n - idx) / k_ * (2 * g - 1));
    }
    return r;
  }

  // Is there a vertex at ranks[c]? The value there (the largest when past the end).
  bool at_a_vertex(size_t c) const { return key_[c].second >= 0; }
  double value_at_rank(size_t c) const { return at_a_vertex(c) ? key_[c].first : hi_; }

  // Paper: classes are rank intervals, so the counts are exactly the quantiles; equal values
  // that straddle a boundary are split by vertex index. thresholds = first value of each class.
  // A vertex's rank is at or past the boundary rank c exactly when its pair is not below key_[c].
  void assign_by_rank() {
    const int64_t n = static_cast<int64_t>(s_.size());
    out_.vertex_class.assign(n, 0);
    out_.class_counts.assign(k_, 0);
    for (int64_t v = 0; v < n; ++v) {
      const std::pair<double, Index> key{s_[v], static_cast<Index>(v)};
      int c = 0;
      while (c < k_ - 1 && at_a_vertex(c) && !(key < key_[c])) ++c;
      out_.vertex_class[v] = c;
      ++out_.class_counts[c];
    }
    for (size_t c = 0; c < key_.size(); ++c) out_.thresholds.push_back(value_at_rank(c));
  }

  // Authors' code: thresholds are the values at the ranks; a vertex's class is the number of
  // thresholds <= its value.
  void assign_by_value() {
    for (size_t c = 0; c < key_.size(); ++c) out_.thresholds.push_back(value_at_rank(c));
    out_.vertex_class.resize(s_.size());
    out_.class_counts.assign(k_, 0);
    for (size_t i = 0; i < s_.size(); ++i) {
      int c = static_cast<int>(std::upper_bound(out_.thresholds.begin(), out_.thresholds.end(),
                                                s_[i]) -
                               out_.thresholds.begin());
      out_.vertex_class[i] = c;
      ++out_.class_counts[c];
    }
  }

  const std::vector<double>& s_;
  int k_;
  const std::vector<double>& factors_;
  int bins_;
  Variant variant_;
  std::vector<std::pair<double, Index>> key_;  // select_ranks
  double lo_ = 0, hi_ = 0, width_ = 0;
  Classification out_;
};

void validate_classes(int k, const std::vector<double>& factors, int bins) {
  if (k < 1 || k % 2 == 0)
    throw InvalidInput("k must be a positive odd number of classes, got " + std::to_string(k));
  if (static_cast<int>(factors.size()) != k)
    throw InvalidInput("factors must have k = " + std::to_string(k) + " entries, got " +
                       std::to_string(factors.size()));
  for (size_t i = 0; i < factors.size(); ++i)
    if (!(factors[i] > 0) || !std::isfinite(factors[i]))
      throw InvalidInput("factors[" + std::to_string(i) + "] must be a positive finite number");
  if (bins < 1 || bins > 10000000)
    throw InvalidInput("bins must lie in [1, 10^7], got " + std::to_string(bins));
}

// ---------------------------------------------------------------------------------------------
// The whole field, one variant per method; the main loop reads like the paper.
class CsfFieldBuilder {
 public:
  CsfFieldBuilder(const TriMesh& mesh, const FieldParams& p) : mesh_(mesh), p_(p) {}

  FieldResult run() {
    if (p_.variant == Variant::Paper)
      run_paper();
    else
      run_authors();
    Classification c =
        classify_values(out_.smoothed, p_.k, p_.factors, p_.bins, p_.variant);
    out_.thresholds = std::move(c.thresholds);
    out_.class_counts = std::move(c.class_counts);
    out_.vertex_class = std::move(c.vertex_class);
    out_.factor = std::move(c.factor);
    out_.histogram = std::move(c.histogram);
    out_.base_value = c.base_value;
    out_.base_bin = c.base_bin;
    out_.base_rank = c.base_rank;
    out_.target_length.resize(out_.factor.size());
    for (size_t i = 0; i < out_.factor.size(); ++i)
      out_.target_length[i] = out_.factor[i] * out_.mean_edge;
    return std::move(out_);
  }

 private:
  // Eq. 1 max, Eq. 3 cotan weights, Eq. 4 Jacobi with v_max / v_min fixed per component.
  void run_paper() {
    WeightedGraph w = cotan_graph(mesh_, p_.eta, p_.threads);  // also the 1-ring topology
    out_.raw = max_normal_angle(mesh_, w, p_.threads);
    out_.fixed_vertices = fixed_pair_per_component(w, out_.raw);
    std::vector<uint8_t> fixed(mesh_.nv(), 0);
    for (Index v : out_.fixed_vertices) fixed[v] = 1;
    SmoothResult sm = smooth_field(w, out_.raw, fixed, p_.mu, p_.tol, p_.max_iter, p_.threads);
    out_.smoothed = std::move(sm.values);
    out_.trace = std::move(sm.trace);
    out_.iterations = sm.iterations;
    out_.converged = sm.converged;
    out_.mean_edge = mean_graph_edge(mesh_, w);
  }

  // Mean-per-face curvature; 3 in-place passes with tan weights / edge length; 3 Jacobi passes
  // with edge-length weights; all on float-rounded coordinates.
  void run_authors() {
    TriMesh m = single_precision_copy(mesh_);
    out_.raw = curvature_eq1(m, Variant::AuthorsCode, p_.threads);
    std::vector<double> cw(3 * static_cast<size_t>(m.nf()));
    parallel_for(0, m.nf(), p_.threads, [&](int64_t f) {
      for (int c = 0; c < 3; ++c)
        cw[3 * f + c] = authors_corner_weight(m.V[m.F[f][c]], m.V[m.F[f][(c + 1) % 3]],
                                              m.V[m.F[f][(c + 2) % 3]]);
    });
    WeightedGraph tan_w = edge_graph(m, cw, p_.threads);
    WeightedGraph len_w = tan_w;  // same edges, weights replaced below
    map_weights(tan_w, p_.threads,
                [&](Index i, Index j, double w) { return w / distance(m.V[i], m.V[j]); });
    normalize_rows(tan_w, p_.threads);
    map_weights(len_w, p_.threads,
                [&](Index i, Index j, double) { return distance(m.V[i], m.V[j]); });
    normalize_rows(len_w, p_.threads);

    std::vector<double> s = out_.raw;
    for (int pass = 0; pass < 3; ++pass) in_place_pass(tan_w, s);
    out_.intermediate = s;
    for (int pass = 0; pass < 3; ++pass) jacobi_average_pass(len_w, s);
    out_.smoothed = std::move(s);
    out_.iterations = 6;
    out_.converged = !out_.trace.empty() && out_.trace.back() < p_.tol;
    out_.mean_edge = mean_edge_length(mesh_, Variant::AuthorsCode);
  }

  // s_i <- 0.5 s_i + 0.5 sum_j w_ij s_j, vertices in index order, each reading the values already
  // updated in this pass (Gauss-Seidel; inherently serial).
  void in_place_pass(const WeightedGraph& g, std::vector<double>& s) {
    double sum_abs = 0;
    for (Index i = 0; i < g.n(); ++i) {
      if (g.indptr[i] == g.indptr[i + 1]) continue;  // no neighbours: nothing to average
      double avg = 0;
      for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p) avg += g.weights[p] * s[g.indices[p]];
      double next = 0.5 * s[i] + 0.5 * avg;
      sum_abs += std::fabs(next - s[i]);
      s[i] = next;
    }
    out_.trace.push_back(sum_abs / g.n());
  }

  // s_i <- sum_j w_ij s_j (no self term), Jacobi.
  void jacobi_average_pass(const WeightedGraph& g, std::vector<double>& s) {
    std::vector<double> next(s.size());
    parallel_for(0, g.n(), p_.threads, [&](int64_t i) {
      if (g.indptr[i] == g.indptr[i + 1]) {
        next[i] = s[i];
        return;
      }
      double avg = 0;
      for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p) avg += g.weights[p] * s[g.indices[p]];
      next[i] = avg;
    });
    double sum_abs = 0;
    for (size_t i = 0; i < s.size(); ++i) sum_abs += std::fabs(next[i] - s[i]);
    out_.trace.push_back(sum_abs / s.size());
    s.swap(next);
  }

  const TriMesh& mesh_;
  const FieldParams& p_;
  FieldResult out_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

Variant parse_variant(const std::string& name) {
  if (name == "paper") return Variant::Paper;
  if (name == "authors-code") return Variant::AuthorsCode;
  throw InvalidInput("unknown variant '" + name + "': expected 'paper' or 'authors-code'");
}

const char* variant_name(Variant variant) {
  return variant == Variant::Paper ? "paper" : "authors-code";
}

void validate_field_params(const FieldParams& p) {
  validate_classes(p.k, p.factors, p.bins);
  if (!(p.mu > 0 && p.mu < 1)) throw InvalidInput("mu must lie in (0, 1), got " + std::to_string(p.mu));
  if (!(p.tol > 0)) throw InvalidInput("tol must be > 0, got " + std::to_string(p.tol));
  if (p.max_iter < 1) throw InvalidInput("max_iter must be >= 1, got " + std::to_string(p.max_iter));
  if (!(p.eta >= 0) || !std::isfinite(p.eta))
    throw InvalidInput("eta must be a finite number >= 0, got " + std::to_string(p.eta));
}

TriMesh single_precision_copy(const TriMesh& mesh) {
  // The store through a volatile float forces the rounding: GCC 12 at -O3 was seen to vectorise
  // (double)(float)x for the x and y members into a no-op, leaving them unrounded.
  auto to_float = [](double x) {
    volatile float f = static_cast<float>(x);
    return static_cast<double>(f);
  };
  TriMesh m = mesh;
  for (Vec3& p : m.V) p = Vec3(to_float(p.x), to_float(p.y), to_float(p.z));
  return m;
}

std::vector<Vec3> vertex_normals(const TriMesh& mesh, bool renormalize, int threads) {
  std::vector<Vec3> fn(mesh.nf());
  std::vector<double> fa(mesh.nf());
  for (Index f = 0; f < mesh.nf(); ++f) {
    Vec3 c = triangle_cross(mesh.V[mesh.F[f][0]], mesh.V[mesh.F[f][1]], mesh.V[mesh.F[f][2]]);
    fa[f] = norm(c);  // twice the area: the factor 2 cancels in the weighted mean
    fn[f] = fa[f] > 0 ? c / fa[f] : Vec3{0, 0, 0};
  }
  VertexFaces vf(mesh);
  std::vector<Vec3> N(mesh.nv());
  parallel_for(0, mesh.nv(), threads, [&](int64_t v) {
    Vec3 sum;
    double area = 0;
    for (int64_t p = vf.indptr[v]; p < vf.indptr[v + 1]; ++p) {
      sum += fn[vf.faces[p]] * fa[vf.faces[p]];
      area += fa[vf.faces[p]];
    }
    Vec3 n = area > 0 ? sum / area : Vec3{0, 0, 0};
    N[v] = renormalize ? normalized(n) : n;
  });
  return N;
}

std::vector<double> curvature_eq1(const TriMesh& input, Variant variant, int threads) {
  check_mesh(input);
  std::vector<double> s(input.nv(), 0.0);
  if (variant == Variant::Paper) return max_normal_angle(input, edge_graph(input, {}, threads), threads);
  TriMesh m = single_precision_copy(input);
  std::vector<Vec3> N = vertex_normals(m, false, threads);
  VertexFaces vf(m);
  parallel_for(0, m.nv(), threads, [&](int64_t i) {
    double sum = 0;
    int64_t count = vf.indptr[i + 1] - vf.indptr[i];
    for (int64_t p = vf.indptr[i]; p < vf.indptr[i + 1]; ++p) {
      const auto& f = m.F[vf.faces[p]];
      int c = vf.corner[p];
      sum += safe_acos(dot(N[i], N[f[(c + 1) % 3]])) + safe_acos(dot(N[i], N[f[(c + 2) % 3]]));
    }
    s[i] = count > 0 ? sum / (2.0 * count) : 0.0;
  });
  return s;
}

double mean_edge_length(const TriMesh& input, Variant variant) {
  check_mesh(input);
  if (variant == Variant::AuthorsCode) {
    TriMesh m = single_precision_copy(input);
    CompensatedSum sum;
    for (const auto& f : m.F)
      sum.add((distance(m.V[f[0]], m.V[f[1]]) + distance(m.V[f[1]], m.V[f[2]]) +
               distance(m.V[f[2]], m.V[f[0]])) / 3.0);
    return sum.value() / m.nf();
  }
  return mean_graph_edge(input, edge_graph(input, {}, 0));
}

WeightedGraph edge_graph(const TriMesh& mesh, const std::vector<double>& corner_weights,
                         int threads) {
  const Index n = mesh.nv();
  const size_t nf = mesh.F.size();
  if (!corner_weights.empty() && corner_weights.size() != 3 * nf)
    throw InvalidInput("edge_graph: corner_weights has " + std::to_string(corner_weights.size()) +
                       " entries, expected 3 * faces = " + std::to_string(3 * nf));
  // Directed entries of row i: for every incident face (in face order, from the vertex-face
  // incidence) the two edges leaving i, each weighted by the corner opposite it. Rows are
  // filled in parallel; the only scattered writes are the incidence's (3 per face).
  VertexFaces vf(mesh);
  std::vector<int64_t> start(n + 1);
  for (Index i = 0; i <= n; ++i) start[i] = 2 * vf.indptr[i];
  std::vector<Index> col(start.back());
  std::vector<double> wt(start.back());
  parallel_for(0, n, threads, [&](int64_t i) {
    int64_t out = start[i];
    for (int64_t p = vf.indptr[i]; p < vf.indptr[i + 1]; ++p) {
      const size_t f = vf.faces[p];
      const int c = vf.corner[p], c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      col[out] = mesh.F[f][c1];  // edge (c, c1) is opposite corner c2
      wt[out++] = corner_weights.empty() ? 0.0 : corner_weights[3 * f + c2];
      col[out] = mesh.F[f][c2];  // edge (c, c2) is opposite corner c1
      wt[out++] = corner_weights.empty() ? 0.0 : corner_weights[3 * f + c1];
    }
  });
  // Per row: stable sort by column, merge duplicates (sum in face order), drop self loops.
  // Insertion sort in place for the usual short rows; a long row (a CAD fan's centre: thousands
  // of entries, where insertion sort was quadratic, 43 % of cad_box(10000)'s field) is sorted
  // stably through a scratch copy. Both are stable, so the sums are the same bits.
  constexpr int64_t kInsertionSortMax = 64;
  std::vector<int64_t> unique(n, 0);
  parallel_for(0, n, threads, [&](int64_t i) {
    const int64_t b = start[i], e = start[i + 1];
    if (e - b > kInsertionSortMax) {
      thread_local std::vector<std::pair<Index, double>> row;
      row.clear();
      for (int64_t p = b; p < e; ++p) row.emplace_back(col[p], wt[p]);
      std::stable_sort(row.begin(), row.end(),
                       [](const auto& x, const auto& y) { return x.first < y.first; });
      for (int64_t p = b; p < e; ++p) {
        col[p] = row[p - b].first;
        wt[p] = row[p - b].second;
      }
    } else {
      for (int64_t p = b + 1; p < e; ++p) {
        Index c = col[p];
        double w = wt[p];
        int64_t q = p;
        for (; q > b && col[q - 1] > c; --q) {
          col[q] = col[q - 1];
          wt[q] = wt[q - 1];
        }
        col[q] = c;
        wt[q] = w;
      }
    }
    int64_t out = b;
    for (int64_t p = b; p < e; ++p) {
      if (col[p] == i) continue;
      if (out > b && col[out - 1] == col[p]) {
        wt[out - 1] += wt[p];
      } else {
        col[out] = col[p];
        wt[out] = wt[p];
        ++out;
      }
    }
    unique[i] = out - b;
  });
  WeightedGraph g;
  g.indptr.assign(n + 1, 0);
  for (Index i = 0; i < n; ++i) g.indptr[i + 1] = g.indptr[i] + unique[i];
  g.indices.resize(g.indptr.back());
  g.weights.resize(g.indptr.back());
  parallel_for(0, n, threads, [&](int64_t i) {
    std::copy(col.begin() + start[i], col.begin() + start[i] + unique[i],
              g.indices.begin() + g.indptr[i]);
    std::copy(wt.begin() + start[i], wt.begin() + start[i] + unique[i],
              g.weights.begin() + g.indptr[i]);
  });
  return g;
}

WeightedGraph cotan_graph(const TriMesh& mesh, double eta, int threads) {
  std::vector<double> cw(3 * mesh.F.size());
  parallel_for(0, mesh.nf(), threads, [&](int64_t f) {
    for (int c = 0; c < 3; ++c)
      cw[3 * f + c] = 0.5 * cotangent(mesh.V[mesh.F[f][c]], mesh.V[mesh.F[f][(c + 1) % 3]],
                                      mesh.V[mesh.F[f][(c + 2) % 3]]);
  });
  WeightedGraph g = edge_graph(mesh, cw, threads);
  // Eq. 3 acts on the summed weight (cot a + cot b)/2; a boundary edge has only cot a / 2.
  map_weights(g, threads, [eta](Index, Index, double w) { return w > 0 ? w : eta; });
  return g;
}

void validate_graph(const WeightedGraph& g) {
  if (g.indptr.empty() || g.indptr.front() != 0)
    throw InvalidInput("graph: indptr must be non-empty and start at 0");
  for (size_t i = 0; i + 1 < g.indptr.size(); ++i)
    if (g.indptr[i + 1] < g.indptr[i])
      throw InvalidInput("graph: indptr decreases at row " + std::to_string(i));
  if (static_cast<size_t>(g.indptr.back()) != g.indices.size() ||
      g.indices.size() != g.weights.size())
    throw InvalidInput("graph: indptr[-1] = " + std::to_string(g.indptr.back()) + ", " +
                       std::to_string(g.indices.size()) + " indices, " +
                       std::to_string(g.weights.size()) + " weights; all three must agree");
  for (size_t p = 0; p < g.indices.size(); ++p) {
    if (g.indices[p] < 0 || g.indices[p] >= g.n())
      throw InvalidInput("graph: index " + std::to_string(g.indices[p]) + " at entry " +
                         std::to_string(p) + " outside [0, " + std::to_string(g.n()) + ")");
    if (!(g.weights[p] >= 0) || !std::isfinite(g.weights[p]))
      throw InvalidInput("graph: weight at entry " + std::to_string(p) +
                         " must be finite and >= 0");
  }
}

SmoothResult smooth_field(const WeightedGraph& g, std::vector<double> values,
                          const std::vector<uint8_t>& fixed, double mu, double tol, int max_iter,
                          int threads) {
  const Index n = g.n();
  if (static_cast<Index>(values.size()) != n)
    throw InvalidInput("smooth: " + std::to_string(values.size()) + " values for a graph of " +
                       std::to_string(n) + " vertices");
  if (!fixed.empty() && static_cast<Index>(fixed.size()) != n)
    throw InvalidInput("smooth: fixed mask has " + std::to_string(fixed.size()) +
                       " entries, expected " + std::to_string(n));
  if (!(mu > 0 && mu < 1)) throw InvalidInput("mu must lie in (0, 1), got " + std::to_string(mu));
  if (!(tol >= 0)) throw InvalidInput("tol must be >= 0, got " + std::to_string(tol));
  if (max_iter < 1) throw InvalidInput("max_iter must be >= 1, got " + std::to_string(max_iter));
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(values[i]))
      throw InvalidInput("smooth: value at vertex " + std::to_string(i) + " is not finite");

  auto is_fixed = [&](Index i) { return !fixed.empty() && fixed[i]; };
  int64_t free_count = 0;
  for (Index i = 0; i < n; ++i) free_count += !is_fixed(i);

  SmoothResult r;
  std::vector<double> delta(n, 0.0), next(n);
  for (int it = 0; it < max_iter; ++it) {
    // Eq. 2 at every free vertex from the previous iterate (Jacobi), then Eq. 4.
    parallel_for(0, n, threads, [&](int64_t i) {
      double d = 0;
      if (!is_fixed(static_cast<Index>(i))) {
        double wsum = 0, acc = 0;
        for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p) {
          wsum += g.weights[p];
          acc += g.weights[p] * values[g.indices[p]];
        }
        if (wsum > 0) d = acc / wsum - values[i];
      }
      delta[i] = d;
      next[i] = values[i] + (1.0 - mu) * d;
    });
    values.swap(next);
    double sum_abs = 0;  // serial, index order: the same sum for any thread count
    for (Index i = 0; i < n; ++i) sum_abs += std::fabs(delta[i]);
    r.trace.push_back(free_count > 0 ? sum_abs / free_count : 0.0);
    r.iterations = it + 1;
    if (r.trace.back() < tol) {
      r.converged = true;
      break;
    }
  }
  r.values = std::move(values);
  return r;
}

std::vector<Index> fixed_pair_per_component(const WeightedGraph& g, const std::vector<double>& s) {
  const Index n = g.n();
  std::vector<Index> comp(n, -1), fixed;
  std::vector<Index> members, stack;
  std::vector<uint8_t> near_max(n, 0);
  for (Index seed = 0; seed < n; ++seed) {
    if (comp[seed] >= 0) continue;
    members.clear();
    stack.assign(1, seed);
    comp[seed] = seed;
    while (!stack.empty()) {
      Index v = stack.back();
      stack.pop_back();
      members.push_back(v);
      for (int64_t p = g.indptr[v]; p < g.indptr[v + 1]; ++p)
        if (comp[g.indices[p]] < 0) {
          comp[g.indices[p]] = seed;
          stack.push_back(g.indices[p]);
        }
    }
    // The first maximum and the first minimum in index order, ties to the lower index (as a
    // scan of the sorted members; sorting a 1M-vertex component was 1/20 of the field's time).
    Index vmax = members.front();
    for (Index v : members)
      if (s[v] > s[vmax] || (s[v] == s[vmax] && v < vmax)) vmax = v;
    near_max[vmax] = 1;
    for (int64_t p = g.indptr[vmax]; p < g.indptr[vmax + 1]; ++p) near_max[g.indices[p]] = 1;
    Index vmin = -1;
    for (Index v : members)
      if (!near_max[v] && (vmin < 0 || s[v] < s[vmin] || (s[v] == s[vmin] && v < vmin))) vmin = v;
    fixed.push_back(vmax);
    if (vmin >= 0) fixed.push_back(vmin);
  }
  return fixed;
}

Classification classify_values(const std::vector<double>& values, int k,
                               const std::vector<double>& factors, int bins, Variant variant) {
  validate_classes(k, factors, bins);
  if (values.empty()) throw InvalidInput("classify: no values");
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw InvalidInput("classify: value " + std::to_string(i) + " is not finite");
  return HistogramClassifier(values, k, factors, bins, variant).run();
}

FieldResult csf_field(const TriMesh& mesh, const FieldParams& params) {
  validate_field_params(params);
  check_mesh(mesh);
  return CsfFieldBuilder(mesh, params).run();
}

}  // namespace rb
