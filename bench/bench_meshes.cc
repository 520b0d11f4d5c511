#include "bench/bench_meshes.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/mesh/mesh_loader.h"

namespace graspd::bench {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TriangleMesh LoadOrDie(const std::string& name) {
  const std::string path = name.find('/') != std::string::npos
                               ? name
                               : std::string(GRASPD_SOURCE_DIR) + "/tests/data/meshes/" + name;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    std::exit(1);
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  absl::StatusOr<graspd::LoadedMesh> loaded =
      graspd::LoadMeshFromBytes(bytes.str(), {.format = graspd::MeshFormatFromFileName(name)});
  if (!loaded.ok()) {
    std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(),
                 std::string(loaded.status().message()).c_str());
    std::exit(1);
  }
  return std::move(loaded->mesh);
}

// Every triangle split into four at its edge midpoints (shared between neighbours).
TriangleMesh SubdivideMidpoint(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  out.faces.reserve(mesh.faces.size() * 4);
  std::unordered_map<uint64_t, int32_t> mid;
  mid.reserve(mesh.faces.size() * 2);
  auto midpoint = [&](int32_t a, int32_t b) {
    const uint64_t key =
        (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    auto [it, inserted] = mid.emplace(key, 0);
    if (inserted) {
      it->second = static_cast<int32_t>(out.vertices.size());
      out.vertices.push_back(0.5 * (mesh.vertices[a] + mesh.vertices[b]));
    }
    return it->second;
  };
  for (const auto& f : mesh.faces) {
    const int32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    out.faces.push_back({f[0], ab, ca});
    out.faces.push_back({ab, f[1], bc});
    out.faces.push_back({ca, bc, f[2]});
    out.faces.push_back({ab, bc, ca});
  }
  return out;
}

TriangleMesh Subdivided(const std::string& name, int times) {
  TriangleMesh m = LoadOrDie(name);
  for (int i = 0; i < times; ++i) m = SubdivideMidpoint(m);
  return m;
}

}  // namespace graspd::bench
