#include "bench/bench_meshes.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/mesh/mesh_loader.h"
#include "core/mesh/midpoint_subdivision.h"

namespace graspd::bench {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string ReadMeshBytesOrDie(const std::string& name) {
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
  return bytes.str();
}

TriangleMesh LoadOrDie(const std::string& name) {
  absl::StatusOr<graspd::LoadedMesh> loaded = graspd::LoadMeshFromBytes(
      ReadMeshBytesOrDie(name), {.format = graspd::MeshFormatFromFileName(name)});
  if (!loaded.ok()) {
    std::fprintf(stderr, "cannot load %s: %s\n", name.c_str(),
                 std::string(loaded.status().message()).c_str());
    std::exit(1);
  }
  return std::move(loaded->mesh);
}

TriangleMesh Subdivided(const std::string& name, int times) {
  TriangleMesh m = LoadOrDie(name);
  for (int i = 0; i < times; ++i) m = SubdivideMidpoint(m);
  return m;
}

}  // namespace graspd::bench
