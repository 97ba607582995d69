// Cleaning and manifold check of a method's input (validate.h). A small private class runs the
// stages in the order of the Python reference (remeshbench.mesh.cleaning.clean): merge coincident
// vertices, drop faces with a repeated corner, zero-area faces, duplicate faces, unreferenced
// vertices; then the manifold check, without building a halfedge mesh. Hash tables instead of
// sorts: O(n) and no copy of the input when nothing changes.
#include "validate.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <memory>

#include "errors.h"
#include "halfedge.h"
#include "parallel.h"

namespace rb {

MergeMode merge_mode_from(const std::string& name) {
  if (name == "safe") return MergeMode::Safe;
  if (name == "all") return MergeMode::All;
  if (name == "none") return MergeMode::None;
  throw InvalidInput("merge must be 'safe', 'all' or 'none', got '" + name + "'");
}

namespace {

uint64_t mix(uint64_t h) {  // splitmix64's finaliser
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}
uint64_t bits_of(double d) {
  d += 0.0;  // -0.0 -> +0.0: coordinates are compared by value, as numpy's sort does
  uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}
size_t table_size(size_t n) {
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  return cap;
}

// A face corner seen from its vertex v: the face's halfedge v -> dst, its third vertex, the face.
struct Corner {
  Index dst, third, face;
};

// The corners of every vertex, grouped by vertex (a counting sort of the kept faces): all the
// checks below read one vertex's few corners at a time, so they stay in cache.
struct CornerLists {
  std::vector<Index> start;  // (nv + 1): the corners of v are corners[start[v] .. start[v + 1])
  std::vector<Corner> corners;

  CornerLists(const Index* F, Index nf, Index nv, const std::vector<Index>* rep,
              const std::vector<char>* keep) {
    auto corner = [&](Index f, int k) {
      Index x = F[3 * static_cast<size_t>(f) + k];
      return rep ? (*rep)[x] : x;
    };
    start.assign(static_cast<size_t>(nv) + 1, 0);
    for (Index f = 0; f < nf; ++f)
      if (!keep || (*keep)[f])
        for (int k = 0; k < 3; ++k) ++start[corner(f, k) + 1];
    for (Index v = 0; v < nv; ++v) start[v + 1] += start[v];
    corners.resize(start[nv]);
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (Index f = 0; f < nf; ++f) {
      if (keep && !(*keep)[f]) continue;
      const Index a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
      corners[fill[a]++] = {b, c, f};
      corners[fill[b]++] = {c, a, f};
      corners[fill[c]++] = {a, b, f};
    }
  }
};

// Is the fan of corners around one vertex v manifold? Faces (v, b_i, c_i) are oriented, so the
// edge v-b_i is shared by two faces exactly when some c_j == b_i. Problems: an out-edge v -> b
// twice (an edge of more than two faces or of two faces the same way round), more than one
// boundary (c_i that is no b_j), or the corners in more than one fan.
class FanCheck {
 public:
  bool ok(Index v, const std::vector<std::pair<Index, Index>>& bc, const std::function<void(Index)>& problem) {
    const size_t d = bc.size();
    bool good = true;
    for (size_t i = 1; i < d; ++i)
      if (bc[i].first == bc[i - 1].first) problem(v), problem(bc[i].first), good = false;
    if (!good) return false;
    parent_.resize(d);
    for (size_t i = 0; i < d; ++i) parent_[i] = static_cast<Index>(i);
    size_t open = 0, fans = d;
    for (size_t i = 0; i < d; ++i) {
      auto it = std::lower_bound(bc.begin(), bc.end(), std::make_pair(bc[i].second, Index(-1)));
      if (it == bc.end() || it->first != bc[i].second) {
        ++open;  // the edge v-c_i has only this face: a boundary edge leaving v
        continue;
      }
      Index x = find(static_cast<Index>(i)), y = find(static_cast<Index>(it - bc.begin()));
      if (x != y) parent_[x] = y, --fans;
    }
    if (open > 1 || fans != 1) problem(v);
    return open <= 1 && fans == 1;
  }

 private:
  Index find(Index x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  std::vector<Index> parent_;
};

// The common case of FanCheck::ok without its sort and union-find: true only when ok() would
// return true without reporting a problem -- every b distinct, every c distinct (then the corners
// form disjoint chains c_i == b_succ(i) and cycles), at most one boundary and a single chain or
// cycle through all corners. Anything else (including fans of more than kMax corners) returns
// false and the caller runs ok(), which decides and names the problems as it always did.
bool simple_fan(const std::vector<std::pair<Index, Index>>& bc) {
  constexpr int kMax = 32;
  const int d = static_cast<int>(bc.size());
  if (d > kMax) return false;
  Index b[kMax], c[kMax];
  for (int i = 0; i < d; ++i) b[i] = bc[i].first, c[i] = bc[i].second;
  // Branch-free scans (d is about 6): succ[i] = the j with b_j == c_i (-1: none); `repeated`
  // when two b or two c are equal.
  int succ[kMax];
  bool repeated = false;
  for (int i = 0; i < d; ++i) {
    int s = -1;
    for (int j = 0; j < d; ++j) {
      s = b[j] == c[i] ? j : s;
      repeated |= (j > i) & ((b[j] == b[i]) | (c[j] == c[i]));
    }
    succ[i] = s;
  }
  if (repeated) return false;
  bool has_pred[kMax] = {};
  int open = 0;
  for (int i = 0; i < d; ++i) {
    open += succ[i] < 0;
    if (succ[i] >= 0) has_pred[succ[i]] = true;
  }
  if (open > 1) return false;
  int start = 0;
  if (open == 1)
    while (has_pred[start]) ++start;  // the chain's first corner (exactly one has no predecessor)
  int seen = 1;
  for (int i = succ[start]; i >= 0 && i != start && seen <= d; i = succ[i]) ++seen;
  return seen == d;
}

class InputCleaner {
 public:
  InputCleaner(const MeshView& in, double area_eps, int threads)
      : in_(in), eps_(area_eps), threads_(threads) {}

  // The first vertex of equal coordinates for every vertex; `any` says whether one is not itself.
  // Equal coordinates hash alike, so the vertices are split by the top bits of their hash into
  // kParts lists (each in vertex order) and every list gets its own table, the lists in parallel:
  // each table is small enough to stay in cache (the one table of a 1M mesh was 8 MB of random
  // probes, ~65 ms), and within a list the first equal vertex is the lowest index, as in one table.
  std::vector<Index> coincident(bool& any) const {
    constexpr int kPartBits = 6, kParts = 1 << kPartBits;
    const Index n = in_.nv;
    std::vector<Index> rep(n);
    std::vector<uint64_t> hash(n);
    parallel_for(0, n, threads_, [&](int64_t i) {
      const double* p = in_.V + 3 * static_cast<size_t>(i);
      hash[i] = mix(bits_of(p[0]) ^ mix(bits_of(p[1]) ^ mix(bits_of(p[2]))));
    });
    std::vector<Index> start(kParts + 1, 0), order(n);
    for (Index i = 0; i < n; ++i) ++start[(hash[i] >> (64 - kPartBits)) + 1];
    for (int k = 0; k < kParts; ++k) start[k + 1] += start[k];
    {
      std::vector<Index> fill(start.begin(), start.end() - 1);
      for (Index i = 0; i < n; ++i) order[fill[hash[i] >> (64 - kPartBits)]++] = i;
    }
    std::vector<char> found(kParts, 0);
    parallel_for(0, kParts, threads_, [&](int64_t k) {
      const Index b = start[k], e = start[k + 1];
      const size_t mask = table_size(static_cast<size_t>(e - b)) - 1;
      std::vector<Index> slot(mask + 1, -1);
      for (Index s = b; s < e; ++s) {
        const Index i = order[s];
        const double* p = in_.V + 3 * static_cast<size_t>(i);
        size_t h = hash[i] & mask;
        rep[i] = i;
        while (slot[h] >= 0) {
          const double* q = in_.V + 3 * static_cast<size_t>(slot[h]);
          if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
            rep[i] = slot[h];
            found[k] = 1;
            break;
          }
          h = (h + 1) & mask;
        }
        if (rep[i] == i) slot[h] = i;
      }
    }, 1);  // a hash's top bits split the vertices evenly: equal chunks of lists balance
    any = std::find(found.begin(), found.end(), 1) != found.end();
    return rep;
  }

  // Faces renumbered through `rep` and cleaned, vertices renumbered; `manifold` receives the
  // verdict on the result and `problems` (if given) the output vertices at its problems.
  CleanResult apply(const std::vector<Index>& rep, bool& manifold, std::vector<Index>* problems) const {
    CleanResult r;
    const Index n = in_.nv, nf = in_.nf;
    for (Index i = 0; i < n; ++i) r.duplicate_vertices += rep[i] != i;
    // Per face in parallel (1: repeated corner, 2: zero area), counted after.
    std::vector<char> drop(nf, 0), keep(nf, 1);
    parallel_for(0, nf, threads_, [&](int64_t f) {
      const Index* t = in_.F + 3 * static_cast<size_t>(f);
      const Index a = rep[t[0]], b = rep[t[1]], c = rep[t[2]];
      drop[f] = (a == b || b == c || c == a) ? 1 : zero_area(a, b, c) ? 2 : 0;
    });
    for (Index f = 0; f < nf; ++f) {
      if (!drop[f]) continue;
      keep[f] = 0;
      ++(drop[f] == 1 ? r.repeated_index_faces : r.zero_area_faces);
    }
    std::vector<char>().swap(drop);
    CornerLists lists(in_.F, nf, n, r.duplicate_vertices ? &rep : nullptr, &keep);
    std::vector<Index> new_index(n, -1);
    Index next = 0;
    r.duplicate_faces = duplicates_and_fans(lists, keep, new_index, next, manifold, problems, threads_);
    r.unreferenced_vertices = n - next - r.duplicate_vertices;
    const Index kept = nf - static_cast<Index>(r.repeated_index_faces + r.zero_area_faces + r.duplicate_faces);
    r.changed = r.duplicate_vertices || kept != nf || next != n;
    if (problems)  // in the output's numbering, as check_manifold names them
      for (Index& v : *problems) v = new_index[v];
    if (r.changed) renumber(rep, keep, new_index, next, r);
    return r;
  }

  const Index* faces_of(const CleanResult& r) const { return r.changed ? r.F.data() : in_.F; }
  Index nf_of(const CleanResult& r) const { return r.changed ? static_cast<Index>(r.F.size() / 3) : in_.nf; }
  Index nv_of(const CleanResult& r) const {
    if (!r.changed) return in_.nv;
    return r.V.empty() ? in_.nv : static_cast<Index>(r.V.size() / 3);
  }

  // check_manifold's verdict on the result, as it always named the problem: its message in
  // r.topology_error (in the result's numbering; face_origin and vertex_map translate it back).
  CleanResult with_check_manifold(CleanResult r) const {
    try {
      check_manifold_of(r);
    } catch (const TopologyError& e) {
      r.topology_error = e.what();
    }
    return r;
  }

 private:
  void check_manifold_of(const CleanResult& r) const {
    TriMesh mesh;
    const Index nv = nv_of(r), nf = nf_of(r);
    const double* V = r.V.empty() ? in_.V : r.V.data();
    mesh.V.resize(nv);
    for (Index i = 0; i < nv; ++i) mesh.V[i] = Vec3(V[3 * i], V[3 * i + 1], V[3 * i + 2]);
    mesh.F.resize(nf);
    std::memcpy(mesh.F.data(), faces_of(r), sizeof(Index) * 3 * static_cast<size_t>(nf));
    check_manifold(mesh);
  }

  // The reference's arithmetic, operation for operation (identical bits at the threshold).
  bool zero_area(Index a, Index b, Index c) const {
    const double *p0 = in_.V + 3 * static_cast<size_t>(a), *p1 = in_.V + 3 * static_cast<size_t>(b),
                 *p2 = in_.V + 3 * static_cast<size_t>(c);
    const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const double w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    const double x[3] = {p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]};
    const double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    auto sq = [](const double* v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; };
    const double su = sq(u), sw = sq(w), sx = sq(x);
    double edge2 = su > sw ? su : sw;
    edge2 = edge2 > sx ? edge2 : sx;
    const double bound = eps_ * edge2;
    return sq(cr) <= bound * bound;
  }

  // Duplicates first: a face is decided at its smallest vertex v -- dropped when it repeats the
  // three vertices of an earlier (lower-index) kept face there -- and only there, so the vertices
  // are independent and run in parallel. Then every vertex's fan of kept faces (all decided now):
  // a vertex used by a kept face is numbered in increasing order, and its fan checked -- the
  // common simple fan in parallel, the others (which name problems, in vertex order) after, on
  // the calling thread. The same decisions and problems as one pass in vertex order, where each
  // fan read only faces decided at smaller or equal vertices. Returns the duplicate faces
  // dropped; `manifold` the verdict.
  static int64_t duplicates_and_fans(const CornerLists& lists, std::vector<char>& keep,
                                     std::vector<Index>& new_index, Index& next, bool& manifold,
                                     std::vector<Index>* problems, int threads) {
    const Index nv = static_cast<Index>(lists.start.size()) - 1;
    auto corners_of = [&](Index v) {
      return std::make_pair(lists.corners.data() + lists.start[v], lists.corners.data() + lists.start[v + 1]);
    };
    std::vector<Index> dropped_at(nv, 0);
    parallel_for(0, nv, threads, [&](int64_t v) {
      thread_local std::vector<std::array<Index, 3>> keys;  // (smaller, larger other vertex, face)
      keys.clear();
      const auto [begin, end] = corners_of(static_cast<Index>(v));
      for (const Corner* c = begin; c < end; ++c)
        if (c->dst > v && c->third > v) keys.push_back({std::min(c->dst, c->third), std::max(c->dst, c->third), c->face});
      if (keys.size() < 2) return;
      std::sort(keys.begin(), keys.end());
      for (size_t i = 1; i < keys.size(); ++i)
        if (keys[i][0] == keys[i - 1][0] && keys[i][1] == keys[i - 1][1]) keep[keys[i][2]] = 0, ++dropped_at[v];
    }, 4096);
    // fan[v]: 0 no kept face, 1 a simple fan, 2 to be checked by FanCheck
    std::vector<char> fan(nv, 0);
    // (b, c) of every kept face (v, b, c) around v
    auto kept_fan = [&](Index v, std::vector<std::pair<Index, Index>>& bc) {
      bc.clear();
      const auto [begin, end] = corners_of(v);
      for (const Corner* c = begin; c < end; ++c)
        if (keep[c->face]) bc.emplace_back(c->dst, c->third);
    };
    parallel_for(0, nv, threads, [&](int64_t v) {
      thread_local std::vector<std::pair<Index, Index>> bc;
      kept_fan(static_cast<Index>(v), bc);
      fan[v] = bc.empty() ? 0 : simple_fan(bc) ? 1 : 2;
    }, 4096);
    int64_t dropped = 0;
    manifold = true;
    auto problem = [&](Index v) {
      manifold = false;
      if (problems) problems->push_back(v);
    };
    std::function<void(Index)> note = problem;
    FanCheck check;
    std::vector<std::pair<Index, Index>> bc;
    for (Index v = 0; v < nv; ++v) {
      dropped += dropped_at[v];
      if (!fan[v]) continue;
      new_index[v] = next++;
      if (fan[v] == 1) continue;
      kept_fan(v, bc);
      std::sort(bc.begin(), bc.end());
      check.ok(v, bc, note);
    }
    return dropped;
  }

  void renumber(const std::vector<Index>& rep, const std::vector<char>& keep,
                const std::vector<Index>& new_index, Index next, CleanResult& r) const {
    const Index n = in_.nv;
    r.F.reserve(3 * static_cast<size_t>(in_.nf));
    for (Index f = 0; f < in_.nf; ++f)
      if (keep[f])
        for (int k = 0; k < 3; ++k) r.F.push_back(new_index[rep[in_.F[3 * static_cast<size_t>(f) + k]]]);
    if (next != n) {
      r.V.reserve(3 * static_cast<size_t>(next));
      for (Index i = 0; i < n; ++i)
        if (new_index[i] >= 0)
          r.V.insert(r.V.end(), in_.V + 3 * static_cast<size_t>(i), in_.V + 3 * static_cast<size_t>(i) + 3);
    }
    r.vertex_map.resize(n);
    for (Index i = 0; i < n; ++i) r.vertex_map[i] = new_index[rep[i]];
    r.face_origin.reserve(r.F.size() / 3);
    for (Index f = 0; f < in_.nf; ++f)
      if (keep[f]) r.face_origin.push_back(f);
  }

  const MeshView& in_;
  double eps_;
  int threads_;
};

// Safe mode: at the coincident groups where the merged mesh has a problem, merge less, round by
// round -- first only the members of a group that share a neighbour (they glue an edge: a seam
// stored twice), then none -- until the result is manifold (true, `out`) or nothing is left to
// keep apart (false).
class KeepApart {
 public:
  KeepApart(const InputCleaner& cleaner, const MeshView& in, const std::vector<Index>& rep_all)
      : cleaner_(cleaner), in_(in), rep_all_(rep_all), rep_(rep_all), stage_(rep_all.size(), 0) {}

  bool run(std::vector<Index> problems, const CleanResult& merged, CleanResult& out) {
    const Index n = in_.nv;
    const CleanResult* current = &merged;
    CleanResult next;
    for (int round = 0; round < 64; ++round) {
      // output index -> the input vertex it came from (its representative)
      std::vector<Index> origin(cleaner_.nv_of(*current), -1);
      for (Index i = 0; i < n; ++i) {
        const Index j = current->changed ? static_cast<Index>(current->vertex_map[i]) : i;
        if (j >= 0 && rep_[i] == i) origin[j] = i;
      }
      bool changed = false;
      for (Index j : problems)
        if (j >= 0 && origin[j] >= 0) changed |= merge_less(rep_all_[origin[j]]);
      if (!changed) return false;
      problems.clear();
      bool manifold = false;
      next = cleaner_.apply(rep_, manifold, &problems);
      current = &next;
      if (manifold) {
        for (Index i = 0; i < n; ++i) next.coincident_kept += rep_all_[i] != i && rep_[i] == i;
        out = std::move(next);
        return true;
      }
    }
    return false;
  }

 private:
  // One step less merging for the group of root r: stage 0 -> members joined only through a
  // shared neighbour, stage 1 -> every member apart. False when there is nothing left to undo.
  bool merge_less(Index r) {
    if (stage_[r] >= 2) return false;
    std::vector<Index> members;
    for (Index i = r; i < in_.nv; ++i)  // members come after their root
      if (rep_all_[i] == r) members.push_back(i);
    if (members.size() < 2) return false;
    if (stage_[r]++ == 1) {
      for (Index m : members) rep_[m] = m;
      return true;
    }
    if (!corners_) corners_.reset(new CornerLists(in_.F, in_.nf, in_.nv, nullptr, nullptr));
    std::vector<Index> parent(members.size());
    for (size_t k = 0; k < members.size(); ++k) parent[k] = static_cast<Index>(k);
    auto find = [&](Index x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<std::pair<Index, Index>> around;  // (neighbour's root, member slot)
    for (size_t k = 0; k < members.size(); ++k)
      for (Index c = corners_->start[members[k]]; c < corners_->start[members[k] + 1]; ++c) {
        around.emplace_back(rep_all_[corners_->corners[c].dst], static_cast<Index>(k));
        around.emplace_back(rep_all_[corners_->corners[c].third], static_cast<Index>(k));
      }
    std::sort(around.begin(), around.end());
    for (size_t a = 1; a < around.size(); ++a)
      if (around[a].first == around[a - 1].first) {
        const Index x = find(around[a].second), y = find(around[a - 1].second);
        if (x != y) parent[std::max(x, y)] = std::min(x, y);
      }
    bool split = false;
    for (size_t k = 0; k < members.size(); ++k) {
      const Index root = members[find(static_cast<Index>(k))];  // the smallest member of its part
      split |= rep_[members[k]] != root;
      rep_[members[k]] = root;
    }
    return split || merge_less(r);  // one part only: go straight to keeping every member apart
  }

  const InputCleaner& cleaner_;
  const MeshView& in_;
  const std::vector<Index>& rep_all_;
  std::vector<Index> rep_;
  std::vector<char> stage_;
  std::unique_ptr<CornerLists> corners_;
};

}  // namespace

CleanResult clean_and_check(const MeshView& in, double area_eps, MergeMode mode, int threads) {
  InputCleaner cleaner(in, area_eps, threads);
  bool any = false, manifold = false;
  std::vector<Index> rep = cleaner.coincident(any);
  if (any && mode == MergeMode::None) {
    int64_t coincident = 0;
    for (Index i = 0; i < in.nv; ++i) coincident += rep[i] != i, rep[i] = i;
    CleanResult r = cleaner.apply(rep, manifold, nullptr);
    r.coincident_kept = coincident;
    return manifold ? r : cleaner.with_check_manifold(std::move(r));
  }
  std::vector<Index> problems;
  CleanResult merged = cleaner.apply(rep, manifold, mode == MergeMode::Safe ? &problems : nullptr);
  if (manifold) return merged;
  CleanResult safe;
  if (any && mode == MergeMode::Safe && KeepApart(cleaner, in, rep).run(problems, merged, safe))
    return safe;
  return cleaner.with_check_manifold(std::move(merged));  // its message, as without Safe
}

}  // namespace rb
