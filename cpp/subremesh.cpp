// Sub-remeshing (paper Sec. 4.1, Alg. 1) on indexed arrays. See subremesh.h and docs/subremesh.md.
//
// Alg. 1 inserts points edge by edge and re-connects face by face; done literally, the two faces of
// an edge could disagree on its points. Here each pass first decides, per unique edge, how many
// equally spaced points it carries (the most any adjacent face's rule asks for), then triangulates
// every face from the points on its three sides. The faces of a pass are therefore conforming by
// construction, and the output does not depend on face order.
#include "subremesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <utility>

#include "errors.h"

namespace rb {

namespace {

// Guards against a mesh whose E_ave is tiny against a few huge edges (int32 indices, memory).
constexpr int kMaxPointsPerEdge = 10'000'000;
constexpr int64_t kMaxVertices = 200'000'000;

struct Edge {
  Index u = 0, v = 0;  // u < v: points are stored from u towards v
  Index first_half = -1;  // its first halfedge in u's bucket: (u, first_half) is the edge's rank
  double length = 0;
  int count = 0;          // interior points this pass
  Index first_point = 0;  // vertex id of the first interior point (then consecutive)
  Index face[2] = {-1, -1};  // the one or two faces using it
};

// Side h % 3 of face h / 3 as (smaller, larger) vertex.
void halfedge_ends(const TriMesh& m, size_t h, Index& lo, Index& hi) {
  const Index a = m.F[h / 3][h % 3], b = m.F[h / 3][(h % 3 + 1) % 3];
  lo = std::min(a, b);
  hi = std::max(a, b);
}

// The halfedges bucketed by their smaller vertex (counting sort, stable): bucket v is
// slot[start[v]] .. slot[start[v + 1] - 1], in increasing halfedge order.
struct HalfedgeBuckets {
  std::vector<Index> start, slot;
};

HalfedgeBuckets bucket_by_smaller_vertex(const TriMesh& m) {
  const size_t nh = 3 * static_cast<size_t>(m.nf());
  const Index nv = m.nv();
  HalfedgeBuckets b{std::vector<Index>(static_cast<size_t>(nv) + 1, 0), std::vector<Index>(nh)};
  Index lo, hi;
  for (size_t h = 0; h < nh; ++h) {
    halfedge_ends(m, h, lo, hi);
    ++b.start[lo + 1];
  }
  for (Index v = 0; v < nv; ++v) b.start[v + 1] += b.start[v];
  std::vector<Index> fill(b.start.begin(), b.start.end() - 1);
  for (size_t h = 0; h < nh; ++h) {
    halfedge_ends(m, h, lo, hi);
    b.slot[fill[lo]++] = static_cast<Index>(h);
  }
  return b;
}

TopologyError shared_by_more_than_two(Index u, Index w, Index f0, Index f1, Index f2) {
  return TopologyError("sub-remeshing needs an edge-manifold mesh: edge (" + std::to_string(u) + ", " +
                       std::to_string(w) + ") is shared by more than two faces (faces " +
                       std::to_string(f0) + ", " + std::to_string(f1) + ", " + std::to_string(f2) + ")");
}

// Linear time, no table: each bucket (a vertex's few edges) is scanned for equal larger
// vertices, and fn(u, w, h, length) is called once per unique edge (u < w, h its first
// halfedge), in the order of (u, h): the edges' rank everywhere below, so that sums over them
// (E_ave) and the order of inserted points depend only on the input arrays. Throws the error
// for an edge of more than two faces at the first such edge in that order.
// seen_by[w] == u <=> edge (u, w) already met (O(1) per halfedge even around the high-valence
// centres of CAD fans). visit(u) == false skips the edges whose smaller vertex is u (their
// state is per u, so the other edges come as without it).
template <class Fn, class Visit>
void each_unique_edge(const TriMesh& m, const HalfedgeBuckets& b, Fn&& fn, Visit&& visit) {
  const Index nv = m.nv();
  std::vector<Index> seen_by(nv, -1), uses(nv, 0), face0(nv, -1), face1(nv, -1);
  for (Index u = 0; u < nv; ++u) {
    if (!visit(u)) continue;
    for (Index s = b.start[u]; s < b.start[u + 1]; ++s) {
      const Index h = b.slot[s];
      Index lo, w;
      halfedge_ends(m, h, lo, w);
      if (seen_by[w] != u) {
        seen_by[w] = u;
        uses[w] = 0;
        fn(u, w, h, distance(m.V[u], m.V[w]));
      }
      if (uses[w] == 0) face0[w] = h / 3;
      if (uses[w] == 1) face1[w] = h / 3;
      if (++uses[w] > 2) throw shared_by_more_than_two(u, w, face0[w], face1[w], h / 3);
    }
  }
}
template <class Fn>
void each_unique_edge(const TriMesh& m, const HalfedgeBuckets& b, Fn&& fn) {
  each_unique_edge(m, b, std::forward<Fn>(fn), [](Index) { return true; });
}

// Mean unique edge length (summed in rank order) and the longest; with longest_from, per vertex
// u the longest edge (u, w) with u < w (0 if none), so that a later walk for the edges over a
// length visits only the vertices that have one (SubRemesher::run).
struct EdgeStats {
  double mean = 0, longest = 0;
  // Is some edge longer than ratio x the mean (has_long_edges, the "auto" trigger)?
  bool some_longer_than(double ratio) const { return longest > ratio * mean; }
};

EdgeStats edge_stats(const TriMesh& m, const HalfedgeBuckets& b, std::vector<double>* longest_from = nullptr) {
  double sum = 0, longest = 0;
  int64_t count = 0;
  if (longest_from) longest_from->assign(m.nv(), 0.0);
  each_unique_edge(m, b, [&](Index u, Index, Index, double length) {
    sum += length;
    longest = std::max(longest, length);
    if (longest_from) (*longest_from)[u] = std::max((*longest_from)[u], length);
    ++count;
  });
  return {count == 0 ? 0.0 : sum / static_cast<double>(count), longest};
}

// The edges a pass reads: those of the faces next to a cut, found on demand from the buckets
// (each edge's record is built the first time a face asks for it). Smooth inputs have a few
// dozen long edges among millions: a table of every edge was most of the sub-remeshing's time
// and memory (docs/subremesh.md, "On the cut only").
class EdgeLookup {
 public:
  EdgeLookup(const TriMesh& m, HalfedgeBuckets b) : m_(m), b_(std::move(b)) {}

  // The record of edge (a, b) (either order), built on first use.
  Index of(Index a, Index b) {
    const Index lo = std::min(a, b), hi = std::max(a, b);
    const uint64_t key = static_cast<uint64_t>(static_cast<uint32_t>(lo)) << 32 | static_cast<uint32_t>(hi);
    const auto [it, added] = index_.try_emplace(key, static_cast<Index>(edges.size()));
    if (!added) return it->second;
    Edge e;
    e.u = lo;
    e.v = hi;
    int uses = 0;
    for (Index s = b_.start[lo]; s < b_.start[lo + 1]; ++s) {
      const Index h = b_.slot[s];
      Index x, y;
      halfedge_ends(m_, h, x, y);
      if (y != hi) continue;
      if (uses == 0) e.first_half = h;
      if (uses < 2) e.face[uses] = h / 3;
      ++uses;
    }
    e.length = distance(m_.V[lo], m_.V[hi]);
    edges.push_back(e);
    return it->second;
  }
  // The three edges of face f, side k being (F[f][k], F[f][k + 1]).
  std::array<Index, 3> of_face(Index f) {
    const auto& t = m_.F[f];
    return {of(t[0], t[1]), of(t[1], t[2]), of(t[2], t[0])};
  }
  // a ranks before b (build order of the old full table: smaller vertex, then first halfedge).
  bool before(Index a, Index b) const {
    const Edge &x = edges[a], &y = edges[b];
    return x.u < y.u || (x.u == y.u && x.first_half < y.first_half);
  }

  const HalfedgeBuckets& buckets() const { return b_; }

  std::vector<Edge> edges;

 private:
  const TriMesh& m_;
  HalfedgeBuckets b_;
  std::unordered_map<uint64_t, Index> index_;
};

void check_input(const TriMesh& m) {
  if (m.nf() == 0) throw InvalidInput("sub-remeshing needs at least one face");
  for (Index i = 0; i < m.nv(); ++i)
    if (!std::isfinite(m.V[i].x) || !std::isfinite(m.V[i].y) || !std::isfinite(m.V[i].z))
      throw InvalidInput("vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Index f = 0; f < m.nf(); ++f) {
    const auto& t = m.F[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= m.nv())
        throw InvalidInput("face " + std::to_string(f) + " has vertex index " + std::to_string(t[k]) +
                           " outside [0, " + std::to_string(m.nv()) + ")");
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      throw InvalidInput("face " + std::to_string(f) + " repeats a vertex (degenerate face)");
  }
}

// Cosine of the largest corner angle of triangle (a, b, c): smaller means more obtuse.
double cos_largest_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto cosine = [](const Vec3& o, const Vec3& p, const Vec3& q) {
    Vec3 u = p - o, v = q - o;
    double d = norm(u) * norm(v);
    return d > 0 ? dot(u, v) / d : -1.0;
  };
  return std::min(cosine(a, b, c), std::min(cosine(b, c, a), cosine(c, a, b)));
}

class SubRemesher {
 public:
  SubRemesher(const TriMesh& input, double e_ave, double ratio, double fan_max_angle_deg)
      : mesh_(input), e_ave_(e_ave), threshold_(ratio * e_ave),
        cos_fan_max_(std::cos(fan_max_angle_deg * M_PI / 180.0)) {}

  // `buckets`: the input's halfedge buckets, and `longest_from` its per-vertex longest edges
  // (edge_stats), both already built by the caller for E_ave.
  SubremeshResult run(HalfedgeBuckets buckets, const std::vector<double>& longest_from, int max_passes) {
    SubremeshResult r;
    r.e_ave = e_ave_;
    const Index nv0 = mesh_.nv();
    for (int pass = 0;; ++pass) {
      EdgeLookup look(mesh_, std::move(buckets));
      // Alg. 1 line 3: the long edges, in rank order (so is a too-many-points error). On the
      // input only the vertices with a long edge are walked (the same edges, in the same order:
      // a smooth mesh has a few dozen among millions; the walk was ~1/4 of a 1M input's
      // sub-remeshing); the mesh of a later pass is walked whole.
      std::vector<Index> seeds;
      each_unique_edge(mesh_, look.buckets(), [&](Index u, Index w, Index, double length) {
        if (length > threshold_) seeds.push_back(look.of(u, w));
      }, [&](Index u) { return pass > 0 || longest_from[u] > threshold_; });
      if (pass == 0) r.long_edges = static_cast<int64_t>(seeds.size());
      if (seeds.empty()) break;
      if (pass == max_passes) {
        r.remaining_long_edges = static_cast<int64_t>(seeds.size());
        break;
      }
      request_points(look, seeds);  // lines 4-9: faces with long edges ask for points
      insert_points(look);          // line 8
      ++r.passes;
      // lines 11-16; line 14, "check the new edges": a long edge can only be a side of a face
      // just cut (a face left as it was had no point on any side, so no long side), so those
      // sides alone are checked, and the edges are walked again only for another pass (or the
      // count of what is left): most inputs need one pass.
      if (!retriangulate(look)) break;
      buckets = bucket_by_smaller_vertex(mesh_);
    }
    r.inserted_vertices = mesh_.nv() - nv0;
    r.mesh = std::move(mesh_);
    return r;
  }

 private:
  TriMesh mesh_;
  double e_ave_, threshold_, cos_fan_max_;

  // Alg. 1 line 7; at least one point, so that a ratio < 1 still makes progress.
  int points_for_length(double len) const {
    double n = std::floor(len / e_ave_);
    if (!(n <= kMaxPointsPerEdge))
      throw InvalidInput("an edge of length " + std::to_string(len) + " is " + std::to_string(len / e_ave_) +
                         " x E_ave: sub-remeshing would insert more than " +
                         std::to_string(kMaxPointsPerEdge) + " points on it");
    return std::max(1, static_cast<int>(n));
  }

  // Step (1): the count of interior points of every edge, as the least fixed point of
  //   count(e) = max(own(e), what each face of e asks for given the current counts),
  // own(e) = floor(len / E_ave) for a long edge, else 0. A face with edges e0 >= e1 >= e2 asks:
  //   - e0 long, e1 long: e1 carries as many points as e0 (pair longest with second longest);
  //   - e0 long, e1 short: count(e0) points over e1 and e2 by length ratio (Alg. 1 line 13);
  //   - any face with points on a side that a fan from the opposite corner would turn into
  //     triangles with an angle > fan_max_angle (a near-flat face: its corner lies near the side's
  //     line): as many points over the other two sides by length ratio, so the strip continues
  //     through it. This spreads the cut through CAD fans of slivers and stops at faces where a
  //     fan is acceptable.
  // Every rule is monotone in the counts and bounded by the largest own(e), so the worklist
  // terminates, and its result does not depend on the order faces are visited. A face with no
  // long edge and no point on a side asks for nothing, so the worklist starts from the faces of
  // the long edges (`seeds`) and reaches the others only through the edges it raises.
  void request_points(EdgeLookup& t, const std::vector<Index>& seeds) const {
    for (Index id : seeds) t.edges[id].count = points_for_length(t.edges[id].length);
    std::vector<Index> queue;
    for (Index id : seeds)
      for (Index g : t.edges[id].face)
        if (g >= 0) queue.push_back(g);
    std::sort(queue.begin(), queue.end());
    queue.erase(std::unique(queue.begin(), queue.end()), queue.end());
    std::vector<char> queued(mesh_.nf(), 0);
    for (Index f : queue) queued[f] = 1;
    auto raise = [&](Index id, int n) {
      Edge& e = t.edges[id];
      if (n <= e.count) return;
      e.count = n;
      for (Index g : e.face)
        if (g >= 0 && !queued[g]) {
          queued[g] = 1;
          queue.push_back(g);
        }
    };
    // n points over edges a (the longer) and b by length ratio; the rounding half goes to a
    auto split = [&](int n, Index a, Index b) {
      double la = t.edges[a].length, lb = t.edges[b].length;
      if (!(la + lb > 0)) return;  // a face collapsed to a point: nothing to cut
      int na = std::clamp(static_cast<int>(std::floor(n * la / (la + lb) + 0.5)), 0, n);
      raise(a, na);
      raise(b, n - na);
    };
    for (size_t head = 0; head < queue.size(); ++head) {
      const Index f = queue[head];
      queued[f] = 0;
      std::array<Index, 3> e = t.of_face(f);  // builds any record first: no reference is held
      // longest first; equal lengths by rank, so both faces of an edge agree on the order
      std::sort(e.begin(), e.end(), [&](Index a, Index b) {
        double la = t.edges[a].length, lb = t.edges[b].length;
        return la > lb || (la == lb && t.before(a, b));
      });
      if (t.edges[e[0]].length > threshold_) {
        if (t.edges[e[1]].length > threshold_)
          raise(e[1], t.edges[e[0]].count);
        else
          split(t.edges[e[0]].count, e[1], e[2]);
      }
      for (int k = 0; k < 3; ++k) {
        const int n = t.edges[e[k]].count;
        if (n == 0 || !bad_fan(f, t.edges[e[k]], n)) continue;
        const Index a = e[k == 0 ? 1 : 0], b = e[k == 2 ? 1 : 2];  // the other two, longer first
        split(n, a, b);
      }
    }
  }

  // Would fanning n points on edge e of face f from the opposite corner make an angle larger
  // than fan_max_angle? Along the fan the largest angle grows away from the corner's foot, so
  // the two end triangles (A, p_1, b) and (p_n, C, b) are the worst.
  bool bad_fan(Index f, const Edge& e, int n) const {
    const auto& tri = mesh_.F[f];
    const Index b = tri[0] != e.u && tri[0] != e.v ? tri[0] : (tri[1] != e.u && tri[1] != e.v ? tri[1] : tri[2]);
    const Vec3 &A = mesh_.V[e.u], &C = mesh_.V[e.v], &B = mesh_.V[b];
    const Vec3 p1 = A + (C - A) * (1.0 / (n + 1)), pn = A + (C - A) * (static_cast<double>(n) / (n + 1));
    return std::min(cos_largest_angle(A, p1, B), cos_largest_angle(pn, C, B)) < cos_fan_max_;
  }

  // Equally spaced points on every edge with count > 0, appended in rank order.
  void insert_points(EdgeLookup& t) {
    std::vector<Index> cut;
    int64_t total = mesh_.nv();
    for (Index id = 0; id < static_cast<Index>(t.edges.size()); ++id)
      if (t.edges[id].count > 0) {
        cut.push_back(id);
        total += t.edges[id].count;
      }
    if (total > kMaxVertices)
      throw InvalidInput("sub-remeshing would create " + std::to_string(total) + " vertices (limit " +
                         std::to_string(kMaxVertices) + "): E_ave is tiny against the longest edges");
    std::sort(cut.begin(), cut.end(), [&](Index a, Index b) { return t.before(a, b); });
    mesh_.V.reserve(total);
    for (Index id : cut) {
      Edge& e = t.edges[id];
      e.first_point = mesh_.nv();
      const Vec3 a = mesh_.V[e.u], b = mesh_.V[e.v];
      for (int k = 1; k <= e.count; ++k) {
        double s = static_cast<double>(k) / (e.count + 1);
        mesh_.V.push_back(a + (b - a) * s);
      }
    }
  }

  // Appends the points of side (from -> to) of a face, excluding both corners, in that direction.
  void side_points(const Edge& e, Index from, std::vector<Index>& out) const {
    if (from == e.u)
      for (int k = 0; k < e.count; ++k) out.push_back(e.first_point + k);
    else
      for (int k = e.count - 1; k >= 0; --k) out.push_back(e.first_point + k);
  }

  // Step (2): triangulate every face given the points on its sides. Returns whether a side of a
  // new face is longer than the threshold (the same lengths as the edge walk computes).
  bool retriangulate(EdgeLookup& t) {
    bool long_side = false;
    std::vector<char> cut(mesh_.nf(), 0);  // the faces with a point on a side
    for (const Edge& e : t.edges)
      if (e.count > 0)
        for (Index g : e.face)
          if (g >= 0) cut[g] = 1;
    std::vector<std::array<Index, 3>> out;
    out.reserve(mesh_.F.size() * 2);
    std::vector<Index> P, Q;
    for (Index f = 0; f < mesh_.nf(); ++f) {
      const auto& tri = mesh_.F[f];
      if (!cut[f]) {
        out.push_back(tri);
        continue;
      }
      const std::array<Index, 3> fe = t.of_face(f);  // known already: every cut face was visited
      int base = 0;
      for (int k = 1; k < 3; ++k) {
        const Edge &ek = t.edges[fe[k]], &eb = t.edges[fe[base]];
        if (ek.count > eb.count || (ek.count == eb.count && ek.length > eb.length)) base = k;
      }
      if (t.edges[fe[base]].count == 0) {
        out.push_back(tri);
        continue;
      }
      const Index A = tri[base], C = tri[(base + 1) % 3], B = tri[(base + 2) % 3];
      if (!(norm(triangle_cross(mesh_.V[A], mesh_.V[B], mesh_.V[C])) > 0))
        throw InvalidInput("face " + std::to_string(f) + " has zero area and cannot be sub-remeshed");
      // P: the base side A -> C. Q: the other two sides A -> B -> C. Face order is (A, C, B).
      P.assign(1, A);
      side_points(t.edges[fe[base]], A, P);
      P.push_back(C);
      Q.assign(1, A);
      side_points(t.edges[fe[(base + 2) % 3]], A, Q);
      Q.push_back(B);
      side_points(t.edges[fe[(base + 1) % 3]], B, Q);
      Q.push_back(C);
      const size_t first = out.size();
      zipper(P, Q, out);
      for (size_t k = first; k < out.size() && !long_side; ++k)
        for (int j = 0; j < 3; ++j) {
          const Index a = out[k][j], b = out[k][(j + 1) % 3];
          if (distance(mesh_.V[std::min(a, b)], mesh_.V[std::max(a, b)]) > threshold_) long_side = true;
        }
    }
    mesh_.F = std::move(out);
    return long_side;
  }

  // Triangulates the region between chains P and Q (shared end points, P[0] = Q[0], P.back() =
  // Q.back(), both with >= 1 interior point, all points on the sides of one convex triangle).
  // From the current rung (P[i], Q[j]) the next step is either a quad (P[i], P[i+1], Q[j+1], Q[j])
  // split by the diagonal whose two triangles have the smaller largest angle (the paper's "avoid
  // obtuse angles"), or, only while one chain has more points left than the other, a single fan
  // triangle on that chain; the candidate with the smallest largest angle wins (ties: quad, then
  // diagonal from P[i+1]). With equal counts this is exactly the paper's strip of quads.
  // Triangles keep the face's orientation and never use three collinear points (P's interior
  // points are off the lines of Q's sides and vice versa), so none has zero area.
  void zipper(const std::vector<Index>& P, const std::vector<Index>& Q,
              std::vector<std::array<Index, 3>>& out) const {
    const size_t I = P.size() - 1, J = Q.size() - 1;
    const auto& X = mesh_.V;
    auto tri_p = [&](size_t i, size_t j) {  // advance on P: (P[i], P[i+1], Q[j])
      out.push_back({P[i], P[i + 1], Q[j]});
    };
    auto tri_q = [&](size_t i, size_t j) {  // advance on Q: (P[i], Q[j+1], Q[j])
      out.push_back({P[i], Q[j + 1], Q[j]});
    };
    out.push_back({P[0], P[1], Q[1]});
    size_t i = 1, j = 1;
    while (i + 1 < I || j + 1 < J) {
      const size_t left_p = I - 1 - i, left_q = J - 1 - j;
      if (left_p == 0) {
        tri_q(i, j++);
        continue;
      }
      if (left_q == 0) {
        tri_p(i++, j);
        continue;
      }
      const Vec3 &p0 = X[P[i]], &p1 = X[P[i + 1]], &q0 = X[Q[j]], &q1 = X[Q[j + 1]];
      // diagonal P[i+1]-Q[j]: (p0, p1, q0) + (p1, q1, q0); diagonal P[i]-Q[j+1]: (p0, q1, q0) + (p0, p1, q1)
      const double fan_p = cos_largest_angle(p0, p1, q0), fan_q = cos_largest_angle(p0, q1, q0);
      const double diag_a = std::min(fan_p, cos_largest_angle(p1, q1, q0));
      const double diag_b = std::min(fan_q, cos_largest_angle(p0, p1, q1));
      enum { DiagA, DiagB, FanP, FanQ } best = diag_a >= diag_b ? DiagA : DiagB;
      double score = std::max(diag_a, diag_b);
      if (left_p > left_q && fan_p > score) best = FanP;
      if (left_q > left_p && fan_q > score) best = FanQ;
      switch (best) {
        case DiagA: tri_p(i, j); tri_q(i + 1, j); break;
        case DiagB: tri_q(i, j); tri_p(i, j + 1); break;
        case FanP: tri_p(i, j); j -= 1; break;
        case FanQ: tri_q(i, j); i -= 1; break;
      }
      i += 1;
      j += 1;
    }
    out.push_back({P[I - 1], P[I], Q[J - 1]});
  }
};

void check_params(double ratio, int max_passes) {
  if (!(ratio > 0) || !std::isfinite(ratio))
    throw InvalidInput("sub-remeshing ratio must be a finite number > 0, got " + std::to_string(ratio));
  if (max_passes < 0) throw InvalidInput("max_passes must be >= 0, got " + std::to_string(max_passes));
}

}  // namespace

bool has_long_edges(const TriMesh& m, double ratio) {
  check_params(ratio, 0);
  check_input(m);
  return edge_stats(m, bucket_by_smaller_vertex(m)).some_longer_than(ratio);
}

SubremeshResult subremesh(const TriMesh& mesh, Variant variant, double ratio, int max_passes, double e_ave,
                          double fan_max_angle, double only_if_longer) {
  check_params(ratio, max_passes);
  if (!(fan_max_angle > 60 && fan_max_angle <= 180))
    throw InvalidInput("fan_max_angle must be in (60, 180] degrees, got " + std::to_string(fan_max_angle));
  if (!std::isfinite(e_ave) || e_ave < 0)
    throw InvalidInput("e_ave must be finite and >= 0 (0 = the variant's default), got " + std::to_string(e_ave));
  if (!std::isfinite(only_if_longer) || only_if_longer < 0)
    throw InvalidInput("only_if_longer must be finite and >= 0 (0 = always run), got " +
                       std::to_string(only_if_longer));
  check_input(mesh);
  HalfedgeBuckets b = bucket_by_smaller_vertex(mesh);
  std::vector<double> longest_from;
  const EdgeStats st = edge_stats(mesh, b, &longest_from);
  if (only_if_longer > 0 && !st.some_longer_than(only_if_longer)) {
    SubremeshResult r;  // has_long_edges(mesh, only_if_longer) is false: nothing runs
    r.ran = false;
    return r;
  }
  if (e_ave == 0) e_ave = variant == Variant::AuthorsCode ? 0.75 * st.mean : st.mean;
  if (!(e_ave > 0)) throw InvalidInput("all edges have zero length: sub-remeshing needs E_ave > 0");
  return SubRemesher(mesh, e_ave, ratio, fan_max_angle).run(std::move(b), longest_from, max_passes);
}

}  // namespace rb
