// Halfedge mesh: construction with manifold checks, PMP-style collapse / flip / split, compaction.
#include "halfedge.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>

namespace rb {

namespace {
std::string edge_str(Index a, Index b) {
  if (a > b) std::swap(a, b);
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}
}  // namespace

void check_manifold(const TriMesh& mesh) { HalfedgeMesh check(mesh); }

HalfedgeMesh::HalfedgeMesh(const TriMesh& mesh) {
  const Index nv = mesh.nv(), nf = mesh.nf();
  for (Index f = 0; f < nf; ++f) {
    const auto& t = mesh.F[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= nv)
        throw InvalidInput("face " + std::to_string(f) + " has vertex index " + std::to_string(t[k]) +
                           " outside [0, " + std::to_string(nv) + ")");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidInput("face " + std::to_string(f) + " has a repeated vertex index (" +
                         std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " +
                         std::to_string(t[2]) + ")");
  }
  pos_ = mesh.V;
  vhalf_.assign(nv, -1);
  vdel_.assign(nv, 0);
  fhalf_.assign(nf, -1);
  fdel_.assign(nf, 0);

  // Group the 3*nf face halfedges by undirected edge, ordered by (min vertex, max vertex, face
  // halfedge id): a counting sort on the min vertex, then a sort inside each bucket on (max
  // vertex, id), below. O(n log n) at worst (a fan centre's bucket), and the order does not
  // depend on anything but the input.
  // Face halfedge fh = 3 f + k runs from corner k of face f to corner k + 1 (mod 3). The bulk
  // loops walk faces and corners directly (the divisions of src / dst were ~40 % of this
  // constructor's instructions); src / dst serve the per-edge steps.
  auto src = [&](Index fh) { return mesh.F[fh / 3][fh % 3]; };
  auto dst = [&](Index fh) { return mesh.F[fh / 3][(fh % 3 + 1) % 3]; };
  struct Key {
    Index other;  // the larger end vertex
    Index fh;
  };
  const size_t nfh = 3 * static_cast<size_t>(nf);
  std::vector<Index> start(static_cast<size_t>(nv) + 1, 0);
  for (Index f = 0; f < nf; ++f) {
    const auto& t = mesh.F[f];
    for (int k = 0; k < 3; ++k) ++start[std::min(t[k], t[k == 2 ? 0 : k + 1]) + 1];
  }
  for (Index v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<Key> keys(nfh);
  {
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (Index f = 0; f < nf; ++f) {
      const auto& t = mesh.F[f];
      for (int k = 0; k < 3; ++k) {
        const Index a = t[k], b = t[k == 2 ? 0 : k + 1];
        keys[fill[std::min(a, b)]++] = {std::max(a, b), 3 * f + k};
      }
    }
  }
  // Each bucket sorted by (larger vertex, face halfedge), a total order, so any sort gives the
  // same keys: insertion sort for the usual few entries, std::sort for a CAD fan centre's
  // thousands (insertion sort was quadratic there: most of cad_box(10000)'s mesh build).
  const auto before = [](const Key& x, const Key& y) {
    return x.other < y.other || (x.other == y.other && x.fh < y.fh);
  };
  for (Index v = 0; v < nv; ++v) {
    if (start[v + 1] - start[v] > 64) {
      std::sort(keys.begin() + start[v], keys.begin() + start[v + 1], before);
      continue;
    }
    for (Index i = start[v] + 1; i < start[v + 1]; ++i) {
      Key k = keys[i];
      Index j = i;
      while (j > start[v] && before(k, keys[j - 1])) {
        keys[j] = keys[j - 1];
        --j;
      }
      keys[j] = k;
    }
  }
  // The halfedges of one undirected edge are consecutive keys of one bucket (every key of
  // bucket v has min vertex v) with the same larger vertex.
  std::vector<Index> fh2h(keys.size());
  hvert_.reserve(nfh + nfh / 8 + 64);
  hface_.reserve(nfh + nfh / 8 + 64);
  for (Index v = 0; v < nv; ++v) {
    const size_t end = static_cast<size_t>(start[v + 1]);
    size_t i = static_cast<size_t>(start[v]);
    while (i < end) {
      size_t j = i + 1;
      while (j < end && keys[j].other == keys[i].other) ++j;
      const Index f0 = keys[i].fh;
      const Index a0 = src(f0), b0 = dst(f0);
      if (j - i > 2)
        throw TopologyError("non-manifold edge " + edge_str(a0, b0) + " shared by " +
                            std::to_string(j - i) + " faces");
      Index e = static_cast<Index>(hvert_.size() / 2);
      hvert_.push_back(b0);
      hvert_.push_back(a0);
      hface_.push_back(f0 / 3);
      fh2h[f0] = 2 * e;
      if (j - i == 2) {
        const Index f1 = keys[i + 1].fh;
        if (src(f1) != b0)
          throw TopologyError("inconsistent orientation at edge " + edge_str(a0, b0) + " (faces " +
                              std::to_string(f0 / 3) + " and " + std::to_string(f1 / 3) + ")");
        hface_.push_back(f1 / 3);
        fh2h[f1] = 2 * e + 1;
      } else {
        hface_.push_back(-1);
      }
      i = j;
    }
  }
  const Index nh = static_cast<Index>(hvert_.size());
  hnext_.assign(nh, -1);
  hprev_.assign(nh, -1);
  edel_.assign(nh / 2, 0);
  for (Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) link(fh2h[3 * f + k], fh2h[3 * f + (k + 1) % 3]);
    fhalf_[f] = fh2h[3 * f + 2];  // the halfedge ending at corner 0, so face_vertices keeps (a, b, c)
  }
  for (Index h = 0; h < nh; ++h)
    if (hface_[h] >= 0 && vhalf_[from_vertex(h)] < 0) vhalf_[from_vertex(h)] = h;

  // Boundary loops: a manifold vertex has at most one outgoing boundary halfedge.
  std::vector<Index> bnd_out(nv, -1), bnd_count(nv, 0);
  for (Index h = 1; h < nh; h += 2)
    if (hface_[h] < 0) {
      Index v = from_vertex(h);
      bnd_out[v] = h;
      ++bnd_count[v];
    }
  for (Index v = 0; v < nv; ++v)
    if (bnd_count[v] > 1)
      throw TopologyError("non-manifold vertex " + std::to_string(v) + " (" +
                          std::to_string(bnd_count[v]) + " fans)");
  for (Index h = 1; h < nh; h += 2)
    if (hface_[h] < 0) link(h, bnd_out[to_vertex(h)]);
  for (Index v = 0; v < nv; ++v)
    if (bnd_out[v] >= 0) vhalf_[v] = bnd_out[v];

  // Closed fans: rotating around v must reach every outgoing halfedge of v.
  std::vector<Index> out_count(nv, 0);
  for (Index h = 0; h < nh; ++h) ++out_count[from_vertex(h)];
  for (Index v = 0; v < nv; ++v) {
    if (vhalf_[v] < 0) continue;
    Index h = vhalf_[v], c = 0;
    do {
      ++c;
      h = rotate(h);
    } while (h != vhalf_[v] && c <= out_count[v]);
    if (c == out_count[v]) continue;
    // Rare path: count the fans for the message.
    std::vector<Index> outs;
    for (Index g = 0; g < nh; ++g)
      if (from_vertex(g) == v) outs.push_back(g);
    std::vector<char> seen(outs.size(), 0);
    int fans = 0;
    for (size_t s = 0; s < outs.size(); ++s) {
      if (seen[s]) continue;
      ++fans;
      Index g = outs[s];
      do {
        auto it = std::lower_bound(outs.begin(), outs.end(), g);
        seen[it - outs.begin()] = 1;
        g = rotate(g);
      } while (g != outs[s]);
    }
    throw TopologyError("non-manifold vertex " + std::to_string(v) + " (" + std::to_string(fans) +
                        " fans)");
  }
}

Vec3 HalfedgeMesh::face_normal(Index f) const {
  Index v[3];
  face_vertices(f, v);
  return normalized(triangle_cross(pos_[v[0]], pos_[v[1]], pos_[v[2]]));
}

Index HalfedgeMesh::new_edge(Index a, Index b) {
  Index e = edges_capacity();
  hnext_.push_back(-1); hnext_.push_back(-1);
  hprev_.push_back(-1); hprev_.push_back(-1);
  hvert_.push_back(b); hvert_.push_back(a);
  hface_.push_back(-1); hface_.push_back(-1);
  edel_.push_back(0);
  return e;
}

Index HalfedgeMesh::new_face(Index h) {
  fhalf_.push_back(h);
  fdel_.push_back(0);
  return faces_capacity() - 1;
}

void HalfedgeMesh::adjust_outgoing(Index v) {
  Index h0 = vhalf_[v];
  if (h0 < 0) return;
  Index h = h0;
  do {
    if (hface_[h] < 0) {
      vhalf_[v] = h;
      return;
    }
    h = rotate(h);
  } while (h != h0);
}

// ---------------------------------------------------------------- collapse

bool HalfedgeMesh::is_collapse_ok(Index h) const {
  const Index o = h ^ 1;
  const Index v0 = hvert_[o], v1 = hvert_[h];  // v0 removed, v1 kept
  Index vl = -1, vr = -1;
  if (hface_[h] >= 0) {
    Index h1 = hnext_[h], h2 = hnext_[h1];
    vl = hvert_[h1];
    // Both other edges of this face on the boundary: the collapse would leave a dangling pinch.
    if (hface_[h1 ^ 1] < 0 && hface_[h2 ^ 1] < 0) return false;
  }
  if (hface_[o] >= 0) {
    Index o1 = hnext_[o], o2 = hnext_[o1];
    vr = hvert_[o1];
    if (hface_[o1 ^ 1] < 0 && hface_[o2 ^ 1] < 0) return false;
  }
  // A boundary loop of three edges would close up into a double edge: keep every hole open.
  for (Index b : {h, o})
    if (hface_[b] < 0 && hnext_[hnext_[hnext_[b]]] == b) return false;
  if (vl == vr) return false;  // both -1 (isolated edge) or a degenerate two-face configuration
  // An interior edge joining two boundary vertices would pinch the surface there.
  if (is_boundary_vertex(v0) && is_boundary_vertex(v1) && hface_[h] >= 0 && hface_[o] >= 0)
    return false;
  // Link condition: common neighbours of v0 and v1 are exactly vl and vr. v1's neighbours are
  // marked first (a generation stamp per vertex, so nothing is cleared): O(valence), where a
  // find_halfedge per neighbour of v0 was O(valence^2) and most of the collapse test's time.
  thread_local std::vector<uint32_t> mark;
  thread_local uint32_t generation = 0;
  if (mark.size() < vhalf_.size()) mark.resize(vhalf_.size(), 0);
  if (++generation == 0) {
    std::fill(mark.begin(), mark.end(), 0);
    generation = 1;
  }
  {
    Index g0 = vhalf_[v1], g = g0;
    do {
      mark[hvert_[g]] = generation;
      g = rotate(g);
    } while (g != g0);
  }
  Index g0 = vhalf_[v0], g = g0;
  do {
    Index w = hvert_[g];
    if (w != v1 && w != vl && w != vr && mark[w] == generation) return false;
    g = rotate(g);
  } while (g != g0);
  // An interior opposite vertex of valence 3 would end with valence 2: its two faces would coincide
  // (this also keeps every closed component at least a tetrahedron).
  for (Index w : {vl, vr})
    if (w >= 0 && !is_boundary_vertex(w) && valence_at_most(w, 3)) return false;
  return true;
}

void HalfedgeMesh::remove_edge_helper(Index h) {
  const Index hn = hnext_[h], hp = hprev_[h];
  const Index o = h ^ 1, on = hnext_[o], op = hprev_[o];
  const Index fh = hface_[h], fo = hface_[o];
  const Index vh = hvert_[h], vo = hvert_[o];
  // Every halfedge ending at vo now ends at vh.
  {
    Index g0 = vhalf_[vo], g = g0;
    do {
      hvert_[g ^ 1] = vh;
      g = rotate(g);
    } while (g != g0);
  }
  link(hp, hn);
  link(op, on);
  if (fh >= 0) fhalf_[fh] = hn;
  if (fo >= 0) fhalf_[fo] = on;
  if (vhalf_[vh] == o) vhalf_[vh] = hn;
  adjust_outgoing(vh);
  delete_vertex(vo);
  delete_edge(edge(h));
}

void HalfedgeMesh::remove_loop_helper(Index h) {
  const Index h0 = h, h1 = hnext_[h0];
  const Index o0 = h0 ^ 1, o1 = h1 ^ 1;
  const Index v0 = hvert_[h0], v1 = hvert_[h1];
  const Index fh = hface_[h0], fo = hface_[o0];
  // What adjust_outgoing would find, without walking the rings (an opposite vertex of a
  // collapse may be a fan centre with thousands of edges). v0 keeps h1 (to be in face fo) and
  // loses o0; v1 keeps o1 and loses h0. A manifold vertex has at most one outgoing boundary
  // halfedge, and halfedge(v) is it when there is one (the invariant adjust_outgoing keeps). So
  // if the old halfedge(v) is a boundary one and neither kept nor lost, it is still the only
  // one; else the only one can be the kept halfedge (h1 is one exactly when o0 was, fo < 0), or
  // there is none, and the walk from the kept halfedge would end where it started.
  const auto outgoing = [&](Index v, Index kept, Index lost) {
    const Index old = vhalf_[v];
    return old >= 0 && old != kept && old != lost && hface_[old] < 0 ? old : kept;
  };
  const Index out0 = outgoing(v0, h1, o0), out1 = outgoing(v1, o1, h0);
  link(h1, hnext_[o0]);
  link(hprev_[o0], h1);
  hface_[h1] = fo;
  vhalf_[v0] = out0;
  vhalf_[v1] = out1;
  if (fo >= 0 && fhalf_[fo] == o0) fhalf_[fo] = h1;
  if (fh >= 0) delete_face(fh);
  delete_edge(edge(h0));
}

void HalfedgeMesh::collapse(Index h, const Vec3& new_pos) {
  const Index h1 = hprev_[h];
  const Index o1 = hnext_[h ^ 1];
  const Index v1 = hvert_[h];
  remove_edge_helper(h);
  if (hnext_[hnext_[h1]] == h1) remove_loop_helper(h1);
  if (hnext_[hnext_[o1]] == o1) remove_loop_helper(o1);
  pos_[v1] = new_pos;
}

// ---------------------------------------------------------------- flip

bool HalfedgeMesh::is_flip_ok(Index e) const {
  if (is_boundary_edge(e)) return false;
  const Index h0 = 2 * e, h1 = 2 * e + 1;
  const Index v0 = hvert_[h0], v1 = hvert_[h1];
  const Index v2 = hvert_[hnext_[h0]], v3 = hvert_[hnext_[h1]];
  if (v2 == v3) return false;
  if (find_halfedge(v2, v3) >= 0) return false;
  if (valence_at_most(v0, 3) || valence_at_most(v1, 3)) return false;
  return true;
}

void HalfedgeMesh::flip(Index e) {
  const Index a0 = 2 * e, b0 = 2 * e + 1;
  const Index a1 = hnext_[a0], a2 = hnext_[a1];
  const Index b1 = hnext_[b0], b2 = hnext_[b1];
  const Index va0 = hvert_[a0], va1 = hvert_[a1];
  const Index vb0 = hvert_[b0], vb1 = hvert_[b1];
  const Index fa = hface_[a0], fb = hface_[b0];
  hvert_[a0] = va1;
  hvert_[b0] = vb1;
  link(a0, a2); link(a2, b1); link(b1, a0);
  link(b0, b2); link(b2, a1); link(a1, b0);
  hface_[a1] = fb;
  hface_[b1] = fa;
  fhalf_[fa] = a0;
  fhalf_[fb] = b0;
  if (vhalf_[va0] == b0) vhalf_[va0] = a1;
  if (vhalf_[vb0] == a0) vhalf_[vb0] = b1;
}

// ---------------------------------------------------------------- split

Index HalfedgeMesh::split(Index e, const Vec3& p) {
  const Index h = 2 * e, o = 2 * e + 1;
  const Index b = hvert_[h];
  const Index m = vertices_capacity();
  pos_.push_back(p);
  vhalf_.push_back(-1);
  vdel_.push_back(0);
  vprops_.grow();
  // h: a->m, n: m->b, nb = n^1: b->m, o: m->a.
  const Index hn_old = hnext_[h], hp_old = hprev_[h];
  const Index on_old = hnext_[o], op_old = hprev_[o];
  const Index n = 2 * new_edge(m, b), nb = n ^ 1;
  hvert_[h] = m;
  if (hface_[h] >= 0) {
    // face (a, b, c): h1 = b->c, h2 = c->a  ->  (a, m, c) + (m, b, c)
    const Index f = hface_[h], h1 = hn_old, h2 = hp_old;
    const Index c = hvert_[h1];
    const Index s = 2 * new_edge(m, c);  // s: m->c, s^1: c->m
    const Index f2 = new_face(n);
    link(h, s); link(s, h2); link(h2, h);
    hface_[s] = f;
    fhalf_[f] = h;
    link(n, h1); link(h1, s ^ 1); link(s ^ 1, n);
    hface_[n] = f2; hface_[h1] = f2; hface_[s ^ 1] = f2;
  } else {
    link(h, n);
    link(n, hn_old);
    hface_[n] = -1;
  }
  if (hface_[o] >= 0) {
    // face (b, a, d): o1 = a->d, o2 = d->b  ->  (m, a, d) + (b, m, d)
    const Index g = hface_[o], o1 = on_old, o2 = op_old;
    const Index d = hvert_[o1];
    const Index t = 2 * new_edge(m, d);  // t: m->d, t^1: d->m
    const Index g2 = new_face(nb);
    link(o, o1); link(o1, t ^ 1); link(t ^ 1, o);
    hface_[t ^ 1] = g;
    fhalf_[g] = o;
    link(nb, t); link(t, o2); link(o2, nb);
    hface_[nb] = g2; hface_[t] = g2; hface_[o2] = g2;
  } else {
    link(op_old, nb);
    link(nb, o);
    hface_[nb] = -1;
  }
  if (vhalf_[b] == o) vhalf_[b] = nb;
  vhalf_[m] = hface_[h] < 0 ? n : o;  // boundary outgoing if any (n or o), else any
  return m;
}

// ---------------------------------------------------------------- compaction, export, checks

std::vector<Index> HalfedgeMesh::garbage_collection() {
  const Index nv = vertices_capacity(), ne = edges_capacity(), nf = faces_capacity();
  std::vector<Index> vmap(nv, -1), emap(ne, -1), fmap(nf, -1);
  Index cv = 0, ce = 0, cf = 0;
  for (Index v = 0; v < nv; ++v)
    if (!vdel_[v]) vmap[v] = cv++;
  for (Index e = 0; e < ne; ++e)
    if (!edel_[e]) emap[e] = ce++;
  for (Index f = 0; f < nf; ++f)
    if (!fdel_[f]) fmap[f] = cf++;
  auto hmap = [&](Index h) { return h < 0 ? -1 : 2 * emap[h >> 1] + (h & 1); };
  // In place, in increasing order: every kept element moves to an index no larger than its own,
  // so it is read before its slot can be overwritten. The same arrays as building compacted
  // copies, without holding a second mesh (at 1M input vertices the copies were ~100 MB on top
  // of the mesh at the first collapse pass). The arrays keep their capacity: shrink_to_fit
  // reallocated and copied each of them here, and the next split's push_back copied them again
  // to grow (13 collections per 200k -> 20k run; without it -1 % of the run's instructions, and
  // the 1M -> 100k run's peak RSS 698 -> 686 MB, no array being copied at the peak).
  auto shrink = [](auto& a, Index n) { a.resize(n); };
  for (Index e = 0; e < ne; ++e) {
    if (edel_[e]) continue;
    for (int k = 0; k < 2; ++k) {
      const Index oh = 2 * e + k, nh = 2 * emap[e] + k;
      const Index next = hmap(hnext_[oh]), vert = vmap[hvert_[oh]];
      const Index face = hface_[oh] < 0 ? -1 : fmap[hface_[oh]];
      hnext_[nh] = next;
      hvert_[nh] = vert;
      hface_[nh] = face;
    }
  }
  shrink(hnext_, 2 * ce);
  shrink(hvert_, 2 * ce);
  shrink(hface_, 2 * ce);
  for (Index v = 0; v < nv; ++v)
    if (vmap[v] >= 0) {
      vhalf_[vmap[v]] = hmap(vhalf_[v]);
      pos_[vmap[v]] = pos_[v];
    }
  shrink(vhalf_, cv);
  shrink(pos_, cv);
  for (Index f = 0; f < nf; ++f)
    if (fmap[f] >= 0) fhalf_[fmap[f]] = hmap(fhalf_[f]);
  shrink(fhalf_, cf);
  hprev_.assign(hnext_.size(), -1);
  for (Index h = 0; h < static_cast<Index>(hnext_.size()); ++h) hprev_[hnext_[h]] = h;
  vprops_.compact(vmap, cv);  // the mesh-owned vertex properties, in the same order
  vdel_.assign(cv, 0);
  edel_.assign(ce, 0);
  fdel_.assign(cf, 0);
  n_deleted_v_ = n_deleted_e_ = n_deleted_f_ = 0;
  return vmap;
}

void HalfedgeMesh::reorder(const std::vector<Index>& order) {
  const Index nv = vertices_capacity(), ne = edges_capacity(), nf = faces_capacity();
  if (n_deleted_v_ || n_deleted_e_ || n_deleted_f_)
    throw InvalidInput("reorder needs a mesh without deleted elements (call garbage_collection first)");
  if (static_cast<Index>(order.size()) != nv)
    throw InvalidInput("order has " + std::to_string(order.size()) + " entries for " + std::to_string(nv) +
                       " vertices");
  std::vector<Index> vmap(nv, -1);
  for (Index k = 0; k < nv; ++k) {
    const Index v = order[k];
    if (v < 0 || v >= nv)
      throw InvalidInput("order[" + std::to_string(k) + "] = " + std::to_string(v) + " is not a vertex");
    if (vmap[v] >= 0) throw InvalidInput("vertex " + std::to_string(v) + " appears twice in order");
    vmap[v] = k;
  }
  // Counting sorts (stable, so ties keep the old order): edges by larger then smaller new end,
  // faces by smallest new corner.
  auto counting_order = [&](Index n, auto key) {
    std::vector<Index> start(static_cast<size_t>(nv) + 1, 0), out(n);
    for (Index i = 0; i < n; ++i) ++start[key(i) + 1];
    for (Index v = 0; v < nv; ++v) start[v + 1] += start[v];
    for (Index i = 0; i < n; ++i) out[start[key(i)]++] = i;
    return out;
  };
  auto lo_end = [&](Index e) { return std::min(vmap[hvert_[2 * e]], vmap[hvert_[2 * e + 1]]); };
  auto hi_end = [&](Index e) { return std::max(vmap[hvert_[2 * e]], vmap[hvert_[2 * e + 1]]); };
  const std::vector<Index> by_hi = counting_order(ne, hi_end);
  std::vector<Index> eorder = counting_order(ne, [&](Index i) { return lo_end(by_hi[i]); });
  for (Index& e : eorder) e = by_hi[e];
  const std::vector<Index> forder = counting_order(nf, [&](Index f) {
    Index t[3];
    face_vertices(f, t);
    return std::min(vmap[t[0]], std::min(vmap[t[1]], vmap[t[2]]));
  });
  std::vector<Index> emap(ne), fmap(nf);
  for (Index k = 0; k < ne; ++k) emap[eorder[k]] = k;
  for (Index k = 0; k < nf; ++k) fmap[forder[k]] = k;
  auto hmap = [&](Index h) { return h < 0 ? -1 : 2 * emap[h >> 1] + (h & 1); };
  std::vector<Index> next(hnext_.size()), vert(hvert_.size()), face(hface_.size());
  for (Index e = 0; e < ne; ++e)
    for (int k = 0; k < 2; ++k) {
      const Index oh = 2 * e + k, nh = hmap(oh);
      next[nh] = hmap(hnext_[oh]);
      vert[nh] = vmap[hvert_[oh]];
      face[nh] = hface_[oh] < 0 ? -1 : fmap[hface_[oh]];
    }
  hnext_.swap(next);
  hvert_.swap(vert);
  hface_.swap(face);
  for (Index h = 0; h < static_cast<Index>(hnext_.size()); ++h) hprev_[hnext_[h]] = h;
  std::vector<Index> vhalf(nv);
  std::vector<Vec3> pos(nv);
  for (Index k = 0; k < nv; ++k) {
    vhalf[k] = hmap(vhalf_[order[k]]);
    pos[k] = pos_[order[k]];
  }
  vhalf_.swap(vhalf);
  pos_.swap(pos);
  std::vector<Index> fhalf(nf);
  for (Index k = 0; k < nf; ++k) fhalf[k] = hmap(fhalf_[forder[k]]);
  fhalf_.swap(fhalf);
  vprops_.permute(order);
}

TriMesh HalfedgeMesh::to_trimesh() const {
  TriMesh out;
  std::vector<Index> vmap(vertices_capacity(), -1);
  for (Index v = 0; v < vertices_capacity(); ++v)
    if (!vdel_[v] && vhalf_[v] >= 0) {
      vmap[v] = out.nv();
      out.V.push_back(pos_[v]);
    }
  out.F.reserve(n_faces());
  for (Index f = 0; f < faces_capacity(); ++f) {
    if (fdel_[f]) continue;
    Index t[3];
    face_vertices(f, t);
    out.F.push_back({vmap[t[0]], vmap[t[1]], vmap[t[2]]});
  }
  return out;
}

std::vector<std::string> HalfedgeMesh::check_consistency() const {
  std::vector<std::string> problems;
  auto add = [&](const std::string& s) {
    if (problems.size() < 50) problems.push_back(s);
  };
  const Index nh = 2 * edges_capacity(), nv = vertices_capacity(), nf = faces_capacity();
  std::vector<Index> out_count(nv, 0);
  for (Index h = 0; h < nh; ++h) {
    if (edel_[h >> 1]) continue;
    const std::string H = "halfedge " + std::to_string(h);
    Index n = hnext_[h];
    if (n < 0 || n >= nh || edel_[n >> 1]) { add(H + ": next invalid or deleted"); continue; }
    if (hprev_[n] != h) add(H + ": prev(next(h)) != h");
    if (hface_[n] != hface_[h]) add(H + ": next has a different face");
    if (from_vertex(n) != hvert_[h]) add(H + ": next does not start at its target");
    Index v = hvert_[h];
    if (v < 0 || v >= nv || vdel_[v]) { add(H + ": target vertex invalid or deleted"); continue; }
    if (hvert_[h ^ 1] == v) add(H + ": loop edge (both ends at vertex " + std::to_string(v) + ")");
    Index f = hface_[h];
    if (f >= 0) {
      if (f >= nf || fdel_[f]) add(H + ": face invalid or deleted");
      else if (hnext_[hnext_[hnext_[h]]] != h) add(H + ": face " + std::to_string(f) + " is not a triangle");
    }
    ++out_count[from_vertex(h)];
  }
  for (Index f = 0; f < nf; ++f) {
    if (fdel_[f]) continue;
    Index h = fhalf_[f];
    if (h < 0 || h >= nh || edel_[h >> 1] || hface_[h] != f)
      add("face " + std::to_string(f) + ": halfedge does not belong to it");
  }
  std::vector<Index> mark(nv, -1);
  for (Index v = 0; v < nv; ++v) {
    if (vdel_[v]) continue;
    const std::string S = "vertex " + std::to_string(v);
    Index h0 = vhalf_[v];
    if (h0 < 0) {
      if (out_count[v] != 0) add(S + ": isolated but has halfedges");
      continue;
    }
    if (h0 >= nh || edel_[h0 >> 1] || from_vertex(h0) != v) { add(S + ": outgoing halfedge invalid"); continue; }
    Index h = h0, c = 0;
    bool boundary = false;
    do {
      if (hface_[h] < 0) boundary = true;
      Index w = hvert_[h];
      if (mark[w] == v) add(S + ": duplicate edge to vertex " + std::to_string(w));
      mark[w] = v;
      ++c;
      h = rotate(h);
    } while (h != h0 && c <= out_count[v]);
    if (c != out_count[v])
      add(S + ": non-manifold (fan reaches " + std::to_string(c) + " of " +
          std::to_string(out_count[v]) + " halfedges)");
    if (boundary && hface_[h0] >= 0) add(S + ": on the boundary but its halfedge is interior");
  }
  // Counts of deleted elements.
  Index dv = 0, de = 0, df = 0;
  for (char x : vdel_) dv += x;
  for (char x : edel_) de += x;
  for (char x : fdel_) df += x;
  if (dv != n_deleted_v_ || de != n_deleted_e_ || df != n_deleted_f_) add("deleted-element counters out of sync");
  return problems;
}

}  // namespace rb
