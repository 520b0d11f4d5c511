// Every supported format, generated from cube.obj and spot.obj, reloads to the same triangles.
#include <string>
#include <tuple>

#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/mesh_test_util.h"

namespace graspd {
namespace {

using testing::ExportWithAssimp;
using testing::LoadOrFail;
using testing::ReadTestMesh;
using testing::SameTriangles;

struct Case {
  const char* assimp_id;  // exporter format id
  MeshFormat format;
};

constexpr Case kCases[] = {
    {"ply", MeshFormat::kPly},  {"plyb", MeshFormat::kPly}, {"stl", MeshFormat::kStl},
    {"stlb", MeshFormat::kStl}, {"obj", MeshFormat::kObj},  {"gltf2", MeshFormat::kGltf},
    {"glb2", MeshFormat::kGlb},
};

class ExportedFormatTest : public ::testing::TestWithParam<std::tuple<const char*, Case, bool>> {};

TEST_P(ExportedFormatTest, ReloadsToTheSameTriangles) {
  const auto& [mesh_name, c, with_hint] = GetParam();
  const std::string obj = ReadTestMesh(mesh_name);
  const LoadedMesh original = LoadOrFail(obj, {.format = MeshFormat::kObj});
  const std::string bytes = ExportWithAssimp(obj, c.assimp_id);
  ASSERT_FALSE(bytes.empty());
  const LoadedMesh reloaded =
      LoadOrFail(bytes, {.format = with_hint ? c.format : MeshFormat::kAuto});
  EXPECT_EQ(reloaded.mesh.num_faces(), original.mesh.num_faces());
  // assimp's text exporters print about 6-9 significant digits; binary ones carry float32.
  EXPECT_TRUE(SameTriangles(original.mesh, reloaded.mesh, 2e-6));
  // Identical positions are joined even where the format repeats them per face (STL).
  EXPECT_EQ(reloaded.mesh.num_vertices(), original.mesh.num_vertices());
  EXPECT_EQ(reloaded.report.reoriented_faces, 0);
  EXPECT_FALSE(reloaded.report.flipped_inside_out);
  EXPECT_TRUE(reloaded.report.closed());
}

INSTANTIATE_TEST_SUITE_P(CubeAndSpot, ExportedFormatTest,
                         ::testing::Combine(::testing::Values("cube.obj", "spot.obj"),
                                            ::testing::ValuesIn(kCases), ::testing::Bool()),
                         [](const auto& info) {
                           std::string name = std::string(std::get<0>(info.param)) + "_" +
                                              std::get<1>(info.param).assimp_id +
                                              (std::get<2>(info.param) ? "_hint" : "_auto");
                           for (char& ch : name) {
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

class HandWrittenFormatTest : public ::testing::TestWithParam<std::tuple<const char*, bool>> {};

// OFF and ascii PLY written with the exact decimals come back bit for bit (precision restore);
// binary PLY carries float32.
TEST_P(HandWrittenFormatTest, TextFormatsKeepTheDecimalsExactly) {
  const auto& [mesh_name, with_hint] = GetParam();
  const LoadedMesh original = LoadOrFail(ReadTestMesh(mesh_name), {.format = MeshFormat::kObj});
  const LoadedMesh off = LoadOrFail(testing::WriteOff(original.mesh),
                                    {.format = with_hint ? MeshFormat::kOff : MeshFormat::kAuto});
  EXPECT_EQ(off.mesh.vertices, original.mesh.vertices);
  EXPECT_EQ(off.mesh.faces, original.mesh.faces);
  const LoadedMesh ply = LoadOrFail(testing::WriteAsciiPly(original.mesh),
                                    {.format = with_hint ? MeshFormat::kPly : MeshFormat::kAuto});
  EXPECT_EQ(ply.mesh.vertices, original.mesh.vertices);
  EXPECT_EQ(ply.mesh.faces, original.mesh.faces);
  const LoadedMesh plyb = LoadOrFail(testing::WriteBinaryPly(original.mesh),
                                     {.format = with_hint ? MeshFormat::kPly : MeshFormat::kAuto});
  ASSERT_EQ(plyb.mesh.num_vertices(), original.mesh.num_vertices());
  EXPECT_EQ(plyb.mesh.faces, original.mesh.faces);
  for (int v = 0; v < plyb.mesh.num_vertices(); ++v) {
    EXPECT_EQ(plyb.mesh.vertices[v], original.mesh.vertices[v].cast<float>().cast<double>()) << v;
  }
}

INSTANTIATE_TEST_SUITE_P(CubeAndSpot, HandWrittenFormatTest,
                         ::testing::Combine(::testing::Values("cube.obj", "spot.obj"),
                                            ::testing::Bool()),
                         [](const auto& info) {
                           std::string name = std::string(std::get<0>(info.param)) +
                                              (std::get<1>(info.param) ? "_hint" : "_auto");
                           for (char& ch : name) {
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace graspd
