// Closest-point queries on a fixed triangle soup (the remesher's input surface) and nearest-vertex
// queries on a fixed point set.
//
// Preconditions: all coordinates finite; face indices in range (checked by the caller).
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
  AABBTree(const std::vector<Vec3>& V, const std::vector<std::array<Index, 3>>& F);
  // Exact closest point on the triangle set. Throws InvalidInput if the tree is empty.
  ClosestHit closest(const Vec3& p) const;
  // Same, seeded with a face that is probably close (prunes faster; the result is identical to
  // closest(p) up to ties between equidistant faces, which resolve to the lower face index).
  ClosestHit closest(const Vec3& p, Index hint_face) const;
  Index size() const { return static_cast<Index>(faces_.size()); }

 private:
  struct Node {
    Vec3 lo, hi;
    Index left = -1, right = -1;  // children (internal) or -1
    Index begin = 0, end = 0;     // range into order_ (leaves)
  };
  std::vector<Vec3> verts_;
  std::vector<std::array<Index, 3>> faces_;
  std::vector<Index> order_;
  std::vector<Node> nodes_;
  void query(Index node, const Vec3& p, ClosestHit& best) const;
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
ClosestHit closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace rb
