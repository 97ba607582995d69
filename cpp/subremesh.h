// Sub-remeshing, paper Alg. 1: refine distorted (long, thin) triangles before anything else.
// Edges longer than `ratio` * E_ave get points inserted; each touched face is re-triangulated into
// strips of quads split by the diagonal that avoids obtuse angles; repeated until no edge exceeds
// ratio * E_ave (or max_passes). The surface is unchanged: new vertices lie on old edges/faces.
//
// Variant::Paper: n = floor(len / E_ave) inserted points (Alg. 1 line 7), E_ave = mean edge.
// Variant::AuthorsCode: E_ave = 0.75 * mean edge, edges cut into floor(len / E_ave) + 1 pieces.
//
// Per pass: (1) every face whose longest edge exceeds ratio * E_ave asks for points on its edges
// (longest: floor(len / E_ave); one long edge: the same number on the other two, split by length
// ratio; two or three long edges: the second longest gets as many as the longest, a third long
// edge its own floor(len / E_ave); near-flat faces pass points on, see fan_max_angle); an edge
// carries the maximum any adjacent face asks for, equally spaced. (2) every face with points on
// its sides is re-triangulated as a strip between its side with most points and the polyline of
// the other two sides (quads split by the diagonal with the smaller largest angle; fans where
// counts differ). (3) repeat while long edges remain. E_ave stays the input's value for all
// passes. Input vertices keep their indices; new ones are appended. See docs/subremesh.md.
//
// Preconditions: finite coordinates, indices in range, no face with a repeated vertex (InvalidInput
// otherwise); every edge in at most two faces (TopologyError naming the edge otherwise); a face
// that must be refined has non-zero area (InvalidInput naming it); E_ave not so small that an edge
// would get more than 1e7 points or the mesh more than 2e8 vertices (InvalidInput). Postconditions: manifold, same
// boundary loops, components and orientation; every new vertex lies on an input edge; no face of
// zero area is created; total area unchanged. If max_passes ends the loop first, the remaining
// long edges are counted in remaining_long_edges.
#pragma once
#include "csf_field.h"
#include "geometry.h"

namespace rb {

struct SubremeshResult {
  bool ran = true;  // false: only_if_longer found no edge that long (mesh empty, nothing else set)
  TriMesh mesh;
  double e_ave = 0;
  int64_t long_edges = 0;      // edges longer than ratio * E_ave in the input
  int64_t inserted_vertices = 0;
  int passes = 0;                   // passes that inserted points
  int64_t remaining_long_edges = 0; // edges still longer than ratio * E_ave (0 unless max_passes hit)
};

// True when some edge is longer than ratio * mean edge (the "auto" trigger).
bool has_long_edges(const TriMesh& mesh, double ratio = 2.0);
// e_ave > 0 overrides the variant's E_ave (tests, or a caller that wants a fixed reference length).
// fan_max_angle (degrees): a face whose side carries points that a fan from the opposite corner
// would turn into triangles with a larger angle passes the points on to its other two sides
// (180 = never: the paper's literal rule, which leaves needle fans in CAD fans of slivers).
// only_if_longer > 0: the "auto" trigger in the same walk over the edges: unless
// has_long_edges(mesh, only_if_longer), return at once with ran = false (no copy of the mesh).
// Throws InvalidInput if ratio <= 0 or not finite, max_passes < 0, e_ave or only_if_longer is not
// finite or < 0, or fan_max_angle is outside (60, 180].
SubremeshResult subremesh(const TriMesh& mesh, Variant variant, double ratio = 2.0, int max_passes = 8,
                          double e_ave = 0, double fan_max_angle = 160, double only_if_longer = 0);

}  // namespace rb
