#include "tests/core/mesh/mesh_test_util.h"

#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "tests/test_support.h"

namespace graspd::testing {
namespace {

std::string Shortest(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

std::string Base64(const unsigned char* data, size_t n) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < n; i += 3) {
    uint32_t v = data[i] << 16;
    if (i + 1 < n) v |= data[i + 1] << 8;
    if (i + 2 < n) v |= data[i + 2];
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < n ? kAlphabet[v & 63] : '=');
  }
  return out;
}

using Tri = std::array<Vec3, 3>;

std::vector<Tri> Triangles(const TriangleMesh& m) {
  std::vector<Tri> t;
  for (const auto& f : m.faces) t.push_back({m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]});
  return t;
}

bool Near(const Vec3& a, const Vec3& b, double tol) {
  return (a - b).lpNorm<Eigen::Infinity>() <= tol;
}

bool SameUpToRotation(const Tri& a, const Tri& b, double tol) {
  for (int r = 0; r < 3; ++r) {
    if (Near(a[0], b[r], tol) && Near(a[1], b[(r + 1) % 3], tol) && Near(a[2], b[(r + 2) % 3], tol))
      return true;
  }
  return false;
}

}  // namespace

std::string ReadTestMesh(const std::string& name) {
  return ReadFileOrDie(TestDataPath("meshes/" + name));
}

LoadedMesh LoadOrFail(const std::string& bytes, const LoadMeshOptions& options) {
  auto loaded = LoadMeshFromBytes(bytes, options);
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  if (!loaded.ok()) return LoadedMesh{};
  return *std::move(loaded);
}

::testing::AssertionResult SameTriangles(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  if (a.num_faces() != b.num_faces()) {
    return ::testing::AssertionFailure() << a.num_faces() << " vs " << b.num_faces() << " faces";
  }
  std::vector<Tri> ta = Triangles(a), tb = Triangles(b);
  auto cx = [](const Tri& t) { return t[0].x() + t[1].x() + t[2].x(); };
  std::sort(tb.begin(), tb.end(), [&](const Tri& x, const Tri& y) { return cx(x) < cx(y); });
  std::vector<char> taken(tb.size(), 0);
  for (size_t i = 0; i < ta.size(); ++i) {
    const double x = cx(ta[i]);
    auto lo = std::lower_bound(tb.begin(), tb.end(), x - 3 * tol - 1e-15,
                               [&](const Tri& t, double v) { return cx(t) < v; });
    bool found = false;
    for (auto it = lo; it != tb.end() && cx(*it) <= x + 3 * tol + 1e-15; ++it) {
      const size_t j = static_cast<size_t>(it - tb.begin());
      if (!taken[j] && SameUpToRotation(ta[i], *it, tol)) {
        taken[j] = 1;
        found = true;
        break;
      }
    }
    if (!found) {
      return ::testing::AssertionFailure()
             << "triangle " << i << " of the first mesh (" << ta[i][0].transpose() << " | "
             << ta[i][1].transpose() << " | " << ta[i][2].transpose()
             << ") has no match with the same orientation in the second";
    }
  }
  return ::testing::AssertionSuccess();
}

std::string ExportWithAssimp(const std::string& obj_bytes, const std::string& format_id) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(obj_bytes.data(), obj_bytes.size(), 0, "obj");
  EXPECT_NE(scene, nullptr) << importer.GetErrorString();
  if (scene == nullptr) return "";
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene, format_id.c_str());
  EXPECT_NE(blob, nullptr) << exporter.GetErrorString();
  if (blob == nullptr) return "";
  std::string main(static_cast<const char*>(blob->data), blob->size);
  for (const aiExportDataBlob* b = blob->next; b != nullptr; b = b->next) {
    // An external buffer (e.g. "<name>.bin"): embed it as a data URI.
    const std::string file = std::string(b->name.C_Str());
    if (file.find("bin") == std::string::npos) continue;  // e.g. the OBJ exporter's .mtl
    const std::string uri = "data:application/octet-stream;base64," +
                            Base64(static_cast<const unsigned char*>(b->data), b->size);
    bool replaced = false;
    for (size_t pos = main.find("\"uri\""); pos != std::string::npos;
         pos = main.find("\"uri\"", pos + 1)) {
      const size_t q1 = main.find('"', pos + 5);
      const size_t q2 = main.find('"', q1 + 1);
      const std::string value = main.substr(q1 + 1, q2 - q1 - 1);
      if (value.size() >= 4 && value.substr(value.size() - 4) == ".bin") {
        main.replace(q1 + 1, q2 - q1 - 1, uri);
        replaced = true;
        break;
      }
    }
    EXPECT_TRUE(replaced) << "no external buffer uri for blob " << file;
  }
  return main;
}

std::string WriteOff(const TriangleMesh& mesh) {
  std::ostringstream out;
  out << "OFF\n" << mesh.num_vertices() << " " << mesh.num_faces() << " 0\n";
  for (const Vec3& v : mesh.vertices)
    out << Shortest(v.x()) << " " << Shortest(v.y()) << " " << Shortest(v.z()) << "\n";
  for (const auto& f : mesh.faces) out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return out.str();
}

std::string WriteAsciiPly(const TriangleMesh& mesh) {
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\nelement vertex " << mesh.num_vertices()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.num_faces()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& v : mesh.vertices)
    out << Shortest(v.x()) << " " << Shortest(v.y()) << " " << Shortest(v.z()) << "\n";
  for (const auto& f : mesh.faces) out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return out.str();
}

std::string WriteBinaryPly(const TriangleMesh& mesh) {
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << mesh.num_vertices()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.num_faces()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string s = out.str();
  for (const Vec3& v : mesh.vertices) {
    for (int i = 0; i < 3; ++i) {
      const float f = static_cast<float>(v[i]);
      s.append(reinterpret_cast<const char*>(&f), 4);
    }
  }
  for (const auto& f : mesh.faces) {
    s.push_back(3);
    for (int i = 0; i < 3; ++i) s.append(reinterpret_cast<const char*>(&f[i]), 4);
  }
  return s;
}

std::string WriteObj(const TriangleMesh& mesh) {
  std::ostringstream out;
  for (const Vec3& v : mesh.vertices)
    out << "v " << Shortest(v.x()) << " " << Shortest(v.y()) << " " << Shortest(v.z()) << "\n";
  for (const auto& f : mesh.faces)
    out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  return out.str();
}

}  // namespace graspd::testing
