// The new OBJ reader + soup -> mesh step on the bundled meshes gives the reference convention's
// face counts, normalisation and contacts (tests/data/quality_vectors.json), and exactly the
// vertices and faces of today's loader (mesh_loader.cc, assimp); the files of the hostile-input
// corpus in the four formats are refused or read as the loader reads them.
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "absl/status/status.h"
#include "core/mesh/io/obj_reader.h"
#include "core/mesh/io/off_reader.h"
#include "core/mesh/io/ply_reader.h"
#include "core/mesh/io/soup_to_mesh.h"
#include "core/mesh/io/stl_reader.h"
#include "core/mesh/mesh_loader.h"
#include "core/mesh/normalizing_frame.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/test_support.h"

namespace graspd {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string DataPath(const std::string& relative) {
  return graspd::testing::TestDataPath(relative);
}

const nlohmann::json& QualityVectors() {
  static const auto* json =
      new nlohmann::json(nlohmann::json::parse(ReadFile(DataPath("quality_vectors.json"))));
  return *json;
}

Vec3 ToVec3(const nlohmann::json& j) { return Vec3(j[0], j[1], j[2]); }

const SoupMesh& NewReader(const std::string& file) {
  static auto* cache = new std::map<std::string, SoupMesh>();
  auto it = cache->find(file);
  if (it == cache->end()) {
    absl::StatusOr<PolygonSoup> soup = ReadObj(ReadFile(DataPath(file)));
    EXPECT_TRUE(soup.ok()) << file << ": " << soup.status();
    absl::StatusOr<SoupMesh> mesh =
        soup.ok() ? MeshFromPolygonSoup(*soup) : absl::StatusOr<SoupMesh>(soup.status());
    EXPECT_TRUE(mesh.ok()) << file << ": " << mesh.status();
    it = cache->emplace(file, mesh.ok() ? *std::move(mesh) : SoupMesh{}).first;
  }
  return it->second;
}

TEST(BundledMeshesTest, FaceCountsAndNormalisationAreTheReferenceOnes) {
  const nlohmann::json& meshes = QualityVectors()["meshes"];
  ASSERT_EQ(meshes.size(), 5u);
  for (const nlohmann::json& ref : meshes) {
    const std::string file = ref["file"];
    SCOPED_TRACE(file);
    const SoupMesh& m = NewReader(file);
    EXPECT_EQ(m.mesh.num_faces(), ref["faces"].get<int>());
    EXPECT_EQ(m.mesh.num_vertices(), ref["vertices"].get<int>());
    EXPECT_EQ(m.degenerate_faces, ref["degenerate_faces"].get<int>());
    EXPECT_EQ(m.joined_vertices, 0);
    const NormalizingFrame frame = ComputeNormalizingFrame(m.mesh);
    const double scale = ref["normalization_scale"];
    const Vec3 center = ToVec3(ref["normalization_center"]);
    EXPECT_NEAR(frame.scale, scale, 1e-12 * scale);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(frame.center[k], center[k], 1e-12 * scale);
  }
}

TEST(BundledMeshesTest, QualityVectorContactsAndNormalsAreReproduced) {
  std::map<std::string, NormalizingFrame> frames;
  for (const nlohmann::json& ref : QualityVectors()["meshes"]) {
    frames[ref["file"]] = {ToVec3(ref["normalization_center"]), ref["normalization_scale"]};
  }
  int checked = 0;
  for (const nlohmann::json& v : QualityVectors()["vectors"]) {
    const std::string file = v["mesh"];
    const TriangleMesh& mesh = NewReader(file).mesh;
    const NormalizingFrame& frame = frames.at(file);
    for (size_t i = 0; i < v["faces"].size(); ++i) {
      const int face = v["faces"][i];
      ASSERT_LT(face, mesh.num_faces());
      const auto& f = mesh.faces[face];
      const Vec3 a = frame.ToNormalized(mesh.vertices[f[0]]);
      const Vec3 b = frame.ToNormalized(mesh.vertices[f[1]]);
      const Vec3 c = frame.ToNormalized(mesh.vertices[f[2]]);
      const Vec3 p = (a + b + c) / 3.0;
      const Vec3 n = -((b - a).cross(c - a)).normalized();
      EXPECT_LE((p - ToVec3(v["contacts"][i])).lpNorm<Eigen::Infinity>(), 1e-12)
          << file << " face " << face;
      EXPECT_LE((n - ToVec3(v["normals"][i])).lpNorm<Eigen::Infinity>(), 1e-12)
          << file << " face " << face;
      ++checked;
    }
  }
  EXPECT_GT(checked, 600);
}

TEST(BundledMeshesTest, TheLoaderGivesTheSameVerticesAndFacesFaceForFace) {
  for (const nlohmann::json& ref : QualityVectors()["meshes"]) {
    const std::string file = ref["file"];
    SCOPED_TRACE(file);
    absl::StatusOr<LoadedMesh> loaded =
        LoadMeshFromBytes(ReadFile(DataPath(file)), {.format = MeshFormat::kObj});
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    const SoupMesh& m = NewReader(file);
    EXPECT_EQ(m.mesh.vertices, loaded->mesh.vertices);  // bit for bit (Eigen's ==)
    EXPECT_EQ(m.mesh.faces, loaded->mesh.faces);
    EXPECT_EQ(m.input_vertices, loaded->report.input_vertices);
    EXPECT_EQ(m.joined_vertices, loaded->report.joined_vertices);
    EXPECT_EQ(m.unused_vertices, loaded->report.unused_vertices);
    EXPECT_EQ(m.degenerate_faces, loaded->report.degenerate_faces);
  }
}

absl::StatusOr<SoupMesh> ReadWithNewReader(const std::string& bytes, const std::string& ext) {
  absl::StatusOr<PolygonSoup> soup = ext == ".obj"   ? ReadObj(bytes)
                                     : ext == ".ply" ? ReadPly(bytes)
                                     : ext == ".stl" ? ReadStl(bytes)
                                                     : ReadOff(bytes);
  if (!soup.ok()) return soup.status();
  return MeshFromPolygonSoup(*soup, {.max_faces = 1000});  // the server test's limit
}

TEST(BundledMeshesTest, HostileInputsAreRefusedOrReadAsTheLoaderReadsThem) {
  int files = 0, accepted = 0;
  for (const auto& entry : std::filesystem::directory_iterator(DataPath("bad_inputs"))) {
    const std::string ext = entry.path().extension();
    if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") continue;
    SCOPED_TRACE(entry.path().filename());
    ++files;
    const std::string bytes = ReadFile(entry.path());
    const absl::StatusOr<SoupMesh> ours = ReadWithNewReader(bytes, ext);
    const MeshFormat format = ext == ".obj"   ? MeshFormat::kObj
                              : ext == ".ply" ? MeshFormat::kPly
                              : ext == ".stl" ? MeshFormat::kStl
                                              : MeshFormat::kOff;
    const absl::StatusOr<LoadedMesh> loader =
        LoadMeshFromBytes(bytes, {.format = format, .max_faces = 1000});
    if (!ours.ok()) {
      EXPECT_TRUE(ours.status().code() == absl::StatusCode::kInvalidArgument ||
                  ours.status().code() == absl::StatusCode::kResourceExhausted)
          << ours.status();
      EXPECT_FALSE(ours.status().message().empty());
      // What the loader refuses for the same reason (an orientation it cannot repair is the
      // loader's own later step) the new path refuses too, and the other way round.
      if (loader.ok()) ADD_FAILURE() << "only the new reader refuses it: " << ours.status();
      continue;
    }
    ++accepted;
    if (!loader.ok()) {
      EXPECT_NE(loader.status().message().find("orient"), std::string::npos)
          << "only the loader refuses it: " << loader.status();
      continue;
    }
    EXPECT_EQ(ours->mesh.vertices, loader->mesh.vertices);
    if (loader->report.reoriented_faces == 0 && !loader->report.flipped_inside_out) {
      EXPECT_EQ(ours->mesh.faces, loader->mesh.faces);
    } else {
      EXPECT_EQ(ours->mesh.num_faces(), loader->mesh.num_faces());
    }
  }
  EXPECT_GT(files, 50);
  EXPECT_GT(accepted, 5);
}

}  // namespace
}  // namespace graspd
