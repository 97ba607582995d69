// Sizing fields other than the CSF (uniform, Dunyach et al. 2013), on the same engine.
// Choices (documented in docs/csf-field.md): cotan mean curvature with the mixed (Meyer) area,
// angle-deficit Gaussian curvature, boundary vertices take the mean of their interior neighbours
// (as PMP does), smoothing passes s += 0.5 (weighted mean - s) with negative cotan weights set to 0.
#include "sizing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "csf_field.h"
#include "errors.h"
#include "parallel.h"

namespace rb {

namespace {

constexpr double kPi = 3.14159265358979323846;

void check_mesh(const TriMesh& mesh, const char* who) {
  if (mesh.nv() == 0 || mesh.nf() == 0)
    throw InvalidInput(std::string(who) + ": the mesh has no vertices or no faces");
  for (Index i = 0; i < mesh.nv(); ++i) {
    const Vec3& p = mesh.V[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InvalidInput(std::string(who) + ": vertex " + std::to_string(i) +
                         " has a non-finite coordinate");
  }
}

// Per-vertex cotan mean-curvature vector sum, mixed area, angle sum and boundary flag,
// accumulated face by face (serial: scattered writes).
class CurvatureAnalyzer {
 public:
  explicit CurvatureAnalyzer(const TriMesh& m) : m_(m) {}

  std::vector<double> max_abs(int threads) {
    accumulate_faces();
    mark_boundary();
    std::vector<double> kappa(m_.nv(), 0.0);
    parallel_for(0, m_.nv(), threads, [&](int64_t v) {
      if (boundary_[v] || area_[v] <= 0) return;
      double H = 0.5 * norm(lap_[v]) / area_[v];  // |Delta x| = 2 |H|
      double K = (2 * kPi - angle_sum_[v]) / area_[v];
      kappa[v] = std::fabs(H) + std::sqrt(std::max(H * H - K, 0.0));
    });
    set_boundary_values(kappa);
    return kappa;
  }

 private:
  void accumulate_faces() {
    const Index n = m_.nv();
    lap_.assign(n, Vec3{});
    area_.assign(n, 0.0);
    angle_sum_.assign(n, 0.0);
    for (const auto& f : m_.F) {
      const Vec3 p[3] = {m_.V[f[0]], m_.V[f[1]], m_.V[f[2]]};
      double A = triangle_area(p[0], p[1], p[2]);
      if (!(A > 0)) continue;
      double ang[3], cot[3];
      for (int c = 0; c < 3; ++c) {
        ang[c] = corner_angle(p[c], p[(c + 1) % 3], p[(c + 2) % 3]);
        cot[c] = cotangent(p[c], p[(c + 1) % 3], p[(c + 2) % 3]);
      }
      for (int c = 0; c < 3; ++c) {
        int a = (c + 1) % 3, b = (c + 2) % 3;  // edge (a, b) opposite corner c
        // (1/2) cot(angle at c) (x_b - x_a): the cotan Laplacian with weights (cot + cot) / 2.
        lap_[f[a]] += 0.5 * cot[c] * (p[b] - p[a]);
        lap_[f[b]] += 0.5 * cot[c] * (p[a] - p[b]);
        angle_sum_[f[c]] += ang[c];
      }
      // Mixed area (Meyer et al. 2003): Voronoi part for non-obtuse triangles, else A/2 at the
      // obtuse corner and A/4 at the others.
      int obtuse = -1;
      for (int c = 0; c < 3; ++c)
        if (ang[c] > 0.5 * kPi) obtuse = c;
      for (int c = 0; c < 3; ++c) {
        if (obtuse < 0) {
          int a = (c + 1) % 3, b = (c + 2) % 3;
          area_[f[c]] += (sqnorm(p[a] - p[c]) * cot[b] + sqnorm(p[b] - p[c]) * cot[a]) / 8.0;
        } else {
          area_[f[c]] += c == obtuse ? A / 2 : A / 4;
        }
      }
    }
  }

  // A boundary vertex has an edge used by exactly one face.
  void mark_boundary() {
    WeightedGraph g = edge_graph(m_, std::vector<double>(3 * m_.F.size(), 1.0), 1);
    boundary_.assign(m_.nv(), 0);
    for (Index i = 0; i < g.n(); ++i)
      for (int64_t p = g.indptr[i]; p < g.indptr[i + 1]; ++p)
        if (g.weights[p] == 1.0) boundary_[i] = 1;
    graph_ = std::move(g);
  }

  void set_boundary_values(std::vector<double>& kappa) const {
    for (Index v = 0; v < m_.nv(); ++v) {
      if (!boundary_[v]) continue;
      double sum = 0;
      int count = 0;
      for (int64_t p = graph_.indptr[v]; p < graph_.indptr[v + 1]; ++p)
        if (!boundary_[graph_.indices[p]]) {
          sum += kappa[graph_.indices[p]];
          ++count;
        }
      kappa[v] = count > 0 ? sum / count : 0.0;
    }
  }

  const TriMesh& m_;
  std::vector<Vec3> lap_;
  std::vector<double> area_, angle_sum_;
  std::vector<uint8_t> boundary_;
  WeightedGraph graph_;
};

double bbox_diagonal(const TriMesh& m) {
  Vec3 lo = m.V[0], hi = m.V[0];
  for (const Vec3& p : m.V) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  return distance(lo, hi);
}

}  // namespace

std::vector<double> uniform_sizing(const TriMesh& mesh) {
  check_mesh(mesh, "uniform_sizing");
  return std::vector<double>(mesh.nv(), mean_edge_length(mesh, Variant::Paper));
}

std::vector<double> max_abs_curvature(const TriMesh& mesh, int threads) {
  check_mesh(mesh, "max_abs_curvature");
  return CurvatureAnalyzer(mesh).max_abs(threads);
}

DunyachParams resolved_dunyach_params(const TriMesh& mesh, const DunyachParams& in) {
  for (double x : {in.error, in.hmin, in.hmax})
    if (!std::isfinite(x)) throw InvalidInput("dunyach_sizing: error, hmin and hmax must be finite");
  if (in.smoothing < 0)
    throw InvalidInput("dunyach_sizing: smoothing must be >= 0, got " + std::to_string(in.smoothing));
  DunyachParams p = in;
  double l = mean_edge_length(mesh, Variant::Paper);
  if (p.error <= 0) p.error = 0.001 * bbox_diagonal(mesh);
  if (p.hmin <= 0) p.hmin = 0.1 * l;
  if (p.hmax <= 0) p.hmax = 10.0 * l;
  if (p.hmin > p.hmax)
    throw InvalidInput("dunyach_sizing: hmin = " + std::to_string(p.hmin) + " exceeds hmax = " +
                       std::to_string(p.hmax));
  return p;
}

double dunyach_length(double kappa, double e) {
  if (!(kappa > 0)) return std::numeric_limits<double>::infinity();
  double r = 1.0 / kappa;
  // Dunyach et al.: the chord of length h on a circle of radius r deviates by e when
  // h = sqrt(6 e r - 3 e^2); for e >= r the formula is continued by its value at e = r.
  return e < r ? std::sqrt(6.0 * e * r - 3.0 * e * e) : std::sqrt(3.0) * e;
}

std::vector<double> dunyach_sizing(const TriMesh& mesh, const DunyachParams& params) {
  check_mesh(mesh, "dunyach_sizing");
  DunyachParams p = resolved_dunyach_params(mesh, params);
  std::vector<double> kappa = max_abs_curvature(mesh, p.threads);
  if (p.smoothing > 0) {
    WeightedGraph w = cotan_graph(mesh, 0.0, p.threads);
    // tol 0: run exactly `smoothing` passes of s += 0.5 (weighted mean - s).
    kappa = smooth_field(w, std::move(kappa), {}, 0.5, 0.0, p.smoothing, p.threads).values;
  }
  std::vector<double> h(mesh.nv());
  parallel_for(0, mesh.nv(), p.threads, [&](int64_t v) {
    h[v] = std::clamp(dunyach_length(kappa[v], p.error), p.hmin, p.hmax);
  });
  return h;
}

std::vector<double> vertex_areas(const double* V, Index nv, const Index* F, Index nf) {
  std::vector<double> out(static_cast<size_t>(nv), 0.0);
  for (Index f = 0; f < nf; ++f) {
    const Index* t = F + 3 * static_cast<size_t>(f);
    const double *p0 = V + 3 * static_cast<size_t>(t[0]), *p1 = V + 3 * static_cast<size_t>(t[1]),
                 *p2 = V + 3 * static_cast<size_t>(t[2]);
    const double u0 = p1[0] - p0[0], u1 = p1[1] - p0[1], u2 = p1[2] - p0[2];
    const double w0 = p2[0] - p0[0], w1 = p2[1] - p0[1], w2 = p2[2] - p0[2];
    const double c0 = u1 * w2 - u2 * w1;
    const double c1 = u2 * w0 - u0 * w2;
    const double c2 = u0 * w1 - u1 * w0;
    const double area = 0.5 * std::sqrt((c0 * c0 + c1 * c1) + c2 * c2);
    const double third = area / 3.0;
    out[t[0]] += third;
    out[t[1]] += third;
    out[t[2]] += third;
  }
  return out;
}

}  // namespace rb
