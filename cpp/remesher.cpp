// The edge-reconnection remesher (see remesher.h and docs/remesher.md).
//
// One RemeshRun per run(scale): its run() is the paper's loop. Everything that changes topology is
// serial (deterministic order over edge indices); the per-vertex stages (normals, relaxation,
// projection) are Jacobi updates under parallel_for, so any thread count gives the same bits.
#include "remesher.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include "aabb.h"
#include "errors.h"
#include "halfedge.h"
#include "parallel.h"

namespace rb {

namespace {

// ------------------------------------------------------------------ variant rules
// Where the paper's text and the authors' released code differ inside the loop, each variant is
// one object, chosen once per Remesher (Remesher::Impl::rules): the stages call its rules by name
// and never ask which variant they run. (Differences that are plain numbers -- ratios, relocation
// weights and steps, projection -- are parameter defaults instead, see resolve().)
class VariantRules {
 public:
  VariantRules(const RemeshParams& p, const TriMesh& input, const std::vector<double>& sizing)
      : split_ratio_(*p.split_ratio), collapse_ratio_(*p.collapse_ratio), input_(input),
        sizing_(sizing) {}
  virtual ~VariantRules() = default;
  // Split: is an edge of length len between vertices of target lengths La, Lb too long?
  virtual bool too_long(double len, double La, double Lb) const = 0;
  // Collapse (the loop's stage): is it too short?
  virtual bool too_short(double len, double La, double Lb) const = 0;
  // The target length at scale 1 for a vertex at p, whose closest input point is hit.
  virtual double input_sizing(const ClosestHit& hit, const Vec3& p) const = 0;
  // May a collapse take an edge with a boundary vertex (keeping the boundary where it is)?
  virtual bool collapses_at_boundary() const = 0;
  // After a midpoint collapse in the loop, is the target length re-read at the midpoint (true)
  // or the mean of the two ends kept (false)?
  virtual bool rereads_collapsed_sizing() const = 0;
  // Flip: the cost of a vertex whose valence is off its ideal by d (summed over the quad).
  virtual int valence_cost(int d) const = 0;
  // Flip: may the new diagonal (c, d) exist, whatever the valences gain?
  virtual bool flip_length_ok(const Vec3& c, const Vec3& d, double Lc, double Ld) const = 0;

 protected:
  const double split_ratio_, collapse_ratio_;
  const TriMesh& input_;
  const std::vector<double>& sizing_;
};

// What the paper states (csf-method.md, Sec. 4.2 steps 4-7).
class PaperRules final : public VariantRules {
 public:
  using VariantRules::VariantRules;
  bool too_long(double len, double La, double Lb) const override {
    return len > split_ratio_ * std::min(La, Lb);
  }
  bool too_short(double len, double La, double Lb) const override {
    return len < collapse_ratio_ * std::max(La, Lb);
  }
  // Linear interpolation of the input's per-vertex sizing on the closest input face.
  double input_sizing(const ClosestHit& hit, const Vec3&) const override {
    const auto& t = input_.F[hit.face];
    return hit.bary[0] * sizing_[t[0]] + hit.bary[1] * sizing_[t[1]] + hit.bary[2] * sizing_[t[2]];
  }
  bool collapses_at_boundary() const override { return true; }
  // The mean of the ends is what the interpolation would give up to the projection, which
  // re-reads it at the end of the iteration (a tree query saved per collapse).
  bool rereads_collapsed_sizing() const override { return false; }
  int valence_cost(int d) const override { return d * d; }
  bool flip_length_ok(const Vec3&, const Vec3&, double, double) const override { return true; }
};

// What the authors' released code does.
class AuthorsCodeRules final : public VariantRules {
 public:
  AuthorsCodeRules(const RemeshParams& p, const TriMesh& input, const std::vector<double>& sizing,
                   const PointKdTree& nearest)
      : VariantRules(p, input, sizing), nearest_(nearest) {}
  bool too_long(double len, double La, double Lb) const override {
    return len >= split_ratio_ * std::min(La, Lb);
  }
  bool too_short(double len, double La, double Lb) const override {
    return len < collapse_ratio_ * std::min(La, Lb);
  }
  // The sizing of the input vertex nearest to the vertex.
  double input_sizing(const ClosestHit&, const Vec3& p) const override {
    return sizing_[nearest_.nearest(p)];
  }
  bool collapses_at_boundary() const override { return false; }
  // It never projects, so nothing else would refresh the kept vertex's length and hint.
  bool rereads_collapsed_sizing() const override { return true; }
  int valence_cost(int d) const override { return std::abs(d); }
  // The new diagonal must lie in [0.8, 4/3] x the smaller target length of its ends.
  bool flip_length_ok(const Vec3& c, const Vec3& d, double Lc, double Ld) const override {
    const double len = distance(c, d), m = std::min(Lc, Ld);
    return !(len < 0.8 * m || len > 4.0 / 3.0 * m);
  }

 private:
  const PointKdTree& nearest_;
};

}  // namespace

struct Remesher::Impl {
  TriMesh input;
  std::vector<double> sizing;
  RemeshParams params;
  // Declared before `base`: build_base fills them (on a second thread) while it builds `base`.
  // The AABB tree: read it through search_tree() (see start_tree_build). Its build's state is
  // declared here too, before `base`, since build_base sets it with one thread.
  std::unique_ptr<AABBTree> tree;
  mutable std::mutex tree_mutex_;
  mutable std::thread tree_thread_;
  mutable std::atomic<bool> tree_ready_{false};
  std::exception_ptr tree_error_;
  bool tree_started_ = false;
  std::unique_ptr<PointKdTree> kd;  // nearest input vertex; built for authors-code only
  std::vector<Vec3> face_normal;    // unit normals of the input faces
  HalfedgeMesh base;  // the input's connectivity, built once (throws TopologyError first)
  std::vector<Index> vertex_face;  // one input face per input vertex (projection hint)
  // face_adj[f][k]: the input face across the edge opposite corner k of face f (-1: boundary).
  std::vector<std::array<Index, 3>> face_adj;
  // Squared distance within which a face may compute a closest point that rounds to the query
  // point (closest_at_zero): (64 eps (largest |coordinate| + longest edge))^2, generous over the
  // few ulps closest_point_on_triangle loses.
  double zero_tol2_ = 0;
  std::unique_ptr<const VariantRules> rules;  // the variant's rules (set_sizing); none before
  std::mutex base_mutex_;
  bool base_taken_ = false;  // base moved into the first run (take_base)
  // Everything but the sizing (the rules read it): set_sizing() completes the Impl.
  Impl(TriMesh in, const RemeshParams& p) : input(std::move(in)), params(p), base(build_base()) {
    // From the face's own halfedges (h0 ends at corner 0, so h0, h1, h2 lie opposite corners
    // 1, 2, 0): the faces of their opposites, without a find_halfedge rotation per edge.
    face_adj.resize(input.nf());
    for (Index f = 0; f < input.nf(); ++f) {
      const Index h0 = base.face_halfedge(f), h1 = base.next(h0), h2 = base.next(h1);
      face_adj[f] = {base.face(h2 ^ 1), base.face(h0 ^ 1), base.face(h1 ^ 1)};
    }
    double coord = 0, edge2 = 0;
    for (const Vec3& v : input.V)
      coord = std::max(coord, std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z))));
    for (const auto& t : input.F)
      for (int k = 0; k < 3; ++k) edge2 = std::max(edge2, sqnorm(input.V[t[k]] - input.V[t[(k + 1) % 3]]));
    const double tol = 64 * std::numeric_limits<double>::epsilon() * (coord + std::sqrt(edge2));
    zero_tol2_ = tol * tol;
  }
  ~Impl() {
    if (tree_thread_.joinable()) tree_thread_.join();
  }

  // With two threads or more the AABB tree (and its normal cones) is not built by the
  // constructor but on a thread of its own that the first run starts: the constructor's caller
  // computes the sizing meanwhile on the other core (methods/csf.py), and the run's first stage,
  // iteration 1's collapse passes, runs on one core and asks the tree only at creases. So the
  // tree (~0.7 s of CPU at 1M input faces) is built on a core that would be idle, instead of
  // competing with the sizing before the run. The first query waits for it (search_tree); the
  // tree is the same, so every result is the same bits. With one thread it is built in the
  // constructor, as before.
  void start_tree_build() {
    if (tree_ready_.load(std::memory_order_acquire)) return;
    std::lock_guard<std::mutex> lock(tree_mutex_);
    if (tree_started_ || tree_ready_.load(std::memory_order_relaxed)) return;
    tree_started_ = true;
    tree_thread_ = std::thread([this] {
      try {
        build_tree();
      } catch (...) {
        tree_error_ = std::current_exception();
      }
    });
  }
  // The AABB tree, waiting for its build (started by run() or closest() first). A failure of
  // the build is thrown to every caller.
  const AABBTree& search_tree() const {
    if (!tree_ready_.load(std::memory_order_acquire)) wait_for_tree();
    return *tree;
  }

  // The mesh a run starts from. The first run takes `base` itself: a csf call usually makes one
  // run (the in-loop target control lands within the size window), so copying base for it
  // doubled the mesh in memory (~140 MB at 1M input vertices) and cost a pass over every array
  // for nothing. A later run rebuilds it from `input`: the same constructor on the same input,
  // so the same mesh, bit for bit. The mutex: the binding releases the GIL during run(), so two
  // runs may start at once.
  HalfedgeMesh take_base() {
    {
      std::lock_guard<std::mutex> lock(base_mutex_);
      if (!base_taken_) {
        base_taken_ = true;
        return std::move(base);
      }
    }
    return HalfedgeMesh(input);
  }
  // The sizing (checked by the caller) and the variant's rules, which read it.
  void set_sizing(std::vector<double> s) {
    rules.reset();
    sizing = std::move(s);
    if (params.variant == Variant::Paper)
      rules = std::make_unique<PaperRules>(params, input, sizing);
    else
      rules = std::make_unique<AuthorsCodeRules>(params, input, sizing, *kd);
  }

  // The exact closest point of the input surface to p (as tree->closest(p)), seeded by a walk
  // from `hint` over adjacent input faces towards p: the walk ends on or next to the closest face,
  // so the tree query starts with a near-final bound and visits one or two leaves instead of
  // every leaf within the distance to the hint face (a vertex that moved by a third of an output
  // edge is several input faces away from its old closest face). Same result for any hint.
  // Steps of the walk: 16 crossed a few slivers of a CAD strip (1e-4 wide) and left half the
  // queries whose answer is at distance 0 to the tree; 64 finds 3/4 of them on cad_box.
  static constexpr int kMaxWalk = 64;
  ClosestHit closest(const Vec3& p, Index hint) const {
    if (hint >= 0) {
      auto on = [&](Index f) {
        const auto& t = input.F[f];
        return closest_point_on_triangle(p, input.V[t[0]], input.V[t[1]], input.V[t[2]]);
      };
      ClosestHit cur = on(hint);
      for (int step = 0; step < kMaxWalk; ++step) {
        Index next = -1;
        ClosestHit best = cur;
        for (int k = 0; k < 3; ++k) {
          // the closest point lies on the edge opposite corner k only where its weight is 0
          if (cur.bary[k] > 0 || face_adj[hint][k] < 0) continue;
          const ClosestHit h = on(face_adj[hint][k]);
          if (h.sqdist < best.sqdist) {
            best = h;
            next = face_adj[hint][k];
          }
        }
        if (next < 0) break;
        hint = next;
        cur = best;
      }
      if (cur.sqdist == 0) {
        const ClosestHit local = closest_at_zero(p, hint, cur);
        if (local.face >= 0) return local;
        return search_tree().closest(p, hint);
      }
    }
    // The tree stops at the first face at distance 0 it meets (a point on a flat face is inside
    // the boxes of 50-450 slivers, each of which a full search must test for a lower index); the
    // tie is then resolved around that face as above.
    const AABBTree& t = search_tree();
    const ClosestHit hit = t.closest_or_first_zero(p, hint);
    if (hit.sqdist > 0) return hit;
    const ClosestHit local = closest_at_zero(p, hit.face, hit);
    return local.face >= 0 ? local : t.closest(p, hint);
  }

  // Exact ties at distance 0, answered locally (the same bits as tree->closest(p)). The walk
  // ended on face f with p exactly on it (sqdist 0: the minimum), and the tree's answer is then
  // the lowest-index face whose computed closest point is p itself. A face can compute exactly p
  // only if it passes within rounding of p (closest_point_on_triangle's point is within a few
  // ulps of the scale of its corners from a point of the triangle), so within zero_tol_ of p,
  // and the faces that do are found by a flood from f across the edges that pass within
  // zero_tol_ of p: a point inside f far from its edges stops at f; one on an edge (or within
  // rounding of it) adds the face across; one at a corner, its fan. Which of these applies is not
  // read from f's barycentrics: a point exactly on an edge may be classed as inside f with a
  // weight of 1e-17 and the neighbour's edge projection may still round to p, or not. Among the
  // faces reached, the lowest index at distance 0 wins, as in the tree.
  // Returns face -1 (the caller asks the tree) when the flood meets a boundary edge (an unwelded
  // seam: the faces across are another component at the same place) or more than kMaxFlood faces
  // (a fan's centre).
  // Inputs where the answer can differ from the tree's: another part of the surface within
  // zero_tol_ of p that the flood does not reach -- overlapping or self-intersecting faces
  // through p, two components or two sheets touching at p (or passing within ~1e-13 x the
  // coordinates of each other there). The result is then still an exact closest point at distance
  // 0, on f or a face around it, but the lowest index among those rather than among all faces at
  // distance 0; the tree would give another face (and barycentrics) at the same point.
  static constexpr int kMaxFlood = 24;
  ClosestHit closest_at_zero(const Vec3& p, Index f, const ClosestHit& on_f) const {
    ClosestHit best = on_f;
    best.face = f;
    Index seen[kMaxFlood];
    int n = 0, head = 0;
    seen[n++] = f;
    while (head < n) {
      const Index g = seen[head++];
      const auto& t = input.F[g];
      for (int k = 0; k < 3; ++k) {
        const Vec3 &a = input.V[t[(k + 1) % 3]], &b = input.V[t[(k + 2) % 3]];
        const Vec3 ab = b - a;
        const double l2 = sqnorm(ab);
        const double u = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
        if (sqnorm(p - (a + ab * u)) > zero_tol2_) continue;  // p is not on this edge
        const Index h = face_adj[g][k];
        if (h < 0) {
          best.face = -1;
          return best;
        }
        bool known = false;
        for (int i = 0; i < n; ++i) known = known || seen[i] == h;
        if (known) continue;
        if (n == kMaxFlood) {
          best.face = -1;
          return best;
        }
        seen[n++] = h;
        if (h < best.face) {
          const auto& th = input.F[h];
          ClosestHit hit = closest_point_on_triangle(p, input.V[th[0]], input.V[th[1]], input.V[th[2]]);
          if (hit.sqdist == 0) {
            hit.face = h;
            best = hit;
          }
        }
      }
    }
    return best;
  }

 private:
  // The kd-tree and the face normals; the AABB tree too with one thread (else start_tree_build).
  void build_search_structures(bool with_tree) {
    if (params.variant == Variant::AuthorsCode) kd = std::make_unique<PointKdTree>(input.V);
    face_normal.resize(input.nf());
    for (Index f = 0; f < input.nf(); ++f) {
      const auto& t = input.F[f];
      face_normal[f] = normalized(triangle_cross(input.V[t[0]], input.V[t[1]], input.V[t[2]]));
    }
    if (with_tree) {
      build_tree();
      tree_ready_.store(true, std::memory_order_release);
    }
  }
  // After the face normals (their cones are the tree's).
  void build_tree() {
    tree = std::make_unique<AABBTree>(input.V, input.F);
    tree->set_face_normals(face_normal);
  }
  void wait_for_tree() const {
    std::lock_guard<std::mutex> lock(tree_mutex_);
    if (tree_ready_.load(std::memory_order_relaxed)) return;
    if (tree_thread_.joinable()) tree_thread_.join();
    if (tree_error_) std::rethrow_exception(tree_error_);
    if (!tree) throw std::logic_error("Remesher: the tree was asked for before its build started");
    tree_ready_.store(true, std::memory_order_release);
  }
  // The halfedge mesh, with the kd-tree and face normals built meanwhile on a second thread when
  // one is allowed (independent read-only work on `input`: the same result, built meanwhile).
  // The halfedge mesh's errors take precedence, as when built in sequence.
  HalfedgeMesh build_base() {
    if (resolve_threads(params.threads) < 2) {
      HalfedgeMesh m(input);
      build_search_structures(true);
      return m;
    }
    std::exception_ptr side_error;
    std::thread side([&] {
      try {
        build_search_structures(false);
      } catch (...) {
        side_error = std::current_exception();
      }
    });
    try {
      HalfedgeMesh m(input);
      side.join();
      if (side_error) std::rethrow_exception(side_error);
      return m;
    } catch (...) {
      if (side.joinable()) side.join();
      throw;
    }
  }
};

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

RemeshParams resolve(RemeshParams p) {
  const bool paper = p.variant == Variant::Paper;
  // The variant defaults (remesher.h says what each means).
  if (!p.split_ratio) p.split_ratio = paper ? 5.0 / 3.0 : 4.0 / 3.0;
  if (!p.collapse_ratio) p.collapse_ratio = paper ? 4.0 / 5.0 : 0.8;
  if (!p.relax_lambda) p.relax_lambda = paper ? 1.0 : 0.6;
  if (!p.project) p.project = paper;
  if (!p.reject_obtuse_flips) p.reject_obtuse_flips = paper;
  if (!p.relax_weighting) p.relax_weighting = paper ? 4 : 1;
  if (!p.relax_steps) p.relax_steps = paper ? 3 : 1;
  if (!p.relax_turn_start) p.relax_turn_start = paper ? 45.0 : 180.0;
  if (!p.relax_turn_stop) p.relax_turn_stop = paper ? 90.0 : 180.0;
  if (!p.relax_project_each) p.relax_project_each = paper;
  if (!p.final_cleanup) p.final_cleanup = true;
  if (!p.collapse_no_worse) p.collapse_no_worse = 1;
  if (!p.collapse_max_deviation) p.collapse_max_deviation = paper ? 0.25 : 0.0;
  auto bad = [](const std::string& what) { throw InvalidInput("remesher parameter " + what); };
  if (p.iterations < 0 || p.iterations > 1000) bad("iterations must be in [0, 1000], got " + std::to_string(p.iterations));
  if (!(*p.split_ratio > 0) || !std::isfinite(*p.split_ratio)) bad("split_ratio must be > 0");
  if (!(*p.collapse_ratio > 0) || !std::isfinite(*p.collapse_ratio)) bad("collapse_ratio must be > 0");
  if (!(*p.collapse_ratio < *p.split_ratio)) bad("collapse_ratio must be < split_ratio (else split and collapse undo each other)");
  if (!(*p.relax_lambda >= 0 && *p.relax_lambda <= 1)) bad("relax_lambda must be in [0, 1]");
  if (*p.relax_weighting < 0 || *p.relax_weighting > 4) bad("relax_weighting must be 0, 1, 2, 3 or 4");
  if (!(p.graded_ratio >= 1)) bad("graded_ratio must be >= 1");
  if (*p.relax_steps < 0 || *p.relax_steps > 100) bad("relax_steps must be in [0, 100]");
  if (!(*p.relax_turn_start >= 0 && *p.relax_turn_start <= *p.relax_turn_stop && *p.relax_turn_stop <= 180))
    bad("relax_turn_start / relax_turn_stop must satisfy 0 <= start <= stop <= 180 degrees");
  if (!(p.relax_project_turn >= 0 && p.relax_project_turn <= 180))
    bad("relax_project_turn must be in [0, 180] degrees");
  if (!(p.flip_max_angle >= 60 && p.flip_max_angle <= 180)) bad("flip_max_angle must be in [60, 180] degrees");
  if (p.max_split_passes < 0 || p.max_collapse_passes < 0 || p.max_flip_passes < 0) bad("pass counts must be >= 0");
  if (p.max_vertices < 0) bad("max_vertices must be >= 0 (0: no cap)");
  if (!(p.min_normal_cos > -1 && p.min_normal_cos < 1)) bad("min_normal_cos must be in (-1, 1)");
  if (!(p.min_input_cos > -1 && p.min_input_cos < 1)) bad("min_input_cos must be in (-1, 1)");
  if (!(*p.collapse_max_deviation >= 0) || !std::isfinite(*p.collapse_max_deviation))
    bad("collapse_max_deviation must be finite and >= 0 (0: off)");
  if (!(p.collapse_min_quality >= 0 && p.collapse_min_quality < 1)) bad("collapse_min_quality must be in [0, 1)");
  if (!(p.cleanup_quality >= 0 && p.cleanup_quality <= 1)) bad("cleanup_quality must be in [0, 1]");
  if (!(p.cleanup_round_share >= 0 && p.cleanup_round_share <= 1)) bad("cleanup_round_share must be in [0, 1]");
  if (*p.collapse_no_worse < 0 || *p.collapse_no_worse > 2) bad("collapse_no_worse must be 0, 1 or 2");
  if (p.cache_ring_sums < 0 || p.cache_ring_sums > 2) bad("cache_ring_sums must be 0, 1 or 2");
  if (!(p.initial_collapse_ratio >= 0 && p.initial_collapse_ratio <= 1))
    bad("initial_collapse_ratio must be in [0, 1]");
  return p;
}

// A face whose doubled area |cross| is below 1e-6 x its longest edge squared (quality ~1e-6) counts
// as zero-area: operations may not create one. (An absolute "area > 0" test lets float noise
// through.)
// degenerate() given the cross product's norm and the squared edge lengths (for callers that
// have them already; each caller keeps its argument order, so the same bits).
inline bool degenerate_from(double cross_norm, double s1, double s2, double s3) {
  return !(cross_norm > 1e-6 * std::max(s1, std::max(s2, s3)));
}

// Bit-for-bit equal (unlike ==, which takes -0.0 for 0.0).
inline bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

bool degenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  return degenerate_from(norm(triangle_cross(a, b, c)), sqnorm(b - a), sqnorm(c - b), sqnorm(a - c));
}

// triangle_quality(a, b, c) given norm(triangle_cross(a, b, c)) and the edge lengths
// la = |bc|, lb = |ac|, lc = |ab| (the same arithmetic, for callers that have them already).
inline double quality_from(double cross_norm, double la, double lb, double lc) {
  double p = 0.5 * (la + lb + lc);
  double h = fmax_exact(la, fmax_exact(lb, lc));
  if (p <= 0 || h <= 0) return 0.0;
  return 6.0 / std::sqrt(3.0) * (0.5 * cross_norm) / (p * h);
}

double max_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::max(corner_angle(a, b, c), std::max(corner_angle(b, c, a), corner_angle(c, a, b)));
}

// One remeshing run at one scale. Members are the mesh plus its per-vertex properties: target
// length L and closest-input-face hint (owned by the mesh, so splits and garbage collection keep
// them in step with the vertex indices).
class RemeshRun {
 public:
  // `mesh`: the input's halfedge mesh (Impl::take_base), which the run rebuilds in place.
  RemeshRun(const Remesher::Impl& in, HalfedgeMesh mesh, double scale, int64_t target = 0,
            int adjust_iterations = 0)
      : in_(in), p_(in.params), rules_(*in.rules), scale_(scale), target_(target),
        adjust_iterations_(adjust_iterations), mesh_(std::move(mesh)),
        L_(mesh_.add_vertex_property<double>(0.0)), hint_(mesh_.add_vertex_property<Index>(-1)),
        collapse_stamp_(mesh_.add_vertex_property<int>(0)) {
    const Index nv = mesh_.vertices_capacity();
    hint_ = in.vertex_face;  // one per input vertex: the property's size
    for (Index v = 0; v < nv; ++v) L_[v] = in.sizing[v] * scale;
  }

  RemeshResult run() {
    auto t_all = Clock::now();
    for (int it = 0; it < p_.iterations; ++it) {
      auto t0 = Clock::now();
      IterationStats st;
      if (it > 0 && p_.spatial_renumbering) renumber_for_locality();
      if (it == 0) st.collapses = timed(res_.seconds_collapse, [&] { return initial_collapse(); });
      st.splits = timed(res_.seconds_split, [&] { return split_long_edges(); });
      st.collapses += timed(res_.seconds_collapse, [&] { return collapse_short_edges(); });
      st.flips = timed(res_.seconds_flip, [&] { return flip_edges(); });
      timed(res_.seconds_relax, [&] { tangential_relaxation(); return 0; });
      timed(res_.seconds_project, [&] { project_to_surface(); return 0; });
      st.vertices = mesh_.n_vertices();
      st.faces = mesh_.n_faces();
      st.length_ratio_sq = length_ratio_sq();
      st.seconds = seconds_since(t0);
      res_.iterations.push_back(st);
      res_.scale_trace.push_back(scale_);
      if (target_ > 0 && it < adjust_iterations_ && it + 1 < p_.iterations) rescale_towards_target(it);
    }
    res_.scale = scale_;
    if (*p_.final_cleanup && p_.iterations > 0)
      timed(res_.seconds_cleanup, [&] { final_cleanup(); return 0; });
    collect_garbage();
    res_.mesh = mesh_.to_trimesh();  // drops isolated input vertices: keep L in the same order
    for (Index v = 0; v < mesh_.vertices_capacity(); ++v)
      if (!mesh_.is_isolated(v)) res_.target_length.push_back(L_[v]);
    res_.seconds_total = seconds_since(t_all);
    return std::move(res_);
  }

 private:
  const Remesher::Impl& in_;
  const RemeshParams& p_;
  const VariantRules& rules_;
  double scale_;  // changes only between iterations, under in-loop target control
  const int64_t target_;
  const int adjust_iterations_;

  double length_ratio_sq() const {
    double sum = 0;
    int64_t n = 0;
    const Index ne = mesh_.edges_capacity();
    for (Index e = 0; e < ne; ++e) {
      if (mesh_.is_deleted_edge(e)) continue;
      const Index a = mesh_.to_vertex(2 * e), b = mesh_.to_vertex(2 * e + 1);
      const double r = 2.0 * distance(pos(a), pos(b)) / (L_[a] + L_[b]);
      sum += r * r;
      ++n;
    }
    return n ? sum / n : 0.0;
  }
  // In-loop target control: an isotropic mesh's vertex count goes as 1/scale^2, so scaling by
  // sqrt(n_final / target) moves the density towards the target; the clamp keeps one noisy count
  // (an iteration that has not settled yet) from throwing the sizing far off. n_final is the
  // count now times the drift still to come: at a fixed scale the count keeps falling after
  // iteration k by the factor kCountDrift[k] per iteration (relaxation lengthens edges that the
  // next collapse stage removes), so the uncorrected count overestimates the final one and runs
  // land under their target (docs/remesher.md, "Target count", has the measurements).
  void rescale_towards_target(int it) {
    double n_final = double(mesh_.n_vertices());
    for (int j = it; j + 1 < p_.iterations; ++j) n_final *= count_drift(j);
    const double ratio = std::clamp(std::sqrt(n_final / double(target_)), 0.7, 1.4);
    scale_ *= ratio;
    for (double& l : L_) l *= ratio;
  }
  // Median ratio n_{j+2} / n_{j+1} of vertex counts after consecutive iterations at a fixed
  // scale (j = 0 after the first iteration): measured constants (docs/remesher.md, "Target count").
  static double count_drift(int j) {
    static constexpr double kCountDrift[] = {0.954, 0.985, 0.995, 0.995};
    return j < 4 ? kCountDrift[j] : 0.998;
  }
  HalfedgeMesh mesh_;
  // Per-vertex properties of mesh_ (see the constructor).
  std::vector<double>& L_;
  std::vector<Index>& hint_;
  std::vector<int>& collapse_stamp_;  // see collapse_pass_loop
  // RemeshParams::spatial_renumbering. Between iterations nothing but the mesh and its vertex
  // properties refers to an element index, so renumbering the mesh is all it takes. A small mesh
  // fits in cache whatever its numbering and is left as it is (its edges too: reorder would sort
  // them even under the identity order).
  void renumber_for_locality() {
    collect_garbage();
    if (mesh_.positions().size() < kSpatialOrderMin) return;
    mesh_.reorder(spatial_order(mesh_.positions()));
  }
  // Compacts the mesh (and its vertex properties with it) when something was removed.
  void collect_garbage() {
    if (mesh_.n_vertices() == mesh_.vertices_capacity() && mesh_.n_faces() == mesh_.faces_capacity() &&
        mesh_.n_edges() == mesh_.edges_capacity())
      return;
    mesh_.garbage_collection();
  }
  RemeshResult res_;
  // The no-worse collapse rules apply in the initial collapse only (collapse_no_worse = 1), or
  // in every collapse (2). In the loop's own collapse stage the spokes have been split already,
  // and there, on graded sizings (CSF jumps up to 3x between neighbours) they let collapses
  // create long edges that the next split undoes, which costs quality (docs/remesher.md,
  // "Dense fans").
  bool in_initial_collapse_ = false;
  bool no_worse_now() const {
    return *p_.collapse_no_worse == 2 || (*p_.collapse_no_worse == 1 && in_initial_collapse_);
  }

  template <class Fn>
  int64_t timed(double& acc, Fn&& fn) {
    auto t0 = Clock::now();
    int64_t r = fn();
    acc += seconds_since(t0);
    return r;
  }

  // Below this quality a face is a near-degenerate needle or cap: vertex moves may not create one,
  // and the cleanup removes them with looser normal checks (see unfold_collapse_ok).
  static constexpr double kDegenerate = 0.2;

  const Vec3& pos(Index v) const { return mesh_.position(v); }

  // Target length at point p (input sizing x scale). Also updates the closest-face hint, which
  // the geometric checks use as the input normal near the vertex (so both variants query the
  // tree, whatever their rule for the sizing).
  double sizing_at(const Vec3& p, Index& hint) const {
    ClosestHit hit = in_.closest(p, hint);
    hint = hit.face;
    return sizing_of(hit, p);
  }
  // p: the vertex position, hit: its closest input point (VariantRules::input_sizing).
  double sizing_of(const ClosestHit& hit, const Vec3& p) const {
    return scale_ * rules_.input_sizing(hit, p);
  }

  // Does a (new) face with unit normal n and centroid c face the input surface? Reference: the
  // input faces closest to its vertices at their last query (hints). Where those agree (a smooth
  // region), n must be within acos(min_input_cos) of the best of them; where they disagree by more
  // than 60 degrees (a crease or corner, where the nearest side is ambiguous), the input face
  // closest to c is looked up and n must be within acos(min_input_cos) of it. A bound against the
  // INPUT, not the face replaced, so that successive operations cannot turn a face over step by
  // step; exact at creases, where that matters, and cheap elsewhere.
  // The face's corners q0, q1, q2: its centroid (q0 + q1 + q2) / 3 is needed only at a crease,
  // so it is computed there (the callers' expressions, in their order: the same bits).
  bool faces_input(const Vec3& n, const Vec3& q0, const Vec3& q1, const Vec3& q2,
                   std::initializer_list<Index> hints) const {
    // Where the hint faces agree (every pair within 60 degrees), the answer is whether any of
    // them passes; the first pair that does not agree sends the test to the closest face's side.
    // (The max of the dot products against the threshold, as before: the same answer from the
    // same products, without the ones after the first that passes.)
    bool agree = true;
    Index first = -1;
    for (const Index* a = hints.begin(); a != hints.end() && agree; ++a) {
      if (*a < 0) continue;
      if (first < 0) first = *a;
      const Vec3& na = in_.face_normal[*a];
      for (const Index* b = a + 1; b != hints.end(); ++b)
        if (*b >= 0 && *b != *a && dot(na, in_.face_normal[*b]) <= 0.5) {  // (a NaN agrees, as before)
          agree = false;
          break;
        }
    }
    if (agree) {
      for (const Index* a = hints.begin(); a != hints.end(); ++a)
        if (*a >= 0 && dot(n, in_.face_normal[*a]) > p_.min_input_cos) return true;
      return false;
    }
    // Only the side of the closest face matters. The closest face is no farther than the
    // nearest hint face; where every input face that could lie that near is on the same side of
    // the test, that is the answer, without the closest point (AABBTree::side_near: the same
    // decisions, ~70 % of them without the query, -20 to -28 % of a CAD run's instructions;
    // docs/remesher.md). Else the closest point decides, its search seeded with the nearest hint
    // (any seed gives the same face).
    const Vec3 c = (q0 + q1 + q2) / 3.0;
    double bound = INFINITY;
    Index nearest = first;
    for (const Index* a = hints.begin(); a != hints.end(); ++a) {
      if (*a < 0) continue;
      const auto& t = in_.input.F[*a];
      const double d2 =
          closest_point_on_triangle(c, in_.input.V[t[0]], in_.input.V[t[1]], in_.input.V[t[2]]).sqdist;
      if (d2 < bound) bound = d2, nearest = *a;
    }
    const int side = in_.search_tree().side_near(c, bound, n, p_.min_input_cos, in_.face_normal);
    if (side != 0) return side > 0;
    const ClosestHit hit = in_.closest(c, nearest);
    return dot(n, in_.face_normal[hit.face]) > p_.min_input_cos;
  }

  // ------------------------------------------------------------------ initial collapse
  // Iteration 1 only, before the first split: thin the edges far below the collapse threshold
  // (RemeshParams::initial_collapse_ratio), so that splitting a CAD fan's spokes does not copy its
  // dense rim inward ring after ring. Counted with iteration 1's collapses.
  int64_t initial_collapse() {
    if (!(p_.initial_collapse_ratio > 0)) return 0;
    in_initial_collapse_ = true;
    const int64_t count = collapse_pass_loop(p_.initial_collapse_ratio, true);
    in_initial_collapse_ = false;
    return count;
  }

  // ------------------------------------------------------------------ split
  // Each pass reads the sizing at the midpoints of all its candidates first, in parallel (a tree
  // query each: ~3/4 of the stage on one thread). A split changes no existing vertex and no
  // other edge's ends, so every candidate later in the pass has the same ends, length, midpoint
  // and hint as at the pass's start, and the queries' results are those a serial loop would get
  // (the same splits, bit for bit, for any thread count). The quality test reads the faces,
  // which earlier splits of the pass do change: it stays in the loop.
  int64_t split_long_edges() {
    struct Candidate { Index e, a, b, hint; double L; };
    std::vector<Candidate> cand;
    int64_t count = 0;
    for (int pass = 0; pass < p_.max_split_passes; ++pass) {
      const int64_t before = count;
      const Index ne = mesh_.edges_capacity();
      cand.clear();
      for (Index e = 0; e < ne; ++e) {
        if (mesh_.is_deleted_edge(e)) continue;
        const Index a = mesh_.to_vertex(2 * e), b = mesh_.to_vertex(2 * e + 1);
        if (rules_.too_long(distance(pos(a), pos(b)), L_[a], L_[b])) cand.push_back({e, a, b, hint_[a], 0.0});
      }
      parallel_for(0, static_cast<int64_t>(cand.size()), p_.threads, [&](int64_t i) {
        Candidate& c = cand[i];
        c.L = sizing_at(0.5 * (pos(c.a) + pos(c.b)), c.hint);
      }, 256);
      for (const Candidate& c : cand) {
        const Vec3 m = 0.5 * (pos(c.a) + pos(c.b));
        if (!split_quality_ok(c.e, m)) continue;
        const Index vm = mesh_.split(c.e, m);
        L_[vm] = c.L;
        hint_[vm] = c.hint;
        ++count;
        if (p_.max_vertices > 0 && mesh_.n_vertices() > p_.max_vertices) refuse_size();
      }
      if (count == before) break;
    }
    return count;
  }

  [[noreturn]] void refuse_size() const {
    throw OutputSizeError("the run reached " + std::to_string(mesh_.n_vertices()) +
                          " vertices in the split stage of iteration " +
                          std::to_string(res_.iterations.size() + 1) + ", past the cap of " +
                          std::to_string(p_.max_vertices));
  }

  // Splitting the long edge of a needle or cap at its midpoint gives children of about half its
  // quality, so ten passes can take a face from 1e-3 to 1e-6 (and five iterations to zero area,
  // where nothing relaxes it: authors-code, flat CAD faces). A split may not create a face of
  // quality < 1e-4 unless it keeps at least 0.9 x the worst quality of the faces it replaces.
  bool split_quality_ok(Index e, const Vec3& m) const {
    double q_old = 1, q_new = 1;
    for (Index h : {2 * e, 2 * e + 1}) {
      if (mesh_.face(h) < 0) continue;
      const Vec3 &pa = pos(mesh_.from_vertex(h)), &pb = pos(mesh_.to_vertex(h));
      const Vec3& pc = pos(mesh_.to_vertex(mesh_.next(h)));
      q_old = std::min(q_old, triangle_quality(pa, pb, pc));
      q_new = std::min(q_new, std::min(triangle_quality(pa, m, pc), triangle_quality(m, pb, pc)));
    }
    return q_new >= 1e-4 || q_new >= 0.9 * q_old;
  }

  // ------------------------------------------------------------------ collapse
  // Would the new edge p-w (after collapsing v0-v1 to p, target length Lp) be too long? The
  // spec's rule: it may not pass the split test. With collapse_no_worse it may, when it is no
  // longer than the longest edge now incident to v0 or v1 (`longest`, computed on first need;
  // pass -1): such a collapse does not make the longest edge there worse, and it is what lets a
  // CAD fan's dense rim (every rim vertex carries a long spoke) be thinned.
  bool new_edge_too_long(const Vec3& p, Index w, double Lp, Index v0, Index v1, double& longest) const {
    const double len = distance(p, pos(w));
    if (!rules_.too_long(len, Lp, L_[w])) return false;
    if (!no_worse_now()) return true;
    if (longest < 0) {
      double l2 = 0;
      for (Index v : {v0, v1}) {
        const Index h0 = mesh_.halfedge(v);
        Index h = h0;
        do {
          const Index x = mesh_.to_vertex(h);
          if (x != v0 && x != v1) l2 = std::max(l2, sqnorm(pos(v) - pos(x)));
          h = mesh_.rotate(h);
        } while (h != h0);
      }
      // Up to 1 %: a rim vertex sliding along the rim by a fraction of the rim spacing d
      // lengthens the slanted strip edges of length H next to it by ~ d^2 / H (relative
      // (d / H)^2, < 1 % while d < H / 10). Not an absolute slack (say, the distance moved): a
      // midpoint that goes on swallowing its next neighbour moves half-way each time and would
      // then run around a whole rim, its new edges growing by a little each step.
      longest = 1.01 * std::sqrt(l2);
    }
    return len > longest;
  }

  // Would moving v0 and v1 to p (removing edge v0-v1) keep every remaining incident face
  // unflipped, non-degenerate, and every new edge not too long?
  // check_input = false (cleanup of a near-degenerate face only): skip the input-normal bound.
  bool collapse_geometry_ok(Index v0, Index v1, const Vec3& p, double Lp, bool check_input = true) const {
    double worst_new = 1.0, longest = -1;
    // The result is the AND of pure tests, so their order does not change it; the cheapest go
    // first. Every new edge's length first: most candidates that fail, fail there (in the
    // loop's collapse stage at 1M -> 100k, ~90 % of the geometric failures), and then no face
    // of either ring is computed.
    for (Index v : {v0, v1}) {
      const Index other = v == v0 ? v1 : v0;
      const Index h0 = mesh_.halfedge(v);
      Index h = h0;
      do {
        const Index w = mesh_.to_vertex(h);
        if (w != other && new_edge_too_long(p, w, Lp, v0, v1, longest)) return false;
        h = mesh_.rotate(h);
      } while (h != h0);
    }
    // The input-facing test may query the tree (at creases): run it last, only for candidates
    // that passed every cheap test (same result, a fraction of the queries). Its unit normal
    // and centroid are computed there too, from the same expressions.
    struct Deferred { Vec3 n; double a; Index w, x; };
    thread_local std::vector<Deferred> deferred;
    deferred.clear();
    const bool faces_ok = each_replaced_face(v0, v1, [&](Index v, Index w, Index x) {
      const Vec3 &pw = pos(w), &px = pos(x), &pv = pos(v);
      Vec3 n_old = triangle_cross(pv, pw, px), n_new = triangle_cross(p, pw, px);
      double a_old = norm(n_old), a_new = norm(n_new);
      // degenerate() and triangle_quality() of both faces from the cross products and
      // squared edge lengths computed once (the same expressions, so the same bits).
      const double s_wx = sqnorm(px - pw);
      const double s_pw = sqnorm(pw - p), s_px = sqnorm(px - p);
      if (degenerate_from(a_new, s_pw, s_wx, s_px) ||
          dot(n_old, n_new) < p_.min_normal_cos * a_old * a_new)
        return false;
      if (check_input) deferred.push_back({n_new, a_new, w, x});
      worst_new = std::min(worst_new, quality_from(a_new, std::sqrt(s_wx), std::sqrt(s_px), std::sqrt(s_pw)));
      return true;
    });
    if (!faces_ok) return false;
    // Never below 0.01 though: with midpoints of midpoints on a flat region (no relaxation to
    // undo it, as in authors-code on a CAD face) the rule alone let caps degrade to zero area.
    // The quality rule reads the replaced faces' worst quality only when worst_new is below
    // collapse_min_quality (quality_ok): for most candidates it is not computed at all.
    if (!(worst_new >= p_.collapse_min_quality) && !quality_ok(worst_old_quality(v0, v1), worst_new))
      return false;
    for (const Deferred& d : deferred)
      if (!faces_input(d.n / d.a, p, pos(d.w), pos(d.x),
                       {hint_[v0], hint_[v1], hint_[d.w], hint_[d.x]}))
        return false;
    return check_input ? keeps_features(v0, v1, p, Lp) : true;
  }

  // RemeshParams::collapse_max_deviation: do the old positions of v0 and v1 lie within the bound
  // of the new faces around p? p is a corner of each, so an end within the bound of p needs no
  // face test: every interior initial collapse (edges < 0.4 L, ends within 0.2 L of the midpoint)
  // and most loop collapses pass there.
  bool keeps_features(Index v0, Index v1, const Vec3& p, double Lp) const {
    const double bound = *p_.collapse_max_deviation * Lp, bound2 = bound * bound;
    if (!(bound > 0)) return true;
    for (Index q : {v0, v1}) {
      const Vec3& pq = pos(q);
      if (sqnorm(pq - p) <= bound2) continue;
      double nearest = INFINITY;
      each_replaced_face(v0, v1, [&](Index, Index w, Index x) {
        nearest = std::min(nearest, closest_point_on_triangle(pq, p, pos(w), pos(x)).sqdist);
        return nearest > bound2;  // stop at the first face within the bound
      });
      if (nearest > bound2) return false;
    }
    return true;
  }

  // The worst quality of the faces a collapse of v0-v1 replaces (those of either ring but the
  // edge's own), each from the ring's vertex as collapse_geometry_ok sees it (the same bits).
  double worst_old_quality(Index v0, Index v1) const {
    double worst_old = 1.0;
    each_replaced_face(v0, v1, [&](Index v, Index w, Index x) {
      const Vec3 &pw = pos(w), &px = pos(x), &pv = pos(v);
      const double a_old = norm(triangle_cross(pv, pw, px));
      const double l_wx = std::sqrt(sqnorm(px - pw));
      worst_old = std::min(worst_old, quality_from(a_old, l_wx, distance(pv, px), distance(pv, pw)));
      return true;
    });
    return worst_old;
  }

  // fn(v, w, x) for each face (v, w, x) a collapse of v0-v1 replaces: the faces of either ring
  // but the edge's own, v the ring's centre, in ring order (v0's first). Stops, returning false,
  // at the first face for which fn returns false.
  template <class Fn>
  bool each_replaced_face(Index v0, Index v1, Fn&& fn) const {
    for (Index v : {v0, v1}) {
      const Index other = v == v0 ? v1 : v0;
      const Index h0 = mesh_.halfedge(v);
      Index h = h0;
      do {
        const Index w = mesh_.to_vertex(h);
        if (w != other && mesh_.face(h) >= 0) {
          const Index x = mesh_.to_vertex(mesh_.next(h));
          if (x != other && !fn(v, w, x)) return false;
        }
        h = mesh_.rotate(h);
      } while (h != h0);
    }
    return true;
  }

  // The collapse's quality rule (see collapse_geometry_ok). True whenever worst_new >=
  // collapse_min_quality, whatever worst_old.
  bool quality_ok(double worst_old, double worst_new) const {
    if (worst_new >= std::min(p_.collapse_min_quality, std::max(worst_old, 0.01))) return true;
    // collapse_no_worse: among slivers already below that floor (a CAD sliver strip, whose faces
    // keep their area and height when a vertex slides along the strip) a collapse that keeps the
    // worst quality around (up to 0.1 %: such moves change it by ~1e-5 relative, either way) is
    // allowed; otherwise a strip denser than the target could never be thinned.
    return no_worse_now() && worst_old < p_.collapse_min_quality &&
           worst_new >= (1 - 1e-3) * worst_old;
  }

  // Is either face of h's edge a needle or cap? (Then the collapse may use the looser
  // unfold_collapse_ok test: the per-face checks would keep a fold copied from the input.)
  bool edge_touches_degenerate(Index h) const {
    for (Index g : {h, h ^ 1})
      if (mesh_.face(g) >= 0 && face_quality(mesh_.face(g)) < kDegenerate) return true;
    return false;
  }

  int64_t collapse_short_edges() { return collapse_pass_loop(1.0); }

  // Collapse passes on the edges shorter than `factor` x the collapse threshold. once_per_pass:
  // a vertex takes part in at most one collapse per pass (the initial collapse: a midpoint that
  // goes on swallowing its next neighbour moves only half-way each time, so along a rim of
  // spacing d it runs on while d/2 + d is short, thinning far past the threshold; one collapse
  // per pass halves the density instead, stopping between 1 and 2 x the threshold).
  int64_t collapse_pass_loop(double factor, bool once_per_pass = false) {
    int64_t count = 0;
    std::vector<char> touched;
    // Skipping edges whose outcome cannot have changed: a candidate's test reads positions, L
    // and hints of its ends and their neighbours, the faces around its ends, and of the
    // connectivity beyond: the valence of its two opposite vertices. A collapse of a into b moves
    // b, changes L and hint of b only, and the faces and neighbours only of vertices now in b's
    // one-ring (a's ring joined b's); the only valences it changes outside b are those of its
    // own two opposite vertices, each down by one, which can only turn an edge's topology test
    // from pass to fail, never back. So an edge with neither end in b's one-ring fails its test
    // again if it failed before: after each collapse that one-ring is stamped with the pass
    // number, and in a later pass an edge neither of whose ends was stamped since the previous
    // pass began is skipped (the same collapses, a fraction of the tests; the two-ring this
    // stamped before walked a fan centre's thousands of edges at every rim collapse).
    std::vector<int>& stamp = collapse_stamp_;
    std::fill(stamp.begin(), stamp.end(), 0);
    ring_cache_.clear();
    ring_cache_on_ = p_.cache_ring_sums != 0;
    for (int pass = 0; pass < p_.max_collapse_passes; ++pass) {
      int64_t before = count;
      const Index ne = mesh_.edges_capacity();
      if (once_per_pass) touched.assign(mesh_.vertices_capacity(), 0);
      for (Index e = 0; e < ne; ++e) {
        if (mesh_.is_deleted_edge(e)) continue;
        Index h = 2 * e;
        Index a = mesh_.from_vertex(h), b = mesh_.to_vertex(h);
        if (p_.collapse_skip_unchanged && pass > 0 && stamp[a] < pass && stamp[b] < pass) continue;
        if (once_per_pass && (touched[a] || touched[b])) continue;
        // The initial collapse (once_per_pass) takes edges far below the threshold at BOTH ends
        // (min L, for either variant): with paper's max(La, Lb) an edge from a crease (small L
        // under a curvature sizing) to a face interior (large L) qualified, and its midpoint
        // collapse pulled the crease vertex off the crease (docs/remesher.md, "Dense fans").
        const double len = distance(pos(a), pos(b)) / factor;
        if (once_per_pass ? !(len < *p_.collapse_ratio * std::min(L_[a], L_[b]))
                          : !rules_.too_short(len, L_[a], L_[b]))
          continue;
        const bool ba = mesh_.is_boundary_vertex(a), bb = mesh_.is_boundary_vertex(b);
        Vec3 p;
        double Lp;
        bool midpoint = true;
        if (ba && bb) {
          if (!rules_.collapses_at_boundary() || !mesh_.is_boundary_edge(e)) continue;  // only along it
          p = 0.5 * (pos(a) + pos(b));
          Lp = 0.5 * (L_[a] + L_[b]);
        } else if (ba || bb) {
          if (!rules_.collapses_at_boundary()) continue;
          if (ba) {                 // keep the boundary vertex where it is: remove b
            h ^= 1;
            std::swap(a, b);
          }
          p = pos(b);
          Lp = L_[b];
          midpoint = false;
        } else {
          p = 0.5 * (pos(a) + pos(b));
          Lp = 0.5 * (L_[a] + L_[b]);
        }
        // Geometry first: both tests are pure and must pass, and far more candidates fail the
        // geometric one than the topological one (the same decisions, fewer link-condition
        // walks; docs/remesher.md has the shares).
        if (!collapse_geometry_ok(a, b, p, Lp) &&
            !(edge_touches_degenerate(h) && unfold_collapse_ok(a, b, p, Lp)))
          continue;
        if (!mesh_.is_collapse_ok(h)) continue;
        mesh_.collapse(h, p);  // removes a, keeps b at p
        forget_ring_sums_around(a, b);
        if (once_per_pass) touched[b] = 1;
        stamp_one_ring(stamp, b, pass + 1);
        // L at the midpoint: the mean of the two ends unless the variant re-reads it
        // (VariantRules::rereads_collapsed_sizing). The initial collapse always takes the mean:
        // L is re-read everywhere after the relaxation that ends the iteration, and the queries
        // would double its cost.
        if (midpoint) {
          if (!rules_.rereads_collapsed_sizing() || once_per_pass) {
            L_[b] = Lp;
          } else {
            Index hint = hint_[b];
            L_[b] = sizing_at(p, hint);
            hint_[b] = hint;
          }
        }
        ++count;
      }
      if (count == before) break;
      // Garbage collection only when a quarter of the edge slots are deleted, and once after
      // the passes: it is stable (the kept edges and vertices keep their relative order, see
      // HalfedgeMesh::garbage_collection) and the passes read no index but through the mesh and
      // its vertex properties, so every pass visits the same edges in the same order whenever
      // it runs (deleted ones are skipped). At 50k -> 10k one collection per pass was ~9 % of
      // the run's instructions; the quarter bounds the deleted slots a pass walks over.
      if (4 * (mesh_.edges_capacity() - mesh_.n_edges()) > mesh_.edges_capacity()) {
        collect_garbage();
        ring_cache_.clear();  // renumbered
      }
    }
    ring_cache_on_ = false;
    ring_cache_.clear();
    collect_garbage();
    return count;
  }
  // Marks v and its 1-ring with value (the pass-skipping stamps of collapse and flip passes).
  void stamp_one_ring(std::vector<int>& stamp, Index v, int value) const {
    stamp[v] = value;
    const Index h0 = mesh_.halfedge(v);
    if (h0 < 0) return;
    Index h = h0;
    do {
      stamp[mesh_.to_vertex(h)] = value;
      h = mesh_.rotate(h);
    } while (h != h0);
  }

  // ------------------------------------------------------------------ flip
  int64_t flip_edges() {
    const Index nv = mesh_.vertices_capacity(), ne = mesh_.edges_capacity();
    std::vector<int> val(nv), target(nv);
    for (Index v = 0; v < nv; ++v) {
      if (mesh_.is_deleted_vertex(v)) continue;
      val[v] = mesh_.valence(v);
      target[v] = mesh_.is_boundary_vertex(v) ? 4 : 6;
    }
    // The variant's valence cost (a virtual call, 8 per edge and pass) tabulated once for the
    // usual deviations; the rare others (CAD fans' centres) ask the rule itself.
    constexpr int kCostLo = -8, kCostHi = 56;
    int cost[kCostHi - kCostLo + 1];
    for (int d = kCostLo; d <= kCostHi; ++d) cost[d - kCostLo] = rules_.valence_cost(d);
    auto dev = [&](Index v, int delta) {
      int d = val[v] + delta - target[v];
      return d >= kCostLo && d <= kCostHi ? cost[d - kCostLo] : rules_.valence_cost(d);
    };
    int64_t count = 0;
    // As in collapse_pass_loop: an edge's test reads the valences, rings and positions of its
    // four quad vertices (positions do not change here); a flip changes only those of its own
    // four, so it stamps them and their neighbours with the pass number, and a later pass skips
    // an edge neither of whose ends was stamped since the previous pass began (it failed then and
    // would fail again).
    std::vector<int> stamp(nv, 0);
    for (int pass = 0; pass < p_.max_flip_passes; ++pass) {
      int64_t before = count;
      for (Index e = 0; e < ne; ++e) {
        if (mesh_.is_deleted_edge(e) || mesh_.is_boundary_edge(e)) continue;
        const Index h0 = 2 * e, h1 = 2 * e + 1;
        const Index v0 = mesh_.to_vertex(h0), v1 = mesh_.to_vertex(h1);
        if (pass > 0 && stamp[v0] < pass && stamp[v1] < pass) continue;
        const Index v2 = mesh_.to_vertex(mesh_.next(h0)), v3 = mesh_.to_vertex(mesh_.next(h1));
        const int dev_before = dev(v0, 0) + dev(v1, 0) + dev(v2, 0) + dev(v3, 0);
        const int dev_after = dev(v0, -1) + dev(v1, -1) + dev(v2, 1) + dev(v3, 1);
        if (!(dev_after < dev_before)) continue;
        if (!flip_geometry_ok(v0, v1, v2, v3)) continue;
        if (!mesh_.is_flip_ok(e)) continue;
        mesh_.flip(e);
        --val[v0]; --val[v1]; ++val[v2]; ++val[v3];
        for (Index v : {v0, v1, v2, v3}) stamp_one_ring(stamp, v, pass + 1);
        ++count;
      }
      if (count == before) break;
    }
    return count;
  }

  // Faces before: (v1, v0, v2) and (v0, v1, v3); after: (v3, v2, v1) and (v2, v3, v0).
  bool flip_geometry_ok(Index v0, Index v1, Index v2, Index v3) const {
    const Vec3 &p0 = pos(v0), &p1 = pos(v1), &p2 = pos(v2), &p3 = pos(v3);
    if (!rules_.flip_length_ok(p2, p3, L_[v2], L_[v3])) return false;
    if (!flip_normals_ok(v0, v1, v2, v3)) return false;
    // No needle or cap below quality 0.01 unless the pair had one already (authors-code has no
    // angle rule; without this its valence flips slowly degrade flat regions to zero area).
    const double q_new = std::min(triangle_quality(p3, p2, p1), triangle_quality(p2, p3, p0));
    if (q_new < 0.01 && q_new < std::min(triangle_quality(p1, p0, p2), triangle_quality(p0, p1, p3)))
      return false;
    if (*p_.reject_obtuse_flips) {
      const double limit = p_.flip_max_angle * (M_PI / 180.0);
      double after = std::max(max_angle(p3, p2, p1), max_angle(p2, p3, p0));
      if (after > limit) {
        double before = std::max(max_angle(p1, p0, p2), max_angle(p0, p1, p3));
        if (after > before) return false;
      }
    }
    return true;
  }

  // Unit area-weighted normal of the mesh at v.
  Vec3 vertex_normal(Index v) const {
    Vec3 n;
    const Index h0 = mesh_.halfedge(v);
    Index h = h0;
    do {
      if (mesh_.face(h) >= 0)
        n += triangle_cross(pos(v), pos(mesh_.to_vertex(h)), pos(mesh_.to_vertex(mesh_.next(h))));
      h = mesh_.rotate(h);
    } while (h != h0);
    return normalized(n);
  }

  // ------------------------------------------------------------------ relaxation
  std::vector<Vec3> vertex_normals() const {
    const Index nf = mesh_.faces_capacity(), nv = mesh_.vertices_capacity();
    std::vector<Vec3> fn(nf);  // area-weighted (unnormalised cross products)
    parallel_for(0, nf, p_.threads, [&](int64_t f) {
      if (mesh_.is_deleted_face(f)) return;
      Index t[3];
      mesh_.face_vertices(f, t);
      fn[f] = triangle_cross(pos(t[0]), pos(t[1]), pos(t[2]));
    });
    std::vector<Vec3> vn(nv);
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      if (mesh_.is_deleted_vertex(v) || mesh_.is_isolated(v)) return;
      vn[v] = ring_normal(v, [&](Index f) { return fn[f]; });
    });
    return vn;
  }

  // The normalised sum of cross(f) over the faces around v, in rotation order.
  template <class FaceCross>
  Vec3 ring_normal(Index v, FaceCross&& cross) const {
    Vec3 n;
    Index h0 = mesh_.halfedge(v), h = h0;
    do {
      const Index f = mesh_.face(h);
      if (f >= 0) n += cross(f);
      h = mesh_.rotate(h);
    } while (h != h0);
    return normalized(n);
  }

  // The vertex normals vertex_normals() gives (the same sums in the same order, so the same
  // bits), for the vertices flagged in `which` only; the others are left zero.
  std::vector<Vec3> vertex_normals_at(const std::vector<char>& which) const {
    const Index nv = mesh_.vertices_capacity();
    std::vector<Vec3> vn(nv);
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      if (!which[v] || mesh_.is_deleted_vertex(v) || mesh_.is_isolated(v)) return;
      vn[v] = ring_normal(v, [&](Index f) {
        Index t[3];
        mesh_.face_vertices(f, t);
        return triangle_cross(pos(t[0]), pos(t[1]), pos(t[2]));
      });
    }, 2048);
    return vn;
  }

  // relax_steps Jacobi steps; with relax_project_each, a projection between steps: of every
  // vertex when relax_project_turn is 0, else of the vertices whose 1-ring turns by more than
  // relax_project_turn (flagged by the step) and those up to kProjectRings edges from one.
  void tangential_relaxation() {
    const bool all = p_.relax_project_turn == 0;
    std::vector<char> turned;
    for (int step = 0; step < *p_.relax_steps; ++step) {
      const bool between = *p_.relax_project_each && step + 1 < *p_.relax_steps;
      relaxation_step(between && !all ? &turned : nullptr);
      if (between) {
        if (all) project_to_surface();
        else project_to_surface(&turned);
      }
    }
    if (!*p_.project) update_sizing();
  }

  // One Jacobi step: every interior vertex moves towards its centroid (relax_weighting), in its
  // tangent plane, from the positions before the step. turned (if given): set to 1 where the
  // 1-ring's normals turn by more than relax_project_turn (c < cos), 0 elsewhere.
  void relaxation_step(std::vector<char>* turned = nullptr) {
    const Index nv = mesh_.vertices_capacity();
    const std::vector<Vec3> normal = vertex_normals();
    std::vector<double> varea;
    if (*p_.relax_weighting == 1) {  // vertex areas (one third of the incident faces' areas)
      varea.assign(nv, 0.0);
      parallel_for(0, nv, p_.threads, [&](int64_t v) {
        if (mesh_.is_deleted_vertex(v) || mesh_.is_isolated(v)) return;
        double a = 0;
        Index h0 = mesh_.halfedge(v), h = h0;
        do {
          if (mesh_.face(h) >= 0)
            a += triangle_area(pos(v), pos(mesh_.to_vertex(h)), pos(mesh_.to_vertex(mesh_.next(h))));
          h = mesh_.rotate(h);
        } while (h != h0);
        varea[v] = a / 3.0;
      });
    }
    const bool turn_on = *p_.relax_turn_start < 180;
    const double cos_start = std::cos(*p_.relax_turn_start * M_PI / 180.0);
    const double cos_stop = std::cos(*p_.relax_turn_stop * M_PI / 180.0);
    const double cos_project = std::cos(p_.relax_project_turn * M_PI / 180.0);
    if (turned) turned->assign(nv, 0);
    std::vector<Vec3> out(nv);
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      out[v] = pos(v);
      if (mesh_.is_deleted_vertex(v) || mesh_.is_boundary_vertex(v)) return;  // boundary stays
      const Vec3& p = pos(v);
      Vec3 c;
      double ww = 0;
      Index h0 = mesh_.halfedge(v), h = h0;
      // relax_weighting 4: the uniform centroid where the target length is about constant over
      // the 1-ring, the area-weighted one where it changes by more than graded_ratio: there the
      // uniform centroid pulls the vertex across the gradation (towards the far, coarse side),
      // and the next iteration's splits have to undo it (docs/remesher.md, "Relaxation").
      int mode = *p_.relax_weighting;
      if (mode == 4) {
        double lo = L_[v], hi = L_[v];
        do {
          lo = std::min(lo, L_[mesh_.to_vertex(h)]);
          hi = std::max(hi, L_[mesh_.to_vertex(h)]);
          h = mesh_.rotate(h);
        } while (h != h0);
        mode = hi > p_.graded_ratio * lo ? 0 : 3;
      }
      do {
        const Index w = mesh_.to_vertex(h), x = mesh_.to_vertex(mesh_.next(h));
        if (mode == 3) {
          c += pos(w);
          ww += 1;
        } else if (mode == 1) {
          double wt = varea[w] * L_[w];
          c += wt * pos(w);
          ww += wt;
        } else {
          double a = triangle_area(p, pos(w), pos(x));
          if (mode == 2) {
            double l = (L_[v] + L_[w] + L_[x]) / 3.0;
            a /= l * l;
          }
          c += (a / 3.0) * (p + pos(w) + pos(x));
          ww += a;
        }
        h = mesh_.rotate(h);
      } while (h != h0);
      if (!(ww > 0)) return;
      Vec3 u = c / ww - p;
      const Vec3& n = normal[v];
      u -= dot(u, n) * n;
      double lambda = *p_.relax_lambda;
      if (turn_on || turned) {
        double cmin = 1.0;
        h = h0;
        do {
          cmin = std::min(cmin, dot(n, normal[mesh_.to_vertex(h)]));
          h = mesh_.rotate(h);
        } while (h != h0);
        if (turned) (*turned)[v] = cmin < cos_project;
        if (turn_on) {
          if (cmin <= cos_stop) lambda = 0;
          else if (cmin < cos_start) lambda *= (cmin - cos_stop) / (cos_start - cos_stop);
        }
      }
      out[v] = p + lambda * u;
    }, 2048);
    std::vector<char> moved = guard_moves(out, normal);
    for (Index v = 0; v < nv; ++v)
      if (moved[v]) mesh_.position(v) = out[v];
  }

  // Vertex moves (relaxation, projection) are Jacobi: every vertex gets a target position from the
  // old ones. Applying them all may turn a face over (a vertex pushed across a crease, two
  // neighbours crossing). So: a face is bad if, with the new positions, it degenerates, turns by
  // more than 90 degrees, becomes a needle or cap (quality < kDegenerate and worse than before),
  // or stops facing the input near its vertices when it did before; the
  // vertices of bad faces keep their old position; repeat until no face is bad (at worst nobody
  // moves, which is the valid old mesh). Deterministic: each round reads only the previous one.
  // Returns, per vertex, whether it takes its new position.
  //
  // A face's badness is a function of the moved flags of its three corners (positions, targets,
  // normals and hints are fixed here), so after the first round only the faces around the
  // vertices just reset can change: the later rounds evaluate those alone (the same flags, round
  // by round, as evaluating every face again).
  //
  // only (if given): the vertices that get a target at all; the others keep their position, so
  // only the faces around these are evaluated (vnormal is needed at their corners only).
  std::vector<char> guard_moves(std::vector<Vec3>& target, const std::vector<Vec3>& vnormal,
                                const std::vector<char>* only = nullptr) const {
    const Index nf = mesh_.faces_capacity(), nv = mesh_.vertices_capacity();
    std::vector<char> moved(nv, 0), bad(nf, 0);
    for (Index v = 0; v < nv; ++v)
      if (!mesh_.is_deleted_vertex(v) && (!only || (*only)[v])) moved[v] = 1;
    auto is_bad = [&](Index f) -> bool {
      Index t[3];
      mesh_.face_vertices(f, t);
      if (!moved[t[0]] && !moved[t[1]] && !moved[t[2]]) return false;
      auto at = [&](Index v) -> const Vec3& { return moved[v] ? target[v] : pos(v); };
      const Vec3 &A = at(t[0]), &B = at(t[1]), &C = at(t[2]);
      const Vec3 n_old = triangle_cross(pos(t[0]), pos(t[1]), pos(t[2]));
      const Vec3 n_new = triangle_cross(A, B, C);
      const double a_new = norm(n_new), a_old = norm(n_old);
      // degenerate(A, B, C) and triangle_quality(A, B, C) from the cross product and squared
      // edge lengths computed once (the same expressions, so the same bits).
      const double s_ab = sqnorm(B - A), s_bc = sqnorm(C - B), s_ca = sqnorm(A - C);
      if (degenerate_from(a_new, s_ab, s_bc, s_ca)) return true;
      // Turning over: a face that agrees with its corners' vertex normals (the local majority
      // orientation) must keep agreeing and must not turn by more than 90 degrees. A face that
      // is folded already (a fold copied from a scanned input) may move any way, so that
      // relaxation can unfold it.
      const Vec3 ref = vnormal[t[0]] + vnormal[t[1]] + vnormal[t[2]];
      if (dot(n_old, ref) > 0 && (dot(n_new, n_old) <= 0 || dot(n_new, ref) <= 0)) return true;
      // Nor may a move make a needle or cap (projecting onto a fold of a scanned input would).
      const double q_new = quality_from(a_new, std::sqrt(s_bc), std::sqrt(s_ca), std::sqrt(s_ab));
      if (q_new < kDegenerate && q_new < triangle_quality(pos(t[0]), pos(t[1]), pos(t[2])))
        return true;
      // A face none of whose corners moves (a crease vertex the relaxation holds, a vertex
      // already on the surface) faces the input after exactly as before: the same bits in, the
      // same answer from both tests below, which then cannot differ.
      if (p_.guard_skip_still && same_bits(A, pos(t[0])) && same_bits(B, pos(t[1])) &&
          same_bits(C, pos(t[2])))
        return false;
      return a_old > 0 && !faces_input(n_new / a_new, A, B, C, {hint_[t[0]], hint_[t[1]], hint_[t[2]]}) &&
             faces_input(n_old / a_old, pos(t[0]), pos(t[1]), pos(t[2]), {hint_[t[0]], hint_[t[1]], hint_[t[2]]});
    };
    std::vector<Index> faces;  // the faces evaluated in this round (all of them in round 0)
    std::vector<Index> reset;  // the vertices the round reset
    std::vector<int> seen(nf, -1);  // the last round a face was listed in
    auto list_faces_around = [&](Index v, int mark) {
      const Index h0 = mesh_.halfedge(v);
      Index h = h0;
      do {
        const Index f = mesh_.face(h);
        if (f >= 0 && seen[f] != mark) {
          seen[f] = mark;
          faces.push_back(f);
        }
        h = mesh_.rotate(h);
      } while (h != h0);
    };
    if (only) {  // round 0 over the faces around the candidates (listed, as in later rounds)
      for (Index v = 0; v < nv; ++v)
        if (moved[v] && !mesh_.is_isolated(v)) list_faces_around(v, -2);
      parallel_for(0, static_cast<int64_t>(faces.size()), p_.threads,
                   [&](int64_t i) { bad[i] = is_bad(faces[i]); });
    } else {
      parallel_for(0, nf, p_.threads, [&](int64_t f) {
        bad[f] = !mesh_.is_deleted_face(f) && is_bad(f);
      });
    }
    for (int round = 0; round < 50; ++round) {
      reset.clear();
      auto reset_corners = [&](Index f) {
        Index t[3];
        mesh_.face_vertices(f, t);
        for (Index v : t)
          if (moved[v]) {
            moved[v] = 0;
            reset.push_back(v);
          }
      };
      bool any = false;
      if (round == 0 && !only) {
        for (Index f = 0; f < nf; ++f)
          if (bad[f]) {
            reset_corners(f);
            any = true;
          }
      } else {
        for (size_t i = 0; i < faces.size(); ++i)
          if (bad[i]) {
            reset_corners(faces[i]);
            any = true;
          }
      }
      if (!any) break;
      if (round == 49) {
        std::fill(moved.begin(), moved.end(), 0);
        break;
      }
      faces.clear();
      for (Index v : reset) list_faces_around(v, round);
      // bad[i]: face faces[i] of the next round (the array is reused, shorter from now on)
      parallel_for(0, static_cast<int64_t>(faces.size()), p_.threads,
                   [&](int64_t i) { bad[i] = is_bad(faces[i]); });
    }
    return moved;
  }

  // ------------------------------------------------------------------ projection
  // Between relaxation steps, the vertices flagged in turned and those up to kProjectRings edges
  // from one are projected (RemeshParams::relax_project_turn); one ring was not enough on cgal/man
  // (sampled Hd 0.0071 against 0.0067 with every vertex, two rings: 0.0067; docs/remesher.md).
  static constexpr int kProjectRings = 2;
  // `in` and the vertices one edge from a vertex of it.
  std::vector<char> with_ring(const std::vector<char>& in) const {
    std::vector<char> out = in;
    parallel_for(0, static_cast<int64_t>(in.size()), p_.threads, [&](int64_t v) {
      if (in[v] || mesh_.is_deleted_vertex(v) || mesh_.is_isolated(v)) return;
      const Index h0 = mesh_.halfedge(v);
      Index h = h0;
      do {
        if (in[mesh_.to_vertex(h)]) {
          out[v] = 1;
          return;
        }
        h = mesh_.rotate(h);
      } while (h != h0);
    }, 2048);
    return out;
  }
  // Every vertex; or (turned given) the vertices near a turned one only (kProjectRings).
  void project_to_surface(const std::vector<char>* turned = nullptr) {
    if (!*p_.project) return;
    const Index nv = mesh_.vertices_capacity();
    std::vector<char> sel;  // with turned: the vertices projected
    if (turned) {
      sel = *turned;
      for (int ring = 0; ring < kProjectRings; ++ring) sel = with_ring(sel);
    }
    std::vector<ClosestHit> hits(nv);
    std::vector<Vec3> target(nv);
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      if (mesh_.is_deleted_vertex(v)) return;
      if (turned && !sel[v]) {
        target[v] = pos(v);
        return;
      }
      hits[v] = in_.closest(pos(v), hint_[v]);
      target[v] = hits[v].point;
    }, 1024);
    std::vector<char> moved;
    if (turned) {
      // normals at the corners of the faces around the projected vertices: those and their rings
      moved = guard_moves(target, vertex_normals_at(with_ring(sel)), &sel);
    } else {
      moved = guard_moves(target, vertex_normals());
    }
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      if (!moved[v]) return;
      hint_[v] = hits[v].face;
      mesh_.position(v) = hits[v].point;
      L_[v] = sizing_of(hits[v], hits[v].point);
    }, 1024);
  }

  // Without projection the vertices still moved: re-read their target length where they are.
  void update_sizing() {
    const Index nv = mesh_.vertices_capacity();
    parallel_for(0, nv, p_.threads, [&](int64_t v) {
      if (mesh_.is_deleted_vertex(v)) return;
      Index h = hint_[v];
      L_[v] = sizing_at(pos(v), h);
      hint_[v] = h;
    }, 1024);
  }

  // ------------------------------------------------------------------ cleanup
  // Removes the few bad triangles the loop leaves (PMP-like post-processing, see docs): flips an
  // edge of a bad face when that raises the worse quality of its two faces, else collapses an edge
  // of the bad face (or of its obtuse corner) when every resulting face beats it; then relaxes and
  // projects again. Rounds stop when nothing changes, or when a round after the first changed
  // less than cleanup_round_share of the faces (its few fixes are kept; the last flips and
  // collapses below follow as after any round).
  void final_cleanup() {
    for (int round = 0; round < 3; ++round) {
      const int64_t changed = cleanup_flips() + cleanup_collapses();
      collect_garbage();
      if (round > 0 && (changed == 0 || double(changed) < p_.cleanup_round_share * double(mesh_.n_faces())))
        break;
      tangential_relaxation();
      project_to_surface();
    }
    // Relaxation can undo some fixes: flip and collapse once more (no vertex moves but the
    // collapsed ones, which land on the input surface).
    cleanup_flips();
    cleanup_collapses();
    cleanup_flips();
  }

  double face_quality(Index f) const {
    Index t[3];
    mesh_.face_vertices(f, t);
    return triangle_quality(pos(t[0]), pos(t[1]), pos(t[2]));
  }

  // Normal checks shared by every flip: faces before (v1, v0, v2), (v0, v1, v3); after
  // (v3, v2, v1), (v2, v3, v0).
  bool flip_normals_ok(Index v0, Index v1, Index v2, Index v3, bool check_input = true) const {
    const Vec3 &p0 = pos(v0), &p1 = pos(v1), &p2 = pos(v2), &p3 = pos(v3);
    const Vec3 nA = triangle_cross(p1, p0, p2), nB = triangle_cross(p0, p1, p3);
    const Vec3 nC = triangle_cross(p3, p2, p1), nD = triangle_cross(p2, p3, p0);
    if (!check_input) {
      // Removing a needle or cap (possibly folded against its neighbour, so the pair's mean
      // normal means nothing): compare the new faces with the mesh's vertex normals at the four
      // vertices (the local majority orientation) instead.
      const Vec3 ref = vertex_normal(v0) + vertex_normal(v1) + vertex_normal(v2) + vertex_normal(v3);
      for (const Vec3& n : {nC, nD}) {
        double a = norm(n);
        if (!(a > 0) || dot(n, ref) < p_.min_normal_cos * a * norm(ref)) return false;
      }
      return !degenerate(p3, p2, p1) && !degenerate(p2, p3, p0);
    }
    if (degenerate(p3, p2, p1) || degenerate(p2, p3, p0)) return false;
    const Vec3 n_old = normalized(normalized(nA) + normalized(nB));
    for (const Vec3& n : {nC, nD}) {
      double a = norm(n);
      if (!(a > 0) || dot(n, n_old) < p_.min_normal_cos * a) return false;
    }
    return faces_input(normalized(nC), p3, p2, p1, {hint_[v3], hint_[v2], hint_[v1]}) &&
           faces_input(normalized(nD), p2, p3, p0, {hint_[v2], hint_[v3], hint_[v0]});
  }

  int64_t cleanup_flips() {
    int64_t count = 0;
    const Index ne = mesh_.edges_capacity(), nf = mesh_.faces_capacity();
    // Face qualities, computed once (no vertex moves here) and refreshed for the two faces of
    // each flip: every face was otherwise evaluated three times per pass.
    std::vector<double> fq(nf, 0.0);
    parallel_for(0, nf, p_.threads, [&](int64_t f) {
      if (!mesh_.is_deleted_face(f)) fq[f] = face_quality(f);
    });
    for (int pass = 0; pass < 5; ++pass) {
      int64_t before = count;
      for (Index e = 0; e < ne; ++e) {
        if (mesh_.is_deleted_edge(e) || mesh_.is_boundary_edge(e)) continue;
        const Index h0 = 2 * e, h1 = 2 * e + 1;
        const double q_old = std::min(fq[mesh_.face(h0)], fq[mesh_.face(h1)]);
        if (q_old >= p_.cleanup_quality) continue;
        const Index v0 = mesh_.to_vertex(h0), v1 = mesh_.to_vertex(h1);
        const Index v2 = mesh_.to_vertex(mesh_.next(h0)), v3 = mesh_.to_vertex(mesh_.next(h1));
        const double q_new = std::min(triangle_quality(pos(v3), pos(v2), pos(v1)),
                                      triangle_quality(pos(v2), pos(v3), pos(v0)));
        if (!(q_new > q_old + 1e-6)) continue;
        if (!flip_normals_ok(v0, v1, v2, v3, q_old >= kDegenerate) || !mesh_.is_flip_ok(e)) continue;
        mesh_.flip(e);
        fq[mesh_.face(h0)] = face_quality(mesh_.face(h0));
        fq[mesh_.face(h1)] = face_quality(mesh_.face(h1));
        ++count;
      }
      if (count == before) break;
    }
    res_.cleanup_flips += count;
    return count;
  }

  // Tries to collapse halfedge h (removing from_vertex) to its midpoint so that every new face
  // has quality > q_floor. Interior vertices only.
  // Either direction: both give the same midpoint and the same geometric checks (symmetric in
  // the two ends), so only the topology test can tell them apart -- one closest-point query, not
  // two (the queries are most of the cleanup's cost on CAD fans).
  bool try_cleanup_collapse(Index h, double q_floor) {
    if (mesh_.is_boundary_vertex(mesh_.from_vertex(h)) || mesh_.is_boundary_vertex(mesh_.to_vertex(h)))
      return false;
    if (!mesh_.is_collapse_ok(h)) {
      h ^= 1;
      if (!mesh_.is_collapse_ok(h)) return false;
    }
    const Index a = mesh_.from_vertex(h), b = mesh_.to_vertex(h);
    // The midpoint, on the input surface when projecting (cleanup collapses also run after the
    // last projection). The checks run first at the plain midpoint, and only a candidate that
    // passes there is projected (a tree query) and checked again: on CAD inputs whose features
    // are finer than the target most faces are "bad", and querying the tree for every candidate
    // made the cleanup most of the run (docs/remesher.md, "Dense fans").
    Vec3 p = 0.5 * (pos(a) + pos(b));
    Index hint = hint_[b];
    if (!cleanup_collapse_ok(a, b, p, q_floor)) return false;
    if (*p_.project) {
      const ClosestHit hit = in_.closest(p, hint);
      p = hit.point;
      hint = hit.face;
      if (!cleanup_collapse_ok(a, b, p, q_floor)) return false;
    }
    mesh_.collapse(h, p);
    L_[b] = sizing_at(p, hint);
    hint_[b] = hint;
    return true;
  }

  // Collapsing a-b to p: the loop's checks (or unfold_collapse_ok for a needle or cap), and every
  // new face beats q_floor.
  bool cleanup_collapse_ok(Index a, Index b, const Vec3& p, double q_floor) const {
    for (Index v : {a, b}) {  // the cheapest test first
      const Index other = v == a ? b : a;
      const Index h0 = mesh_.halfedge(v);
      Index g = h0;
      do {
        const Index w = mesh_.to_vertex(g), x = mesh_.to_vertex(mesh_.next(g));
        if (mesh_.face(g) >= 0 && w != other && x != other &&
            triangle_quality(p, pos(w), pos(x)) <= q_floor)
          return false;
        g = mesh_.rotate(g);
      } while (g != h0);
    }
    if (q_floor >= kDegenerate) return collapse_geometry_ok(a, b, p, 0.5 * (L_[a] + L_[b]));
    return unfold_collapse_ok(a, b, p, 0.5 * (L_[a] + L_[b]));
  }

  // Collapse test for removing a near-degenerate face (quality < kDegenerate). Such faces sit
  // where the surface folds onto itself (copying a fold of the input), and there the per-face
  // checks keep the fold: undoing it turns some face over w.r.t. its old self. So here the new
  // faces are compared with the area-weighted mean normal of the whole neighbourhood (the
  // majority orientation) instead, and the worst quality around must strictly improve.
  bool unfold_collapse_ok(Index v0, Index v1, const Vec3& p, double Lp) const {
    double worst_old = 1.0, worst_new = 1.0, longest = -1;
    // The result is the AND of pure tests, so their order does not change it. Cheapest first: the
    // new edges' lengths (a CAD fan's centre has thousands of neighbours, and most candidates
    // there fail on length). Then one pass over the old faces (the ring's normal and their worst
    // quality), one over the new faces, and the crease test.
    for (Index v : {v0, v1}) {
      const Index other = v == v0 ? v1 : v0;
      const Index h0 = mesh_.halfedge(v);
      Index h = h0;
      do {
        const Index w = mesh_.to_vertex(h);
        if (w != other && new_edge_too_long(p, w, Lp, v0, v1, longest)) return false;
        h = mesh_.rotate(h);
      } while (h != h0);
    }
    const RingSums s0 = ring_sums(v0), s1 = ring_sums(v1);
    worst_old = std::min(s0.worst, s1.worst);
    const Vec3 n_ring = normalized(s0.cross + s1.cross);
    struct Replaced { Vec3 n_old, n_new; double a_old, a_new; Index v, w, x; };
    thread_local std::vector<Replaced> replaced;
    replaced.clear();
    const bool faces_ok = each_replaced_face(v0, v1, [&](Index v, Index w, Index x) {
      const Vec3 &pw = pos(w), &px = pos(x);
      const Vec3 n_new = triangle_cross(p, pw, px);
      const double a_new = norm(n_new);
      // degenerate(p, pw, px) and triangle_quality(p, pw, px) from that cross product (the
      // same expressions, so the same bits)
      const double s_pw = sqnorm(pw - p), s_wx = sqnorm(px - pw), s_xp = sqnorm(p - px);
      if (degenerate_from(a_new, s_pw, s_wx, s_xp)) return false;
      const double q_new = quality_from(a_new, distance(pw, px), distance(p, px), distance(p, pw));
      // The worst quality around must strictly improve: no new face at or below the old worst.
      if (q_new <= worst_old) return false;
      worst_new = std::min(worst_new, q_new);
      const Vec3 n_old = triangle_cross(pos(v), pw, px);
      const double a_old = norm(n_old);
      // A face that agreed with the majority must still agree; one that was folded already may
      // stay folded (a later step can unfold it).
      const bool agreed = dot(n_old, n_ring) >= p_.min_normal_cos * a_old;
      if (agreed && dot(n_new, n_ring) < p_.min_normal_cos * a_new) return false;
      if (!agreed && dot(n_new, n_old) < p_.min_normal_cos * a_new * a_old)
        replaced.push_back({n_old, n_new, a_old, a_new, v, w, x});
      return true;
    });
    if (!faces_ok || !(worst_new > worst_old)) return false;
    // At a crease the ring's mean normal lies between the two sides, so the faces of the side
    // with fewer faces count as "folded" above and could turn over freely (a random sizing on
    // cad_box left faces standing across its edges). So a face exempted there that turns by
    // more than acos(min_normal_cos) (`replaced`) must keep facing the input if it did (the
    // rule guard_moves applies to every vertex move); one folded against the input may still
    // move any way.
    // Not for the faces that turn less: on a thin part (cgal/man's fingers) the input face
    // closest to a face's centroid can be the far side, and refusing those collapses cost 5 %
    // of man's Hd. Last, as it may query the tree.
    for (const Replaced& r : replaced)
      if (r.a_old > 0 &&
          !faces_input(r.n_new / r.a_new, p, pos(r.w), pos(r.x), {hint_[v0], hint_[v1], hint_[r.w], hint_[r.x]}) &&
          faces_input(r.n_old / r.a_old, pos(r.v), pos(r.w), pos(r.x), {hint_[r.v], hint_[r.w], hint_[r.x]}))
        return false;
    return true;
  }

  // What unfold_collapse_ok reads of the faces around v: the sum of their cross products (in
  // ring order from v's halfedge) and their worst quality with v as the centre.
  struct RingSums {
    Vec3 cross;
    double worst = 1.0;
    int faces = 0;  // how many faces (whether the sums are worth keeping)
  };
  // A CAD fan's centre has thousands of faces, every spoke there is a needle edge, and each of
  // their tests walked them all (16M face visits in adaptive-dunyach's cad_gear(5000) run, 27 %
  // of its instructions). So inside a collapse pass the sums of vertices with at least
  // kCachedRing faces are kept until a collapse changes them (collapse_pass_loop erases the
  // kept vertex and its ring): the same values, computed once per change. (The ring normal is
  // now S(v0) + S(v1); it was v1's crosses added one by one onto S(v0), another rounding. The
  // outputs of engine-outputs' 136 arrays and of 12 CAD runs stayed bit-identical.)
  static constexpr int kCachedRing = 32;
  RingSums ring_sums(Index v) const {
    if (ring_cache_on_) {
      const auto it = ring_cache_.find(v);
      if (it != ring_cache_.end()) {
        if (p_.cache_ring_sums == 2) {
          const RingSums fresh = computed_ring_sums(v);
          const RingSums& kept = it->second;
          if (!(fresh.cross.x == kept.cross.x && fresh.cross.y == kept.cross.y &&
                fresh.cross.z == kept.cross.z && fresh.worst == kept.worst))
            throw std::logic_error("kept ring sums of vertex " + std::to_string(v) + " are stale");
        }
        return it->second;
      }
    }
    const RingSums s = computed_ring_sums(v);
    if (ring_cache_on_ && s.faces >= kCachedRing) ring_cache_.emplace(v, s);
    return s;
  }
  RingSums computed_ring_sums(Index v) const {
    RingSums s;
    const Index h0 = mesh_.halfedge(v);
    Index h = h0;
    do {
      if (mesh_.face(h) >= 0) {
        const Vec3 &pv = pos(v), &pw = pos(mesh_.to_vertex(h)), &px = pos(mesh_.to_vertex(mesh_.next(h)));
        const Vec3 c = triangle_cross(pv, pw, px);
        s.cross += c;
        // triangle_quality(pv, pw, px), its cross product computed once (the same bits)
        s.worst = std::min(s.worst, quality_from(norm(c), distance(pw, px), distance(pv, px), distance(pv, pw)));
        ++s.faces;
      }
      h = mesh_.rotate(h);
    } while (h != h0);
    return s;
  }
  // Drops the kept sums that a collapse of a into b changed: a's, b's and b's ring's (a's former
  // neighbours are in it now).
  void forget_ring_sums_around(Index a, Index b) {
    if (ring_cache_.empty()) return;
    ring_cache_.erase(a);
    ring_cache_.erase(b);
    const Index h0 = mesh_.halfedge(b);
    Index h = h0;
    do {
      ring_cache_.erase(mesh_.to_vertex(h));
      h = mesh_.rotate(h);
    } while (h != h0);
  }
  bool ring_cache_on_ = false;  // true inside collapse_pass_loop only, which keeps it up to date
  mutable std::unordered_map<Index, RingSums> ring_cache_;

  int64_t cleanup_collapses() {
    int64_t count = 0;
    const Index nf = mesh_.faces_capacity();
    std::vector<std::pair<double, Index>> cand;
    for (Index f = 0; f < nf; ++f) {
      if (mesh_.is_deleted_face(f)) continue;
      const double q = face_quality(f);
      if (q >= p_.cleanup_quality) continue;
      // Candidates: the face's edges and the edges at its largest angle's vertex, shortest first.
      cand.clear();
      Index h = mesh_.face_halfedge(f), obtuse = -1;
      double best_angle = -1;
      for (int k = 0; k < 3; ++k, h = mesh_.next(h)) {
        const Index a = mesh_.from_vertex(h), b = mesh_.to_vertex(h);
        cand.push_back({distance(pos(a), pos(b)), h});
        const Index c = mesh_.to_vertex(mesh_.next(h));
        double ang = corner_angle(pos(c), pos(a), pos(b));
        if (ang > best_angle) { best_angle = ang; obtuse = mesh_.next(h); }  // outgoing from c
      }
      {
        Index g = obtuse;
        do {
          cand.push_back({distance(pos(mesh_.from_vertex(g)), pos(mesh_.to_vertex(g))), g});
          g = mesh_.rotate(g);
        } while (g != obtuse);
      }
      std::sort(cand.begin(), cand.end());
      for (const auto& c : cand) {
        if (try_cleanup_collapse(c.second, q)) {
          ++count;
          break;
        }
      }
    }
    res_.cleanup_collapses += count;
    return count;
  }
};

}  // namespace

namespace {

// The checks of a Remesher's input (and sizing, if given), in the order of their messages: the
// face count, the sizing's length, then per vertex its coordinates and its sizing.
void check_remesher_input(const TriMesh& input, const std::vector<double>* sizing) {
  if (input.nf() == 0) throw InvalidInput("remesher input has no faces");
  if (sizing && static_cast<Index>(sizing->size()) != input.nv())
    throw InvalidInput("sizing has " + std::to_string(sizing->size()) + " values for " +
                       std::to_string(input.nv()) + " vertices");
  for (Index v = 0; v < input.nv(); ++v) {
    const Vec3& p = input.V[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InvalidInput("vertex " + std::to_string(v) + " has a non-finite coordinate");
    if (sizing && (!((*sizing)[v] > 0) || !std::isfinite((*sizing)[v])))
      throw InvalidInput("sizing at vertex " + std::to_string(v) + " is " +
                         std::to_string((*sizing)[v]) + " (must be finite and > 0)");
  }
}

}  // namespace

Remesher::Remesher(TriMesh input, std::vector<double> sizing, RemeshParams params) {
  params = resolve(params);
  check_remesher_input(input, &sizing);  // before building anything, as always
  impl_ = std::make_unique<Impl>(std::move(input), params);
  impl_->set_sizing(std::move(sizing));
  impl_->vertex_face.assign(impl_->input.nv(), -1);
  for (Index f = impl_->input.nf() - 1; f >= 0; --f)
    for (int k = 0; k < 3; ++k) impl_->vertex_face[impl_->input.F[f][k]] = f;
}

Remesher::Remesher(TriMesh input, RemeshParams params) {
  params = resolve(params);
  check_remesher_input(input, nullptr);
  impl_ = std::make_unique<Impl>(std::move(input), params);
  impl_->vertex_face.assign(impl_->input.nv(), -1);
  for (Index f = impl_->input.nf() - 1; f >= 0; --f)
    for (int k = 0; k < 3; ++k) impl_->vertex_face[impl_->input.F[f][k]] = f;
}

void Remesher::set_sizing(std::vector<double> sizing) {
  const Index nv = impl_->input.nv();
  if (static_cast<Index>(sizing.size()) != nv)
    throw InvalidInput("sizing has " + std::to_string(sizing.size()) + " values for " +
                       std::to_string(nv) + " vertices");
  for (Index v = 0; v < nv; ++v)
    if (!(sizing[v] > 0) || !std::isfinite(sizing[v]))
      throw InvalidInput("sizing at vertex " + std::to_string(v) + " is " + std::to_string(sizing[v]) +
                         " (must be finite and > 0)");
  impl_->set_sizing(std::move(sizing));
}

Remesher::~Remesher() = default;

const TriMesh& Remesher::input() const { return impl_->input; }
const RemeshParams& Remesher::params() const { return impl_->params; }
ClosestHit Remesher::closest(const Vec3& p, Index hint) const {
  if (hint < -1 || hint >= impl_->input.nf())
    throw InvalidInput("closest: hint face " + std::to_string(hint) + " outside [-1, " +
                       std::to_string(impl_->input.nf()) + ")");
  impl_->start_tree_build();
  return impl_->closest(p, hint);
}

RemeshResult Remesher::run(double scale, int64_t target_vertices, int adjust_iterations) const {
  if (!(scale > 0) || !std::isfinite(scale))
    throw InvalidInput("scale must be finite and > 0, got " + std::to_string(scale));
  if (target_vertices < 0 || adjust_iterations < 0)
    throw InvalidInput("target_vertices and adjust_iterations must be >= 0");
  if (!impl_->rules) throw InvalidInput("run: no sizing yet (Remesher built without one: call set_sizing first)");
  impl_->start_tree_build();  // a no-op after the first run, or with one thread
  RemeshRun r(*impl_, impl_->take_base(), scale, target_vertices, adjust_iterations);
  return r.run();
}

}  // namespace rb
