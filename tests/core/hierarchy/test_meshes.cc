#include "tests/core/hierarchy/test_meshes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tests/test_support.h"

namespace graspd::testing {
namespace {

[[noreturn]] void Die(const std::string& message) {
  std::cerr << "test mesh: " << message << "\n";
  std::abort();
}

}  // namespace

TriangleMesh ParseObjForTest(const std::string& text) {
  TriangleMesh mesh;
  std::istringstream in(text);
  std::string line;
  std::vector<int32_t> poly;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      double x = 0, y = 0, z = 0;
      ls >> x >> y >> z;
      mesh.vertices.emplace_back(x, y, z);
    } else if (tag == "f") {
      poly.clear();
      std::string token;
      while (ls >> token) {
        const long i = std::strtol(token.c_str(), nullptr, 10);
        const long idx = i > 0 ? i - 1 : static_cast<long>(mesh.vertices.size()) + i;
        if (i == 0 || idx < 0 || idx >= static_cast<long>(mesh.vertices.size())) {
          Die("bad face token " + token);
        }
        poly.push_back(static_cast<int32_t>(idx));
      }
      for (size_t k = 2; k < poly.size(); ++k)
        mesh.faces.push_back({poly[0], poly[k - 1], poly[k]});
    }
  }
  return mesh;
}

TriangleMesh LoadTestMesh(const std::string& name) {
  return ParseObjForTest(ReadFileOrDie(TestDataPath("meshes/" + name)));
}

TriangleMesh Octahedron() {
  TriangleMesh m;
  m.vertices = {Vec3(1, 0, 0),  Vec3(-1, 0, 0), Vec3(0, 1, 0),
                Vec3(0, -1, 0), Vec3(0, 0, 1),  Vec3(0, 0, -1)};
  // +x=0 -x=1 +y=2 -y=3 +z=4 -z=5
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
             {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

TriangleMesh Icosphere(int levels, double radius) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.vertices = {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0),
                Vec3(0, -1, t), Vec3(0, 1, t), Vec3(0, -1, -t), Vec3(0, 1, -t),
                Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
  m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int i = 0; i < levels; ++i) m = SubdivideMidpoint(m);
  for (Vec3& v : m.vertices) v = v.normalized() * radius;
  return m;
}

TriangleMesh Torus(int nu, int nv, double major, double minor) {
  TriangleMesh m;
  const double two_pi = 2.0 * std::acos(-1.0);
  for (int i = 0; i < nu; ++i) {
    const double u = two_pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = two_pi * j / nv;
      m.vertices.emplace_back((major + minor * std::cos(v)) * std::cos(u),
                              (major + minor * std::cos(v)) * std::sin(u), minor * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return static_cast<int32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  }
  return m;
}

double SignedVolume6(const TriangleMesh& mesh) {
  double vol = 0.0;
  for (const auto& f : mesh.faces) {
    vol += mesh.vertices[f[0]].dot(mesh.vertices[f[1]].cross(mesh.vertices[f[2]]));
  }
  return vol;
}

int CountBoundaryEdges(const TriangleMesh& mesh) {
  std::map<std::pair<int32_t, int32_t>, int> count;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  int boundary = 0;
  for (const auto& [edge, n] : count) boundary += n == 1;
  return boundary;
}

bool ConsistentlyOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  std::map<std::pair<int32_t, int32_t>, int> undirected;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      if (++directed[{a, b}] > 1) return false;
      if (++undirected[{std::min(a, b), std::max(a, b)}] > 2) return false;
    }
  }
  return true;
}

}  // namespace graspd::testing
