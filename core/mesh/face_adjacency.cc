#include "core/mesh/face_adjacency.h"

#include <algorithm>
#include <array>
#include <limits>

namespace graspd {
namespace {

// Per-thread visit stamps for the breadth-first search, so that Neighbourhood allocates
// nothing after warm-up. A face is visited in the current call iff stamp[f] == epoch; the
// epoch grows with every call, so stamps left by earlier calls (of any adjacency) are stale.
struct VisitStamps {
  std::vector<uint32_t> stamp;
  uint32_t epoch = 0;
  std::vector<int32_t> frontier;
  std::vector<int32_t> next;

  uint32_t Begin(size_t num_faces) {
    if (stamp.size() < num_faces) stamp.resize(num_faces, 0);
    if (++epoch == 0) {  // wrapped: forget every stamp
      std::fill(stamp.begin(), stamp.end(), 0);
      epoch = 1;
    }
    return epoch;
  }
};

VisitStamps& ThreadStamps() {
  thread_local VisitStamps stamps;
  return stamps;
}

// Calls visit(g), in ascending order and once each, for every face g != self that shares a
// vertex with `tri`: a three-way merge of the corners' ascending, duplicate-free face lists.
template <class Visit>
void ForEachFaceSharingAVertex(const std::array<int32_t, 3>& tri, int32_t self,
                               const HugePageVector<int64_t>& vertex_offsets,
                               const HugePageVector<int32_t>& vertex_faces, Visit visit) {
  const int32_t* next[3];
  const int32_t* end[3];
  for (int k = 0; k < 3; ++k) {
    const int32_t v = tri[k];
    next[k] = end[k] = vertex_faces.data();
    if (v < 0) continue;
    next[k] += vertex_offsets[v];
    end[k] += vertex_offsets[v + 1];
  }
  constexpr int32_t kExhausted = std::numeric_limits<int32_t>::max();
  while (true) {
    const int32_t a = next[0] != end[0] ? *next[0] : kExhausted;
    const int32_t b = next[1] != end[1] ? *next[1] : kExhausted;
    const int32_t c = next[2] != end[2] ? *next[2] : kExhausted;
    const int32_t smallest = std::min({a, b, c});
    if (smallest == kExhausted) return;
    if (smallest != self) visit(smallest);
    next[0] += a == smallest;
    next[1] += b == smallest;
    next[2] += c == smallest;
  }
}

}  // namespace

FaceAdjacency::FaceAdjacency(const TriangleMesh& mesh) {
  const size_t num_faces = mesh.faces.size();
  int32_t max_vertex = -1;
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) max_vertex = std::max(max_vertex, v);
  }
  const size_t num_vertices = static_cast<size_t>(max_vertex + 1);

  // Vertex -> incident faces, compressed (faces ascending within each vertex).
  HugePageVector<int64_t> vertex_offsets(num_vertices + 1, 0);
  // A face that repeats a vertex is listed once for it (counted once here, filled once below).
  for (const auto& tri : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t v = tri[k];
      if (v < 0 || (k >= 1 && tri[0] == v) || (k == 2 && tri[1] == v)) continue;
      ++vertex_offsets[v + 1];
    }
  }
  for (size_t v = 0; v < num_vertices; ++v) vertex_offsets[v + 1] += vertex_offsets[v];
  HugePageVector<int32_t> vertex_faces(static_cast<size_t>(vertex_offsets[num_vertices]));
  {
    HugePageVector<int64_t> fill(vertex_offsets.begin(), vertex_offsets.end() - 1);
    for (size_t f = 0; f < num_faces; ++f) {
      const auto& tri = mesh.faces[f];
      for (int k = 0; k < 3; ++k) {
        const int32_t v = tri[k];
        if (v < 0 || (k >= 1 && tri[0] == v) || (k == 2 && tri[1] == v)) continue;
        vertex_faces[fill[v]++] = static_cast<int32_t>(f);
      }
    }
  }

  // Face -> faces sharing a vertex: the union of its vertices' lists, without itself. The
  // lists are ascending, so a merge yields each row sorted; counting first sizes the rows
  // exactly (no growth copies, no shrink copy, capacity == size).
  offsets_.resize(num_faces + 1);
  offsets_[0] = 0;
  for (size_t f = 0; f < num_faces; ++f) {
    int64_t count = 0;
    ForEachFaceSharingAVertex(mesh.faces[f], static_cast<int32_t>(f), vertex_offsets, vertex_faces,
                              [&count](int32_t) { ++count; });
    offsets_[f + 1] = offsets_[f] + count;
  }
  neighbours_.resize(static_cast<size_t>(offsets_[num_faces]));
  int32_t* out = neighbours_.data();
  for (size_t f = 0; f < num_faces; ++f) {
    ForEachFaceSharingAVertex(mesh.faces[f], static_cast<int32_t>(f), vertex_offsets, vertex_faces,
                              [&out](int32_t g) { *out++ = g; });
  }
}

void FaceAdjacency::NeighbourhoodInto(int face, int eta, const std::vector<bool>& usable,
                                      std::vector<int32_t>* out) const {
  out->clear();
  const bool face_usable = usable[face];
  if (eta <= 0) {
    if (face_usable) out->push_back(face);
    return;
  }
  if (eta == 1) {
    // The row is sorted: merge `face` into it.
    const absl::Span<const int32_t> row = neighbours(face);
    out->reserve(row.size() + 1);
    bool placed = !face_usable;
    for (int32_t g : row) {
      if (!placed && g > face) {
        out->push_back(face);
        placed = true;
      }
      if (usable[g]) out->push_back(g);
    }
    if (!placed) out->push_back(face);
    return;
  }

  VisitStamps& vs = ThreadStamps();
  const uint32_t epoch = vs.Begin(static_cast<size_t>(num_faces()));
  uint32_t* stamp = vs.stamp.data();
  std::vector<int32_t>& frontier = vs.frontier;
  std::vector<int32_t>& next = vs.next;
  frontier.clear();
  frontier.push_back(face);
  stamp[face] = epoch;
  if (face_usable) out->push_back(face);
  for (int step = 0; step < eta && !frontier.empty(); ++step) {
    next.clear();
    for (int32_t f : frontier) {
      const int32_t* it = neighbours_.data() + offsets_[f];
      const int32_t* end = neighbours_.data() + offsets_[f + 1];
      for (; it != end; ++it) {
        const int32_t g = *it;
        if (stamp[g] == epoch) continue;
        stamp[g] = epoch;
        next.push_back(g);
        if (usable[g]) out->push_back(g);
      }
    }
    frontier.swap(next);
  }
  std::sort(out->begin(), out->end());
}

std::vector<int32_t> FaceAdjacency::Neighbourhood(int face, int eta,
                                                  const std::vector<bool>& usable) const {
  std::vector<int32_t> out;
  NeighbourhoodInto(face, eta, usable, &out);
  return out;
}

size_t FaceAdjacency::ByteSize() const {
  return sizeof(*this) + offsets_.capacity() * sizeof(int64_t) +
         neighbours_.capacity() * sizeof(int32_t);
}

}  // namespace graspd
