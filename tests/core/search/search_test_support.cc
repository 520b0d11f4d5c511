#include "tests/core/search/search_test_support.h"

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "core/mesh/mesh_loader.h"
#include "tests/test_support.h"

namespace graspd::testing {

const MeshHierarchy& BundledHierarchy(const std::string& name, int coarsening_steps,
                                      int64_t top_faces) {
  static std::mutex mutex;
  static std::map<std::tuple<std::string, int, int64_t>, std::unique_ptr<MeshHierarchy>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[{name, coarsening_steps, top_faces}];
  if (!slot) {
    auto loaded = LoadMeshFromBytes(ReadFileOrDie(TestDataPath("meshes/" + name)),
                                    {.format = MeshFormat::kObj});
    if (!loaded.ok()) {
      std::cerr << name << ": " << loaded.status() << "\n";
      std::abort();
    }
    auto built = MeshHierarchy::Build(loaded->mesh, {coarsening_steps, top_faces});
    if (!built.ok()) {
      std::cerr << name << ": " << built.status() << "\n";
      std::abort();
    }
    slot = std::make_unique<MeshHierarchy>(std::move(*built));
  }
  return *slot;
}

}  // namespace graspd::testing
