// Closest-point queries on a fixed triangle soup (the remesher's input surface) and nearest-vertex
// queries on a fixed point set.
//
// Preconditions: all coordinates finite and face indices in range; both are checked by the
// constructors, which throw InvalidInput naming the offending vertex/face.
// Both structures are immutable after construction, so concurrent queries from several threads are
// safe.
#pragma once
#include <vector>

#include "geometry.h"

namespace rb {

struct ClosestHit {
  Vec3 point;        // closest point on the surface
  Index face = -1;   // triangle it lies on
  double bary[3] = {0, 0, 0};  // barycentric coordinates of point in that triangle (sum 1)
  double sqdist = 0;           // squared distance from the query
};

class AABBTree {
 public:
  // Builds a bounding-volume hierarchy over the triangles (V, F). O(m log m).
  // max_refs_per_face bounds the early split clipping (see aabb.cpp): a triangle whose
  // axis-aligned box is much larger than the triangle (CAD fan spokes, diagonal slivers) is
  // referenced by several leaves, each with the box of its piece between two parallel planes; the
  // total reference count stays <= max_refs_per_face * m, and <= m + 2M. 1 turns it off. Results
  // do not depend on it (only the pruning does).
  AABBTree(const std::vector<Vec3>& V, const std::vector<std::array<Index, 3>>& F,
           double max_refs_per_face = kDefaultMaxRefsPerFace);
  static constexpr double kDefaultMaxRefsPerFace = 4.0;
  // Exact closest point on the triangle set. Throws InvalidInput if the tree is empty.
  ClosestHit closest(const Vec3& p) const;
  // Same, seeded with a face that is probably close (prunes faster; the result is identical to
  // closest(p) up to ties between equidistant faces, which resolve to the lower face index).
  ClosestHit closest(const Vec3& p, Index hint_face) const;
  // Same as closest(p, hint_face), except that the search stops at the first face it meets at
  // distance exactly 0 and returns that face, which need not be the lowest-index one (the caller
  // resolves the tie from the mesh's adjacency: Remesher's closest_at_zero). A result at a
  // positive distance is closest(p, hint_face)'s, bit for bit.
  ClosestHit closest_or_first_zero(const Vec3& p, Index hint_face) const;
  // Which side of a normal test the faces near p are on, for a caller that needs only the
  // closest face's side (Remesher's crease test): +1 when every face that could lie within
  // sqrt(bound_sqdist) of p has a normal m with dot(n, m) > cos_min, -1 when none does, 0 when
  // both kinds may be there (then only the closest point decides). bound_sqdist must be some
  // face's closest_point_on_triangle sqdist from p, so the closest face is among those looked
  // at. `face_normal` (one unit normal per face) must be the array given to set_face_normals;
  // whole subtrees are decided by their normal cones, single faces by dot(n, face_normal[f]).
  // Throws std::logic_error when set_face_normals was not called.
  int side_near(const Vec3& p, double bound_sqdist, const Vec3& n, double cos_min,
                const std::vector<Vec3>& face_normal) const;
  // Builds the per-node normal cones of side_near. Not thread-safe: call before any query.
  void set_face_normals(const std::vector<Vec3>& face_normal);
  Index size() const { return static_cast<Index>(slot_.size()); }  // number of faces
  Index references() const { return static_cast<Index>(order_.size()); }  // leaf entries (>= size())

 private:
  struct Node {
    Vec3 lo, hi;
    Index left = -1, right = -1;  // children (internal) or -1
    Index begin = 0, end = 0;     // range into order_ (leaves)
  };
  // No copy of the vertex and face arrays (at 1M vertices they were 48 MB next to tris_): a hint
  // face's corners are read from tris_ through slot_.
  std::vector<Index> order_;                // face of each leaf entry (a face may have several)
  std::vector<Index> slot_;                 // slot_[f]: a position of face f in order_ / tris_
  std::vector<std::array<Vec3, 3>> tris_;   // triangle corners in order_ (leaf-contiguous) order
  std::vector<Node> nodes_;
  // For the seeded queries, which start at the hint face's leaf and walk up (see search()):
  std::vector<Index> parent_;   // parent_[n]: the node whose child n is (-1 for the root)
  std::vector<Index> leaf_of_;  // leaf_of_[f]: the leaf holding face f's entry slot_[f]
  double entry_pad_ = 0;        // the leaf scan's box padding (aabb.cpp, triangle_box_sqdist)
  // The slivers' capsules (aabb.cpp, build_capsules): capsule_of_[i] is leaf entry i's index into
  // capsules_, or -1 (not a sliver); both empty when the set has no sliver. A lower bound on the
  // distance where the box test cannot prune: a point on a sliver strip lies inside the boxes of
  // most of its slivers.
  struct Capsule {
    Vec3 a, u;      // the longest edge: from corner a, unit direction u, length len
    double len, radius;  // radius >= the third corner's distance from the edge
  };
  std::vector<Capsule> capsules_;
  std::vector<Index> capsule_of_;
  bool capsule_farther(Index entry, const Vec3& p, double best_sqdist) const;
  void build_capsules(const std::vector<Index>& piece_of);
  // Normal cones of side_near, per node: unit axis, cos and sin of a half-angle that bounds
  // every face normal of the node (cone_cos_ < -1: none, the node is never decided whole).
  std::vector<Vec3> cone_axis_;
  std::vector<double> cone_cos_, cone_sin_;
  template <bool kStopAtZero>
  void query(Index node, const Vec3& p, ClosestHit& best) const;
  template <bool kStopAtZero>
  void scan_leaf(const Node& leaf, const Vec3& p, ClosestHit& best, Index skip = -1) const;
  template <bool kStopAtZero>
  ClosestHit search(const Vec3& p, Index hint_face) const;
};

class PointKdTree {
 public:
  explicit PointKdTree(const std::vector<Vec3>& points);
  // Index of the nearest point (ties: lowest index). Throws InvalidInput if empty.
  Index nearest(const Vec3& p) const;

 private:
  std::vector<Vec3> pts_;
  std::vector<Index> order_;
  struct Node {
    Index point = -1;
    Index left = -1, right = -1;
    int axis = 0;
  };
  std::vector<Node> nodes_;
  Index root_ = -1;
  Index build(Index begin, Index end, int depth);
  void query(Index node, const Vec3& p, Index& best, double& best_d2) const;
};

// Exact closest point of p on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
// bary are the weights of (a, b, c); face is left at -1. Degenerate (zero-area) triangles fall back
// to the closest point on their three edges, so the result is always finite for finite input.
ClosestHit closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The points in order along a Morton (Z-order) curve of their bounding box (21 bits per axis; ties:
// lower index first), or in index order when there are fewer than 2048 (they fit in cache
// anyway). Points close in space come close in the order: batch queries taken in it visit the
// same tree nodes one after another (about 2x on large random batches, the results unchanged),
// and the remesher numbers its mesh by it (RemeshRun::renumber_for_locality).
std::vector<Index> spatial_order(const std::vector<Vec3>& P);
constexpr size_t kSpatialOrderMin = 2048;  // spatial_order's threshold

// Batch queries, parallel over the points with rb::parallel_for (results do not depend on the
// thread count). Throws InvalidInput naming the first non-finite query point (checked before any
// thread starts, so no exception escapes a worker).
// hints (optional, empty or one per point) seed each query via closest(p, hint); a hint outside
// [0, size()) is ignored.
std::vector<ClosestHit> closest_points(const AABBTree& tree, const std::vector<Vec3>& P, int threads,
                                       const std::vector<Index>& hints = {});
std::vector<Index> nearest_points(const PointKdTree& tree, const std::vector<Vec3>& P, int threads);
// side_near for every query point P[i] with its own normal N[i] and bound bound_sqdist[i], after
// tree.set_face_normals(face_normal). Throws InvalidInput on non-finite points or normals, on
// sizes that do not match P's, or on face_normal's size not matching the tree's faces.
std::vector<int> sides_near(AABBTree& tree, const std::vector<Vec3>& P, const std::vector<Vec3>& N,
                            const std::vector<double>& bound_sqdist, double cos_min,
                            const std::vector<Vec3>& face_normal);

}  // namespace rb
