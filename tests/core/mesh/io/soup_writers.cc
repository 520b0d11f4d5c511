#include "tests/core/mesh/io/soup_writers.h"

#include <cstdint>
#include <cstdio>

#include "absl/strings/str_cat.h"

namespace graspd::testing {
namespace {

std::string Full(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

std::string Position(const Vec3& p) {
  return absl::StrCat(Full(p.x()), " ", Full(p.y()), " ", Full(p.z()));
}

}  // namespace

std::string WriteObjText(const PolygonSoup& soup) {
  std::string out = "# written by soup_writers\n";
  for (const Vec3& p : soup.vertices) absl::StrAppend(&out, "v ", Position(p), "\n");
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    out += "f";
    for (int32_t v : soup.polygon(i)) absl::StrAppend(&out, " ", v + 1);
    out += "\n";
  }
  return out;
}

std::string WriteOffText(const PolygonSoup& soup) {
  std::string out = absl::StrCat("OFF\n", soup.vertices.size(), " ", soup.num_polygons(), " 0\n");
  for (const Vec3& p : soup.vertices) absl::StrAppend(&out, Position(p), "\n");
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    absl::StrAppend(&out, soup.polygon(i).size());
    for (int32_t v : soup.polygon(i)) absl::StrAppend(&out, " ", v);
    out += "\n";
  }
  return out;
}

std::string WriteAsciiStl(const PolygonSoup& soup) {
  std::string out = "solid soup\n";
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    out += "  facet normal 0 0 0\n    outer loop\n";
    for (int32_t v : soup.polygon(i)) {
      absl::StrAppend(&out, "      vertex ", Position(soup.vertices[v]), "\n");
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid soup\n";
}

std::string WriteBinaryStl(const PolygonSoup& soup) {
  std::string out(80, ' ');
  AppendBinary<uint32_t>(out, static_cast<uint32_t>(soup.num_polygons()), false);
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    for (int k = 0; k < 3; ++k) AppendBinary<float>(out, 0.0f, false);
    for (int32_t v : soup.polygon(i)) {
      for (int k = 0; k < 3; ++k) {
        AppendBinary<float>(out, static_cast<float>(soup.vertices[v][k]), false);
      }
    }
    AppendBinary<uint16_t>(out, 0, false);
  }
  return out;
}

std::string WritePly(const PolygonSoup& soup, PlyEncoding encoding, bool float_coordinates) {
  const char* format = encoding == PlyEncoding::kAscii                ? "ascii"
                       : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                                      : "binary_big_endian";
  const char* type = float_coordinates ? "float" : "double";
  std::string out = absl::StrCat(
      "ply\nformat ", format, " 1.0\ncomment soup_writers\nelement vertex ", soup.vertices.size(),
      "\nproperty ", type, " x\nproperty ", type, " y\nproperty ", type, " z\nelement face ",
      soup.num_polygons(), "\nproperty list uchar int vertex_indices\nend_header\n");
  const bool big = encoding == PlyEncoding::kBinaryBigEndian;
  for (const Vec3& p : soup.vertices) {
    if (encoding == PlyEncoding::kAscii) {
      absl::StrAppend(&out, Position(p), "\n");
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      if (float_coordinates) {
        AppendBinary<float>(out, static_cast<float>(p[k]), big);
      } else {
        AppendBinary<double>(out, p[k], big);
      }
    }
  }
  for (int64_t i = 0; i < soup.num_polygons(); ++i) {
    const auto polygon = soup.polygon(i);
    if (encoding == PlyEncoding::kAscii) {
      absl::StrAppend(&out, polygon.size());
      for (int32_t v : polygon) absl::StrAppend(&out, " ", v);
      out += "\n";
      continue;
    }
    AppendBinary<uint8_t>(out, static_cast<uint8_t>(polygon.size()), big);
    for (int32_t v : polygon) AppendBinary<int32_t>(out, v, big);
  }
  return out;
}

PolygonSoup OctahedronSoup() {
  PolygonSoup soup;
  const double a = 0.12345678901234567, b = -1.2345678901234567e-3, c = 3.3333333333333335;
  soup.vertices = {{a, 0, 0}, {-a, 0, 0}, {0, c, 0}, {0, -c, 0}, {0, 0, b}, {0, 0, -b}};
  const int32_t faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                               {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& f : faces) {
    soup.corners.insert(soup.corners.end(), f, f + 3);
    soup.EndPolygon();
  }
  return soup;
}

}  // namespace graspd::testing
