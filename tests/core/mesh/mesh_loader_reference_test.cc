// The bundled meshes load with the counts of tests/data/meshes/README.md, and the faces named in
// quality_vectors.json give exactly the reference contacts and normals (face order + precision).
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <string>

#include "core/mesh/mesh_loader.h"
#include "core/mesh/normalizing_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using testing::LoadQualityVectors;
using testing::LoadReferenceMeshes;
using testing::ReadFileOrDie;
using testing::ReferenceMesh;
using testing::TestDataPath;

const LoadedMesh& Loaded(const std::string& file) {
  static auto* cache = new std::map<std::string, LoadedMesh>();
  auto it = cache->find(file);
  if (it == cache->end()) {
    auto loaded =
        LoadMeshFromBytes(ReadFileOrDie(TestDataPath(file)), {.format = MeshFormat::kObj});
    EXPECT_TRUE(loaded.ok()) << file << ": " << loaded.status();
    it = cache->emplace(file, loaded.ok() ? *std::move(loaded) : LoadedMesh{}).first;
  }
  return it->second;
}

TEST(MeshLoaderReferenceTest, EveryBundledMeshLoadsWithTheReferenceCounts) {
  const std::vector<ReferenceMesh> refs = LoadReferenceMeshes();
  ASSERT_EQ(refs.size(), 5u);
  for (const ReferenceMesh& ref : refs) {
    SCOPED_TRACE(ref.file);
    const LoadedMesh& m = Loaded(ref.file);
    EXPECT_EQ(m.mesh.num_faces(), ref.faces);
    EXPECT_EQ(m.mesh.num_vertices(), ref.vertices);
    EXPECT_EQ(m.report.input_vertices, ref.vertices);
    EXPECT_EQ(m.report.joined_vertices, 0);
    EXPECT_EQ(m.report.degenerate_faces, 0);
    EXPECT_EQ(m.report.reoriented_faces, 0);
    EXPECT_FALSE(m.report.flipped_inside_out);
    EXPECT_EQ(m.report.non_manifold_edges, 0);
  }
}

TEST(MeshLoaderReferenceTest, ClosednessAndUnusedVerticesMatchTheReadme) {
  const LoadedMesh& bunny = Loaded("meshes/stanford-bunny.obj");
  EXPECT_EQ(bunny.report.unused_vertices, 1113);
  EXPECT_EQ(bunny.report.boundary_edges, 223);
  EXPECT_FALSE(bunny.report.closed());
  for (const char* f :
       {"meshes/homer.obj", "meshes/spot.obj", "meshes/fandisk.obj", "meshes/cube.obj"}) {
    SCOPED_TRACE(f);
    EXPECT_TRUE(Loaded(f).report.closed());
    EXPECT_EQ(Loaded(f).report.unused_vertices, 0);
  }
}

TEST(MeshLoaderReferenceTest, AutoDetectionGivesTheSameMesh) {
  const std::string bytes = ReadFileOrDie(TestDataPath("meshes/spot.obj"));
  auto a = LoadMeshFromBytes(bytes);
  ASSERT_TRUE(a.ok()) << a.status();
  const LoadedMesh& b = Loaded("meshes/spot.obj");
  EXPECT_EQ(a->mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a->mesh.faces, b.mesh.faces);
}

TEST(MeshLoaderReferenceTest, VerticesAreTheFileDecimalsExactly) {
  // The first v line of the bunny, parsed as double, must be vertex 0 bit for bit.
  const LoadedMesh& bunny = Loaded("meshes/stanford-bunny.obj");
  const std::string text = ReadFileOrDie(TestDataPath("meshes/stanford-bunny.obj"));
  size_t pos = text.find("\nv ");
  ASSERT_NE(pos, std::string::npos);
  double x, y, z;
  ASSERT_EQ(std::sscanf(text.c_str() + pos + 3, "%lf %lf %lf", &x, &y, &z), 3);
  EXPECT_EQ(bunny.mesh.vertices[0], Vec3(x, y, z));
}

TEST(MeshLoaderReferenceTest, QualityVectorContactsAndNormalsAreReproduced) {
  std::map<std::string, ReferenceMesh> refs;
  for (const ReferenceMesh& r : LoadReferenceMeshes()) refs[r.file] = r;
  const auto vectors = LoadQualityVectors();
  ASSERT_FALSE(vectors.empty());
  int checked = 0;
  double worst = 0;
  for (const auto& v : vectors) {
    SCOPED_TRACE("vector " + std::to_string(v.id) + " on " + v.mesh);
    ASSERT_TRUE(refs.count(v.mesh));
    const ReferenceMesh& ref = refs[v.mesh];
    const TriangleMesh& mesh = Loaded(v.mesh).mesh;
    ASSERT_EQ(v.faces.size(), v.contacts.size());
    for (size_t i = 0; i < v.faces.size(); ++i) {
      ASSERT_GE(v.faces[i], 0);
      ASSERT_LT(v.faces[i], mesh.num_faces());
      const auto& f = mesh.faces[v.faces[i]];
      auto normalized = [&](int k) {
        return Vec3((mesh.vertices[f[k]] - ref.normalization_center) / ref.normalization_scale);
      };
      const Vec3 a = normalized(0), b = normalized(1), c = normalized(2);
      const Vec3 p = (a + b + c) / 3.0;
      const Vec3 n = -((b - a).cross(c - a)).normalized();
      const double ep = (p - v.contacts[i]).lpNorm<Eigen::Infinity>();
      const double en = (n - v.normals[i]).lpNorm<Eigen::Infinity>();
      worst = std::max({worst, ep, en});
      EXPECT_LE(ep, 1e-12) << "face " << v.faces[i] << " contact " << p.transpose() << " vs "
                           << v.contacts[i].transpose();
      EXPECT_LE(en, 1e-12) << "face " << v.faces[i] << " normal " << n.transpose() << " vs "
                           << v.normals[i].transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 600);
  RecordProperty("worst_deviation", std::to_string(worst));
}

TEST(MeshLoaderReferenceTest, NormalizingFrameMatchesTheReference) {
  for (const ReferenceMesh& ref : LoadReferenceMeshes()) {
    SCOPED_TRACE(ref.file);
    const NormalizingFrame frame = ComputeNormalizingFrame(Loaded(ref.file).mesh);
    const double tol = 1e-12 * ref.normalization_scale;
    EXPECT_NEAR(frame.scale, ref.normalization_scale, tol);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(frame.center[k], ref.normalization_center[k], tol);
  }
}

}  // namespace
}  // namespace graspd
