// MeshHierarchy::Serialize / Deserialize.
//
// Layout (version 2, little-endian, no padding):
//   char[8]  magic "GRSPHIER"
//   u32      version (2)
//   i32      options.coarsening_steps
//   i64      options.top_faces
//   f64[3]   frame.center, f64 frame.scale
//   u32      stop_reason length, then its bytes
//   u32      number of levels L (>= 1)
//   L times: i64 target_faces, u32 #V, u32 #F, f64[3 #V] vertices, i32[3 #F] faces
//   u64      FNV-1a (64-bit) of every byte before it
// Deserialize checks the magic, then the checksum (DataLoss), then the version
// (FailedPrecondition), then every size and index (DataLoss). Adjacency, contact data, the
// matching frames and the k-d trees are derived data and are rebuilt.

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/hierarchy/mesh_hierarchy.h"

namespace graspd {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the hierarchy blob is written in native order, which must be little-endian");

constexpr char kMagic[8] = {'G', 'R', 'S', 'P', 'H', 'I', 'E', 'R'};
// Version 1 blobs hold levels of CGAL's simplifier; version 2 those of the edge collapser
// (core/hierarchy/edge_collapse.h), the same layout. A version 1 blob is refused, so a shared
// cache filled by an older build is rebuilt (and overwritten) rather than serving other levels,
// and so other grasps, than a fresh build of the same mesh.
constexpr uint32_t kVersion = 2;
constexpr size_t kChecksumBytes = sizeof(uint64_t);

uint64_t Fnv1a64(const char* data, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void Put(const T& value) {
    PutBytes(&value, sizeof(T));
  }
  void PutBytes(const void* data, size_t n) { out_.append(static_cast<const char*>(data), n); }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const char* data, size_t n) : data_(data), left_(n) {}

  template <typename T>
  bool Get(T* value) {
    return GetBytes(value, sizeof(T));
  }
  bool GetBytes(void* out, size_t n) {
    if (n > left_) return false;
    std::memcpy(out, data_, n);
    data_ += n;
    left_ -= n;
    return true;
  }
  size_t left() const { return left_; }

 private:
  const char* data_;
  size_t left_;
};

absl::Status Corrupt(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("corrupt mesh hierarchy blob: ", what));
}

}  // namespace

std::string MeshHierarchy::Serialize() const {
  Writer w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put<uint32_t>(kVersion);
  w.Put<int32_t>(options_.coarsening_steps);
  w.Put<int64_t>(options_.top_faces);
  for (int i = 0; i < 3; ++i) w.Put<double>(frame_.center[i]);
  w.Put<double>(frame_.scale);
  w.Put<uint32_t>(static_cast<uint32_t>(stop_reason_.size()));
  w.PutBytes(stop_reason_.data(), stop_reason_.size());
  w.Put<uint32_t>(static_cast<uint32_t>(levels_.size()));
  for (const HierarchyLevel& level : levels_) {
    w.Put<int64_t>(level.target_faces);
    w.Put<uint32_t>(static_cast<uint32_t>(level.mesh_N.vertices.size()));
    w.Put<uint32_t>(static_cast<uint32_t>(level.mesh_N.faces.size()));
    for (const Vec3& v : level.mesh_N.vertices) {
      const double xyz[3] = {v.x(), v.y(), v.z()};
      w.PutBytes(xyz, sizeof(xyz));
    }
    w.PutBytes(level.mesh_N.faces.data(), level.mesh_N.faces.size() * 3 * sizeof(int32_t));
  }
  const uint64_t checksum = Fnv1a64(w.str().data(), w.str().size());
  w.Put<uint64_t>(checksum);
  return std::move(w.str());
}

absl::StatusOr<MeshHierarchy> MeshHierarchy::Deserialize(absl::string_view bytes) {
  if (bytes.size() < sizeof(kMagic) + sizeof(uint32_t) + kChecksumBytes) {
    return Corrupt(absl::StrCat("only ", bytes.size(), " bytes"));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) return Corrupt("bad magic");
  const size_t body = bytes.size() - kChecksumBytes;
  uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof(stored));
  if (Fnv1a64(bytes.data(), body) != stored) return Corrupt("checksum mismatch");

  Reader r(bytes.data() + sizeof(kMagic), body - sizeof(kMagic));
  uint32_t version = 0;
  r.Get(&version);
  if (version != kVersion) {
    return absl::FailedPreconditionError(absl::StrCat("mesh hierarchy blob has version ", version,
                                                      "; this build reads version ", kVersion));
  }

  HierarchyOptions options;
  NormalizingFrame frame;
  uint32_t reason_size = 0;
  if (!r.Get(&options.coarsening_steps) || !r.Get(&options.top_faces) || !r.Get(&frame.center[0]) ||
      !r.Get(&frame.center[1]) || !r.Get(&frame.center[2]) || !r.Get(&frame.scale) ||
      !r.Get(&reason_size)) {
    return Corrupt("truncated header");
  }
  if (!frame.center.allFinite() || !std::isfinite(frame.scale) || !(frame.scale > 0.0)) {
    return Corrupt("bad frame");
  }
  if (reason_size > r.left()) return Corrupt("truncated stop reason");
  std::string stop_reason(reason_size, '\0');
  r.GetBytes(stop_reason.data(), reason_size);

  uint32_t num_levels = 0;
  if (!r.Get(&num_levels)) return Corrupt("truncated level count");
  if (num_levels == 0 || num_levels > 64) return Corrupt("bad level count");
  std::vector<TriangleMesh> meshes(num_levels);
  std::vector<int64_t> targets(num_levels);
  for (uint32_t l = 0; l < num_levels; ++l) {
    uint32_t nv = 0, nf = 0;
    if (!r.Get(&targets[l]) || !r.Get(&nv) || !r.Get(&nf)) {
      return Corrupt(absl::StrCat("truncated level ", l));
    }
    const uint64_t need = uint64_t{nv} * 3 * sizeof(double) + uint64_t{nf} * 3 * sizeof(int32_t);
    if (need > r.left()) return Corrupt(absl::StrCat("truncated level ", l));
    if (nf == 0) return Corrupt(absl::StrCat("level ", l, " has no faces"));
    TriangleMesh& mesh = meshes[l];
    mesh.vertices.resize(nv);
    for (uint32_t v = 0; v < nv; ++v) {
      double xyz[3];
      r.GetBytes(xyz, sizeof(xyz));
      mesh.vertices[v] = Vec3(xyz[0], xyz[1], xyz[2]);
      if (!mesh.vertices[v].allFinite()) return Corrupt("non-finite vertex");
    }
    mesh.faces.resize(nf);
    r.GetBytes(mesh.faces.data(), size_t{nf} * 3 * sizeof(int32_t));
    for (const auto& t : mesh.faces) {
      for (int32_t v : t) {
        if (v < 0 || static_cast<uint32_t>(v) >= nv) return Corrupt("face index out of range");
      }
    }
  }
  if (r.left() != 0) return Corrupt("trailing bytes");

  MeshHierarchy h = FromLevels(std::move(meshes), std::move(targets), frame, options);
  h.stop_reason_ = std::move(stop_reason);
  return h;
}

}  // namespace graspd
