// OBJ details: file order across groups/materials, fan triangulation, indices, joining,
// degenerate faces, and the exact decimals.
#include <charconv>
#include <cmath>
#include <random>
#include <string>

#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/mesh/mesh_test_util.h"

namespace graspd {
namespace {

using testing::LoadOrFail;
using Face = std::array<int32_t, 3>;

// Six vertices with distinct positions, so vertex ids are the file's (0-based).
constexpr char kSixVertices[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\n";

TEST(MeshLoaderObjTest, FacesStayInFileOrderAcrossObjectsGroupsAndMaterials) {
  // assimp alone returns these faces as 1 2 6 3 4 5 7 8 9 (one aiMesh per object/material).
  const std::string obj = std::string("mtllib nowhere.mtl\n") + kSixVertices +
                          "o A\nf 1 2 3\nusemtl m1\nf 1 2 4\no B\nf 1 2 5\nusemtl m2\nf 1 2 6\n"
                          "o A\nf 2 3 4\nusemtl m1\nf 2 3 5\ng G1\nf 2 3 6\ng G2\nf 3 4 5\n"
                          "g G1\ns 1\nf 3 4 6\n";
  for (MeshFormat format : {MeshFormat::kObj, MeshFormat::kAuto}) {
    const LoadedMesh m = LoadOrFail(obj, {.format = format});
    const std::vector<Face> expected = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}, {0, 1, 5}, {1, 2, 3},
                                        {1, 2, 4}, {1, 2, 5}, {2, 3, 4}, {2, 3, 5}};
    EXPECT_EQ(m.mesh.faces, expected) << MeshFormatName(format);
    EXPECT_EQ(m.mesh.num_vertices(), 6);
  }
}

TEST(MeshLoaderObjTest, PolygonsAreFanTriangulatedFromTheirFirstCorner) {
  // A convex quad, a concave quad (corner 3 is concave; assimp's Triangulate starts there) and
  // a pentagon (assimp ear-clips it).
  // Three separate polygons (in planes z = 0, 1, 2), so no edge is shared.
  const std::string obj =
      "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\n"
      "v 0 0 1\nv 2 0 1\nv 1 0.5 1\nv 2 2 1\n"
      "v 0 0 2\nv 2 0 2\nv 3 1 2\nv 2 2 2\nv 0 2 2\n"
      "f 1 2 3 4\nf 5 6 7 8\nf 9 10 11 12 13\n";
  const LoadedMesh m = LoadOrFail(obj, {.format = MeshFormat::kObj});
  const std::vector<Face> expected = {{0, 1, 2},  {0, 2, 3},   {4, 5, 6},  {4, 6, 7},
                                      {8, 9, 10}, {8, 10, 11}, {8, 11, 12}};
  EXPECT_EQ(m.mesh.faces, expected);
}

TEST(MeshLoaderObjTest, TokensWithTextureAndNormalIndicesAndNegativeIndices) {
  const std::string obj = std::string(kSixVertices) +
                          "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                          "f 1/1 2/2 3/3\nf 1//1 3//1 4//1\nf -5/1/1 -6/2/1 -2/3/1\n";
  const LoadedMesh m = LoadOrFail(obj, {.format = MeshFormat::kObj});
  const std::vector<Face> expected = {{0, 1, 2}, {0, 2, 3}, {1, 0, 4}};
  EXPECT_EQ(m.mesh.faces, expected);
  EXPECT_EQ(m.report.unused_vertices, 1);  // vertex 6 (1-based)
  EXPECT_EQ(m.mesh.num_vertices(), 6);
}

TEST(MeshLoaderObjTest, IdenticalPositionsAreJoinedAndUnusedVerticesKept) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nv -0.0 0 0\n"
      "f 1 2 3\nf 8 5 6\n";
  const LoadedMesh m = LoadOrFail(obj, {.format = MeshFormat::kObj});
  EXPECT_EQ(m.report.input_vertices, 8);
  EXPECT_EQ(m.report.joined_vertices, 3);  // v4 = v2, v5 = v3, v8 = v1 (-0 == 0)
  ASSERT_EQ(m.mesh.num_vertices(), 5);
  EXPECT_EQ(m.mesh.vertices[4], Vec3(5, 5, 5));
  EXPECT_EQ(m.report.unused_vertices, 1);
  const std::vector<Face> expected = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(m.mesh.faces, expected);
}

TEST(MeshLoaderObjTest, DegenerateFacesKeepTheirIndexAndAreCounted) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 0 0 1\n"
      "f 1 2 3\nf 2 1 4\nf 1 3 5\nf 1 1 2\n";
  const LoadedMesh m = LoadOrFail(obj, {.format = MeshFormat::kObj});
  ASSERT_EQ(m.mesh.num_faces(), 4);
  EXPECT_EQ(m.report.degenerate_faces, 2);  // collinear (2 1 4) and repeated (1 1 2)
  EXPECT_EQ(m.mesh.faces[1], (Face{1, 0, 3}));
  EXPECT_EQ(m.mesh.faces[3], (Face{0, 0, 1}));
}

// mantissa * 10^exponent written without an exponent, e.g. ("123", -5) -> "0.00123".
std::string FixedDecimal(const std::string& mantissa, int exponent) {
  if (exponent >= 0) return mantissa + std::string(exponent, '0');
  const int point = static_cast<int>(mantissa.size()) + exponent;  // digits before the point
  if (point > 0) return mantissa.substr(0, point) + "." + mantissa.substr(point);
  return "0." + std::string(-point, '0') + mantissa;
}

// assimp parses text into floats, not correctly rounded. Every decimal with at most 6
// significant digits must nevertheless come back as exactly its double.
TEST(MeshLoaderObjTest, SixDigitDecimalsComeBackExactly) {
  std::mt19937_64 rng(20140101);
  std::string obj;
  std::vector<double> expected;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    obj += "v";
    for (int k = 0; k < 3; ++k) {
      // 1 to 6 significant digits, exponents from -4 to 4, both signs, fixed or e notation.
      const int digits = 1 + static_cast<int>(rng() % 6);
      long mantissa = static_cast<long>(rng() % 1000000) % static_cast<long>(std::pow(10, digits));
      if (mantissa == 0) mantissa = 7;
      const int exponent = static_cast<int>(rng() % 9) - 4 - (digits - 1);
      const bool negative = rng() % 2;
      const bool sci = rng() % 4 == 0;
      std::string text;
      if (sci) {
        text = std::to_string(mantissa) + "e" + std::to_string(exponent);
      } else {
        text = FixedDecimal(std::to_string(mantissa), exponent);
      }
      if (negative) text = "-" + text;
      double d = 0;
      std::from_chars(text.data(), text.data() + text.size(), d);
      expected.push_back(d);
      obj += " " + text;
    }
    obj += "\n";
  }
  for (int i = 0; i + 2 < n; i += 3) {
    obj += "f " + std::to_string(i + 1) + " " + std::to_string(i + 2) + " " +
           std::to_string(i + 3) + "\n";
  }
  const LoadedMesh m = LoadOrFail(obj, {.format = MeshFormat::kObj});
  ASSERT_EQ(m.mesh.num_vertices(), n);
  int mismatches = 0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (m.mesh.vertices[i][k] != expected[3 * i + k]) {
        if (++mismatches < 10) {
          ADD_FAILURE() << "vertex " << i << "[" << k << "] = " << m.mesh.vertices[i][k]
                        << ", file says " << expected[3 * i + k];
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace graspd
