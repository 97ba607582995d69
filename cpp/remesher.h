// The edge-reconnection remesher (paper Sec. 4.2 steps 4-7), one engine for every sizing field:
//
//   for it in 1..iterations:
//     if it == 1: initial_collapse();   // thins CAD fans' dense rims first (initial_collapse_ratio)
//     split_long_edges(); collapse_short_edges(); flip_edges(); tangential_relaxation();
//     project_to_surface();
//   final_cleanup();
//
// Where the paper and the authors' released code differ inside the loop, the stages call the
// variant's rule object (PaperRules / AuthorsCodeRules in remesher.cpp), chosen once; numeric
// differences are defaults of RemeshParams. docs/remesher.md maps each stage to its function.
//
// The sizing is a per-vertex target length on the INPUT mesh at scale 1 (from csf_field,
// uniform_sizing or dunyach_sizing); run(scale) multiplies it by scale. New vertices take their
// target length from the input surface at their closest point (Variant::Paper: barycentric
// interpolation on the closest input face; Variant::AuthorsCode: the nearest input vertex).
//
// Preconditions: `input` cleaned (no duplicate vertices, no degenerate or duplicate faces),
// edge- and vertex-manifold, consistently oriented; sizing.size() == input.nv(), all > 0.
// Throws: InvalidInput (sizes, non-positive scale), TopologyError (non-manifold or inconsistently
// oriented input, naming the edge or vertex).
// Postconditions: output edge- and vertex-manifold, no duplicate or zero-area faces, same boundary
// loops, components and genus as the input, no face flipped against the input surface's normal.
// Deterministic: identical output for any `threads`.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "aabb.h"
#include "csf_field.h"
#include "geometry.h"

namespace rb {

// Every default lives here only: the binding exposes the fields as they are (bind_remesher.cpp).
// An empty optional is "the variant's default", which the Remesher resolves once (params()).
struct RemeshParams {
  Variant variant = Variant::Paper;
  int iterations = 5;
  int threads = 0;
  // Thresholds (empty: the variant's default):
  //   paper:        split if len > 5/3 * min(La, Lb); collapse if len < 4/5 * max(La, Lb)
  //   authors-code: split if len >= 4/3 * min(La, Lb); collapse if len < 0.8 * min(La, Lb)
  std::optional<double> split_ratio;
  std::optional<double> collapse_ratio;
  // Relocation step size (paper: 1.0 = move to the tangential centroid; authors-code: 0.6).
  std::optional<double> relax_lambda;
  // Project moved/new vertices onto the input surface (paper: yes; authors-code: no, as released).
  std::optional<bool> project;
  // Refuse flips that create an obtuse angle (paper's rule): a flip may not create an angle
  // wider than flip_max_angle (degrees) that is wider than the widest angle of the pair before.
  // 90 is the literal "obtuse"; the default 120 lets through the valence flips of a near-regular
  // mesh, whose angles the relocation that follows straightens (docs/remesher.md, "Flip").
  // Default: paper yes, authors-code no.
  std::optional<bool> reject_obtuse_flips;
  double flip_max_angle = 120;
  int max_split_passes = 10;
  int max_collapse_passes = 10;
  int max_flip_passes = 10;
  // Relocation weights (empty = the variant's default):
  //   0 area:         centroid of the 1-ring faces' centroids weighted by face area;
  //   1 area_size:    neighbour vertices weighted by their vertex area x target size (authors-code);
  //   2 area_density: face centroids weighted by area / mean(L)^2 (Dunyach et al., as in PMP);
  //   3 uniform:      mean of the 1-ring vertices (paper: "the center of its 1-ring
  //                   neighborhood"; Botsch-Kobbelt);
  //   4 uniform_graded: 3, or 0 where the target length changes by more than graded_ratio over
  //                   the 1-ring (paper's default; docs/remesher.md says why).
  std::optional<int> relax_weighting;
  double graded_ratio = 3.0;
  // Relocation steps per iteration (empty = the variant's default: paper 3, authors-code 1), each a
  // Jacobi update of every interior vertex from the previous step's positions; the projection
  // follows the last one.
  std::optional<int> relax_steps;
  // Where the surface turns fast across the 1-ring (thin tips, ridges), the relocation step
  // shrinks: with c = min over the 1-ring neighbours w of dot(n_v, n_w) (vertex normals), the step
  // is relax_lambda where c >= cos(relax_turn_start), 0 where c <= cos(relax_turn_stop), linear in
  // c between (degrees; empty = the variant's default: paper 45 / 90, authors-code 180 / 180 =
  // off). A tangential step at a thin tip slides the vertex off it, and the projection cannot
  // bring the tip back (docs/remesher.md, "Tangential relaxation").
  std::optional<double> relax_turn_start;
  std::optional<double> relax_turn_stop;
  // Project onto the input after every relocation step, not only after the last (empty = the
  // variant's default: paper yes; authors-code does not project at all).
  std::optional<bool> relax_project_each;
  // ... but those projections in between move only the vertices where the 1-ring turns by more
  // than relax_project_turn degrees (c < cos(relax_project_turn), c as above: thin tips, ridges)
  // and the vertices up to two edges from one; the projection after the last step moves every
  // vertex. Elsewhere a tangential step leaves the vertex close to the input, and projecting it
  // in between cost ~40 % of the loop for no measured gain (docs/remesher.md, "Tangential
  // relaxation"). 0: every vertex, every step (the outputs before relax_project_turn existed).
  double relax_project_turn = 45;
  // Collapse and flip refuse a face whose unit normal turns by more than acos(min_normal_cos)
  // against the face(s) it replaces.
  double min_normal_cos = 0.5;
  // ... and a new face must be within acos(min_input_cos) of the input surface normal near one of
  // its vertices (guards against turning faces over step by step at creases).
  double min_input_cos = 0.2;
  // Collapse refuses to create a face of quality below min(collapse_min_quality, worst quality of
  // the faces it replaces).
  double collapse_min_quality = 0.1;
  // After the loop: flip / collapse away the faces with quality < cleanup_quality, then one more
  // relaxation + projection (default: on for both variants).
  std::optional<bool> final_cleanup;
  double cleanup_quality = 0.5;
  // The cleanup's rounds after the first relax and project the whole mesh again only when their
  // flips + collapses changed at least this share of the faces (0: whenever they changed
  // anything, the rule before 2026-12-24). A handful of flips does not need a relaxation of every
  // vertex: on the 50k torus knot that round was ~40 % of the cleanup (docs/remesher.md).
  double cleanup_round_share = 1e-3;
  // CAD-like inputs (fans from a centre to a very dense rim; see docs/remesher.md "Dense fans"):
  // collapse_no_worse (default 1 for both variants): where it applies, a collapse may create an edge that
  // passes the split test when it is no longer than 1.01 x the longest edge now at the
  // collapsed edge's two ends, and among faces already below collapse_min_quality it may keep the
  // worst quality around (up to 0.1 %) instead of reaching 0.01 -- "a collapse that does not
  // make things worse", so a dense rim whose vertices all carry a long spoke can be thinned.
  // 0: never; 1: in the initial collapse only (below); 2: in every collapse.
  std::optional<int> collapse_no_worse;
  // initial_collapse_ratio: in the first iteration only, before the first split, collapse the
  // edges shorter than initial_collapse_ratio x the collapse threshold, each vertex at most once
  // per pass (0 = off: the literal loop). Without it, splitting fan spokes copies the rim's
  // density inward ring after ring (millions of splits).
  double initial_collapse_ratio = 0.5;
  // Speed only: inside a collapse pass, keep the face sums of vertices with many faces (a CAD
  // fan's centre) between the collapse tests that read them (RemeshRun::ring_sums). 1: on; 0:
  // off (the same outputs); 2: on, and every kept sum is recomputed where it is read and must
  // be equal bit for bit (else std::logic_error): for the tests of the invalidation.
  int cache_ring_sums = 1;
  // Speed only: a collapse pass after the first skips the edges whose test cannot have changed
  // since they failed it (no collapse since then had either end in its kept vertex's one-ring;
  // collapse_pass_loop has the argument). false: every candidate is tested in every pass (the
  // same outputs; for the tests of that argument).
  bool collapse_skip_unchanged = true;
  // Speed only: the move guard (relaxation, projection) does not ask whether a face none of
  // whose corners moves still faces the input (the same bits in, so the same answer before and
  // after: RemeshRun::guard_moves). false: it asks (the same outputs; for the test of that).
  bool guard_skip_still = true;
  // Before every iteration but the first, renumber the mesh's vertices along a Morton curve
  // (spatial_order; edges and faces follow, HalfedgeMesh::reorder), so that elements close on
  // the surface are close in memory. The splits of each iteration append their vertices at the
  // end, and after a few iterations a 100k-vertex mesh was numbered about as badly as a random
  // permutation (its relaxation 2.4x, its projection 1.7x slower than in Morton order). The
  // split / collapse / flip passes visit edges in index order, so the outputs differ from those
  // without it (equally good, deterministic, the same for any `threads`); meshes of fewer than
  // 2048 vertices keep their order. false: the numbering the operations leave.
  bool spatial_renumbering = true;
  // Feature guard of the collapses (not in the paper): a loop or initial collapse of v0-v1 to p
  // may not leave v0 or v1 farther than collapse_max_deviation x the kept vertex's target length
  // from the new faces around p. Without it, which tip of a feature about one edge wide survives
  // was decided by the order of the passes (cgal/man's feet: sampled Hd 0.0062-0.0086 over seven
  // numberings of the input; with 0.25: 0.0048-0.0058; docs/remesher.md, "Collapse"). 0 = off.
  // Default: 0.25 for paper, 0 for authors-code (the released code has no such test).
  std::optional<double> collapse_max_deviation;
  // Output-size guard: the run stops with OutputSizeError as soon as the mesh has more than
  // max_vertices vertices (checked at every split; 0 = no cap). methods/output_guard.py.
  int64_t max_vertices = 0;
};

struct IterationStats {
  int64_t splits = 0, collapses = 0, flips = 0;
  int64_t vertices = 0, faces = 0;  // after the iteration
  double length_ratio_sq = 0;       // mean over edges of (length / target length)^2, after it
  double seconds = 0;
};

struct RemeshResult {
  TriMesh mesh;
  std::vector<double> target_length;  // per output vertex, at the scale used
  std::vector<IterationStats> iterations;
  double seconds_split = 0, seconds_collapse = 0, seconds_flip = 0, seconds_relax = 0,
         seconds_project = 0, seconds_cleanup = 0, seconds_total = 0;
  int64_t cleanup_flips = 0, cleanup_collapses = 0;
  double scale = 0;                 // the scale of the last iteration (the one to report)
  std::vector<double> scale_trace;  // scale used by each iteration (in-loop target control)
};

class Remesher {
 public:
  // Builds the halfedge check of the input, the AABB tree and the nearest-vertex tree once, so that
  // run() can be called for several scales (the target-count search) without rebuilding them.
  // With two threads or more the AABB tree is built on a thread of its own that the first run()
  // or closest() starts, beside that run's first stage (remesher.cpp, Impl::start_tree_build):
  // the same tree, so the same results.
  Remesher(TriMesh input, std::vector<double> sizing, RemeshParams params);
  // The same structures without a sizing: set_sizing() must follow before run(). So that a caller
  // can compute the sizing meanwhile on another core (methods/csf.py: the CSF field while the
  // trees are built); the result is that of Remesher(input, sizing, params).
  Remesher(TriMesh input, RemeshParams params);
  // Target lengths per input vertex at scale 1 (finite, > 0; one per input vertex). Replaces any
  // sizing set before. Not while a run is under way.
  void set_sizing(std::vector<double> sizing);
  ~Remesher();
  Remesher(const Remesher&) = delete;
  Remesher& operator=(const Remesher&) = delete;
  // Remeshes at target length sizing * scale.
  // target_vertices > 0 turns on in-loop target control: after each of the first
  // adjust_iterations iterations (never the last one), the scale is multiplied by
  // sqrt(vertices / target_vertices), clamped to [0.7, 1.4], and every target length with it, so
  // that the remaining iterations settle the mesh at the corrected density. One run then usually
  // lands within a few percent of the target; the caller checks and falls back to fixed-scale
  // runs otherwise. Deterministic like every run.
  RemeshResult run(double scale, int64_t target_vertices = 0, int adjust_iterations = 2) const;
  const TriMesh& input() const;
  // The closest input point to p as the runs query it: a walk from input face `hint` (-1: none)
  // over adjacent faces, then exact ties at distance 0 answered from the faces around the walk's
  // face, else the AABB tree. Equal to AABBTree::closest(p) on inputs without self-intersections
  // (remesher.cpp, Impl::closest_at_zero, says where it can differ). For tests.
  ClosestHit closest(const Vec3& p, Index hint) const;
  // The parameters with every variant default resolved (no optional left empty).
  const RemeshParams& params() const;

  struct Impl;  // opaque (defined in remesher.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rb
