// Orientation: inconsistent faces are re-oriented, inside-out meshes flipped, non-orientable
// surfaces rejected; consistent positive-volume meshes are untouched.
#include <cmath>
#include <numbers>
#include <string>

#include "core/cgal/orientation.h"
#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/mesh_test_util.h"

namespace graspd {
namespace {

using ::testing::HasSubstr;
using testing::LoadOrFail;
using testing::ReadTestMesh;
using testing::WriteObj;

TriangleMesh Cube() {
  return LoadOrFail(ReadTestMesh("cube.obj"), {.format = MeshFormat::kObj}).mesh;
}

void Flip(TriangleMesh& m, int face) { std::swap(m.faces[face][1], m.faces[face][2]); }

// The same face as `want`, up to a rotation of its vertex order (orientation kept).
bool SameOrientedFace(const std::array<int32_t, 3>& got, const std::array<int32_t, 3>& want) {
  for (int r = 0; r < 3; ++r) {
    if (got[0] == want[r] && got[1] == want[(r + 1) % 3] && got[2] == want[(r + 2) % 3])
      return true;
  }
  return false;
}

void ExpectSameOrientation(const TriangleMesh& got, const TriangleMesh& want) {
  ASSERT_EQ(got.num_faces(), want.num_faces());
  EXPECT_EQ(got.vertices, want.vertices);
  for (int f = 0; f < got.num_faces(); ++f) {
    EXPECT_TRUE(SameOrientedFace(got.faces[f], want.faces[f])) << "face " << f;
  }
}

TEST(OrientationTest, ConsistentPositiveMeshesAreUnchanged) {
  for (const char* name :
       {"cube.obj", "spot.obj", "homer.obj", "fandisk.obj", "stanford-bunny.obj"}) {
    SCOPED_TRACE(name);
    TriangleMesh mesh = LoadOrFail(ReadTestMesh(name), {.format = MeshFormat::kObj}).mesh;
    const TriangleMesh before = mesh;
    OrientationRepair repair;
    ASSERT_TRUE(OrientConsistently(mesh, &repair).ok());
    EXPECT_EQ(mesh.faces, before.faces);
    EXPECT_EQ(repair.reoriented_faces, 0);
    EXPECT_FALSE(repair.flipped_inside_out);
  }
}

class FlippedCubeFacesTest : public ::testing::TestWithParam<std::vector<int>> {};

TEST_P(FlippedCubeFacesTest, AreReorientedLikeTheOriginal) {
  const TriangleMesh cube = Cube();
  TriangleMesh bad = cube;
  for (int f : GetParam()) Flip(bad, f);
  const LoadedMesh loaded = LoadOrFail(WriteObj(bad), {.format = MeshFormat::kObj});
  ExpectSameOrientation(loaded.mesh, cube);
  EXPECT_EQ(loaded.report.reoriented_faces, static_cast<int64_t>(GetParam().size()));
  EXPECT_FALSE(loaded.report.flipped_inside_out);
  EXPECT_TRUE(loaded.report.closed());
  // Directly, too.
  OrientationRepair repair;
  ASSERT_TRUE(OrientConsistently(bad, &repair).ok());
  ExpectSameOrientation(bad, cube);
  EXPECT_EQ(repair.reoriented_faces, static_cast<int64_t>(GetParam().size()));
}

INSTANTIATE_TEST_SUITE_P(Subsets, FlippedCubeFacesTest,
                         ::testing::Values(std::vector<int>{3}, std::vector<int>{0},
                                           std::vector<int>{0, 1}, std::vector<int>{2, 7, 11},
                                           std::vector<int>{0, 4, 5, 9, 10}));

TEST(OrientationTest, InsideOutCubeIsFlipped) {
  const TriangleMesh cube = Cube();
  TriangleMesh bad = cube;
  for (int f = 0; f < bad.num_faces(); ++f) Flip(bad, f);
  const LoadedMesh loaded = LoadOrFail(WriteObj(bad), {.format = MeshFormat::kObj});
  ExpectSameOrientation(loaded.mesh, cube);
  EXPECT_TRUE(loaded.report.flipped_inside_out);
  EXPECT_EQ(loaded.report.reoriented_faces, 0);
}

TEST(OrientationTest, InsideOutAndInconsistent) {
  const TriangleMesh cube = Cube();
  TriangleMesh bad = cube;
  for (int f = 0; f < bad.num_faces(); ++f) {
    if (f != 4 && f != 8) Flip(bad, f);
  }
  const LoadedMesh loaded = LoadOrFail(WriteObj(bad), {.format = MeshFormat::kObj});
  ExpectSameOrientation(loaded.mesh, cube);
  EXPECT_TRUE(loaded.report.flipped_inside_out);
  EXPECT_EQ(loaded.report.reoriented_faces, 2);
}

TEST(OrientationTest, InsideOutOpenMeshIsFlipped) {
  // The bunny has holes, so it bounds no volume exactly; inside out it is still recognised.
  TriangleMesh bunny =
      LoadOrFail(ReadTestMesh("stanford-bunny.obj"), {.format = MeshFormat::kObj}).mesh;
  const TriangleMesh original = bunny;
  for (int f = 0; f < bunny.num_faces(); ++f) Flip(bunny, f);
  Flip(bunny, 100);  // and one face inconsistent
  OrientationRepair repair;
  ASSERT_TRUE(OrientConsistently(bunny, &repair).ok());
  ExpectSameOrientation(bunny, original);
  EXPECT_TRUE(repair.flipped_inside_out);
  EXPECT_EQ(repair.reoriented_faces, 1);
}

TEST(OrientationTest, TwoCubesOneInsideOut) {
  TriangleMesh two = Cube();
  const int nv = two.num_vertices();
  const int nf = two.num_faces();
  for (int v = 0; v < nv; ++v) two.vertices.push_back(two.vertices[v] + Vec3(3, 0, 0));
  for (int f = 0; f < nf; ++f) {
    auto face = two.faces[f];
    for (int32_t& i : face) i += nv;
    std::swap(face[1], face[2]);  // the second cube inside out
    two.faces.push_back(face);
  }
  TriangleMesh want = two;
  for (int f = nf; f < 2 * nf; ++f) Flip(want, f);
  OrientationRepair repair;
  ASSERT_TRUE(OrientConsistently(two, &repair).ok());
  ExpectSameOrientation(two, want);
  EXPECT_EQ(repair.reoriented_faces, nf);
  EXPECT_FALSE(repair.flipped_inside_out);
}

TriangleMesh MoebiusStrip(int n) {
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n, phi = t / 2;
    for (double s : {-0.3, 0.3}) {
      m.vertices.emplace_back((1 + s * std::cos(phi)) * std::cos(t),
                              (1 + s * std::cos(phi)) * std::sin(t), s * std::sin(phi));
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    // After a full turn the band has a half twist: bottom meets top.
    const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    m.faces.push_back({a, c, b});
    m.faces.push_back({b, c, d});
  }
  return m;
}

TEST(OrientationTest, MoebiusStripIsRejected) {
  const TriangleMesh strip = MoebiusStrip(24);
  const absl::Status s = LoadMeshFromBytes(WriteObj(strip), {.format = MeshFormat::kObj}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("not orientable"));
  EXPECT_THAT(s.message(), HasSubstr("oriented consistently"));
  TriangleMesh copy = strip;
  const absl::Status d = OrientConsistently(copy, nullptr);
  EXPECT_EQ(d.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(copy.faces, strip.faces);  // left as it was
}

TEST(OrientationTest, OpenStripWithoutTwistIsFine) {
  // The same band without the twist (a cylinder wall) is orientable; flip a few faces.
  TriangleMesh band;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    band.vertices.emplace_back(std::cos(t), std::sin(t), -0.3);
    band.vertices.emplace_back(std::cos(t), std::sin(t), 0.3);
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1, c = 2 * ((i + 1) % n), d = c + 1;
    band.faces.push_back({a, c, b});
    band.faces.push_back({b, c, d});
  }
  TriangleMesh bad = band;
  Flip(bad, 5);
  Flip(bad, 17);
  Flip(bad, 18);
  const LoadedMesh loaded = LoadOrFail(WriteObj(bad), {.format = MeshFormat::kObj});
  ExpectSameOrientation(loaded.mesh, band);
  EXPECT_EQ(loaded.report.reoriented_faces, 3);
  EXPECT_EQ(loaded.report.boundary_edges, 2 * n);
}

TEST(OrientationTest, IndicesOutOfRangeAreAnError) {
  TriangleMesh m = Cube();
  m.faces[2][0] = 99;
  EXPECT_EQ(OrientConsistently(m, nullptr).code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace graspd
