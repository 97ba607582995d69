// Closest-point BVH over triangles and a kd-tree over points (see aabb.h).
//
// Determinism: both trees are built by sorting on (coordinate, index) keys, so the layout depends
// only on the input. Ties between equidistant candidates resolve to the lowest face / point index;
// traversal prunes a subtree only when its box is STRICTLY farther than the best candidate, so tied
// candidates are never skipped and closest(p) == closest(p, any_hint).
#include "aabb.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#ifdef RB_AABB_STATS
#include <atomic>
#include <cstdio>
#include <cstdlib>
#endif

#include "errors.h"
#include "parallel.h"

namespace rb {

namespace {

#ifdef RB_AABB_STATS
// Instrumented build only (cmake -DCMAKE_CXX_FLAGS=-DRB_AABB_STATS): counts tree queries, leaves
// scanned and point-triangle tests, printed to stderr at exit. Not compiled into release builds.
std::atomic<long long> g_queries{0}, g_leaves{0}, g_tests{0};
struct StatsPrinter {
  ~StatsPrinter() {
    long long q = g_queries, l = g_leaves, t = g_tests;
    std::fprintf(stderr, "aabb-stats queries %lld leaves %lld tests %lld tests/query %.2f\n", q, l, t,
                 q ? double(t) / double(q) : 0.0);
  }
} g_stats_printer;
#define RB_STAT(counter, n) (counter).fetch_add((n), std::memory_order_relaxed)
#else
#define RB_STAT(counter, n) ((void)0)
#endif

constexpr Index kLeafSize = 8;  // max entries per BVH leaf (median split: leaves hold 4-8)

// Early split clipping (Ernst & Greiner 2007): a triangle whose box's half surface area is more
// than 2 kSplitRatio times its own area is cut, by planes across the longest axis of its box, into
// pieces, each entered in the tree with the box of the triangle's part between its two planes.
// Cutting in k pieces divides that ratio by about k for a sliver lying diagonally, so k =
// ceil(ratio / threshold), at most kMaxPieces; the threshold is raised until the total stays
// within the reference budget. A well-shaped triangle has a ratio of 2-6, so smooth meshes are
// left as they are.
constexpr double kSplitRatio = 8.0;
constexpr int kMaxPieces = 64;
// Whatever the budget per face, at most this many extra entries (~100 bytes each with their
// share of nodes, plus 80 during the build): a huge CAD input must not multiply the tree's memory.
constexpr double kMaxExtraRefs = 2e6;

// Branch-free min/max (std::fmin is a library call on some targets and dominated the build).
inline Vec3 lo3(const Vec3& a, const Vec3& b) {
  return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
inline Vec3 hi3(const Vec3& a, const Vec3& b) {
  return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}

bool finite(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Squared distance from p to the axis-aligned box [lo, hi] (0 inside).
// Branch-free: with lo <= hi at most one of lo - v, v - hi is positive, and that one is the gap.
inline double box_sqdist(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double v = p[k], below = lo[k] - v, above = v - hi[k];
    const double gap = below > above ? below : above;
    const double d = gap > 0.0 ? gap : 0.0;
    d2 += d * d;
  }
  return d2;
}

// Squared distance from p to the box of triangle t, padded by `pad` (the tree's entry_pad_: 1e-12
// x the largest |coordinate| of the whole set, at least what the nodes' boxes are padded by and
// far more than the rounding of a computed closest point), so a triangle farther than that from
// p cannot compute a closest point at or below it: a lower bound at a fraction of
// closest_point_on_triangle's cost. One pad for the set, not the triangle's own scale: a larger
// pad only lets a few more triangles through to the exact test (the result is the same), and
// the per-triangle scale was a third of this test's cost in the remesher's projections.
inline double triangle_box_sqdist(const Vec3& p, const std::array<Vec3, 3>& t, double pad) {
  const Vec3 lo = lo3(lo3(t[0], t[1]), t[2]), hi = hi3(hi3(t[0], t[1]), t[2]);
  return box_sqdist(p, lo - Vec3(pad, pad, pad), hi + Vec3(pad, pad, pad));
}

// Candidate c beats best: strictly closer, or equally close with a lower face index.
inline bool better(double d2, Index face, const ClosestHit& best) {
  return d2 < best.sqdist || (d2 == best.sqdist && face < best.face);
}

// Closest point on segment [a, b]; t is the weight of b.
inline Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, double& t) {
  Vec3 ab = b - a;
  double l2 = sqnorm(ab);
  t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return a + ab * t;
}

ClosestHit make_hit(const Vec3& p, const Vec3& q, double u, double v, double w) {
  ClosestHit h;
  h.point = q;
  h.bary[0] = u;
  h.bary[1] = v;
  h.bary[2] = w;
  h.sqdist = sqnorm(p - q);
  return h;
}

void check_vertices(const std::vector<Vec3>& V, const char* what) {
  for (size_t i = 0; i < V.size(); ++i)
    if (!finite(V[i]))
      throw InvalidInput(std::string(what) + " " + std::to_string(i) + " has a non-finite coordinate");
}

}  // namespace

std::vector<Index> spatial_order(const std::vector<Vec3>& P) {
  std::vector<Index> order(P.size());
  std::iota(order.begin(), order.end(), 0);
  if (P.size() < kSpatialOrderMin) return order;
  Vec3 lo = P[0], hi = P[0];
  for (const Vec3& p : P) {
    lo = lo3(lo, p);
    hi = hi3(hi, p);
  }
  auto spread = [](uint64_t x) {  // 21 bits -> every third bit
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<uint64_t, Index>> keys(P.size());
  for (size_t i = 0; i < P.size(); ++i) {
    uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      double ext = hi[k] - lo[k];
      double t = ext > 0 ? (P[i][k] - lo[k]) / ext : 0.0;
      code |= spread(static_cast<uint64_t>(t * 2097151.0)) << k;
    }
    keys[i] = {code, static_cast<Index>(i)};
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < P.size(); ++i) order[i] = keys[i].second;
  return order;
}

// ---------------------------------------------------------------------------------------------
ClosestHit closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi-region walk of Ericson 5.1.5: vertex regions, edge regions, then the interior.
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return make_hit(p, a, 1, 0, 0);

  Vec3 bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return make_hit(p, b, 0, 1, 0);

  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {
    double v = d1 / (d1 - d3);
    return make_hit(p, a + ab * v, 1 - v, v, 0);
  }

  Vec3 cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return make_hit(p, c, 0, 0, 1);

  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {
    double w = d2 / (d2 - d6);
    return make_hit(p, a + ac * w, 1 - w, 0, w);
  }

  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0 && (d4 - d3) + (d5 - d6) > 0) {
    double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return make_hit(p, b + (c - b) * w, 0, 1 - w, w);
  }

  double sum = va + vb + vc;
  if (sum > 0 && va >= 0 && vb >= 0 && vc >= 0) {
    // Interior: the point is the projection onto the plane, computed directly (its error is
    // ~eps * |p - a| whatever the triangle's shape; a + v ab + w ac loses ~eps * (len/height)^2
    // on slivers). The barycentrics are reported from the Voronoi-region sums.
    double v = vb / sum, w = vc / sum;
    Vec3 n = cross(ab, ac);
    double nn = sqnorm(n);
    Vec3 q = nn > 0 ? p - n * (dot(ap, n) / nn) : a + ab * v + ac * w;
    return make_hit(p, q, 1 - v - w, v, w);
  }

  // Degenerate triangle (collinear or coincident corners): best of the three edges.
  double t;
  ClosestHit best = make_hit(p, closest_on_segment(p, a, b, t), 1 - t, t, 0);
  ClosestHit h = make_hit(p, closest_on_segment(p, b, c, t), 0, 1 - t, t);
  if (h.sqdist < best.sqdist) best = h;
  h = make_hit(p, closest_on_segment(p, c, a, t), t, 0, 1 - t);
  if (h.sqdist < best.sqdist) best = h;
  return best;
}

// ---------------------------------------------------------------------------------------------
AABBTree::AABBTree(const std::vector<Vec3>& V, const std::vector<std::array<Index, 3>>& F,
                   double max_refs_per_face) {
  check_vertices(V, "vertex");
  const Index nv = static_cast<Index>(V.size());
  for (size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F[f][k] < 0 || F[f][k] >= nv)
        throw InvalidInput("face " + std::to_string(f) + " has vertex index " + std::to_string(F[f][k]) +
                           " outside [0, " + std::to_string(nv) + ")");
  const Index m = static_cast<Index>(F.size());
  if (m == 0) return;

  // The faces' centroids travel with them: rec[i] is the face at position i of order_, so every
  // scan of a node's range and its median split run on contiguous memory (they used to read
  // per-face boxes and centroids scattered over 160 MB at 1M vertices, level after level).
  struct Rec {
    Vec3 c;
    Index f;
    Index piece;  // -1: the whole triangle; else its box is pieces[piece]
  };
  // Pieces per face (early split clipping, see kSplitRatio).
  std::vector<uint8_t> npieces(m, 1);
#ifdef RB_AABB_STATS
  if (const char* env = std::getenv("RB_AABB_REFS")) max_refs_per_face = std::atof(env);
#endif
  const double budget =
      m + std::fmin((std::fmax(1.0, max_refs_per_face) - 1.0) * static_cast<double>(m), kMaxExtraRefs);
  if (budget > m) {
    // The expected number of leaf boxes containing a query point on the surface grows with the
    // sum of the boxes' areas. Cutting a sliver whose box has half area A into k pieces leaves
    // about A / k in all (each piece's box shrinks in both directions across which the sliver
    // lies), so the k - 1 -> k step gains A / (k (k - 1)): one common threshold lambda on that
    // gain, k = sqrt(A / lambda), is the best use of the reference budget. A piece's box cannot
    // be smaller than the piece, so k <= ratio / kSplitRatio (well-shaped triangles: k = 1).
    std::vector<float> box_area(m), ratio(m);
    double amax = 0;
    for (Index f = 0; f < m; ++f) {
      const Vec3 &a = V[F[f][0]], &b = V[F[f][1]], &c = V[F[f][2]];
      Vec3 e = hi3(hi3(a, b), c) - lo3(lo3(a, b), c);
      double ba = e.x * e.y + e.y * e.z + e.z * e.x;
      double area = 0.5 * std::sqrt(sqnorm(cross(b - a, c - a)));
      double r = area > 0 ? ba / area : (ba > 0 ? 1e30 : 0.0);
      ratio[f] = static_cast<float>(std::fmin(r, 1e30));
      box_area[f] = static_cast<float>(ba);
      amax = std::fmax(amax, ba);
    }
    auto pieces_at = [&](Index f, double lambda) -> int {
      if (!(ratio[f] > 2 * kSplitRatio)) return 1;
      double k = std::fmin(ratio[f] / kSplitRatio, static_cast<double>(kMaxPieces));
      if (lambda > 0) k = std::fmin(k, std::sqrt(box_area[f] / lambda));
      return k < 2 ? 1 : static_cast<int>(k);
    };
    auto total_at = [&](double lambda) {
      double t = 0;
      for (Index f = 0; f < m; ++f) t += pieces_at(f, lambda);
      return t;
    };
    double lambda = 0;
    if (total_at(0) > budget && amax > 0) {  // bisect lambda (in log scale) to fit the budget
      double lo_l = amax * 1e-12, hi_l = amax;
      for (int it = 0; it < 30; ++it) {
        double mid = std::sqrt(lo_l * hi_l);
        (total_at(mid) > budget ? lo_l : hi_l) = mid;
      }
      lambda = hi_l;
    }
    for (Index f = 0; f < m; ++f) npieces[f] = static_cast<uint8_t>(pieces_at(f, lambda));
  }
  size_t nrefs = 0;
  for (Index f = 0; f < m; ++f) nrefs += npieces[f];
  std::vector<Rec> rec(nrefs);
  std::vector<std::pair<Vec3, Vec3>> pieces;
  pieces.reserve(nrefs - m);
  {
    size_t r = 0;
    for (Index f = 0; f < m; ++f) {
      const Vec3 &a = V[F[f][0]], &b = V[F[f][1]], &c = V[F[f][2]];
      const int k = npieces[f];
      if (k == 1) {
        rec[r++] = {(a + b + c) / 3.0, f, -1};
        continue;
      }
      // Cut across the longest axis of the box into k slabs; each piece's box is the bounds of
      // the triangle's corners inside the slab and of its edges' crossings of the slab's planes.
      const Vec3 lo = lo3(lo3(a, b), c), hi = hi3(hi3(a, b), c);
      const Vec3 e = hi - lo;
      const int ax = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
      const Vec3* corner[3] = {&a, &b, &c};
      for (int j = 0; j < k; ++j) {
        const double s0 = j == 0 ? lo[ax] : lo[ax] + e[ax] * j / k;
        const double s1 = j == k - 1 ? hi[ax] : lo[ax] + e[ax] * (j + 1) / k;
        Vec3 plo(INFINITY, INFINITY, INFINITY), phi(-INFINITY, -INFINITY, -INFINITY);
        auto add = [&](const Vec3& q) {
          plo = lo3(plo, q);
          phi = hi3(phi, q);
        };
        for (int i = 0; i < 3; ++i) {
          const Vec3 &u = *corner[i], &v = *corner[(i + 1) % 3];
          if (u[ax] >= s0 && u[ax] <= s1) add(u);
          for (double s : {s0, s1}) {
            if ((u[ax] < s && v[ax] > s) || (u[ax] > s && v[ax] < s)) {
              Vec3 q = u + (v - u) * ((s - u[ax]) / (v[ax] - u[ax]));
              // keep the crossing inside the edge's own bounds (rounding)
              q = hi3(lo3(q, hi3(u, v)), lo3(u, v));
              add(q);
            }
          }
        }
        if (!(plo.x <= phi.x)) continue;  // cannot happen (the slab meets the triangle)
        pieces.push_back({plo, phi});
        rec[r++] = {(plo + phi) * 0.5, f, static_cast<Index>(pieces.size() - 1)};
      }
    }
    rec.resize(r);
    nrefs = r;
  }
  std::vector<uint8_t>().swap(npieces);
  Index nr = static_cast<Index>(nrefs);
  nodes_.reserve(2 * (nr / kLeafSize + 1));

  // Top-down median split on the longest axis of the centroid bounds; explicit stack, children are
  // created before being filled so that node indices do not depend on recursion order. The
  // median is by (centroid coordinate, face index), a strict total order, so each node's set of
  // faces is the same whatever order nth_element leaves inside the halves.
  struct Task {
    Index node, begin, end;
  };
  nodes_.push_back(Node{});
  std::vector<Task> stack{{0, 0, nr}};
  while (!stack.empty()) {
    Task t = stack.back();
    stack.pop_back();
    Node nd;
    Vec3 clo = rec[t.begin].c, chi = clo;
    for (Index i = t.begin; i < t.end; ++i) {
      clo = lo3(clo, rec[i].c);
      chi = hi3(chi, rec[i].c);
    }
    nd.begin = t.begin;
    nd.end = t.end;
    Vec3 ext = chi - clo;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    if (t.end - t.begin > kLeafSize && ext[axis] > 0) {
      Index mid = t.begin + (t.end - t.begin) / 2;
      std::nth_element(rec.begin() + t.begin, rec.begin() + mid, rec.begin() + t.end,
                       [axis](const Rec& a, const Rec& b) {
                         if (a.c[axis] != b.c[axis]) return a.c[axis] < b.c[axis];
                         return a.f < b.f || (a.f == b.f && a.piece < b.piece);
                       });
      nd.left = static_cast<Index>(nodes_.size());
      nd.right = nd.left + 1;
      nodes_.push_back(Node{});
      nodes_.push_back(Node{});
      stack.push_back({nd.right, mid, t.end});
      stack.push_back({nd.left, t.begin, mid});
    }
    nodes_[t.node] = nd;
  }
  Index nr_kept = nr;
  if (!pieces.empty()) {
    // Pieces of one face that ended in the same leaf become one entry with the union of their
    // boxes (the face would be tested twice). Leaves are compacted in range order; only leaves
    // read begin/end.
    std::vector<Index> leaves;
    for (Index n = 0; n < static_cast<Index>(nodes_.size()); ++n)
      if (nodes_[n].left < 0) leaves.push_back(n);
    std::sort(leaves.begin(), leaves.end(),
              [&](Index a, Index b) { return nodes_[a].begin < nodes_[b].begin; });
    Index w = 0;
    for (Index n : leaves) {
      Node& nd = nodes_[n];
      std::sort(rec.begin() + nd.begin, rec.begin() + nd.end, [](const Rec& a, const Rec& b) {
        return a.f < b.f || (a.f == b.f && a.piece < b.piece);
      });
      const Index begin = w;
      for (Index i = nd.begin; i < nd.end; ++i) {
        if (w > begin && rec[w - 1].f == rec[i].f) {
          auto& u = pieces[rec[w - 1].piece];
          const auto& v = pieces[rec[i].piece];
          u = {lo3(u.first, v.first), hi3(u.second, v.second)};
          continue;
        }
        rec[w++] = rec[i];
      }
      nd.begin = begin;
      nd.end = w;
    }
    nr_kept = w;
    rec.resize(w);
  }
#ifdef RB_AABB_STATS
  std::fprintf(stderr, "aabb-build faces %d refs %d (before merging %d)\n", m, nr_kept, nr);
#endif
  nr = nr_kept;
  order_.resize(nr);
  std::vector<Index> piece_of(pieces.empty() ? 0 : nr);
  for (Index i = 0; i < nr; ++i) {
    order_[i] = rec[i].f;
    if (!pieces.empty()) piece_of[i] = rec[i].piece;
  }
  std::vector<Rec>().swap(rec);
  tris_.resize(nr);
  slot_.assign(m, -1);
  for (Index i = 0; i < nr; ++i) {
    const auto& t = F[order_[i]];
    tris_[i] = {V[t[0]], V[t[1]], V[t[2]]};
    if (slot_[order_[i]] < 0) slot_[order_[i]] = i;
  }
  // Boxes bottom-up (children have larger indices than their parent): a leaf's is the bounds of
  // its triangles' corners, a parent's the union of its children's -- the bounds of the same
  // faces as a scan of the node's range gives. Then each is padded by a few ulps of its own
  // scale, so a closest point computed with rounding never lies outside the box of its triangle
  // (strict pruning then cannot drop a tied candidate).
  std::vector<std::pair<Vec3, Vec3>> box(nodes_.size());
  for (Index n = static_cast<Index>(nodes_.size()) - 1; n >= 0; --n) {
    const Node& nd = nodes_[n];
    if (nd.left < 0) {
      Vec3 lo = tris_[nd.begin][0], hi = lo;
      if (!piece_of.empty() && piece_of[nd.begin] >= 0) lo = hi = pieces[piece_of[nd.begin]].first;
      for (Index i = nd.begin; i < nd.end; ++i) {
        if (!piece_of.empty() && piece_of[i] >= 0) {
          lo = lo3(lo, pieces[piece_of[i]].first);
          hi = hi3(hi, pieces[piece_of[i]].second);
          continue;
        }
        for (const Vec3& p : tris_[i]) {
          lo = lo3(lo, p);
          hi = hi3(hi, p);
        }
      }
      box[n] = {lo, hi};
    } else {
      box[n] = {lo3(box[nd.left].first, box[nd.right].first), hi3(box[nd.left].second, box[nd.right].second)};
    }
  }
  for (size_t n = 0; n < nodes_.size(); ++n) {
    Node& nd = nodes_[n];
    nd.lo = box[n].first;
    nd.hi = box[n].second;
    double pad = 1e-12 * (1.0 + std::fmax(std::fabs(nd.lo.x), std::fmax(std::fabs(nd.hi.x),
                          std::fmax(std::fmax(std::fabs(nd.lo.y), std::fabs(nd.hi.y)),
                                    std::fmax(std::fabs(nd.lo.z), std::fabs(nd.hi.z))))));
    nd.lo -= Vec3(pad, pad, pad);
    nd.hi += Vec3(pad, pad, pad);
    // the root's box bounds every corner, so its pad is 1e-12 x the set's largest |coordinate|
    if (n == 0) entry_pad_ = pad;
  }
  parent_.assign(nodes_.size(), -1);
  leaf_of_.assign(m, -1);
  for (size_t n = 0; n < nodes_.size(); ++n) {
    const Node& nd = nodes_[n];
    if (nd.left >= 0) {
      if (!(nd.left & 1) || nd.right != nd.left + 1)
        throw std::logic_error("AABBTree: children must be created in (odd, odd + 1) pairs");
      parent_[nd.left] = parent_[nd.right] = static_cast<Index>(n);
      continue;
    }
    for (Index i = nd.begin; i < nd.end; ++i)
      if (slot_[order_[i]] == i) leaf_of_[order_[i]] = static_cast<Index>(n);
  }
  build_capsules(piece_of);
}

// A sliver (height over its longest edge below kSliverHeight) lies in the capsule of radius
// `height` around that edge: every point of the triangle is a convex combination of its corners,
// and the distance to a segment is convex, so at most its largest value at a corner (0, 0 and
// the third corner's). A query point at distance d from the segment is then at least d - height
// from the triangle. Where a point lies on a sliver strip (a CAD face cut into long thin faces)
// it is inside the axis-aligned boxes of most of the strip, and the box test keeps them all; the
// capsule prunes every sliver that does not pass within its own height of the point.
namespace {
constexpr double kSliverHeight = 0.25;
}

void AABBTree::build_capsules(const std::vector<Index>& piece_of) {
  if (piece_of.empty()) return;
  const Index nr = static_cast<Index>(tris_.size());
  std::vector<Index> of(nr, -1);
  std::vector<Capsule> caps;
  for (Index i = 0; i < nr; ++i) {
    if (piece_of[i] < 0) continue;
    const auto& t = tris_[i];
    int e = 0;
    double l2 = sqnorm(t[1] - t[0]);
    for (int k = 1; k < 3; ++k) {
      const double s = sqnorm(t[(k + 1) % 3] - t[k]);
      if (s > l2) l2 = s, e = k;
    }
    if (!(l2 > 0)) continue;
    double w;
    const Vec3& c = t[(e + 2) % 3];
    const double h = distance(c, closest_on_segment(c, t[e], t[(e + 1) % 3], w));
    const double len = std::sqrt(l2);
    if (!(h < kSliverHeight * len)) continue;
    of[i] = static_cast<Index>(caps.size());
    caps.push_back({t[e], (t[(e + 1) % 3] - t[e]) / len, len, h});
  }
  if (caps.empty()) return;
  capsules_.swap(caps);
  capsule_of_.swap(of);
}

// Is entry i certainly farther from p than the best so far (`best_sqdist`), by more than 4 entry
// pads (1e-12 of the coordinates' scale each, far above the rounding of the segment distance
// below, of the radius, and of the closest point closest_point_on_triangle computes, a few ulps
// of the same scale, so a face whose computed distance could tie or beat the best is never
// passed over)? The distance to the segment from the cross product with its unit direction
// (no cancellation near the segment, where it matters), or to its nearer end beyond it.
bool AABBTree::capsule_farther(Index i, const Vec3& p, double best_sqdist) const {
  const Index k = capsule_of_[i];
  if (k < 0) return false;  // not a sliver: no square root spent on it
  const Capsule& c = capsules_[k];
  const Vec3 v = p - c.a;
  const double t = dot(v, c.u);
  double d2;
  if (t <= 0) d2 = sqnorm(v);
  else if (t >= c.len) d2 = sqnorm(v - c.len * c.u);
  else d2 = sqnorm(cross(v, c.u));
  const double r = std::sqrt(best_sqdist) + 4 * entry_pad_ + c.radius;
  return d2 > r * r;
}

// The closest point on each triangle of a leaf, kept in best when it beats it (`skip`: an entry
// already tested).
template <bool kStopAtZero>
void AABBTree::scan_leaf(const Node& nd, const Vec3& p, ClosestHit& best, Index skip) const {
  RB_STAT(g_leaves, 1);
  for (Index i = nd.begin; i < nd.end; ++i) {
    if (i == skip) continue;
    const auto& t = tris_[i];
    if (triangle_box_sqdist(p, t, entry_pad_) > best.sqdist) continue;  // then so is its closest point
    if (!capsule_of_.empty() && capsule_farther(i, p, best.sqdist)) continue;
    RB_STAT(g_tests, 1);  // point-triangle tests, as before the box test
    ClosestHit h = closest_point_on_triangle(p, t[0], t[1], t[2]);
    Index f = order_[i];
    if (better(h.sqdist, f, best)) {
      h.face = f;
      best = h;
      if (kStopAtZero && best.sqdist == 0) return;
    }
  }
}

// Nearest-first depth-first traversal with an explicit stack; a subtree is skipped only when its
// box is strictly farther than the best candidate found so far. kStopAtZero: return as soon as
// the best is at distance 0 (closest_or_first_zero).
template <bool kStopAtZero>
void AABBTree::query(Index root, const Vec3& p, ClosestHit& best) const {
  struct Entry {
    Index node;
    double d2;
  };
  Entry stack[128];  // depth <= log2(m / leaf) + 1 < 64 for any Index-sized mesh, two per level
  int top = 0;
  stack[top++] = {root, box_sqdist(p, nodes_[root].lo, nodes_[root].hi)};
  while (top > 0) {
    Entry e = stack[--top];
    if (e.d2 > best.sqdist) continue;
    const Node& nd = nodes_[e.node];
    if (nd.left < 0) {
      scan_leaf<kStopAtZero>(nd, p, best);
      if (kStopAtZero && best.sqdist == 0) return;
      continue;
    }
    const Node &l = nodes_[nd.left], &r = nodes_[nd.right];
    double dl = box_sqdist(p, l.lo, l.hi), dr = box_sqdist(p, r.lo, r.hi);
    // push the farther child first so the nearer one is visited next
    if (dl <= dr) {
      if (dr <= best.sqdist) stack[top++] = {nd.right, dr};
      if (dl <= best.sqdist) stack[top++] = {nd.left, dl};
    } else {
      if (dl <= best.sqdist) stack[top++] = {nd.left, dl};
      if (dr <= best.sqdist) stack[top++] = {nd.right, dr};
    }
  }
}

ClosestHit AABBTree::closest(const Vec3& p) const { return search<false>(p, -1); }
ClosestHit AABBTree::closest(const Vec3& p, Index hint_face) const { return search<false>(p, hint_face); }
ClosestHit AABBTree::closest_or_first_zero(const Vec3& p, Index hint_face) const {
  return search<true>(p, hint_face);
}

template <bool kStopAtZero>
ClosestHit AABBTree::search(const Vec3& p, Index hint_face) const {
  if (nodes_.empty()) throw InvalidInput("closest-point query on an empty triangle set");
  if (!finite(p)) throw InvalidInput("closest-point query at a non-finite point");
  ClosestHit best;
  best.sqdist = INFINITY;
  best.face = std::numeric_limits<Index>::max();
  RB_STAT(g_queries, 1);
  if (hint_face < 0 || hint_face >= size()) {
    query<kStopAtZero>(0, p, best);
    return best;
  }
  // Seeded: the hint face first (the corners tris_ holds for it, so the tie test later compares
  // equal values), then the rest of its leaf, then, walking up to the root, each sibling subtree
  // whose box is not strictly farther than the best so far. Every leaf lies in the hint's leaf or
  // in one of those siblings, and a subtree is skipped only when strictly farther than the best,
  // so the answer is the same (sqdist, face) minimum as a descent from the root gives (the order
  // of the candidates does not matter: `better` is a strict total order), with about half the box
  // tests when the answer is near the hint -- as it is for the remesher's queries.
  const Index hint_slot = slot_[hint_face];
  const auto& t = tris_[hint_slot];
  best = closest_point_on_triangle(p, t[0], t[1], t[2]);
  best.face = hint_face;
  if (kStopAtZero && best.sqdist == 0) return best;
  Index child = leaf_of_[hint_face];
  scan_leaf<kStopAtZero>(nodes_[child], p, best, hint_slot);
  for (Index parent = parent_[child]; parent >= 0; child = parent, parent = parent_[child]) {
    if (kStopAtZero && best.sqdist == 0) return best;
    // children are created in pairs (left odd, right = left + 1; see the build), so the sibling
    // is found without reading the parent's node (a cache miss per level)
    const Index sibling = (child & 1) ? child + 1 : child - 1;
    if (box_sqdist(p, nodes_[sibling].lo, nodes_[sibling].hi) <= best.sqdist)
      query<kStopAtZero>(sibling, p, best);
  }
  return best;
}

void AABBTree::set_face_normals(const std::vector<Vec3>& face_normal) {
  if (face_normal.size() != slot_.size())
    throw InvalidInput("set_face_normals: " + std::to_string(face_normal.size()) + " normals for " +
                       std::to_string(slot_.size()) + " faces");
  const size_t nn = nodes_.size();
  cone_axis_.assign(nn, Vec3());
  cone_cos_.assign(nn, -2.0);
  cone_sin_.assign(nn, 0.0);
  // A slack on every half-angle (radians): the cones only have to contain the normals, and a
  // decision from a cone is taken only with a margin (side_near), so rounding cannot flip it.
  constexpr double kSlack = 1e-9;
  std::vector<double> angle(nn, 4.0);  // > pi: no cone
  for (Index k = static_cast<Index>(nn) - 1; k >= 0; --k) {  // children after their parent
    const Node& nd = nodes_[k];
    Vec3 axis;
    double half = 0;
    if (nd.left < 0) {
      for (Index i = nd.begin; i < nd.end; ++i) axis += face_normal[order_[i]];
      const double len = norm(axis);
      if (!(len > 0)) continue;
      axis = axis / len;
      // The widest normal is the one of the smallest dot, clamped to [-1, 1] as before (a NaN
      // counts as -1): one acos per leaf (acos decreases), not one per face.
      double lowest = 1.0;
      for (Index i = nd.begin; i < nd.end; ++i) {
        const double d = dot(axis, face_normal[order_[i]]);
        lowest = d > -1.0 ? std::min(lowest, d) : -1.0;
        if (lowest == -1.0) break;
      }
      half = std::acos(lowest);
    } else {
      const Index l = nd.left, r = nd.right;
      if (angle[l] > M_PI_2 || angle[r] > M_PI_2) continue;
      axis = cone_axis_[l] + cone_axis_[r];
      const double len = norm(axis);
      if (!(len > 0)) continue;
      axis = axis / len;
      for (Index c : {l, r})
        half = std::max(half, std::acos(std::min(1.0, std::max(-1.0, dot(axis, cone_axis_[c])))) + angle[c]);
    }
    half += kSlack;
    if (!(half < M_PI_2)) continue;
    angle[k] = half;
    cone_axis_[k] = axis;
    cone_cos_[k] = std::cos(half);
    cone_sin_[k] = std::sin(half);
  }
}

int AABBTree::side_near(const Vec3& p, double bound_sqdist, const Vec3& n, double cos_min,
                        const std::vector<Vec3>& face_normal) const {
  if (cone_cos_.size() != nodes_.size() || nodes_.empty())
    throw std::logic_error("AABBTree::side_near before set_face_normals");
  // A cone decides a node only this far from the test's threshold (cosines): far above the
  // rounding of the cone's angles and of dot(n, m), so every normal in it is on that side.
  constexpr double kMargin = 1e-7;
  // 1: every normal of node k passes, -1: none does, 0: its cone cannot tell (or it has none).
  const auto cone_side = [&](Index k) {
    if (!(cone_cos_[k] >= -1)) return 0;
    // theta: the angle of n from the axis; every normal is within theta + half and beyond
    // theta - half of n (half < 90 degrees)
    const double c = std::min(1.0, std::max(-1.0, dot(n, cone_axis_[k])));
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double co = cone_cos_[k], si = cone_sin_[k];
    if (c > 0 && c * co - s * si > cos_min + kMargin) return 1;   // cos(theta + half): all pass
    if (c < co && c * co + s * si < cos_min - kMargin) return -1;  // cos(theta - half): all fail
    return 0;
  };
  // Only a side not seen yet can change the answer, so a face or a subtree known to be on a
  // seen side is passed over whether it lies within the bound or not (the same answer, fewer
  // distance tests).
  bool seen[2] = {false, false};  // [0]: a failing face, [1]: a passing one
  Index stack[128];  // as in query: depth < 64, two entries per level
  int top = 0;
  if (box_sqdist(p, nodes_[0].lo, nodes_[0].hi) <= bound_sqdist) stack[top++] = 0;
  while (top > 0) {
    const Index k = stack[--top];
    const Node& nd = nodes_[k];
    if (const int side = cone_side(k)) {
      seen[side > 0] = true;
      if (seen[0] && seen[1]) return 0;
      continue;
    }
    if (nd.left < 0) {
      for (Index i = nd.begin; i < nd.end; ++i) {
        const bool pass = dot(n, face_normal[order_[i]]) > cos_min;
        if (seen[pass] || triangle_box_sqdist(p, tris_[i], entry_pad_) > bound_sqdist) continue;
        seen[pass] = true;
        if (seen[0] && seen[1]) return 0;
      }
      continue;
    }
    for (Index child : {nd.left, nd.right})
      if (box_sqdist(p, nodes_[child].lo, nodes_[child].hi) <= bound_sqdist) stack[top++] = child;
  }
  return seen[1] ? 1 : seen[0] ? -1 : 0;
}

std::vector<ClosestHit> closest_points(const AABBTree& tree, const std::vector<Vec3>& P, int threads,
                                       const std::vector<Index>& hints) {
  if (tree.size() == 0) throw InvalidInput("closest-point query on an empty triangle set");
  check_vertices(P, "query point");
  if (!hints.empty() && hints.size() != P.size())
    throw InvalidInput("closest_points: " + std::to_string(hints.size()) + " hints for " +
                       std::to_string(P.size()) + " query points");
  std::vector<ClosestHit> out(P.size());
  const std::vector<Index> order = spatial_order(P);
  parallel_for(0, static_cast<int64_t>(P.size()), threads, [&](int64_t k) {
    const Index i = order[k];
    out[i] = hints.empty() ? tree.closest(P[i]) : tree.closest(P[i], hints[i]);
  }, 1024);
  return out;
}

std::vector<int> sides_near(AABBTree& tree, const std::vector<Vec3>& P, const std::vector<Vec3>& N,
                            const std::vector<double>& bound_sqdist, double cos_min,
                            const std::vector<Vec3>& face_normal) {
  if (tree.size() == 0) throw InvalidInput("side query on an empty triangle set");
  check_vertices(P, "query point");
  check_vertices(N, "test normal");
  check_vertices(face_normal, "face normal");
  if (N.size() != P.size() || bound_sqdist.size() != P.size())
    throw InvalidInput("sides_near: " + std::to_string(N.size()) + " normals and " +
                       std::to_string(bound_sqdist.size()) + " bounds for " +
                       std::to_string(P.size()) + " query points");
  tree.set_face_normals(face_normal);
  std::vector<int> out(P.size());
  for (size_t i = 0; i < P.size(); ++i)
    out[i] = tree.side_near(P[i], bound_sqdist[i], N[i], cos_min, face_normal);
  return out;
}

// ---------------------------------------------------------------------------------------------
PointKdTree::PointKdTree(const std::vector<Vec3>& points) : pts_(points) {
  check_vertices(points, "point");
  order_.resize(pts_.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(pts_.size());
  if (!pts_.empty()) root_ = build(0, static_cast<Index>(pts_.size()), 0);
}

// One node per point: the median along the axis of largest spread, (coordinate, index) order.
Index PointKdTree::build(Index begin, Index end, int depth) {
  if (begin >= end) return -1;
  Vec3 lo = pts_[order_[begin]], hi = lo;
  for (Index i = begin; i < end; ++i) {
    lo = vmin(lo, pts_[order_[i]]);
    hi = vmax(hi, pts_[order_[i]]);
  }
  Vec3 ext = hi - lo;
  int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  Index mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](Index i, Index j) {
                     double ci = pts_[i][axis], cj = pts_[j][axis];
                     return ci < cj || (ci == cj && i < j);
                   });
  Index id = static_cast<Index>(nodes_.size());
  nodes_.push_back(Node{order_[mid], -1, -1, axis});
  Index l = build(begin, mid, depth + 1);
  Index r = build(mid + 1, end, depth + 1);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

void PointKdTree::query(Index node, const Vec3& p, Index& best, double& best_d2) const {
  if (node < 0) return;
  const Node& nd = nodes_[node];
  double d2 = sqnorm(p - pts_[nd.point]);
  if (d2 < best_d2 || (d2 == best_d2 && nd.point < best)) {
    best = nd.point;
    best_d2 = d2;
  }
  double diff = p[nd.axis] - pts_[nd.point][nd.axis];
  Index near = diff < 0 ? nd.left : nd.right, far = diff < 0 ? nd.right : nd.left;
  query(near, p, best, best_d2);
  if (diff * diff <= best_d2) query(far, p, best, best_d2);
}

Index PointKdTree::nearest(const Vec3& p) const {
  if (root_ < 0) throw InvalidInput("nearest-point query on an empty point set");
  if (!finite(p)) throw InvalidInput("nearest-point query at a non-finite point");
  Index best = std::numeric_limits<Index>::max();
  double best_d2 = INFINITY;
  query(root_, p, best, best_d2);
  return best;
}

std::vector<Index> nearest_points(const PointKdTree& tree, const std::vector<Vec3>& P, int threads) {
  check_vertices(P, "query point");
  std::vector<Index> out(P.size());
  if (P.empty()) return out;
  tree.nearest(P[0]);  // throws (in this thread) if the tree is empty
  const std::vector<Index> order = spatial_order(P);
  parallel_for(0, static_cast<int64_t>(P.size()), threads, [&](int64_t k) {
    const Index i = order[k];
    out[i] = tree.nearest(P[i]);
  }, 1024);
  return out;
}

}  // namespace rb
