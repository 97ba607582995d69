// Cleaning and manifold check of a method's input, in one pass over the arrays (no halfedge
// structure, no copy of a mesh that needs no change).
//
// The reference is Python's remeshbench.mesh.cleaning.clean (drop_zero_area=True) followed by
// check_manifold (halfedge.cpp): the same merges, the same faces dropped in the same order, the
// same renumbering, and -- for a mesh that is rejected -- the same TopologyError message, which is
// produced by check_manifold itself on the rare failing path. docs/reliability.md, "Input
// cleaning", says what `merge` changes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "geometry.h"

namespace rb {

// What to do with vertices of bit-identical coordinates (value equality: -0.0 == 0.0).
enum class MergeMode {
  All,   // merge every group (the reference behaviour; may pinch a manifold mesh)
  Safe,  // merge every group, then keep apart the groups at which the merged mesh is
         // non-manifold or inconsistently oriented, until the mesh is valid (or nothing is left
         // to keep apart: then the merged mesh's error is raised, as with All)
  None,  // merge nothing
};
MergeMode merge_mode_from(const std::string& name);  // throws InvalidInput for an unknown name

// A validated mesh: finite coordinates, every index in [0, nv). Not owned.
struct MeshView {
  const double* V = nullptr;  // (nv, 3) row-major
  Index nv = 0;
  const Index* F = nullptr;   // (nf, 3) row-major
  Index nf = 0;
};

struct CleanResult {
  int64_t duplicate_vertices = 0;     // vertices merged into an earlier coincident one
  int64_t repeated_index_faces = 0;   // faces with a repeated corner (after merging)
  int64_t zero_area_faces = 0;        // 2 * area <= area_eps * longest edge^2
  int64_t duplicate_faces = 0;        // same three vertices as an earlier face, any order
  int64_t unreferenced_vertices = 0;  // used by no face (merged-away duplicates not counted)
  int64_t coincident_kept = 0;        // vertices left apart from a coincident one (Safe, None)
  bool changed = false;               // false: the input arrays are the result, V/F are empty
  std::vector<double> V;              // (nv', 3) when changed
  std::vector<Index> F;               // (nf', 3) when changed
  std::vector<int64_t> vertex_map;    // (nv,) output index of every input vertex (-1: dropped);
                                      // empty when unchanged (the identity)
  std::vector<Index> face_origin;     // (nf',) input index of every output face (when changed)
  std::string topology_error;         // not manifold: check_manifold's message on the result
};

// Merges coincident vertices (per `mode`), drops faces with a repeated corner, zero-area faces
// and duplicate faces (the first of equal ones kept), drops unreferenced vertices (the survivors
// keep their order), then checks that the result is edge- and vertex-manifold and consistently
// oriented.
//
// Preconditions: `in` validated (finite, indices in range). area_eps >= 0.
// A result that is not manifold carries check_manifold's message in topology_error, in the
// result's numbering (for Safe: the fully merged mesh's, so a mesh rejected by All is rejected
// with the same words); vertex_map and face_origin name the input's elements. A result with no
// face is returned as is (the caller says "all faces are degenerate"). threads (<= 0: all cores)
// runs the per-face and per-vertex stages in parallel; the result does not depend on it.
CleanResult clean_and_check(const MeshView& in, double area_eps, MergeMode mode, int threads = 0);

}  // namespace rb
