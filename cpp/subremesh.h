// Sub-remeshing, paper Alg. 1: refine distorted (long, thin) triangles before anything else.
// Edges longer than `ratio` * E_ave get points inserted; each touched face is re-triangulated into
// strips of quads split by the diagonal that avoids obtuse angles; repeated until no edge exceeds
// ratio * E_ave (or max_passes). The surface is unchanged: new vertices lie on old edges/faces.
//
// Variant::Paper: n = floor(len / E_ave) inserted points (Alg. 1 line 7), E_ave = mean edge.
// Variant::AuthorsCode: E_ave = 0.75 * mean edge, edges cut into floor(len / E_ave) + 1 pieces.
//
// Preconditions: cleaned manifold mesh. Postconditions: manifold, same boundary loops, components
// and orientation; no face of zero area is created.
#pragma once
#include "csf_field.h"
#include "geometry.h"

namespace rb {

struct SubremeshResult {
  TriMesh mesh;
  double e_ave = 0;
  int64_t long_edges = 0;      // edges longer than ratio * E_ave in the input
  int64_t inserted_vertices = 0;
  int passes = 0;
};

// True when some edge is longer than ratio * mean edge (the "auto" trigger).
bool has_long_edges(const TriMesh& mesh, double ratio = 2.0);
SubremeshResult subremesh(const TriMesh& mesh, Variant variant, double ratio = 2.0, int max_passes = 8);

}  // namespace rb
