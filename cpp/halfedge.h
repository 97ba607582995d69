// A halfedge mesh for triangle meshes, on flat arrays (PMP-style connectivity, our own code).
//
// Elements are plain indices. Edge e owns halfedges 2e and 2e+1 (opposite(h) == h ^ 1). A halfedge
// stores its target vertex, its face (-1 on the boundary) and next/prev in its face or boundary
// loop. A vertex stores one outgoing halfedge, which is a boundary halfedge whenever the vertex is
// on the boundary (so is_boundary(v) is O(1)). Removed elements are flagged deleted and stay in the
// arrays until garbage_collection().
//
// Construction (from a TriMesh) throws
//   InvalidInput   a face index outside [0, nv) or a face with a repeated index;
//   TopologyError  "non-manifold edge (a, b) shared by k faces",
//                  "inconsistent orientation at edge (a, b) (faces i and j)",
//                  "non-manifold vertex v (k fans)".
// Vertices referenced by no face are kept as isolated vertices (halfedge -1); to_trimesh() drops them.
//
// The topological operations are only valid when their is_*_ok() check passed; they do not re-check.
//
// Per-vertex data (add_vertex_property) is owned by the mesh, as in PMP: split() gives the new
// vertex the property's initial value and garbage_collection() compacts the arrays with the
// vertices, so data kept by vertex index needs no remapping by its user.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "errors.h"
#include "geometry.h"

namespace rb {

// Throws the construction errors above for a face list; returns normally for a valid manifold.
void check_manifold(const TriMesh& mesh);

// The mesh's per-vertex property arrays, type-erased; copying a mesh copies them.
class VertexProperties {
 public:
  VertexProperties() = default;
  VertexProperties(const VertexProperties& other) {
    for (const auto& a : other.arrays_) arrays_.push_back(a->clone());
  }
  VertexProperties& operator=(const VertexProperties& other) {
    if (this != &other) {
      VertexProperties copy(other);
      arrays_.swap(copy.arrays_);
    }
    return *this;
  }
  VertexProperties(VertexProperties&&) = default;
  VertexProperties& operator=(VertexProperties&&) = default;

  // A new array of n values `init`. The vector lives as long as the owner (its address is stable);
  // its user may change values but not its size.
  template <class T>
  std::vector<T>& add(size_t n, const T& init) {
    auto a = std::make_unique<Array<T>>(n, init);
    std::vector<T>& values = a->values;
    arrays_.push_back(std::move(a));
    return values;
  }
  void grow() {  // one more vertex
    for (auto& a : arrays_) a->grow();
  }
  // vmap: per old vertex its new index or -1 (new indices increase with old ones); n kept.
  void compact(const std::vector<Index>& vmap, Index n) {
    for (auto& a : arrays_) a->compact(vmap, n);
  }
  // order[k]: the old vertex that becomes vertex k (a permutation).
  void permute(const std::vector<Index>& order) {
    for (auto& a : arrays_) a->permute(order);
  }

 private:
  struct Base {
    virtual ~Base() = default;
    virtual std::unique_ptr<Base> clone() const = 0;
    virtual void grow() = 0;
    virtual void compact(const std::vector<Index>& vmap, Index n) = 0;
    virtual void permute(const std::vector<Index>& order) = 0;
  };
  template <class T>
  struct Array final : Base {
    Array(size_t n, const T& init) : values(n, init), init(init) {}
    std::vector<T> values;
    T init;
    std::unique_ptr<Base> clone() const override { return std::make_unique<Array>(*this); }
    void grow() override { values.push_back(init); }
    void compact(const std::vector<Index>& vmap, Index n) override {
      for (size_t v = 0; v < vmap.size(); ++v)
        if (vmap[v] >= 0) values[vmap[v]] = values[v];
      values.resize(n);
    }
    void permute(const std::vector<Index>& order) override {
      std::vector<T> out(order.size());
      for (size_t k = 0; k < order.size(); ++k) out[k] = values[order[k]];
      values.swap(out);
    }
  };
  std::vector<std::unique_ptr<Base>> arrays_;
};

class HalfedgeMesh {
 public:
  explicit HalfedgeMesh(const TriMesh& mesh);

  // ---- sizes: *_capacity() counts deleted elements too (valid index range), n_*() does not.
  Index vertices_capacity() const { return static_cast<Index>(vhalf_.size()); }
  Index edges_capacity() const { return static_cast<Index>(hnext_.size() / 2); }
  Index faces_capacity() const { return static_cast<Index>(fhalf_.size()); }
  Index n_vertices() const { return vertices_capacity() - n_deleted_v_; }
  Index n_edges() const { return edges_capacity() - n_deleted_e_; }
  Index n_faces() const { return faces_capacity() - n_deleted_f_; }

  // ---- connectivity
  Index next(Index h) const { return hnext_[h]; }
  Index prev(Index h) const { return hprev_[h]; }
  static Index opposite(Index h) { return h ^ 1; }
  static Index edge(Index h) { return h >> 1; }
  static Index edge_halfedge(Index e, int i) { return 2 * e + i; }
  Index to_vertex(Index h) const { return hvert_[h]; }
  Index from_vertex(Index h) const { return hvert_[h ^ 1]; }
  Index face(Index h) const { return hface_[h]; }
  Index halfedge(Index v) const { return vhalf_[v]; }        // outgoing; -1 if isolated
  Index face_halfedge(Index f) const { return fhalf_[f]; }
  // Next outgoing halfedge of from_vertex(h) (rotation around the vertex).
  Index rotate(Index h) const { return hnext_[h ^ 1]; }

  bool is_deleted_vertex(Index v) const { return vdel_[v] != 0; }
  bool is_deleted_edge(Index e) const { return edel_[e] != 0; }
  bool is_deleted_face(Index f) const { return fdel_[f] != 0; }
  bool is_boundary_halfedge(Index h) const { return hface_[h] < 0; }
  bool is_boundary_edge(Index e) const { return hface_[2 * e] < 0 || hface_[2 * e + 1] < 0; }
  // True for boundary and isolated vertices.
  bool is_boundary_vertex(Index v) const { return vhalf_[v] < 0 || hface_[vhalf_[v]] < 0; }
  bool is_isolated(Index v) const { return vhalf_[v] < 0; }
  int valence(Index v) const;
  // valence(v) <= k, stopping after k + 1 steps (a fan centre's ring has thousands: the
  // collapse and flip tests ask this of every opposite vertex, and valence() walked it whole).
  bool valence_at_most(Index v, int k) const;
  // Halfedge from a to b, or -1.
  Index find_halfedge(Index a, Index b) const;
  // The three vertices of face f, in order.
  void face_vertices(Index f, Index out[3]) const;

  // ---- per-vertex properties: one value per vertex index (vertices_capacity() of them), initial
  // value `init` for every vertex and for each vertex split() creates; garbage_collection()
  // compacts them with the vertices.
  template <class T>
  std::vector<T>& add_vertex_property(const T& init = T()) {
    return vprops_.add<T>(vhalf_.size(), init);
  }

  // ---- geometry
  const Vec3& position(Index v) const { return pos_[v]; }
  Vec3& position(Index v) { return pos_[v]; }
  const std::vector<Vec3>& positions() const { return pos_; }
  Vec3 face_normal(Index f) const;  // unit (zero for a degenerate face)
  double edge_length(Index e) const { return distance(pos_[hvert_[2 * e]], pos_[hvert_[2 * e + 1]]); }

  // ---- operations
  // Collapsing h removes from_vertex(h) and keeps to_vertex(h), which moves to new_pos.
  // OK when: the link condition holds (the two one-rings share only the edge's opposite vertices),
  // the edge is not the last of a triangle / tetrahedron-like component, an interior edge does not
  // join two boundary vertices, and no face adjacent to the edge would leave a dangling pinch
  // (both other edges of an incident face on the boundary).
  bool is_collapse_ok(Index h) const;
  void collapse(Index h, const Vec3& new_pos);
  // Flipping e replaces it by the other diagonal of its two faces.
  // OK when: e is interior, the new diagonal does not exist yet, and both end vertices keep
  // valence >= 3.
  bool is_flip_ok(Index e) const;
  void flip(Index e);
  // Splits edge e (interior or boundary) at p, triangulating the one or two incident faces.
  // Returns the new vertex. Halfedge 2e keeps its origin; afterwards it ends at the new vertex.
  Index split(Index e, const Vec3& p);

  // Removes deleted elements (compacting the vertex properties with them). Returns, per old vertex
  // index, its new index or -1 if it was deleted.
  std::vector<Index> garbage_collection();
  // Renumbers the elements for locality: vertex k becomes old vertex order[k] (a permutation of
  // the vertices), the edges follow in order of their smaller new end vertex, then larger, the
  // faces in order of their smallest new corner (ties: old order); each edge keeps its
  // orientation (halfedge 2e's origin), each face its corner order and start halfedge, each vertex
  // its outgoing halfedge, and the vertex properties move with their vertices. The mesh is the
  // same; only the indices, and with them the order in which index loops visit the elements,
  // change. Precondition: no deleted element (right after garbage_collection()); throws
  // InvalidInput otherwise or if order is not a permutation of the vertices (naming the entry).
  void reorder(const std::vector<Index>& order);
  // Compact copy (deleted and isolated vertices dropped, vertex order kept).
  TriMesh to_trimesh() const;
  // Full consistency check. Returns an empty list when valid, else one line per problem found
  // (capped at 50 lines).
  std::vector<std::string> check_consistency() const;

 private:
  std::vector<Index> hnext_, hprev_, hvert_, hface_;
  std::vector<Index> vhalf_, fhalf_;
  std::vector<Vec3> pos_;
  std::vector<char> vdel_, edel_, fdel_;
  VertexProperties vprops_;
  Index n_deleted_v_ = 0, n_deleted_e_ = 0, n_deleted_f_ = 0;

  void link(Index h, Index n) { hnext_[h] = n; hprev_[n] = h; }
  Index new_edge(Index a, Index b);  // halfedge 2e: a->b; returns e
  Index new_face(Index h);
  void adjust_outgoing(Index v);     // make halfedge(v) a boundary one if any
  void remove_edge_helper(Index h);
  void remove_loop_helper(Index h);
  void delete_vertex(Index v) { vdel_[v] = 1; vhalf_[v] = -1; ++n_deleted_v_; }
  void delete_edge(Index e) { edel_[e] = 1; ++n_deleted_e_; }
  void delete_face(Index f) { fdel_[f] = 1; ++n_deleted_f_; }
};

// Small queries the remesher calls millions of times: defined here so that they inline into its
// loops (they were out-of-line calls from remesher.cpp; face_vertices alone was ~8 % of a 1M run).
inline int HalfedgeMesh::valence(Index v) const {
  Index h0 = vhalf_[v];
  if (h0 < 0) return 0;
  int c = 0;
  Index h = h0;
  do {
    ++c;
    h = rotate(h);
  } while (h != h0);
  return c;
}

inline bool HalfedgeMesh::valence_at_most(Index v, int k) const {
  const Index h0 = vhalf_[v];
  if (h0 < 0) return true;
  int c = 0;
  Index h = h0;
  do {
    if (++c > k) return false;
    h = rotate(h);
  } while (h != h0);
  return true;
}

inline Index HalfedgeMesh::find_halfedge(Index a, Index b) const {
  Index h0 = vhalf_[a];
  if (h0 < 0) return -1;
  Index h = h0;
  do {
    if (hvert_[h] == b) return h;
    h = rotate(h);
  } while (h != h0);
  return -1;
}

inline void HalfedgeMesh::face_vertices(Index f, Index out[3]) const {
  Index h = fhalf_[f];
  out[0] = hvert_[h];
  h = hnext_[h];
  out[1] = hvert_[h];
  h = hnext_[h];
  out[2] = hvert_[h];
}

}  // namespace rb
