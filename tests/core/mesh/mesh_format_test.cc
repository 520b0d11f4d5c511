#include "core/mesh/mesh_format.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd {
namespace {

using ::testing::HasSubstr;

TEST(MeshFormatTest, ParsesNamesInAnyCaseWithOptionalDot) {
  EXPECT_EQ(ParseMeshFormat("obj").value(), MeshFormat::kObj);
  EXPECT_EQ(ParseMeshFormat(".PLY").value(), MeshFormat::kPly);
  EXPECT_EQ(ParseMeshFormat("Stl").value(), MeshFormat::kStl);
  EXPECT_EQ(ParseMeshFormat("off").value(), MeshFormat::kOff);
  EXPECT_EQ(ParseMeshFormat("gltf").value(), MeshFormat::kGltf);
  EXPECT_EQ(ParseMeshFormat(".glb").value(), MeshFormat::kGlb);
  EXPECT_EQ(ParseMeshFormat("").value(), MeshFormat::kAuto);
  EXPECT_EQ(ParseMeshFormat("AUTO").value(), MeshFormat::kAuto);
}

TEST(MeshFormatTest, UnknownNameIsAClearError) {
  const auto f = ParseMeshFormat("fbx");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("unknown mesh format \"fbx\""));
  EXPECT_THAT(f.status().message(), HasSubstr("obj, ply, stl, off, gltf, glb"));
  EXPECT_FALSE(ParseMeshFormat("o bj").ok());
}

TEST(MeshFormatTest, NameRoundTrips) {
  for (MeshFormat f : {MeshFormat::kAuto, MeshFormat::kObj, MeshFormat::kPly, MeshFormat::kStl,
                       MeshFormat::kOff, MeshFormat::kGltf, MeshFormat::kGlb}) {
    EXPECT_EQ(ParseMeshFormat(MeshFormatName(f)).value(), f) << MeshFormatName(f);
  }
  EXPECT_EQ(MeshFormatName(MeshFormat::kAuto), "auto");
  EXPECT_EQ(MeshFormatName(MeshFormat::kGlb), "glb");
}

TEST(MeshFormatTest, GuessesFromFileName) {
  EXPECT_EQ(MeshFormatFromFileName("bunny.obj"), MeshFormat::kObj);
  EXPECT_EQ(MeshFormatFromFileName("/a.b/c/Part.STL"), MeshFormat::kStl);
  EXPECT_EQ(MeshFormatFromFileName("scan.ply"), MeshFormat::kPly);
  EXPECT_EQ(MeshFormatFromFileName("x.glb"), MeshFormat::kGlb);
  EXPECT_EQ(MeshFormatFromFileName("x.gltf"), MeshFormat::kGltf);
  EXPECT_EQ(MeshFormatFromFileName("x.off"), MeshFormat::kOff);
  EXPECT_EQ(MeshFormatFromFileName("x.fbx"), MeshFormat::kAuto);
  EXPECT_EQ(MeshFormatFromFileName("noext"), MeshFormat::kAuto);
  EXPECT_EQ(MeshFormatFromFileName("dir.obj/noext"), MeshFormat::kAuto);
  EXPECT_EQ(MeshFormatFromFileName("trailingdot."), MeshFormat::kAuto);
}

}  // namespace
}  // namespace graspd
