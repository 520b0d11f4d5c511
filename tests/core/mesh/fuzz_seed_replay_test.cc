// Every seed of the mesh fuzzers (tests/fuzz/corpus) through the loader in every format, in the
// ordinary build: the fuzz build is not run by every change, and the seeds are the inputs that
// once crashed, hung or leaked. Each must load or fail with a clear status, never crash.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/mesh/mesh_loader.h"
#include "gtest/gtest.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

std::vector<std::filesystem::path> Seeds() {
  const std::filesystem::path corpus =
      std::filesystem::path(graspd::testing::TestDataPath("")) / ".." / "fuzz" / "corpus";
  std::vector<std::filesystem::path> seeds;
  for (const char* fuzzer : {"mesh_upload_fuzzer", "obj_reader_fuzzer", "ply_reader_fuzzer",
                             "stl_reader_fuzzer", "off_reader_fuzzer"}) {
    for (const auto& entry : std::filesystem::directory_iterator(corpus / fuzzer)) {
      if (entry.is_regular_file()) seeds.push_back(entry.path());
    }
  }
  return seeds;
}

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

TEST(FuzzSeedReplayTest, EverySeedLoadsOrFailsClearlyInEveryFormat) {
  const std::vector<std::filesystem::path> seeds = Seeds();
  ASSERT_GE(seeds.size(), 50u);  // the five corpora hold over a hundred seeds
  int loaded = 0;
  for (const std::filesystem::path& seed : seeds) {
    const std::string bytes = ReadBytes(seed);
    for (MeshFormat format :
         {MeshFormat::kAuto, MeshFormat::kObj, MeshFormat::kPly, MeshFormat::kStl, MeshFormat::kOff,
          MeshFormat::kGltf, MeshFormat::kGlb}) {
      const auto mesh = LoadMeshFromBytes(bytes, {.format = format, .max_faces = 100'000});
      if (mesh.ok()) {
        ++loaded;
        for (const auto& face : mesh->mesh.faces) {
          for (int32_t v : face) {
            ASSERT_GE(v, 0) << seed;
            ASSERT_LT(v, mesh->mesh.num_vertices()) << seed;
          }
        }
        continue;
      }
      const absl::StatusCode code = mesh.status().code();
      EXPECT_TRUE(code == absl::StatusCode::kInvalidArgument ||
                  code == absl::StatusCode::kResourceExhausted)
          << seed << " as " << MeshFormatName(format) << ": " << mesh.status();
      EXPECT_FALSE(mesh.status().message().empty()) << seed;
    }
  }
  EXPECT_GT(loaded, 0);  // the corpora start from valid meshes
}

}  // namespace
}  // namespace graspd
