// Issue 15, item 2: a mesh far from the origin or at any scale loads exactly (doubles from the
// file's digits), so its hierarchy and planned grasp are those of the mesh at the origin. The
// mesh is written the way such files come: ASCII PLY with 17 significant digits (enough for any
// double) and binary PLY with double coordinates.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/multilevel_solver.h"
#include "gtest/gtest.h"
#include "tests/core/hierarchy/test_meshes.h"

namespace graspd {
namespace {

// An ellipsoid (semi-axes 1, 0.7, 0.5) of 1,280 faces, each vertex moved radially by up to 2%
// (a fixed pseudo-random sequence): without the jitter, mirror-symmetric grasps have the same Q
// in exact arithmetic and the last bit of rounding picks between them, which would test the tie
// and not the loader.
TriangleMesh Ellipsoid() {
  TriangleMesh mesh = testing::Icosphere(3);
  uint64_t state = 12345;
  for (Vec3& v : mesh.vertices) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double jitter = 1.0 + 0.02 * (static_cast<double>(state >> 11) * 0x1p-53 - 0.5);
    v = jitter * Vec3(v.x(), 0.7 * v.y(), 0.5 * v.z());
  }
  return mesh;
}

std::string PlyHeader(const TriangleMesh& mesh, const char* format, const char* type) {
  return absl::StrCat("ply\nformat ", format, " 1.0\nelement vertex ", mesh.num_vertices(),
                      "\nproperty ", type, " x\nproperty ", type, " y\nproperty ", type,
                      " z\nelement face ", mesh.num_faces(),
                      "\nproperty list uchar int vertex_indices\nend_header\n");
}

std::string AsciiPly17(const TriangleMesh& mesh) {
  std::string out = PlyHeader(mesh, "ascii", "double");
  char line[128];
  for (const Vec3& v : mesh.vertices) {
    std::snprintf(line, sizeof(line), "%.17g %.17g %.17g\n", v.x(), v.y(), v.z());
    out += line;
  }
  for (const auto& f : mesh.faces) absl::StrAppend(&out, "3 ", f[0], " ", f[1], " ", f[2], "\n");
  return out;
}

std::string BinaryPlyDouble(const TriangleMesh& mesh) {  // little-endian, as x86 stores it
  std::string out = PlyHeader(mesh, "binary_little_endian", "double");
  for (const Vec3& v : mesh.vertices) {
    const double xyz[3] = {v.x(), v.y(), v.z()};
    out.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  for (const auto& f : mesh.faces) {
    out.push_back(3);
    out.append(reinterpret_cast<const char*>(f.data()), 3 * sizeof(int32_t));
  }
  return out;
}

struct Plan {
  std::vector<int> level_faces;
  GraspFaces faces;
  double q = 0.0;
};

Plan PlanOn(const TriangleMesh& mesh) {
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(mesh, {});
  EXPECT_TRUE(h.ok()) << h.status();
  if (!h.ok()) return {};
  Plan plan;
  for (int i = 0; i < h->num_levels(); ++i) {
    plan.level_faces.push_back(h->level(i).contacts.num_faces());
  }
  absl::StatusOr<RunResult> run = SolveMultilevel(*h, SolverParameters{}, {.seed = 1});
  EXPECT_TRUE(run.ok()) << run.status();
  if (!run.ok()) return plan;
  plan.faces = run->final_grasp.faces;
  plan.q = run->final_grasp.q;
  return plan;
}

struct Placement {
  const char* name;
  double scale;
  double offset;  // added to every coordinate after scaling
};

TEST(PlacementExactnessTest, FarOrScaledMeshesGiveTheSameLevelsAndGrasp) {
  const TriangleMesh original = Ellipsoid();
  const Plan reference = PlanOn(original);
  ASSERT_FALSE(reference.faces.empty());
  ASSERT_GT(reference.q, 0.0);
  for (const Placement& p :
       {Placement{"translated by 1e7", 1.0, 1e7}, Placement{"translated by 1e9", 1.0, 1e9},
        Placement{"scaled by 1e-6", 1e-6, 0.0}, Placement{"scaled by 1e6", 1e6, 0.0}}) {
    TriangleMesh placed = original;
    for (Vec3& v : placed.vertices) v = v * p.scale + Vec3::Constant(p.offset);
    for (const bool binary : {false, true}) {
      const std::string name = absl::StrCat(p.name, binary ? ", binary PLY double" : ", %.17g");
      const std::string bytes = binary ? BinaryPlyDouble(placed) : AsciiPly17(placed);
      const absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(bytes);
      ASSERT_TRUE(loaded.ok()) << name << ": " << loaded.status();
      // Every double is read back bit for bit, so the mesh is the placed one exactly.
      EXPECT_EQ(loaded->mesh.vertices, placed.vertices) << name;
      EXPECT_EQ(loaded->mesh.faces, placed.faces) << name;
      EXPECT_EQ(loaded->report.degenerate_faces, 0) << name;
      EXPECT_TRUE(loaded->report.closed()) << name;
      const Plan plan = PlanOn(loaded->mesh);
      EXPECT_EQ(plan.level_faces, reference.level_faces) << name;
      EXPECT_EQ(plan.faces, reference.faces) << name;
      EXPECT_NEAR(plan.q, reference.q, 1e-6 * reference.q) << name;
    }
  }
}

}  // namespace
}  // namespace graspd
